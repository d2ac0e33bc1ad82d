//! Drilling logs (CSV, LAS, Parquet, spreadsheets' encodings, the Volve
//! logs where present), one case in detail and every plot kind.

use std::path::Path;

use polars::prelude::*;

use crate::common::*;

#[test]
fn logs_from_spreadsheets_read_with_a_byte_order_mark_or_latin1() {
    let d = tmp("bom");
    let text = std::fs::read_to_string(data("log.csv")).unwrap();
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend_from_slice(text.as_bytes());
    std::fs::write(d.join("bom.csv"), &bom).unwrap();
    let mut latin = b"# caf\xE9 au lait, written by a rig's spreadsheet\n".to_vec();
    latin.extend_from_slice(text.as_bytes());
    std::fs::write(d.join("latin.csv"), &latin).unwrap();
    let cols = r#"{ depth = "MD m", wob = "WOB klbf", rotary_speed = "RPM" }"#;
    let units = r#"{ depth = "m", wob = "klbf", rotary_speed = "rpm" }"#;
    write_spec(
        &d,
        "plain.toml",
        &log_spec(&data("log.csv"), cols, units, ""),
    );
    sweep(&d, "plain.toml", "plain", &[]);
    let want = without_wall(&d.join("plain/cases.parquet"));
    for (file, note) in [("bom.csv", "byte-order mark"), ("latin.csv", "Latin-1")] {
        let p = d.join(file).display().to_string();
        write_spec(&d, "s.toml", &log_spec(&p, cols, units, ""));
        let out = format!("out-{file}");
        let o = sweep(&d, "s.toml", &out, &[]);
        assert!(String::from_utf8_lossy(&o.stderr).contains(note), "{file}");
        assert!(
            without_wall(&d.join(format!("{out}/cases.parquet"))).equals_missing(&want),
            "{file}"
        );
    }
}

#[test]
fn simulate_prints_json_and_writes_the_trajectory() {
    let d = tmp("simjson");
    let o = ok(
        &[
            "simulate",
            "--depth-m",
            "1500",
            "--rpm",
            "40",
            "--wob-klbf",
            "15",
            "--duration-s",
            "60",
            "--transient-s",
            "30",
            "--json",
            "--trajectory",
            "traj.parquet",
            "--plot-dir",
            "plots",
        ],
        &d,
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["regime"], "stick_slip");
    assert_eq!(v["stick"], true);
    for k in [
        "bounce",
        "stick_fraction",
        "bounce_fraction",
        "ssi",
        "x_max",
        "rop_m_per_h",
        "mse_pa",
        "solver",
        "params",
    ] {
        assert!(!v[k].is_null(), "{k} missing");
    }
    assert!(v["x_max"].as_array().unwrap().len() > 5);
    let t = read(&d.join("traj.parquet"));
    let cols: Vec<String> = t.get_column_names().iter().map(|s| s.to_string()).collect();
    assert_eq!(
        cols,
        [
            "t_s",
            "x_m",
            "v_m_s",
            "phi_rad",
            "phi_dot_rad_s",
            "phi_mr_rad",
            "wob_n",
            "tob_n_m"
        ]
    );
    // Every 5 ms over 60 s.
    assert_eq!(t.height(), 12_001);
    check_png(&d.join("plots/case.png"));
    check_svg(&d.join("plots/case.svg"));
}

#[test]
fn every_plot_kind_renders() {
    let d = tmp("plots");
    write_spec(&d, "s.toml", DEPTH_SPEC);
    write_spec(&d, "g.toml", GRID_SPEC);
    sweep_with_plots(&d, "s.toml", "depth", &[]);
    sweep_with_plots(&d, "g.toml", "grid", &[]);
    for f in ["depth/bifurcation", "grid/regime-map", "grid/ssi-map"] {
        check_png(&d.join(format!("{f}.png")));
        check_svg(&d.join(format!("{f}.svg")));
    }
    // Field units on request.
    ok(&["plot", "depth", "--units", "field"], &d);
    assert!(
        std::fs::read_to_string(d.join("depth/bifurcation.svg"))
            .unwrap()
            .contains("depth (ft)")
    );
}

#[test]
fn csv_and_las_logs_give_the_same_cases() {
    let d = tmp("las");
    let cols = r#"{ depth = "MD m", wob = "WOB klbf", rotary_speed = "RPM", rop = "ROP m/h", torque = "Torque kN.m" }"#;
    let units =
        r#"{ depth = "m", wob = "klbf", rotary_speed = "rpm", rop = "m/h", torque = "kN.m" }"#;
    write_spec(&d, "csv.toml", &log_spec(&data("log.csv"), cols, units, ""));
    // LAS: mnemonics mapped, units from the ~C section.
    let las_cols =
        r#"{ depth = "DEPT", wob = "WOB", rotary_speed = "RPM", rop = "ROP", torque = "TQ" }"#;
    write_spec(
        &d,
        "las.toml",
        &log_spec(&data("log.las"), las_cols, "{}", ""),
    );
    sweep(&d, "csv.toml", "csv", &[]);
    sweep(&d, "las.toml", "las", &[]);
    let a = without_wall(&d.join("csv/cases.parquet"));
    let b = without_wall(&d.join("las/cases.parquet"));
    assert_eq!(a.height(), 9);
    assert!(a.equals_missing(&b), "CSV and LAS differ");
    // Bin at 1500 m: samples 1499.5..1500.5 -> 1500, 1500.25 (2 rows); the
    // median torque of 2.5 and 2.55 kN.m is 2525 N m.
    let samples: Vec<u32> = u32s(&a, "log_samples");
    assert_eq!(samples[0], 2);
    assert_eq!(samples[1], 4);
    let tq: Vec<f64> = f64s(&a, "measured_torque_n_m");
    assert!((tq[0] - 2525.0).abs() < 1e-9, "{}", tq[0]);
    // WOB median of 4.40 and 4.41 klbf, in N.
    let wob: Vec<f64> = f64s(&a, "f_b_n");
    assert!(
        (wob[0] - 4.405 * 4_448.221_615_260_5).abs() < 1e-6,
        "{}",
        wob[0]
    );
}

#[test]
fn a_messy_log_imports_with_its_problems_counted() {
    let d = tmp("messy");
    let cols =
        r#"{ depth = "depth_ft", wob = "wob_kkgf", rotary_speed = "rpm", rop = "rop_ft_h" }"#;
    let units = r#"{ depth = "ft", wob = "kkgf", rotary_speed = "rpm", rop = "ft/h" }"#;
    write_spec(&d, "m.toml", &log_spec(&data("messy.csv"), cols, units, ""));
    let o = sweep(&d, "m.toml", "m", &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(
            "42 rows: 32 used, 3 null, 4 off bottom, 3 with depth going back, 2 duplicated depths"
        ),
        "{err}"
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("m/manifest.json")).unwrap()).unwrap();
    let r = &m["log_import"]["report"];
    assert_eq!(
        (
            r["rows"].as_u64(),
            r["null_rows"].as_u64(),
            r["off_bottom_rows"].as_u64()
        ),
        (Some(42), Some(3), Some(4))
    );
    assert_eq!(
        (
            r["depth_not_increasing_rows"].as_u64(),
            r["duplicated_depth_rows"].as_u64()
        ),
        (Some(3), Some(2))
    );
    // 2 kkgf = 19,613.3 N; 10 ft/h = 3.048 m/h.
    let cases = read(&d.join("m/cases.parquet"));
    let wob: Vec<f64> = f64s(&cases, "f_b_n");
    assert!((wob[0] - 19_613.3).abs() < 1e-6);
    let rop: Vec<Option<f64>> = cases
        .column("measured_rop_m_per_h")
        .unwrap()
        .f64()
        .unwrap()
        .iter()
        .collect();
    assert!((rop[0].unwrap() - 3.048).abs() < 1e-12);

    // Missing mapped column, unknown unit, no usable rows.
    let bad_col = r#"{ depth = "depth_ft", wob = "weight", rotary_speed = "rpm" }"#;
    fails_with(
        &d,
        &log_spec(&data("messy.csv"), bad_col, units, ""),
        &["messy.csv", "weight", "columns.wob"],
    );
    let bad_unit = r#"{ depth = "ft", wob = "stone", rotary_speed = "rpm" }"#;
    fails_with(
        &d,
        &log_spec(&data("messy.csv"), cols, bad_unit, ""),
        &["messy.csv", "stone", "units.wob"],
    );
    let spec = log_spec(&data("messy.csv"), cols, units, "")
        .replace("units = {", "off_bottom_below_n = 1e9\nunits = {");
    fails_with(&d, &spec, &["messy.csv", "no usable rows"]);
}

#[test]
#[cfg_attr(
    not(volve_data),
    ignore = "the Volve logs (../shared/data/volve-usrop beside the repository) are absent"
)]
fn volve_logs_import_and_sweep_where_the_data_is_present() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let d = tmp("volve");
    for (spec, from, to) in [
        ("sweeps/volve-f5.toml", "3000", "3010"),
        ("sweeps/volve-f7.toml", "400", "410"),
    ] {
        let spec = root.join(spec).display().to_string();
        let o = ok(
            &[
                "run",
                &spec,
                "--from-m",
                from,
                "--to-m",
                to,
                "--out",
                "v",
                "--force",
                "--quiet",
                "--no-plot",
            ],
            &d,
        );
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("used"),
            "import report printed"
        );
        let c = read(&d.join("v/cases.parquet"));
        assert_eq!(c.height(), 11);
        let status: Vec<&str> = strs(&c, "status");
        assert!(status.iter().all(|s| *s == "ok"), "{spec}: {status:?}");
        let rop = c
            .column("measured_rop_m_per_h")
            .unwrap()
            .f64()
            .unwrap()
            .iter()
            .flatten()
            .count();
        assert_eq!(rop, 11, "measured ROP carried into the table");
    }
}

#[test]
fn a_parquet_log_gives_the_same_cases_as_the_csv() {
    let d = tmp("parquet-log");
    // The CSV fixture written as Parquet, with the same column names.
    let text = std::fs::read_to_string(data("log.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let cols: Vec<Column> = (0..header.len())
        .map(|k| {
            Column::new(
                header[k].into(),
                rows.iter().map(|r| r[k]).collect::<Vec<f64>>(),
            )
        })
        .collect();
    let mut df = DataFrame::new(rows.len(), cols).unwrap();
    ParquetWriter::new(std::fs::File::create(d.join("log.parquet")).unwrap())
        .finish(&mut df)
        .unwrap();
    let cols = r#"{ depth = "MD m", wob = "WOB klbf", rotary_speed = "RPM", rop = "ROP m/h", torque = "Torque kN.m" }"#;
    let units =
        r#"{ depth = "m", wob = "klbf", rotary_speed = "rpm", rop = "m/h", torque = "kN.m" }"#;
    write_spec(&d, "csv.toml", &log_spec(&data("log.csv"), cols, units, ""));
    write_spec(
        &d,
        "pq.toml",
        &log_spec(
            &d.join("log.parquet").display().to_string(),
            cols,
            units,
            "",
        ),
    );
    sweep(&d, "csv.toml", "csv", &[]);
    sweep(&d, "pq.toml", "pq", &[]);
    assert!(
        without_wall(&d.join("csv/cases.parquet"))
            .equals_missing(&without_wall(&d.join("pq/cases.parquet")))
    );
}
