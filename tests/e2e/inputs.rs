//! Bad input refused before any run, each message naming the flag, key or
//! file; the conventions users expect of a command line.

use crate::common::*;

#[test]
fn bad_input_is_refused_before_the_run_with_a_message_naming_it() {
    let d = tmp("bad-input");
    const G: [&str; 9] = [
        "grid",
        "--kc-n-per-m",
        "6e6",
        "--depth-m",
        "1800",
        "--quiet",
        "--no-plot",
        "--out",
        "g",
    ];
    let cases = [
        // Crashes and unbounded work.
        Bad {
            args: &["--rpm=1:2:4000000000000000000", "--wob-klbf", "4"],
            needles: &["max_cases"],
        },
        Bad {
            args: &["--rpm=1:2:1000000000", "--wob-klbf", "4"],
            needles: &["1000000000 cases"],
        },
        Bad {
            args: &["--rpm", "100", "--wob-klbf", "4", "--threads", "100000"],
            needles: &["--threads 100000"],
        },
        // Wrong successes.
        Bad {
            args: &["--rpm", "100", "--omega-rad-s=10", "--wob-klbf", "4"],
            needles: &["--rpm", "--omega-rad-s"],
        },
        Bad {
            args: &["--rpm", "100", "--wob-klbf", "4", "--wob-n=10000"],
            needles: &["--wob-klbf", "--wob-n"],
        },
        Bad {
            args: &["--rpm", "100", "--wob-klbf", "4", "--rtol", "0"],
            needles: &["rtol"],
        },
        Bad {
            args: &["--rpm", "100", "--wob-klbf", "4", "--rtol", "nan"],
            needles: &["rtol"],
        },
        Bad {
            args: &["--rpm", "100", "--wob-klbf", "4", "--rtol", "10"],
            needles: &["rtol"],
        },
        Bad {
            args: &["--rpm", "100", "--wob-klbf", "4", "--name", ".."],
            needles: &["name", "\"..\""],
        },
        Bad {
            args: &[
                "--rpm",
                "100",
                "--wob-klbf",
                "4",
                "--duration-s",
                "1e9",
                "--transient-s",
                "10",
            ],
            needles: &["duration_s"],
        },
        // Negative numbers reach the range check.
        Bad {
            args: &["--rpm", "-1", "--wob-klbf", "4"],
            needles: &["omega_mr_rpm", "-1"],
        },
    ];
    for c in cases {
        let mut args: Vec<&str> = G.to_vec();
        args.extend_from_slice(c.args);
        refused(&d, &args, c.needles);
        assert!(!d.join("g/cases.parquet").exists(), "{:?} ran", c.args);
    }
    refused(
        &d,
        &[
            "simulate",
            "--record-dt-s",
            "1e-9",
            "--trajectory",
            "t.parquet",
        ],
        &["--record-dt-s"],
    );
    // Specs: a depth sweep without a case limit, a criterion that can
    // never fire, a solver setting that fails every case, overlapping
    // intervals, a depth the string cannot reach.
    for (spec, needles) in [
        (DEPTH_SPEC.replace("step_m = 1.0", "step_m = 1e-9"), &["depths"][..]),
        (DEPTH_SPEC.replace("from_m = 1500.0\nto_m = 1506.0", "from_m = 0.0\nto_m = 1e300"), &["depths"][..]),
        (DEPTH_SPEC.replace("[depth]", "[criteria]\nstick_speed_rad_s = -1.0\n[depth]"), &["criteria.stick_speed_rad_s"][..]),
        (DEPTH_SPEC.replace("[depth]", "[criteria]\nstick_speed_rad_s = nan\n[depth]"), &["criteria.stick_speed_rad_s"][..]),
        (DEPTH_SPEC.replace("[depth]", "[solver]\nmax_step_period_fraction = 0.0\n[depth]"), &["max_step_period_fraction"][..]),
        (DEPTH_SPEC.replace("from_m = 1500.0\nto_m = 1506.0", "from_m = -10.0\nto_m = 1506.0"), &["depth.from_m", "operating.depth_m"][..]),
        (
            DEPTH_SPEC.replace("rpm = 163.1\n", "rpm = 163.1\n[[depth.well.intervals]]\nfrom_m = 1500.0\nto_m = 1700.0\nlithology = \"basalt\"\nk_c_n_per_m = 1e8\nwob_klbf = 4.0\nrpm = 100.0\n"),
            &["overlap", "basalt"][..],
        ),
    ] {
        fails_with(&d, &spec, needles);
    }
}

#[test]
fn bad_specs_fail_with_a_clear_message() {
    let d = tmp("bad");
    fails_with(
        &d,
        &GRID_SPEC.replace("[grid]", "[grid]\nmax_case = 5"),
        &["bad.toml", "unknown field", "max_case", "line"],
    );
    fails_with(
        &d,
        &GRID_SPEC.replace("duration_s = 20.0", "duration_s = \"long\""),
        &["bad.toml", "duration_s"],
    );
    fails_with(
        &d,
        &DEPTH_SPEC.replace("step_m = 1.0", "step_m = -1.0"),
        &["bad.toml", "step_m"],
    );
    fails_with(
        &d,
        &GRID_SPEC.replace("[grid]", "[grid]\nmax_cases = 5"),
        &["9 cases exceed grid.max_cases = 5"],
    );
    fails_with(
        &d,
        &GRID_SPEC.replace("omega_mr_rpm", "omega_furlongs"),
        &["omega_furlongs"],
    );
    fails_with(
        &d,
        &GRID_SPEC.replace("[window]", "[params.bit_rock]\nmu_e = \"high\"\n[window]"),
        &["mu_e"],
    );
    let o = run(&["run", "missing.toml"], &d);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.toml"));
    let log_spec = DEPTH_SPEC.replace(
        "[[depth.well.intervals]]",
        "[depth.well.log]\npath = \"nolog.csv\"\ncolumns = { depth = \"d\", wob = \"w\", rotary_speed = \"r\" }\n[[depth.well.intervals]]",
    );
    fails_with(&d, &log_spec, &["nolog.csv"]);
}

#[test]
fn simulate_rejects_bad_parameters_naming_the_field() {
    let d = tmp("simbad");
    for (set, field) in [
        ("mu_e=nan", "bit_rock.mu_e"),
        ("string.bha_length_m=-3", "string.bha_length_m"),
        ("pipe_inner_diameter_m=0.2", "string.pipe_inner_diameter_m"),
    ] {
        let o = run(&["simulate", "--set", set, "--no-plot"], &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{set} accepted");
        assert!(err.contains(field), "{set}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let o = run(&["simulate", "--rpm=-5", "--no-plot"], &d);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("operating.omega_mr_rad_s"));
}

#[test]
fn settled_census_and_continuation_inputs_are_refused_naming_them() {
    let d = tmp("bad-new-flags");
    let sim = ["simulate", "--no-plot", "--rpm", "100", "--wob-klbf", "4"];
    let cont = [
        "continue",
        "--no-plot",
        "--set",
        "s0_m=0",
        "--out",
        "c",
        "--param",
        "rpm",
    ];
    let cases: [(&[&str], &[&str], &[&str]); 18] = [
        (&sim, &["--census", "-1"], &["--census", "0 to 4096"]),
        (&sim, &["--census", "5000"], &["--census", "0 to 4096"]),
        (
            &sim,
            &["--census-seed", "-1"],
            &["--census-seed", "whole number"],
        ),
        (
            &sim,
            &["--max-duration-s", "1e-9"],
            &["min_summary_s", "--max-duration-s 1e-9"],
        ),
        (
            &sim,
            &["--window", "fixed", "--max-duration-s", "100"],
            &["--max-duration-s"],
        ),
        (
            &[
                "grid",
                "--rpm",
                "100",
                "--wob-klbf",
                "4",
                "--no-plot",
                "--out",
                "g",
            ],
            &["--census", "-2"],
            &["--census", "0 to 4096"],
        ),
        (
            &[
                "grid",
                "--rpm",
                "100",
                "--wob-klbf",
                "4",
                "--no-plot",
                "--out",
                "g",
            ],
            &["--threads", "2000"],
            &["--threads 2000", "0 (all cores)"],
        ),
        // Continuation.
        (
            &cont,
            &["--from", "20", "--to", "20"],
            &["from 20", "to 20"],
        ),
        (&cont, &["--from", "20", "--to", "nan"], &["finite"]),
        (
            &cont,
            &["--from", "-20", "--to", "60"],
            &["continue.from", "omega_mr"],
        ),
        (
            &cont,
            &["--from", "20", "--to", "60", "--max-points", "1"],
            &["max_points"],
        ),
        (
            &cont,
            &["--from", "20", "--to", "60", "--rtol", "1"],
            &["rtol"],
        ),
        (
            &cont,
            &["--from", "20", "--to", "60", "--second", "wob_klbf"],
            &["--second", "NAME=VALUES"],
        ),
        (
            &cont,
            &["--from", "20", "--to", "60", "--second", "wob_klbf=1:2"],
            &["--second", "start:stop:count"],
        ),
        (
            &cont,
            &["--from", "20", "--to", "60", "--second", "rpm=1,2"],
            &["second parameter must differ"],
        ),
        (
            &cont,
            &["--from", "20", "--to", "60", "--second", "wob_klbf=-1,2"],
            &["continue.second value -1"],
        ),
        (
            &cont,
            &["--from", "20", "--to", "60", "--threads", "5000"],
            &["--threads 5000"],
        ),
        (
            &[
                "continue",
                "--no-plot",
                "--out",
                "c",
                "--param",
                "rpm",
                "--start",
                "cycle",
            ],
            &["--from", "20", "--to", "60"],
            &["s0_m = 0"],
        ),
    ];
    for (base, extra, needles) in cases {
        let mut args: Vec<&str> = base.to_vec();
        args.extend_from_slice(extra);
        refused(&d, &args, needles);
    }
    refused(
        &d,
        &[
            "continue",
            "--no-plot",
            "--param",
            "wob_stone",
            "--from",
            "1",
            "--to",
            "2",
        ],
        &["--param", "wob_stone"],
    );
    // Specs.
    let fixed_settle =
        GRID_SPEC.replace("[grid]", "[window.settle]\nmax_duration_s = 300.0\n[grid]");
    let short_cap = GRID_SPEC
        .replace("duration_s = 20.0\ntransient_s = 10.0\n", "")
        .replace(
            "[grid]",
            "[window.settle]\nmax_duration_s = 300.0\nmin_summary_s = 5000.0\n[grid]",
        );
    for (spec, needles) in [
        (fixed_settle, &["[window.settle]", "fixed"][..]),
        (
            short_cap,
            &["min_summary_s = 5000", "max_duration_s = 300"][..],
        ),
        (
            CONTINUE_SPEC.replace("to = 200.0", "to = 200.0\nmax_point = 5"),
            &["unknown field", "max_point"][..],
        ),
        (
            CONTINUE_SPEC.replace("omega_mr_rpm", "omega_furlongs"),
            &["continue.param", "omega_furlongs"][..],
        ),
        (
            CONTINUE_SPEC.replace("to = 200.0", "to = 200.0\nds = 2.0"),
            &["ds"][..],
        ),
        (
            CONTINUE_SPEC.replace("name = \"small-continue\"", "name = \"a/b\""),
            &["name", "a/b"][..],
        ),
        (
            format!("{GRID_SPEC}[envelope]\n"),
            &["[envelope]", "depth sweep"][..],
        ),
        (
            format!("{DEPTH_SPEC}[envelope]\nrpm = [200.0, 20.0]\n"),
            &["envelope.rpm", "0 < A < B"][..],
        ),
        (
            format!("{DEPTH_SPEC}[envelope]\ncheck_starts = 5000\n"),
            &["envelope.check_starts"][..],
        ),
        (
            format!("{DEPTH_SPEC}[envelope]\nrpms = [20.0, 200.0]\n"),
            &["unknown field", "rpms"][..],
        ),
        (
            format!("{DEPTH_SPEC}[envelope]\nstick_slip_edge = \"lobes\"\n"),
            &["stick_slip_edge", "lobes", "flat_cycles", "runs"][..],
        ),
    ] {
        fails_with(&d, &spec, needles);
    }
    write_spec(&d, "c.toml", CONTINUE_SPEC);
    refused(&d, &["run", "c.toml", "--resume"], &["--resume"]);
}

#[test]
fn conventions_users_expect() {
    let d = tmp("conventions");
    // --threads 0 is all cores; a name in any script; --set in the grid's
    // field units.
    let g = [
        "grid",
        "--rpm",
        "120",
        "--wob-klbf",
        "4",
        "--duration-s",
        "20",
        "--transient-s",
        "10",
        "--quiet",
        "--no-plot",
    ];
    let mut a = g.to_vec();
    a.extend_from_slice(&["--threads", "0", "--name", "grille-é-日本", "--out", "u"]);
    ok(&a, &d);
    assert_eq!(read(&d.join("u/cases.parquet")).height(), 1);
    let j = ok(
        &[
            "simulate",
            "--no-plot",
            "--json",
            "--window",
            "fixed",
            "--duration-s",
            "20",
            "--transient-s",
            "10",
            "--set",
            "omega_mr_rpm=60",
            "--set",
            "f_b_klbf=10",
        ],
        &d,
    );
    let v: serde_json::Value = serde_json::from_slice(&j.stdout).unwrap();
    let w = v["params"]["operating"]["omega_mr_rad_s"].as_f64().unwrap();
    assert!((w - 2.0 * std::f64::consts::PI).abs() < 1e-12, "{w}");
    let f = v["params"]["operating"]["f_b_n"].as_f64().unwrap();
    assert!((f - 44_482.216_152_605).abs() < 1e-6, "{f}");
    // plot on a folder that is not a result folder says so.
    std::fs::create_dir_all(d.join("empty")).unwrap();
    refused(
        &d,
        &["plot", "empty"],
        &["not a drillsweep result folder", "manifest.json"],
    );
    // A huge depth range is printed as a number people read.
    fails_with(
        &d,
        &DEPTH_SPEC.replace(
            "from_m = 1500.0\nto_m = 1506.0",
            "from_m = 0.0\nto_m = 1e300",
        ),
        &["1e300"],
    );
    let o = run(
        &["run", "bad.toml", "--out", "bad", "--quiet", "--no-plot"],
        &d,
    );
    assert!(String::from_utf8_lossy(&o.stderr).len() < 400);
}
