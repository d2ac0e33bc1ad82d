//! Calibration against labelled regimes, and the ROP fit of eq. 8.

use std::path::Path;

use crate::common::*;

#[test]
fn the_calibrated_parameter_file_gives_the_documented_best_match() {
    // FIXME: the paper reports stick-slip at 1800 m; the closest set the
    // calibration found (docs/calibration.md) gives three of four in the
    // paper's fixed window, normal there. This pins the documented best
    // match in that window; settled from rest the same set gives two of four
    // (docs/steady-states.md): its "three of four" is a start-up transient.
    let d = tmp("calibrated");
    let params = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../sweeps/params/withdrawn-paper-fixed-window.toml");
    let params = params.display().to_string();
    for (depth, rpm, wob, kc, want) in [
        ("1500", "163.1", "4.395", "6e6", "normal"),
        ("1800", "171", "4.29", "1.09e7", "normal"),
        ("1600", "176.4", "4.96", "1.83e7", "bit_bounce"),
        (
            "1580",
            "176.4",
            "4.96",
            "1.83e8",
            "stick_slip_and_bit_bounce",
        ),
    ] {
        let o = ok(
            &[
                "simulate",
                "--params",
                &params,
                "--depth-m",
                depth,
                "--rpm",
                rpm,
                "--wob-klbf",
                wob,
                "--kc-n-per-m",
                kc,
                "--window",
                "fixed",
                "--json",
                "--no-plot",
            ],
            &d,
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["regime"], want, "{depth} m");
    }
}

#[test]
fn calibrate_writes_its_outputs_from_well_labels() {
    let d = tmp("calibrate");
    let depth = DEPTH_SPEC.replace(
        "[[depth.well.intervals]]",
        "[[depth.well.labels]]\nfrom_m = 1500.0\nto_m = 1502.0\nregime = \"normal\"\n[[depth.well.intervals]]",
    );
    write_spec(&d, "depth.toml", &depth);
    write_spec(
        &d,
        "cal.toml",
        r#"
name = "cal"
samples = 4
refine_best = 1
refine_evaluations = 6
friction_laws = ["stribeck_floor"]
[labels_from_well]
spec = "depth.toml"
step_m = 1.0
[window]
duration_s = 20.0
transient_s = 10.0
[[bound]]
param = "bit_rock.mu_e"
min = 0.5
max = 1.0
[[bound]]
param = "mu_d_ratio"
min = 0.5
max = 0.9
"#,
    );
    let o = ok(&["calibrate", "cal.toml", "--out", "cal"], &d);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("of 3 labels"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let labels = read(&d.join("cal/labels.parquet"));
    assert_eq!(labels.height(), 3, "1500, 1501 and 1502 m");
    assert_eq!(read(&d.join("cal/samples.parquet")).height(), 4);
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("cal/calibration.json")).unwrap())
            .unwrap();
    assert_eq!(report["one_at_a_time_ranges"].as_array().unwrap().len(), 2);
    // The best set is a parameter file simulate accepts.
    ok(
        &[
            "simulate",
            "--params",
            "cal/best-params.toml",
            "--duration-s",
            "10",
            "--transient-s",
            "5",
            "--no-plot",
        ],
        &d,
    );
}

#[test]
fn calibration_labels_can_claim_that_a_regime_exists_or_is_the_only_one() {
    // At 1800 m, 110 rpm, 10 klbf stick-slip and smooth rotation coexist:
    // "stick-slip exists here" holds, "only normal here" fails, whatever
    // the (narrow) box.
    let d = tmp("claims");
    let spec = r#"
name = "claims"
samples = 2
refine_best = 0
friction_laws = ["stribeck_floor"]
[census]
random_starts = 2
[[bound]]
param = "formation.s0_m"
min = 1.0e-5
max = 1.1e-5
[[label]]
name = "exists"
depth_m = 1800.0
rpm = 110.0
wob_klbf = 10.0
k_c_n_per_m = 1.09e7
regime = "stick_slip"
claim = "exists"
[[label]]
name = "only"
depth_m = 1800.0
rpm = 110.0
wob_klbf = 10.0
k_c_n_per_m = 1.09e7
regime = "normal"
claim = "only"
"#;
    write_spec(&d, "c.toml", spec);
    ok(&["calibrate", "c.toml", "--out", "out"], &d);
    let labels = read(&d.join("out/labels.parquet"));
    let matched: Vec<Option<bool>> = labels
        .column("match")
        .unwrap()
        .bool()
        .unwrap()
        .iter()
        .collect();
    assert_eq!(matched, vec![Some(true), Some(false)]);
    assert_eq!(strs(&labels, "claim"), vec!["exists", "only"]);
    // A claim on the attractors needs the settled window.
    write_spec(
        &d,
        "f.toml",
        &spec.replace("[census]", "[window]\nmode = \"fixed\"\n[census]"),
    );
    refused(
        &d,
        &["calibrate", "f.toml", "--out", "f"],
        &["settled window"],
    );
}

#[test]
fn rop_fit_recovers_the_constants_of_a_log_made_from_eq_8() {
    let d = tmp("rop-fit");
    // A log whose ROP is eq. 8 with c1 = 3e-8, c2 = -2e-4 (SI) at the
    // logged WOB and speed, to the 0.01 m/h the file is written with.
    let (c1, c2) = (3e-8_f64, -2e-4_f64);
    let mut csv = String::from("depth,wob_kn,rpm,rop\n");
    for i in 0..=80 {
        let z = 1500.0 + 0.1 * i as f64;
        // Constant within each 1 m bin of the sweep, so that the bin's
        // medians are one point of eq. 8.
        let k = z.round() as usize;
        let wob_n = 20e3 + 2500.0 * ((k * 7) % 9) as f64;
        let rpm = 60.0 + 15.0 * ((k * 5) % 7) as f64;
        let w = rpm * std::f64::consts::PI / 30.0;
        let rop = (c1 * wob_n * w.sqrt() + c2) * 3600.0;
        csv += &format!("{z:.2},{:.3},{rpm:.1},{rop:.2}\n", wob_n / 1e3);
    }
    std::fs::write(d.join("made.csv"), csv).unwrap();
    let spec = log_spec(
        "made.csv",
        r#"{ depth = "depth", wob = "wob_kn", rotary_speed = "rpm", rop = "rop" }"#,
        r#"{ depth = "m", wob = "kN", rotary_speed = "rpm", rop = "m/h" }"#,
        "",
    );
    write_spec(&d, "made.toml", &spec);
    write_spec(
        &d,
        "fit.toml",
        "name = \"fit\"\n[rop_fit]\nfit = \"made.toml\"\nc1 = [0.0, 1e-5]\nc2_m_per_s = [-0.02, 0.02]\n",
    );
    ok(&["calibrate", "fit.toml", "--out", "fit"], &d);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("fit/rop-fit.json")).unwrap())
            .unwrap();
    let (f1, f2) = (j["c1"].as_f64().unwrap(), j["c2_m_per_s"].as_f64().unwrap());
    // Exact but for the log's 0.01 m/h rounding.
    assert!((f1 - c1).abs() < 1e-3 * c1, "c1 {f1}");
    assert!((f2 - c2).abs() < 2e-2 * c2.abs(), "c2 {f2}");
    assert!(j["wells"][0]["fitted"]["r2"].as_f64().unwrap() > 0.9);
    // The fitted constants as a parameter file.
    let p = std::fs::read_to_string(d.join("fit/rop-fit.toml")).unwrap();
    assert!(p.contains("[rop]") && p.contains("c1 =") && p.contains("c2_m_per_s ="));
    ok(
        &[
            "simulate",
            "--params",
            "fit/rop-fit.toml",
            "--no-plot",
            "--window",
            "fixed",
            "--duration-s",
            "10",
            "--transient-s",
            "5",
        ],
        &d,
    );
    // Bad bounds and a sweep without a log are refused, naming them.
    write_spec(
        &d,
        "bad.toml",
        "name = \"b\"\n[rop_fit]\nfit = \"made.toml\"\nc1 = [1.0, 0.0]\n",
    );
    refused(&d, &["calibrate", "bad.toml"], &["rop_fit.c1", "min < max"]);
    write_spec(&d, "nolog.toml", DEPTH_SPEC);
    write_spec(
        &d,
        "bad2.toml",
        "name = \"b\"\n[rop_fit]\nfit = \"nolog.toml\"\n",
    );
    refused(
        &d,
        &["calibrate", "bad2.toml"],
        &["nolog.toml", "logged ROP"],
    );
}
