//! End-to-end tests: the real `drillsweep` binary in temporary folders.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use polars::prelude::*;

const BIN: &str = env!("CARGO_BIN_EXE_drillsweep");

/// A test's temporary folder, removed when the test passes (kept, for a
/// look, when it fails).
struct Tmp(PathBuf);

impl std::ops::Deref for Tmp {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Tmp {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Tmp {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// The shipped sample well's depth sweep (`sweeps/reservoir-section.toml`).
fn sample_well() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps/reservoir-section.toml")
}

/// A fresh temporary folder for one test.
fn tmp(name: &str) -> Tmp {
    let d = std::env::temp_dir().join(format!("drillsweep-e2e-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Tmp(d)
}

fn run(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run drillsweep")
}

fn ok(args: &[&str], cwd: &Path) -> Output {
    let o = run(args, cwd);
    assert!(
        o.status.success(),
        "drillsweep {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// `drillsweep run SPEC --out OUT --quiet --no-plot EXTRA...` in `d`, which must succeed.
fn sweep(d: &Path, spec: &str, out: &str, extra: &[&str]) -> Output {
    let mut args = vec!["run", spec, "--out", out, "--quiet", "--no-plot"];
    args.extend_from_slice(extra);
    ok(&args, d)
}

/// The same, drawing the plots.
fn sweep_with_plots(d: &Path, spec: &str, out: &str, extra: &[&str]) -> Output {
    let mut args = vec!["run", spec, "--out", out, "--quiet"];
    args.extend_from_slice(extra);
    ok(&args, d)
}

fn read(p: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(p).unwrap())
        .finish()
        .unwrap()
}

/// A float column without nulls.
fn f64s(df: &DataFrame, name: &str) -> Vec<f64> {
    df.column(name)
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .collect()
}

/// A text column without nulls.
fn strs<'a>(df: &'a DataFrame, name: &str) -> Vec<&'a str> {
    df.column(name)
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|s| s.unwrap())
        .collect()
}

/// A u64 column without nulls.
fn u64s(df: &DataFrame, name: &str) -> Vec<u64> {
    df.column(name)
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect()
}

/// A u32 column without nulls.
fn u32s(df: &DataFrame, name: &str) -> Vec<u32> {
    df.column(name)
        .unwrap()
        .u32()
        .unwrap()
        .into_no_null_iter()
        .collect()
}

/// The table without its one non-deterministic column.
fn without_wall(p: &Path) -> DataFrame {
    read(p).drop("wall_ms").unwrap()
}

const DEPTH_SPEC: &str = r#"
name = "small-depth"
[window]
duration_s = 30.0
transient_s = 20.0
continued_duration_s = 20.0
continued_transient_s = 10.0
[depth]
from_m = 1500.0
to_m = 1506.0
step_m = 1.0
continuation = "both"
start = "rotating"
segment_cases = 3
overlap_cases = 1
[[depth.well.intervals]]
from_m = 1400.0
to_m = 1600.0
lithology = "shale"
k_c_n_per_m = 6e6
wob_klbf = 4.395
rpm = 163.1
"#;

const GRID_SPEC: &str = r#"
name = "small-grid"
[window]
duration_s = 20.0
transient_s = 10.0
[grid]
chunk_cases = 2
[[grid.axis]]
name = "omega_mr_rpm"
values = [60.0, 120.0, 180.0]
[[grid.axis]]
name = "f_b_klbf"
start = 4.0
stop = 12.0
count = 3
"#;

fn write_spec(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn columns_and_types(df: &DataFrame) -> Vec<(String, DataType)> {
    df.schema()
        .iter()
        .map(|(n, t)| (n.to_string(), t.clone()))
        .collect()
}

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

/// Runs the spec `spec` in `d` on 1 thread (into `t1`) and on 2 (into `t2`,
/// with its plots when `plots`); returns the cases table, the same on both.
fn same_on_one_and_two_threads(d: &Path, spec: &str, plots: bool) -> DataFrame {
    sweep(d, spec, "t1", &["--threads", "1"]);
    if plots {
        sweep_with_plots(d, spec, "t2", &["--threads", "2"]);
    } else {
        sweep(d, spec, "t2", &["--threads", "2"]);
    }
    let a = without_wall(&d.join("t1/cases.parquet"));
    let b = without_wall(&d.join("t2/cases.parquet"));
    assert!(a.equals_missing(&b), "1 and 2 threads differ");
    a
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

/// Runs `args` in `d` with `DRILLSWEEP_TEST_PAUSE=pause`, waits for the
/// run to say it paused (`chunks/paused`), and kills it (SIGKILL).
fn kill_at(d: &Path, args: &[&str], pause: &str, chunks: &Path) {
    let mut child = Command::new(BIN)
        .args(args)
        .env("DRILLSWEEP_TEST_PAUSE", pause)
        .current_dir(d)
        .spawn()
        .unwrap();
    let marker = chunks.join("paused");
    while !marker.exists() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it paused at {pause}");
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    std::fs::remove_file(&marker).unwrap();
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

/// One bad input: the arguments, and what the message must name.
struct Bad {
    args: &'static [&'static str],
    needles: &'static [&'static str],
}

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

/// Runs `args` in `d`, which must be refused as bad input (exit 2, no
/// panic) with a message holding every needle.
fn refused(d: &Path, args: &[&str], needles: &[&str]) {
    let o = run(args, d);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{args:?} gave {:?}: {err}",
        o.status
    );
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: message {err:?} lacks {n:?}");
    }
}

fn fails_with(d: &Path, spec: &str, needles: &[&str]) {
    write_spec(d, "bad.toml", spec);
    let o = run(
        &["run", "bad.toml", "--out", "bad", "--quiet", "--no-plot"],
        d,
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "accepted: {spec}");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{err}"
    );
    for n in needles {
        assert!(err.contains(n), "message {err:?} lacks {n:?}");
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

fn check_png(p: &Path) {
    let b = std::fs::read(p).unwrap_or_else(|_| panic!("{} missing", p.display()));
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        p.display()
    );
    // Width and height from the IHDR chunk.
    let w = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(b[20..24].try_into().unwrap());
    assert!(
        (600..=3000).contains(&w) && (400..=2000).contains(&h),
        "{}: {w}x{h}",
        p.display()
    );
    assert!(
        b.len() > 20_000 && b.len() < 5_000_000,
        "{}: {} bytes",
        p.display(),
        b.len()
    );
}

fn check_svg(p: &Path) {
    let s = std::fs::read_to_string(p).unwrap_or_else(|_| panic!("{} missing", p.display()));
    assert!(
        s.starts_with("<svg") && s.trim_end().ends_with("</svg>"),
        "{} is not an SVG",
        p.display()
    );
    assert!(s.contains("<text"), "{}: no text drawn", p.display());
    assert!(
        s.len() > 3_000 && s.len() < 5_000_000,
        "{}: {} bytes",
        p.display(),
        s.len()
    );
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

/// x_max_max_m per depth of one direction.
fn xmax_by_depth(p: &Path, direction: &str) -> Vec<(f64, f64)> {
    let df = read(p);
    let dep: Vec<f64> = f64s(&df, "depth_m");
    let dir: Vec<&str> = strs(&df, "direction");
    let x: Vec<f64> = f64s(&df, "x_max_max_m");
    let mut v: Vec<(f64, f64)> = (0..dep.len())
        .filter(|&i| dir[i] == direction)
        .map(|i| (dep[i], x[i]))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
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

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name)
        .display()
        .to_string()
}

fn log_spec(path: &str, columns: &str, units: &str, extra: &str) -> String {
    format!(
        r#"
name = "log"
[window]
duration_s = 20.0
transient_s = 10.0
[depth]
from_m = 1500.0
to_m = 1508.0
step_m = 1.0
continuation = "independent"
[depth.well]
{extra}
[[depth.well.intervals]]
from_m = 1400.0
to_m = 1600.0
lithology = "shale"
k_c_n_per_m = 6e6
[depth.well.log]
path = "{path}"
columns = {columns}
units = {units}
"#
    )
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

/// A continuation spec: steady rotation and the cycle family over the
/// issue's point (1800 m shale, 10 klbf, s0 = 0).
const CONTINUE_SPEC: &str = r#"
name = "small-continue"
[params.operating]
depth_m = 1800.0
f_b_n = 44482.216152605
[params.formation]
k_c_n_per_m = 1.09e7
s0_m = 0.0
[continue]
param = "omega_mr_rpm"
from = 20.0
to = 200.0
"#;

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
            &["min_summary_s", "max_duration_s"],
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

#[test]
fn continue_finds_the_hopf_point_and_the_fold_and_a_spec_run_gives_the_same_tables() {
    let d = tmp("continue");
    let o = ok(
        &[
            "continue",
            "--depth-m",
            "1800",
            "--wob-klbf",
            "10",
            "--kc-n-per-m",
            "1.09e7",
            "--set",
            "s0_m=0",
            "--param",
            "rpm",
            "--from",
            "20",
            "--to",
            "200",
            "--out",
            "c",
            "--json",
        ],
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
        &[
            "continue",
            "--depth-m",
            "1800",
            "--wob-klbf",
            "10",
            "--kc-n-per-m",
            "1.09e7",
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
fn envelope_classes_are_checked_by_censuses_and_bad_input_is_refused() {
    let d = tmp("envelope");
    ok(
        &[
            "envelope",
            "--depth-m",
            "1800",
            "--wob-klbf",
            "10",
            "--kc-n-per-m",
            "1.09e7",
            "--rpm",
            "20:200",
            "--check-starts",
            "4",
            "--out",
            "e",
        ],
        &d,
    );
    let e = read(&d.join("e/envelope.parquet"));
    let class = strs(&e, "class");
    // Stick-slip only below the Neimark-Sacker point, bistable up to the
    // fold of cycles, smooth drilling above (docs/envelope.md).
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
    assert!((to[1] - 136.24).abs() < 0.05, "{}", to[1]);
    assert_eq!(strs(&e, "bound_to")[1], "fold_of_cycles");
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
fn envelope_along_the_sample_well_places_the_rigs_speed_in_it() {
    let d = tmp("envelope-well");
    let well = sample_well();
    ok(
        &[
            "envelope",
            "--well",
            well.to_str().unwrap(),
            "--check-starts",
            "0",
            "--out",
            "w",
            "--no-plot",
        ],
        &d,
    );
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
