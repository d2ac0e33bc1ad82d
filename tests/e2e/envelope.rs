//! `drillsweep envelope`: classes checked by censuses, along a well, at one
//! depth of a well, killed and resumed, in shards.

use std::path::Path;

use polars::prelude::DataFrame;

use crate::common::*;

#[test]
fn envelope_classes_are_checked_by_censuses_and_bad_input_is_refused() {
    let d = tmp("envelope");
    ok(
        &at_1800m(
            "envelope",
            &["--rpm", "20:200", "--check-starts", "4", "--out", "e"],
        ),
        &d,
    );
    let e = read(&d.join("e/envelope.parquet"));
    let class = strs(&e, "class");
    // Stick-slip only below the Neimark-Sacker point, bistable up to where
    // the lobed model's stable stick-slip tori end (the default at a given
    // depth), smooth drilling above (docs/envelope.md).
    assert_eq!(
        class,
        ["stick_slip_only", "bistable", "smooth_only"],
        "{e:?}"
    );
    let from = f64s(&e, "rpm_from");
    let to = f64s(&e, "rpm_to");
    assert_eq!(from[0], 20.0);
    assert_eq!(to[2], 200.0);
    assert!((to[0] - 33.13).abs() < 0.05, "{}", to[0]);
    assert!((to[1] - 132.21).abs() < 0.02, "{}", to[1]);
    assert_eq!(strs(&e, "bound_to")[1], "torus_end");
    let m = std::fs::read_to_string(d.join("e/manifest.json")).unwrap();
    assert!(m.contains(r#""stick_slip_edge": "torus""#), "{m}");
    let agrees: Vec<Option<bool>> = e
        .column("check_agrees")
        .unwrap()
        .bool()
        .unwrap()
        .iter()
        .collect();
    assert!(agrees.iter().all(|a| *a == Some(true)), "{agrees:?}");
    check_png(&d.join("e/envelope.png"));
    let env = [
        "envelope",
        "--kc-n-per-m",
        "1.09e7",
        "--out",
        "bad",
        "--no-plot",
    ];
    for (extra, needles) in [
        (
            &["--depth-m", "1800", "--wob-klbf", ""][..],
            &["--wob-klbf"][..],
        ),
        (
            &["--depth-m", "1800", "--wob-klbf", "2:20:0"],
            &["--wob-klbf", "no values"],
        ),
        (
            &["--depth-m", "-5", "--wob-klbf", "10"],
            &["depth -5 m", "depth_m"],
        ),
        (
            &["--depth-m", "1800", "--wob-klbf", "10", "--rpm", "200:20"],
            &["--rpm", "0 < A < B"],
        ),
        (
            &["--depth-m", "1800", "--wob-klbf", "10", "--rpm", "fast"],
            &["--rpm", "A:B"],
        ),
        (
            &[
                "--depth-m",
                "1800",
                "--wob-klbf",
                "10",
                "--check-starts",
                "-1",
            ],
            &["--check-starts", "0 to 4096"],
        ),
        (
            &["--depth-m", "1:2000:200", "--wob-klbf", "1:20:100"],
            &["pairs", "10000"],
        ),
        (
            &["--depth-m", "1800", "--wob-klbf", "10", "--name", ".x"],
            &["name"],
        ),
    ] {
        let mut a = env.to_vec();
        a.extend_from_slice(extra);
        refused(&d, &a, needles);
    }
    assert!(!d.join("bad/envelope.parquet").exists());
}

#[test]
fn envelope_along_the_sample_well_places_the_rigs_speed_in_it() {
    let d = tmp("envelope-well");
    let well = sample_well();
    ok(
        &[
            "envelope",
            "--well",
            well.to_str().unwrap(),
            "--per-stretch",
            "--check-starts",
            "0",
            "--out",
            "w",
            "--no-plot",
        ],
        &d,
    );
    // Along a well's log the default (`auto`) is the flat cycles' fold,
    // which the tracked envelope interpolates.
    let m = std::fs::read_to_string(d.join("w/manifest.json")).unwrap();
    assert!(m.contains(r#""stick_slip_edge": "flat_cycles""#), "{m}");
    let o = read(&d.join("w/operating.parquet"));
    assert_eq!(
        o.height(),
        6,
        "one row per interval of the sample well: {o:?}"
    );
    assert!(
        strs(&o, "class").iter().all(|c| *c == "smooth_only"),
        "{o:?}"
    );
    // At 1591-1610 m (the rig reports bit-bounce at 1600 m) the rig's 176.4
    // rpm is within a few rpm of the grazing edge where the bit leaves the
    // rock; elsewhere the margin is tens of rpm.
    let from = f64s(&o, "from_m");
    let margin = f64s(&o, "safe_margin_rpm");
    let k = from
        .iter()
        .position(|&f| f == 1591.0)
        .expect("the 1591 m stretch");
    assert!(margin[k] > 0.0 && margin[k] < 3.0, "{margin:?}");
    assert!(
        margin.iter().enumerate().all(|(i, m)| i == k || *m > 30.0),
        "{margin:?}"
    );
    let e = read(&d.join("w/envelope.parquet"));
    assert!(strs(&e, "class").contains(&"bit_bounce"));
    // Smooth drilling where the rig is: no change of speed advised.
    let rig = f64s(&o, "rig_rpm");
    assert_eq!(f64s(&o, "smooth_rpm_down"), rig);
    assert_eq!(f64s(&o, "smooth_rpm_up"), rig);
    // Each row carries its operating point: the 1591 m stretch rerun as one
    // envelope at its depth, WOB, k_c and lithology gives its intervals.
    let (one, at) = rerun_as_one(&d, &o, &e, k);
    for c in ["rpm_from", "rpm_to", "k_c_n_per_m"] {
        let all = f64s(&e, c);
        let mine: Vec<f64> = at.iter().map(|&i| all[i]).collect();
        assert_eq!(f64s(&one, c), mine, "{c}");
    }
    for c in ["class", "bound_from", "bound_to", "lithology"] {
        let all = strs(&e, c);
        let mine: Vec<&str> = at.iter().map(|&i| all[i]).collect();
        assert_eq!(strs(&one, c), mine, "{c}");
    }
    refused(
        &d,
        &[
            "envelope",
            "--well",
            well.to_str().unwrap(),
            "--depth-m",
            "1800",
            "--no-plot",
        ],
        &["--well", "--depth-m"],
    );
    refused(
        &d,
        &[
            "envelope",
            "--well",
            well.to_str().unwrap(),
            "--every-m",
            "0",
            "--no-plot",
        ],
        &["--every-m 0", "distance > 0"],
    );
    refused(
        &d,
        &[
            "envelope",
            "--depth-m",
            "1800",
            "--wob-klbf",
            "10",
            "--every-m",
            "50",
        ],
        &["--every-m", "--well"],
    );
}

/// `envelope --well SPEC --at-depth-m D --wob-klbf ...`: the (rpm, WOB) map
/// at one depth of the well, with the well's string and rock there. At 1600
/// m of the sample well (the paper's bit-bounce point, 176.4 rpm at 4.96
/// klbf) a bit-bounce band, bounded by grazing, lies within 3 rpm below
/// 176.4 rpm (the well test above finds the rig's point 0-3 rpm from it);
/// refusals name the flags.
#[test]
fn envelope_at_one_depth_of_a_well_maps_rpm_against_wob() {
    let d = tmp("envelope-at");
    let well = sample_well();
    let w = well.to_str().unwrap();
    ok(
        &[
            "envelope",
            "--well",
            w,
            "--at-depth-m",
            "1600",
            "--wob-klbf",
            "4.96,10",
            "--check-starts",
            "0",
            "--out",
            "a",
            "--no-plot",
        ],
        &d,
    );
    let e = read(&d.join("a/envelope.parquet"));
    assert!(
        !d.join("a/operating.parquet").exists(),
        "one depth: no operating table"
    );
    let (wob, from, to) = (
        f64s(&e, "f_b_klbf"),
        f64s(&e, "rpm_from"),
        f64s(&e, "rpm_to"),
    );
    let class = strs(&e, "class");
    assert!(f64s(&e, "depth_m").iter().all(|&z| z == 1600.0));
    let k = (0..e.height())
        .find(|&i| (wob[i] - 4.96).abs() < 1e-9 && class[i] == "bit_bounce")
        .expect("a bit-bounce band at 4.96 klbf");
    assert!(
        to[k] < 176.4 && to[k] > 176.4 - 3.0 && from[k] < to[k],
        "{e:?}"
    );
    assert_eq!(strs(&e, "bound_to")[k], "grazing");
    refused(
        &d,
        &["envelope", "--well", w, "--wob-klbf", "10", "--no-plot"],
        &["--wob-klbf", "--at-depth-m"],
    );
    refused(
        &d,
        &[
            "envelope",
            "--well",
            w,
            "--at-depth-m",
            "9000",
            "--wob-klbf",
            "10",
            "--no-plot",
        ],
        &["--at-depth-m 9000", "1470 to 1810 m"],
    );
    refused(
        &d,
        &[
            "envelope",
            "--at-depth-m",
            "1600",
            "--wob-klbf",
            "10",
            "--no-plot",
        ],
        &["--well"],
    );
}

/// `envelope --resume`: killed after its first batch of pairs (a point the
/// run reaches, whatever the machine's speed), refused without --resume,
/// and resumed, it writes the table an uninterrupted run writes.
#[test]
fn an_envelope_killed_and_resumed_equals_an_uninterrupted_one() {
    let d = tmp("envelope-resume");
    let args = |out: &'static str| -> Vec<&'static str> {
        vec![
            "envelope",
            "--depth-m",
            "1800",
            "--wob-klbf",
            "2:18:5",
            "--kc-n-per-m",
            "1.09e7",
            "--check-starts",
            "0",
            "--stick-slip-edge",
            "flat-cycles",
            "--threads",
            "1",
            "--no-plot",
            "--out",
            out,
        ]
    };
    ok(&args("whole"), &d);
    let chunks = d.join("cut/.pairs");
    kill_at(&d, &args("cut"), "batches:1", &chunks);
    assert!(!d.join("cut/envelope.parquet").exists());
    refused(&d, &args("cut"), &["unfinished envelope", "--resume"]);
    let mut again = args("cut");
    again.push("--resume");
    ok(&again, &d);
    assert!(
        read(&d.join("cut/envelope.parquet"))
            .equals_missing(&read(&d.join("whole/envelope.parquet")))
    );
    assert!(
        !chunks.exists(),
        "the batches are removed once the table is written"
    );
    refused(&d, &args("cut"), &["already holds results", "--force"]);
}

/// `envelope --well --shard K/N` and `merge`: two shards of the sample
/// well's envelope, merged, equal the unsharded run (both tables).
#[test]
fn envelope_shards_merged_equal_one_run() {
    let d = tmp("envelope-shards");
    let well = sample_well();
    let w = well.to_str().unwrap();
    let run_to = |out: &str, shard: Option<&str>| {
        let mut a = vec![
            "envelope",
            "--well",
            w,
            "--check-starts",
            "0",
            "--no-plot",
            "--out",
            out,
        ];
        if let Some(s) = shard {
            a.extend(["--shard", s]);
        }
        a.push("--per-stretch");
        ok(&a, &d);
    };
    run_to("whole", None);
    run_to("s0", Some("0/2"));
    run_to("s1", Some("1/2"));
    refused(&d, &["merge", "s0", "--out", "m"], &["1/2", "missing"]);
    ok(&["merge", "s1", "s0", "--out", "m"], &d);
    for t in ["envelope.parquet", "operating.parquet"] {
        assert!(
            read(&d.join("m").join(t)).equals_missing(&read(&d.join("whole").join(t))),
            "{t} differs"
        );
    }
    ok(&["plot", "m"], &d);
}

/// Row `k` of an `operating.parquet` rerun as one envelope at its depth,
/// WOB, k_c and lithology: that envelope's table, and the rows of the
/// well's `envelope.parquet` `e` at that depth.
fn rerun_as_one(d: &Path, o: &DataFrame, e: &DataFrame, k: usize) -> (DataFrame, Vec<usize>) {
    let z = f64s(o, "depth_m")[k];
    let (zs, ws, ks) = (
        z.to_string(),
        f64s(o, "f_b_klbf")[k].to_string(),
        f64s(o, "k_c_n_per_m")[k].to_string(),
    );
    let lset = format!("formation.lithology={}", strs(o, "lithology")[k]);
    let out = format!("one-{k}");
    ok(
        &[
            "envelope",
            "--depth-m",
            &zs,
            "--wob-klbf",
            &ws,
            "--kc-n-per-m",
            &ks,
            "--set",
            &lset,
            "--check-starts",
            "0",
            // A log's rows stand on the flat cycles (`auto` along a well).
            "--stick-slip-edge",
            "flat-cycles",
            "--out",
            &out,
            "--no-plot",
        ],
        d,
    );
    let at: Vec<usize> = (0..e.height())
        .filter(|&i| f64s(e, "depth_m")[i] == z)
        .collect();
    let one = read(&d.join(out).join("envelope.parquet"));
    assert_eq!(at.len(), one.height(), "the intervals at {z} m");
    (one, at)
}

#[test]
fn envelope_at_every_sample_of_the_sample_well_matches_full_envelopes() {
    // Without --per-stretch: every logged depth of the sample well (1361),
    // interpolated between nodes; 12 random samples computed in full as
    // well agree in every class and bound, and every edge within 0.05 rpm.
    let d = tmp("envelope-samples");
    let well = sample_well();
    let w = well.to_str().unwrap();
    ok(
        &[
            "envelope",
            "--well",
            w,
            "--check-starts",
            "0",
            "--verify-samples",
            "12",
            "--out",
            "s",
            "--no-plot",
        ],
        &d,
    );
    let o = read(&d.join("s/operating.parquet"));
    assert_eq!(o.height(), 1361, "one row per logged depth");
    assert!(strs(&o, "method").iter().all(|m| *m == "tracked"), "{o:?}");
    assert!(strs(&o, "class").iter().all(|c| *c == "smooth_only"));
    let v = read(&d.join("s/verify.parquet"));
    assert_eq!(v.height(), 12);
    assert!(
        v.column("same_intervals")
            .unwrap()
            .bool()
            .unwrap()
            .iter()
            .all(|b| b == Some(true))
    );
    assert_eq!(strs(&v, "class_tracked"), strs(&v, "class_full"));
    assert!(
        f64s(&v, "max_edge_diff_rpm").iter().all(|x| *x < 0.05),
        "{v:?}"
    );
    // Each names the edge that differs most, an edge of steady rotation or
    // of the cycles (never the range's end, which both share).
    assert!(
        strs(&v, "worst_edge").iter().all(|b| *b != "range"),
        "{v:?}"
    );
    // The rig's 176.4 rpm at 1591-1610 m is within a few rpm of the
    // grazing edge of the bit-bounce window there, at every sample.
    let z = f64s(&o, "depth_m");
    let margin = f64s(&o, "safe_margin_rpm");
    let near: Vec<usize> = (0..o.height())
        .filter(|&i| (1592.0..=1609.0).contains(&z[i]))
        .collect();
    assert!(!near.is_empty());
    assert!(
        near.iter().all(|&i| margin[i] > 0.0 && margin[i] < 3.0),
        "{margin:?}"
    );
    // Smooth where the rig is: the advice is its own speed and WOB.
    assert_eq!(f64s(&o, "smooth_rpm_down"), f64s(&o, "rig_rpm"));
    assert_eq!(f64s(&o, "smooth_wob_down_klbf"), f64s(&o, "f_b_klbf"));
    // The sample nearest the edge rerun as one envelope (its depth, WOB,
    // k_c, lithology): the same intervals, edges within 0.05 rpm.
    let k = near
        .iter()
        .copied()
        .min_by(|&a, &b| margin[a].total_cmp(&margin[b]))
        .unwrap();
    let e = read(&d.join("s/envelope.parquet"));
    let (one, at) = rerun_as_one(&d, &o, &e, k);
    for c in ["class", "bound_from", "bound_to"] {
        let all = strs(&e, c);
        let mine: Vec<&str> = at.iter().map(|&i| all[i]).collect();
        assert_eq!(strs(&one, c), mine, "{c}");
    }
    for c in ["rpm_from", "rpm_to"] {
        let all = f64s(&e, c);
        for (x, &i) in f64s(&one, c).iter().zip(&at) {
            assert!((x - all[i]).abs() < 0.05, "{c}: {x} against {}", all[i]);
        }
    }
    // Refused: a shard of it, verification or nodes without it.
    refused(
        &d,
        &["envelope", "--well", w, "--shard", "0/2", "--no-plot"],
        &["--shard", "one piece"],
    );
    refused(
        &d,
        &[
            "envelope",
            "--well",
            w,
            "--per-stretch",
            "--verify-samples",
            "3",
            "--no-plot",
        ],
        &["--verify-samples", "every sample"],
    );
    refused(
        &d,
        &[
            "envelope",
            "--well",
            w,
            "--every-m",
            "50",
            "--method",
            "full",
            "--no-plot",
        ],
        &["--method", "every sample"],
    );
    refused(
        &d,
        &[
            "envelope",
            "--well",
            w,
            "--node-wob-step-klbf",
            "0",
            "--no-plot",
        ],
        &["wob_step_klbf 0", "> 0"],
    );
    refused(
        &d,
        &[
            "envelope",
            "--well",
            w,
            "--per-stretch",
            "--node-refine-levels",
            "2",
            "--no-plot",
        ],
        &["--node-refine-levels", "every sample"],
    );
}
