//! Depth and grid sweeps: their tables, threads and shards, kills and
//! resumes, continuation along a well, census chains, refined grids.

use std::process::Command;

use polars::prelude::*;

use crate::common::*;

#[test]
fn depth_sweep_writes_three_files_with_documented_columns() {
    let d = tmp("depth");
    write_spec(&d, "s.toml", DEPTH_SPEC);
    sweep(&d, "s.toml", "out", &[]);
    let cases = read(&d.join("out/cases.parquet"));
    assert_eq!(cases.height(), 14, "7 depths in two directions");
    let ids: Vec<u64> = u64s(&cases, "case_id");
    assert_eq!(ids, (0..14).collect::<Vec<u64>>());
    let cols = columns_and_types(&cases);
    for (name, ty) in [
        ("case_id", DataType::UInt64),
        ("depth_m", DataType::Float64),
        ("lithology", DataType::String),
        ("omega_mr_rpm", DataType::Float64),
        ("f_b_n", DataType::Float64),
        ("k_c_n_per_m", DataType::Float64),
        ("direction", DataType::String),
        ("status", DataType::String),
        ("error", DataType::String),
        ("regime", DataType::String),
        ("persistent_regime", DataType::String),
        ("persistent_s", DataType::Float64),
        ("stick", DataType::Boolean),
        ("bounce", DataType::Boolean),
        ("stick_fraction", DataType::Float64),
        ("bounce_fraction", DataType::Float64),
        ("ssi", DataType::Float64),
        ("bit_speed_min_rad_s", DataType::Float64),
        ("bit_speed_max_rad_s", DataType::Float64),
        ("x_max_min_m", DataType::Float64),
        ("x_max_max_m", DataType::Float64),
        ("n_x_max", DataType::UInt32),
        ("rop_m_per_h", DataType::Float64),
        ("mse_pa", DataType::Float64),
        ("steps", DataType::UInt64),
        ("rhs_evals", DataType::UInt64),
        ("wall_ms", DataType::Float64),
        ("measured_rop_m_per_h", DataType::Float64),
        ("log_samples", DataType::UInt32),
        ("label", DataType::String),
    ] {
        assert!(
            cols.contains(&(name.to_owned(), ty.clone())),
            "missing {name}: {ty:?} in {cols:?}"
        );
    }
    let dirs: Vec<&str> = strs(&cases, "direction");
    assert_eq!(dirs.iter().filter(|d| **d == "forward").count(), 7);
    let maxima = read(&d.join("out/maxima.parquet"));
    let mcols = columns_and_types(&maxima);
    for (name, ty) in [
        ("case_id", DataType::UInt64),
        ("depth_m", DataType::Float64),
        ("direction", DataType::String),
        ("x_max_m", DataType::Float64),
    ] {
        assert!(mcols.contains(&(name.to_owned(), ty)), "maxima: {mcols:?}");
    }
    let n_max: u64 = cases
        .column("n_x_max")
        .unwrap()
        .u32()
        .unwrap()
        .into_no_null_iter()
        .map(u64::from)
        .sum();
    assert_eq!(maxima.height() as u64, n_max);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/manifest.json")).unwrap())
            .unwrap();
    assert_eq!(manifest["status"], "complete");
    assert_eq!(manifest["cases"]["planned"], 14);
    assert_eq!(manifest["cases"]["failed"], 0);
    assert!(manifest["version"]["git_commit"].is_string());
    assert!(
        !d.join("out/.chunks").exists(),
        "chunks are removed after a complete run"
    );
}

#[test]
fn grid_writes_one_row_per_case_and_threads_do_not_change_it() {
    let d = tmp("grid");
    write_spec(&d, "g.toml", GRID_SPEC);
    let a = same_on_one_and_two_threads(&d, "g.toml", false);
    assert_eq!(a.height(), 9);
    assert!(
        a.column("f_b_klbf").is_ok(),
        "the swept klbf axis is a column"
    );
    assert!(read(&d.join("t1/maxima.parquet")).equals_missing(&read(&d.join("t2/maxima.parquet"))));
}

#[test]
fn three_shards_merged_equal_one_run() {
    let d = tmp("shards");
    write_spec(&d, "g.toml", GRID_SPEC);
    sweep(&d, "g.toml", "whole", &[]);
    for k in 0..3 {
        let shard = format!("{k}/3");
        ok(
            &[
                "run",
                "g.toml",
                "--out",
                &format!("s{k}"),
                "--shard",
                &shard,
                "--quiet",
                "--no-plot",
            ],
            &d,
        );
    }
    // One shard through the Slurm environment instead of the flag.
    let o = Command::new(BIN)
        .args(["run", "g.toml", "--out", "slurm1", "--quiet", "--no-plot"])
        .env("SLURM_ARRAY_TASK_ID", "1")
        .env("SLURM_ARRAY_TASK_COUNT", "1")
        .env("DRILLSWEEP_SHARD_COUNT", "3")
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(
        without_wall(&d.join("slurm1/cases.parquet"))
            .equals_missing(&without_wall(&d.join("s1/cases.parquet")))
    );
    ok(
        &["merge", "s0", "s1", "s2", "--out", "merged", "--no-plot"],
        &d,
    );
    assert!(
        without_wall(&d.join("merged/cases.parquet"))
            .equals_missing(&without_wall(&d.join("whole/cases.parquet")))
    );
    assert!(
        read(&d.join("merged/maxima.parquet"))
            .equals_missing(&read(&d.join("whole/maxima.parquet")))
    );
    // Merging a shard twice is refused.
    let o = run(&["merge", "s0", "s0", "--out", "bad", "--no-plot"], &d);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("more than one shard"));
}

#[test]
fn a_killed_run_resumed_equals_an_uninterrupted_one() {
    let d = tmp("resume");
    let spec = GRID_SPEC
        .replace(
            "values = [60.0, 120.0, 180.0]",
            "values = [40.0, 60.0, 90.0, 120.0, 150.0, 180.0]",
        )
        .replace("chunk_cases = 2", "chunk_cases = 1");
    write_spec(&d, "g.toml", &spec);
    sweep(&d, "g.toml", "whole", &["--threads", "2"]);
    // The run pauses itself after three batches (a test-only switch) and is
    // killed there: the kill comes at a point the program reached, whatever
    // the machine's speed.
    let chunks = d.join("cut/.chunks");
    kill_at(
        &d,
        &[
            "run",
            "g.toml",
            "--out",
            "cut",
            "--quiet",
            "--no-plot",
            "--threads",
            "1",
        ],
        "batches:3",
        &chunks,
    );
    assert!(
        !d.join("cut/cases.parquet").exists(),
        "the run was killed before it finished"
    );
    // Without --resume the folder is protected.
    let o = run(
        &["run", "g.toml", "--out", "cut", "--quiet", "--no-plot"],
        &d,
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    // A chunk left empty (as a power loss can leave one: chunks are not
    // fsynced) is computed again, not trusted.
    let damaged = std::fs::read_dir(&chunks)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .find(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("cases-")
        })
        .expect("a finished chunk");
    std::fs::OpenOptions::new()
        .write(true)
        .open(&damaged)
        .unwrap()
        .set_len(0)
        .unwrap();
    sweep(&d, "g.toml", "cut", &["--resume"]);
    let a = without_wall(&d.join("cut/cases.parquet"));
    let b = without_wall(&d.join("whole/cases.parquet"));
    let ids: Vec<u64> = u64s(&a, "case_id");
    assert_eq!(
        ids,
        (0..18).collect::<Vec<u64>>(),
        "no duplicated and no missing case_id"
    );
    assert!(a.equals_missing(&b));
    assert!(
        read(&d.join("cut/maxima.parquet")).equals_missing(&read(&d.join("whole/maxima.parquet")))
    );
}

#[test]
fn a_run_killed_in_its_final_write_is_complete_and_clean() {
    let d = tmp("kill-final");
    write_spec(&d, "g.toml", GRID_SPEC);
    sweep(&d, "g.toml", "whole", &[]);
    let chunks = d.join("cut/.chunks");
    kill_at(
        &d,
        &["run", "g.toml", "--out", "cut", "--quiet", "--no-plot"],
        "cleanup",
        &chunks,
    );
    // A temporary file as a kill in an atomic write leaves one.
    std::fs::write(d.join("cut/cases.parquet.tmp999999"), b"partial").unwrap();
    // --resume finishes the run from its chunks (nothing is computed
    // again) and clears what the kill left; a second --resume finds it
    // complete.
    sweep(&d, "g.toml", "cut", &["--resume"]);
    let o = sweep(&d, "g.toml", "cut", &["--resume"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("already complete"));
    assert!(!d.join("cut/.chunks").exists());
    assert!(!d.join("cut/cases.parquet.tmp999999").exists());
    assert!(
        without_wall(&d.join("cut/cases.parquet"))
            .equals_missing(&without_wall(&d.join("whole/cases.parquet")))
    );
    // Another shard cannot resume into a finished shard's folder.
    refused(
        &d,
        &[
            "run",
            "g.toml",
            "--out",
            "cut",
            "--shard",
            "1/2",
            "--resume",
            "--quiet",
            "--no-plot",
        ],
        &["finished shard 0/1"],
    );
}

#[test]
fn merges_refuse_missing_shards_and_occupied_folders() {
    let d = tmp("merge-holes");
    write_spec(&d, "g.toml", GRID_SPEC);
    for k in 0..3 {
        let shard = format!("{k}/3");
        sweep(&d, "g.toml", &format!("s{k}"), &["--shard", &shard]);
    }
    refused(
        &d,
        &["merge", "s0", "s2", "--out", "m", "--no-plot"],
        &["shards 1/3 of the sweep are missing"],
    );
    ok(
        &["merge", "s0", "s2", "--out", "m", "--no-plot", "--partial"],
        &d,
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("m/manifest.json")).unwrap()).unwrap();
    assert_eq!(m["status"], "partial");
    refused(
        &d,
        &["merge", "s0", "s1", "s2", "--out", "m", "--no-plot"],
        &["--force"],
    );
    ok(
        &[
            "merge",
            "s0",
            "s1",
            "s2",
            "--out",
            "m",
            "--no-plot",
            "--force",
        ],
        &d,
    );
}

#[test]
fn continuation_agrees_across_directions_and_segments_on_a_smooth_stretch() {
    // On a smooth stretch of shale (normal drilling, one attractor) the
    // largest x maximum at each depth agrees between the forward and the
    // backward sweep, and between the segmented parallel forward sweep and
    // a single sequential one, to 1e-6 m (x is about 3.3e-3 m there; the
    // residue is the slowly decaying transient of a lightly damped string).
    let d = tmp("continuation");
    let base = DEPTH_SPEC
        .replace("to_m = 1506.0", "to_m = 1512.0")
        .replace(
            "duration_s = 30.0\ntransient_s = 20.0",
            "duration_s = 150.0\ntransient_s = 100.0",
        )
        .replace(
            "continued_duration_s = 20.0\ncontinued_transient_s = 10.0",
            "continued_duration_s = 40.0\ncontinued_transient_s = 20.0",
        );
    write_spec(
        &d,
        "seg.toml",
        &base
            .replace("segment_cases = 3", "segment_cases = 4")
            .replace("overlap_cases = 1", "overlap_cases = 2"),
    );
    write_spec(
        &d,
        "seq.toml",
        &base.replace("segment_cases = 3", "segment_cases = 0"),
    );
    sweep(&d, "seg.toml", "seg", &[]);
    sweep(&d, "seq.toml", "seq", &[]);
    let fwd = xmax_by_depth(&d.join("seq/cases.parquet"), "forward");
    let bwd = xmax_by_depth(&d.join("seq/cases.parquet"), "backward");
    let seg = xmax_by_depth(&d.join("seg/cases.parquet"), "forward");
    assert_eq!(fwd.len(), 13);
    for ((a, b), c) in fwd.iter().zip(&bwd).zip(&seg) {
        assert_eq!(a.0, b.0);
        assert!((a.1 - b.1).abs() < 1e-6, "forward {a:?} backward {b:?}");
        assert!((a.1 - c.1).abs() < 1e-6, "sequential {a:?} segmented {c:?}");
    }
}

#[test]
fn a_census_along_a_well_follows_its_branches_the_same_on_any_threads() {
    // 1700 to 1800 m at 110 rpm and 10 klbf: stick-slip and smooth
    // rotation coexist at every depth; each depth's census starts from the
    // previous depth's attractors, and both branches keep their ids.
    let d = tmp("census-well");
    let spec = r#"
name = "census-well"
[census]
random_starts = 2
[depth]
from_m = 1700.0
to_m = 1740.0
step_m = 10.0
continuation = "forward"
start = "rest"
segment_cases = 0
[[depth.well.intervals]]
from_m = 1600.0
to_m = 1900.0
lithology = "shale"
k_c_n_per_m = 1.09e7
wob_klbf = 10.0
rpm = 110.0
"#;
    write_spec(&d, "w.toml", spec);
    sweep(&d, "w.toml", "one", &["--threads", "1"]);
    sweep(&d, "w.toml", "two", &["--threads", "2"]);
    let a = read(&d.join("one/attractors.parquet"));
    assert!(a.equals_missing(&read(&d.join("two/attractors.parquet"))));
    let cases = read(&d.join("one/cases.parquet"));
    assert_eq!(u32s(&cases, "n_attractors"), vec![2; 5]);
    let branch = u64s(&a, "branch_id");
    let regimes = strs(&a, "regime");
    // The same two branches at every depth, stick-slip first.
    for (k, pair) in branch.chunks(2).enumerate() {
        assert_eq!(pair, &branch[..2], "depth {k}");
        assert_eq!(&regimes[2 * k..2 * k + 2], &["stick_slip", "normal"]);
    }
    let seeded: Vec<bool> = a
        .column("reached_from_previous_depth")
        .unwrap()
        .bool()
        .unwrap()
        .iter()
        .map(|b| b == Some(true))
        .collect();
    assert_eq!(seeded[..2], [false, false]);
    assert!(seeded[2..].iter().all(|s| *s));
}

const REFINE_SPEC: &str = r#"
name = "refined"
[window]
duration_s = 20.0
transient_s = 10.0
[grid]
chunk_cases = 4
refine = 2
[[grid.axis]]
name = "omega_mr_rpm"
start = 40.0
stop = 200.0
count = 5
[[grid.axis]]
name = "f_b_klbf"
values = [4.0, 8.0, 12.0]
"#;

/// `[grid] refine`: the same rows on 1 and 2 threads and after a kill in a
/// refinement level; new points only inside cells whose corners disagree,
/// at 1/2 and 1/4 of the step; each regime change along an axis bracketed
/// to a quarter of the grid step; refined cells drawn on the map.
#[test]
fn a_refined_grid_splits_only_disagreeing_cells_and_is_deterministic() {
    let d = tmp("refine");
    write_spec(&d, "r.toml", REFINE_SPEC);
    let a = same_on_one_and_two_threads(&d, "r.toml", true);
    check_png(&d.join("t2/regime-map.png"));
    let level = u32s(&a, "refine_level");
    let rpm = f64s(&a, "omega_mr_rpm");
    let wob = f64s(&a, "f_b_klbf");
    let regime = strs(&a, "regime");
    let stable: Vec<Option<bool>> = a
        .column("rotation_stable")
        .unwrap()
        .bool()
        .unwrap()
        .iter()
        .collect();
    assert_eq!(level.iter().filter(|&&l| l == 0).count(), 15);
    assert!(level.contains(&2), "two levels were needed");
    // Ids: the grid's first, then each level's, with no gap.
    assert_eq!(
        u64s(&a, "case_id"),
        (0..a.height() as u64).collect::<Vec<_>>()
    );
    let sig = |i: usize| (regime[i], stable[i]);
    let at = |r: f64, w: f64| {
        (0..a.height()).find(|&i| (rpm[i] - r).abs() < 1e-9 && (wob[i] - w).abs() < 1e-9)
    };
    let (step_r, step_w) = (40.0, 4.0);
    for i in (0..a.height()).filter(|&i| level[i] > 0) {
        // On the lattice of its level, and inside a grid cell whose
        // corners disagree.
        let (fr, fw) = ((rpm[i] - 40.0) / step_r, (wob[i] - 4.0) / step_w);
        let q = f64::from(1u32 << level[i]);
        assert!(
            (fr * q - (fr * q).round()).abs() < 1e-9 && (fw * q - (fw * q).round()).abs() < 1e-9
        );
        // A point on a cell edge belongs to the cells on both sides.
        let near = |f: f64, cells: usize| -> Vec<usize> {
            if (f - f.round()).abs() < 1e-9 {
                let k = f.round() as usize;
                [k.checked_sub(1), (k < cells).then_some(k)]
                    .into_iter()
                    .flatten()
                    .collect()
            } else {
                vec![f.floor() as usize]
            }
        };
        let disagree = |i0: usize, j0: usize| {
            let c: Vec<_> = [(0, 0), (1, 0), (0, 1), (1, 1)]
                .iter()
                .map(|(di, dj)| {
                    sig(at(
                        40.0 + step_r * (i0 + di) as f64,
                        4.0 + step_w * (j0 + dj) as f64,
                    )
                    .unwrap())
                })
                .collect();
            c.iter().any(|x| *x != c[0])
        };
        let in_disagreeing = near(fr, 4)
            .iter()
            .any(|&i0| near(fw, 2).iter().any(|&j0| disagree(i0, j0)));
        assert!(
            in_disagreeing,
            "refined point ({}, {}) inside an agreeing cell",
            rpm[i], wob[i]
        );
    }
    // Along each WOB row, a change of signature between two neighbouring
    // points is bracketed to a quarter step or less once refined.
    for w in [4.0, 8.0, 12.0] {
        let mut row: Vec<usize> = (0..a.height()).filter(|&i| wob[i] == w).collect();
        row.sort_by(|&x, &y| rpm[x].total_cmp(&rpm[y]));
        for p in row.windows(2) {
            if sig(p[0]) != sig(p[1]) {
                assert!(
                    rpm[p[1]] - rpm[p[0]] <= step_r / 4.0 + 1e-9,
                    "a change between {} and {} rpm at {w} klbf is not refined",
                    rpm[p[0]],
                    rpm[p[1]]
                );
            }
        }
    }
    // Killed after its second batch (in the first level: the grid is four
    // batches of 4) and resumed: the same rows.
    let chunks = d.join("cut/.chunks");
    kill_at(
        &d,
        &[
            "run",
            "r.toml",
            "--out",
            "cut",
            "--quiet",
            "--no-plot",
            "--threads",
            "1",
        ],
        "batches:5",
        &chunks,
    );
    sweep(&d, "r.toml", "cut", &["--resume"]);
    assert!(without_wall(&d.join("cut/cases.parquet")).equals_missing(&a));
    // Refused where it cannot hold.
    refused(
        &d,
        &["run", "r.toml", "--out", "s", "--shard", "0/2"],
        &["grid.refine", "--shard"],
    );
    fails_with(
        &d,
        &REFINE_SPEC.replace("refine = 2", "refine = 9"),
        &["grid.refine = 9", "0 to 8"],
    );
}
