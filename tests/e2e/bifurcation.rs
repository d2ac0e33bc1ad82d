//! `drillsweep continue`: branches, special points, two-parameter curves,
//! continuation in depth along a well.

use crate::common::*;

#[test]
fn continue_finds_the_hopf_point_and_the_fold_and_a_spec_run_gives_the_same_tables() {
    let d = tmp("continue");
    let o = ok(
        &at_1800m(
            "continue",
            &[
                "--set", "s0_m=0", "--param", "rpm", "--from", "20", "--to", "200", "--out", "c",
                "--json",
            ],
        ),
        &d,
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let sp = v["special_points"].as_array().unwrap();
    let find = |kind: &str| {
        sp.iter()
            .find(|s| s["kind"] == kind)
            .unwrap_or_else(|| panic!("no {kind} in {sp:?}"))["param_value"]
            .as_f64()
            .unwrap()
    };
    // The project's analytic boundary (crates/model/tests/stability.rs).
    assert!((find("hopf") - 33.127).abs() < 1e-3, "{}", find("hopf"));
    assert!((130.0..140.0).contains(&find("fold")), "{}", find("fold"));
    for f in [
        "branches.parquet",
        "points.parquet",
        "manifest.json",
        "continuation.png",
        "continuation.svg",
    ] {
        assert!(d.join("c").join(f).exists(), "{f}");
    }
    let b = read(&d.join("c/branches.parquet"));
    let fam = strs(&b, "family");
    assert!(fam.contains(&"steady_rotation") && fam.contains(&"cycle"));
    for c in [
        "branch_id",
        "point_index",
        "param_value",
        "period_s",
        "x_max_m",
        "bit_speed_min_rad_s",
        "bit_speed_max_rad_s",
        "stick_fraction",
        "bounce_fraction",
        "stable",
        "max_multiplier",
        "unstable_multipliers",
        "trivial_multiplier_error",
        "flagged",
        "branch_end",
    ] {
        assert!(b.column(c).is_ok(), "branches.parquet lacks {c}");
    }
    let p = read(&d.join("c/points.parquet"));
    assert!(strs(&p, "kind").contains(&"hopf"));
    // The same job as a spec through `run`: the same tables.
    write_spec(&d, "c.toml", CONTINUE_SPEC);
    sweep(&d, "c.toml", "s", &[]);
    for t in ["branches.parquet", "points.parquet"] {
        assert!(
            read(&d.join("c").join(t)).equals_missing(&read(&d.join("s").join(t))),
            "{t}"
        );
    }
    // An occupied folder is refused, --force replaces it.
    refused(
        &d,
        &["run", "c.toml", "--out", "s", "--no-plot", "--quiet"],
        &["already holds results"],
    );
    ok(&["plot", "s"], &d);
    assert!(d.join("s/continuation.png").exists());
    // From the stick-slip attractor a run from rest settles on at 100 rpm
    // (--start cycle), the same fold of cycles.
    let o = ok(
        &at_1800m(
            "continue",
            &[
                "--set",
                "s0_m=0",
                "--param",
                "rpm",
                "--from",
                "100",
                "--to",
                "200",
                "--start",
                "cycle",
                "--out",
                "cyc",
                "--json",
                "--no-plot",
            ],
        ),
        &d,
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let fold = v["special_points"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["kind"] == "fold" && s["family"] == "cycle")
        .expect("a fold from the cycle's own start")["param_value"]
        .as_f64()
        .unwrap();
    assert!(
        (fold - find("fold")).abs() < 1e-3,
        "{fold} against {}",
        find("fold")
    );
}

#[test]
fn two_parameter_curves_are_the_same_on_one_and_two_threads() {
    let d = tmp("curves");
    let base = [
        "continue",
        "--depth-m",
        "1800",
        "--kc-n-per-m",
        "1.09e7",
        "--set",
        "s0_m=0",
        "--param",
        "rpm",
        "--from",
        "20",
        "--to",
        "120",
        "--second",
        "wob_klbf=4,6",
        "--no-plot",
    ];
    for (t, out) in [("1", "one"), ("2", "two")] {
        let mut a = base.to_vec();
        a.extend_from_slice(&["--threads", t, "--out", out]);
        ok(&a, &d);
    }
    let one = read(&d.join("one/curves.parquet"));
    assert!(one.equals_missing(&read(&d.join("two/curves.parquet"))));
    // A Hopf point and a fold of cycles at each WOB, the fold at higher
    // speed with more weight.
    let curve = strs(&one, "curve");
    let x = f64s(&one, "param_value");
    let folds: Vec<f64> = (0..curve.len())
        .filter(|&i| curve[i] == "cycle:fold")
        .map(|i| x[i])
        .collect();
    assert_eq!(folds.len(), 2, "{curve:?}");
    assert!(folds[0] < folds[1], "{folds:?}");
    assert_eq!(
        curve
            .iter()
            .filter(|c| **c == "steady_rotation:hopf")
            .count(),
        2
    );
}

#[test]
fn continuation_along_the_sample_well_follows_each_stretch_of_its_operating_point() {
    let d = tmp("continue-well");
    let well = sample_well();
    let well = well.to_str().unwrap();
    ok(
        &[
            "continue",
            "--well",
            well,
            "--param",
            "depth_m",
            "--from",
            "1470",
            "--to",
            "1810",
            "--out",
            "w",
            "--no-plot",
        ],
        &d,
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("w/manifest.json")).unwrap()).unwrap();
    let branches = m["branches"].as_array().unwrap();
    // One branch per interval of the sample well (its operating point
    // jumps at each boundary), each followed to its end.
    assert_eq!(branches.len(), 6, "{branches:?}");
    assert!(
        branches.iter().all(|b| b["ended_normally"] == true),
        "{branches:?}"
    );
    let b = read(&d.join("w/branches.parquet"));
    let z = f64s(&b, "param_value");
    assert!(z.iter().all(|&z| (1469.0..=1811.0).contains(&z)));
    assert_eq!(f64s(&b, "depth_m"), z);
    // The bit leaves the rock on steady rotation near the bottom of the
    // second basalt interval (the rig reports bit-bounce at 1600 m).
    let p = read(&d.join("w/points.parquet"));
    let graze: Vec<f64> = strs(&p, "kind")
        .iter()
        .zip(f64s(&p, "param_value"))
        .filter(|(k, _)| **k == "grazing")
        .map(|(_, z)| z)
        .collect();
    assert!(
        graze.iter().any(|z| (1590.0..1611.0).contains(z)),
        "{graze:?}"
    );
    refused(
        &d,
        &[
            "continue",
            "--well",
            well,
            "--param",
            "rpm",
            "--from",
            "20",
            "--to",
            "60",
            "--no-plot",
        ],
        &["continue.well", "depth_m"],
    );
    refused(
        &d,
        &[
            "continue",
            "--well",
            well,
            "--param",
            "depth_m",
            "--from",
            "1470",
            "--to",
            "1500",
            "--second",
            "wob_klbf=2,4",
            "--no-plot",
        ],
        &["no second parameter along a well"],
    );
    refused(
        &d,
        &[
            "continue",
            "--well",
            well,
            "--param",
            "depth_m",
            "--from",
            "1000",
            "--to",
            "1500",
            "--no-plot",
        ],
        &["continue.from = 1000", "outside the well"],
    );
}

#[test]
fn continue_start_torus_gives_the_lobed_stick_slip_branches_and_refuses_a_flat_surface() {
    let d = tmp("continue-torus");
    let point = at_1800m(
        "continue",
        &[
            "--param", "rpm", "--from", "60", "--to", "62", "--start", "torus",
        ],
    );
    let args: Vec<&str> = point.iter().copied().chain(["--out", "t"]).collect();
    ok(&args, &d);
    let b = read(&d.join("t/branches.parquet"));
    let (fam, param, id) = (strs(&b, "family"), strs(&b, "param"), u64s(&b, "branch_id"));
    let (pv, s0, rpm) = (
        f64s(&b, "param_value"),
        f64s(&b, "s0_m"),
        f64s(&b, "omega_mr_rpm"),
    );
    let rot = b.column("rotation_number").unwrap().f64().unwrap();
    // Steady rotation, the torus in s0 at 60 rpm (0 to the default 1e-5 m),
    // the torus in rpm at 1e-5 m; the rotation columns on torus rows only.
    let rows = |k: u64| -> Vec<usize> { (0..id.len()).filter(|&i| id[i] == k).collect() };
    assert!(
        rows(0)
            .into_iter()
            .all(|i| fam[i] == "steady_rotation" && rot.get(i).is_none())
    );
    assert!(
        rows(1)
            .into_iter()
            .all(|i| fam[i] == "torus" && param[i] == "s0_m" && (rpm[i] - 60.0).abs() < 1e-9)
    );
    assert!(rows(1).into_iter().all(|i| (s0[i] - pv[i]).abs() < 1e-18));
    let last_s0 = *rows(1).last().unwrap();
    assert!((s0[last_s0] - 1e-5).abs() < 1e-15);
    assert!(
        rows(2)
            .into_iter()
            .all(|i| param[i] == "omega_mr_rpm" && (s0[i] - 1e-5).abs() < 1e-15)
    );
    assert!(rows(2).into_iter().all(|i| {
        let r = rot.get(i).unwrap();
        (0.0..1.0).contains(&r)
    }));
    // At s0 = 0 the torus is the flat model's cycle (`--start cycle`, s0
    // = 0): its mean return is the cycle's period.
    let period = f64s(&b, "period_s");
    let first_s0 = rows(1)[0];
    let flat_cycle: Vec<&str> = point
        .iter()
        .map(|a| if *a == "torus" { "cycle" } else { a })
        .chain(["--set", "s0_m=0", "--max-points", "2", "--out", "c"])
        .collect();
    ok(&flat_cycle, &d);
    let c = read(&d.join("c/branches.parquet"));
    let cyc = (0..c.height())
        .find(|&i| strs(&c, "family")[i] == "cycle")
        .expect("a cycle row");
    let t_c = f64s(&c, "period_s")[cyc];
    assert!(
        (period[first_s0] - t_c).abs() < 1e-8 * t_c,
        "{} against {t_c}",
        period[first_s0]
    );
    check_png(&d.join("t/continuation.png"));
    // A flat surface has no torus; it says which start it wants.
    let flat: Vec<&str> = point
        .iter()
        .copied()
        .chain(["--set", "s0_m=0", "--out", "f"])
        .collect();
    refused(
        &d,
        &flat,
        &["torus", "formation.s0_m > 0", "start = \"cycle\""],
    );
    // No stick-slip from rest at 190 rpm: no cycle to start the torus from.
    let smooth: Vec<&str> = point
        .iter()
        .map(|a| match *a {
            "60" => "190",
            "62" => "200",
            a => a,
        })
        .chain(["--out", "s"])
        .collect();
    refused(
        &d,
        &smooth,
        &["--start torus", "190", "no cycle to continue"],
    );
}

#[test]
fn continue_start_torus_from_ns_gives_the_unstable_torus_born_at_the_neimark_sacker_point() {
    let d = tmp("continue-torus-ns");
    let args = at_1800m(
        "continue",
        &[
            "--param",
            "rpm",
            "--from",
            "20",
            "--to",
            "40",
            "--start",
            "torus-from-ns",
            "--out",
            "n",
            "--no-plot",
        ],
    );
    ok(&args, &d);
    let b = read(&d.join("n/branches.parquet"));
    let (fam, param, id) = (strs(&b, "family"), strs(&b, "param"), u64s(&b, "branch_id"));
    let (pv, stable) = (
        f64s(&b, "param_value"),
        b.column("stable").unwrap().bool().unwrap(),
    );
    let p = read(&d.join("n/points.parquet"));
    // Steady rotation's Neimark-Sacker point (33.13 rpm, docs/envelope.md).
    let ns = (0..p.height())
        .find(|&i| strs(&p, "kind")[i] == "neimark_sacker")
        .map(|i| f64s(&p, "param_value")[i])
        .expect("a Neimark-Sacker point");
    assert!((ns - 33.127).abs() < 0.01, "{ns}");
    // The torus in s0 starts 0.5 % of the range (0.1 rpm) above it, and the
    // torus along rpm from there to 40 rpm is unstable: it is the one
    // that meets the stable stick-slip torus at their fold.
    let along: Vec<usize> = (0..id.len())
        .filter(|&i| fam[i] == "torus" && param[i] == "omega_mr_rpm")
        .collect();
    assert!(along.len() > 5, "{} torus points along rpm", along.len());
    let first = pv[along[0]];
    assert!(first > ns && first < ns + 0.2, "{first} against {ns}");
    assert!((pv[*along.last().unwrap()] - 40.0).abs() < 1e-6);
    assert!(along.iter().all(|&i| stable.get(i) == Some(false)));
    // Where there is no Neimark-Sacker point, or no lobes, it says so.
    let no_ns = at_1800m(
        "continue",
        &[
            "--param",
            "rpm",
            "--from",
            "40",
            "--to",
            "60",
            "--start",
            "torus-from-ns",
            "--out",
            "x",
        ],
    );
    refused(&d, &no_ns, &["no Hopf point", "no Neimark-Sacker point"]);
    let flat: Vec<&str> = args.iter().copied().chain(["--set", "s0_m=0"]).collect();
    refused(&d, &flat, &["torus_from_ns", "formation.s0_m > 0"]);
}
