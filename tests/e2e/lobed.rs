//! The envelope's stick-slip edge with the lobed surface: from the lobed
//! model's tori and from its runs, at given depths and, where it could
//! change the class at the rig's speed, along a log.

use crate::common::*;

#[test]
fn envelope_stick_slip_edge_from_the_tori_lies_below_the_flat_fold_and_says_so() {
    // 1800 m, 10 klbf, k_c 1.09e7: the flat cycles fold at 136.24 rpm, the
    // lobed model's tori at 132.21 (docs/continuation.md, "Tori").
    let d = tmp("envelope-torus");
    let at = |edge: Option<&'static str>, out: &'static str| {
        let mut a = at_1800m(
            "envelope",
            &[
                "--rpm",
                "125:140",
                "--check-starts",
                "0",
                "--out",
                out,
                "--no-plot",
            ],
        );
        if let Some(e) = edge {
            a.extend(["--stick-slip-edge", e]);
        }
        a
    };
    let edge = |out: &str| {
        let e = read(&d.join(out).join("envelope.parquet"));
        assert_eq!(strs(&e, "class"), ["bistable", "smooth_only"], "{e:?}");
        (f64s(&e, "rpm_to")[0], strs(&e, "bound_to")[0].to_owned())
    };
    ok(&at(Some("flat-cycles"), "f"), &d);
    // At a given depth the default (`auto`) is the tori.
    ok(&at(None, "t"), &d);
    let (flat, flat_bound) = edge("f");
    let (torus, torus_bound) = edge("t");
    assert_eq!(flat_bound, "fold_of_cycles");
    // The stable tori lose their normal stability a step before their
    // fold (132.2117).
    assert_eq!(torus_bound, "torus_end");
    assert!((flat - 136.2367).abs() < 0.01, "{flat}");
    assert!((torus - 132.21).abs() < 0.02, "{torus}");
}

#[test]
fn a_tracked_envelope_takes_the_lobed_edge_where_it_could_change_the_class_at_the_rigs_speed() {
    // Two samples at 1800 m, 10 klbf, k_c 1.09e7: the flat cycles fold at
    // 136.24 rpm, the tori end at 132.21. At 134 rpm the rig is between
    // them (within 15 % below the flat fold): bistable by the flat edge,
    // smooth by the tori. At 100 rpm both say bistable.
    let d = tmp("envelope-tracked-tori");
    let csv = write_spec(
        &d,
        "log.csv",
        "depth_m,wob_klbf,rpm\n1800.0,10,134\n1801.0,10,100\n",
    );
    let spec = log_spec_over(
        csv.to_str().unwrap(),
        r#"{ depth = "depth_m", wob = "wob_klbf", rotary_speed = "rpm" }"#,
        r#"{ depth = "m", wob = "klbf", rotary_speed = "rpm" }"#,
        "",
        &LogSpan {
            depths_m: (1800.0, 1801.0),
            shale: (1700.0, 1900.0, 1.09e7),
        },
    );
    let well = write_spec(&d, "well.toml", &spec);
    let well = well.to_str().unwrap();
    let at = |out: &'static str, edge: &'static str| {
        ok(
            &[
                "envelope",
                "--well",
                well,
                "--check-starts",
                "0",
                "--stick-slip-edge",
                edge,
                "--no-plot",
                "--out",
                out,
            ],
            &d,
        );
        let m: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d.join(out).join("manifest.json")).unwrap(),
        )
        .unwrap();
        let o = read(&d.join(out).join("operating.parquet"));
        let t = &m["tracked"];
        (
            strs(&o, "class")
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>(),
            strs(&o, "method")
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>(),
            [
                &t["samples_lobed_edge_in_play"],
                &t["samples_lobed_edge_computed"],
            ]
            .map(|v| v.as_u64()),
            read(&d.join(out).join("envelope.parquet")),
        )
    };
    // The flat edge (the default along a log): the sample in play is
    // counted, not computed.
    let (class, method, tori, _) = at("flat", "auto");
    assert_eq!(class, ["bistable", "bistable"]);
    assert_eq!(method, ["tracked", "tracked"]);
    assert_eq!(tori, [Some(1), Some(0)]);
    // With the tori: the sample at 134 rpm computed with them, its edge
    // where the stable tori end; the other interpolated, its edge flat.
    let (class, method, tori, e) = at("tori", "torus");
    assert_eq!(class, ["smooth_only", "bistable"]);
    assert_eq!(method, ["full", "tracked"]);
    assert_eq!(tori, [Some(1), Some(1)]);
    let edge = |depth: f64| {
        let (to, bound): (Vec<f64>, Vec<&str>) = f64s(&e, "depth_m")
            .iter()
            .zip(f64s(&e, "rpm_to").iter().zip(strs(&e, "bound_to")))
            .filter(|(d, (_, b))| **d == depth && (*b == "torus_end" || *b == "fold_of_cycles"))
            .map(|(_, (t, b))| (*t, b))
            .unzip();
        assert_eq!(to.len(), 1, "{e:?}");
        (to[0], bound[0].to_owned())
    };
    let (torus, bound) = edge(1800.0);
    assert_eq!(bound, "torus_end");
    assert!((torus - 132.21).abs() < 0.02, "{torus}");
    let (flat, bound) = edge(1801.0);
    assert_eq!(bound, "fold_of_cycles");
    assert!((flat - 136.24).abs() < 0.05, "{flat}");
    // With runs of the lobed model: the same sample moved, to where runs
    // stop stick-slipping (132.19 rpm, 0.02 below the tori's end), its
    // cycles' edges interpolated.
    let (class, method, tori, e) = at("runs", "runs");
    assert_eq!(class, ["smooth_only", "bistable"]);
    // Smooth at the logged WOB: no weight need come off there.
    let o = read(&d.join("runs/operating.parquet"));
    assert_eq!(f64s(&o, "smooth_wob_down_klbf")[0], 10.0, "{o:?}");
    assert_eq!(method, ["mixed", "tracked"]);
    assert_eq!(tori, [Some(1), Some(1)]);
    let runs: Vec<f64> = f64s(&e, "rpm_to")
        .into_iter()
        .zip(strs(&e, "bound_to"))
        .filter(|(_, b)| *b == "run_end")
        .map(|(t, _)| t)
        .collect();
    assert_eq!(runs.len(), 1, "{e:?}");
    assert!((runs[0] - torus).abs() < 0.1, "{} against {torus}", runs[0]);
    // Following a log takes the flat edge; a lobed one is refused.
    refused(
        &d,
        &[
            "envelope",
            "--well",
            well,
            "--follow",
            "--stick-slip-edge",
            "torus",
            "--out",
            "fo",
        ],
        &["--stick-slip-edge torus", "--follow"],
    );
}
