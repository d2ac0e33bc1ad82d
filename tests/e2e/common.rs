//! What the end-to-end tests share: the binary, temporary folders, running
//! it, reading its tables, the specs several tests use.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use polars::prelude::*;

pub(crate) const BIN: &str = env!("CARGO_BIN_EXE_drillsweep");

/// A test's temporary folder, removed when the test passes (kept, for a
/// look, when it fails).
pub(crate) struct Tmp(PathBuf);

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

/// The point most tests run at: 1800 m, 10 klbf, k_c 1.09e7 (the flags of
/// `continue`, `envelope` and `simulate`).
pub(crate) const AT_1800M_10KLBF: [&str; 6] = [
    "--depth-m",
    "1800",
    "--wob-klbf",
    "10",
    "--kc-n-per-m",
    "1.09e7",
];

/// `command` at [`AT_1800M_10KLBF`], then `more`.
pub(crate) fn at_1800m<'a>(command: &'a str, more: &[&'a str]) -> Vec<&'a str> {
    std::iter::once(command)
        .chain(AT_1800M_10KLBF)
        .chain(more.iter().copied())
        .collect()
}

/// The shipped sample well's depth sweep (`sweeps/reservoir-section.toml`).
pub(crate) fn sample_well() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps/reservoir-section.toml")
}

/// A fresh temporary folder for one test.
pub(crate) fn tmp(name: &str) -> Tmp {
    let d = std::env::temp_dir().join(format!("drillsweep-e2e-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Tmp(d)
}

pub(crate) fn run(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run drillsweep")
}

pub(crate) fn ok(args: &[&str], cwd: &Path) -> Output {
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
pub(crate) fn sweep(d: &Path, spec: &str, out: &str, extra: &[&str]) -> Output {
    let mut args = vec!["run", spec, "--out", out, "--quiet", "--no-plot"];
    args.extend_from_slice(extra);
    ok(&args, d)
}

/// The same, drawing the plots.
pub(crate) fn sweep_with_plots(d: &Path, spec: &str, out: &str, extra: &[&str]) -> Output {
    let mut args = vec!["run", spec, "--out", out, "--quiet"];
    args.extend_from_slice(extra);
    ok(&args, d)
}

pub(crate) fn read(p: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(p).unwrap())
        .finish()
        .unwrap()
}

/// A float column without nulls.
pub(crate) fn f64s(df: &DataFrame, name: &str) -> Vec<f64> {
    df.column(name)
        .unwrap()
        .f64()
        .unwrap()
        .into_no_null_iter()
        .collect()
}

/// A text column without nulls.
pub(crate) fn strs<'a>(df: &'a DataFrame, name: &str) -> Vec<&'a str> {
    df.column(name)
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|s| s.unwrap())
        .collect()
}

/// A u64 column without nulls.
pub(crate) fn u64s(df: &DataFrame, name: &str) -> Vec<u64> {
    df.column(name)
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect()
}

/// A u32 column without nulls.
pub(crate) fn u32s(df: &DataFrame, name: &str) -> Vec<u32> {
    df.column(name)
        .unwrap()
        .u32()
        .unwrap()
        .into_no_null_iter()
        .collect()
}

/// The table without its one non-deterministic column.
pub(crate) fn without_wall(p: &Path) -> DataFrame {
    read(p).drop("wall_ms").unwrap()
}

pub(crate) const DEPTH_SPEC: &str = r#"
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

pub(crate) const GRID_SPEC: &str = r#"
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

pub(crate) fn write_spec(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

pub(crate) fn columns_and_types(df: &DataFrame) -> Vec<(String, DataType)> {
    df.schema()
        .iter()
        .map(|(n, t)| (n.to_string(), t.clone()))
        .collect()
}

/// Runs the spec `spec` in `d` on 1 thread (into `t1`) and on 2 (into `t2`,
/// with its plots when `plots`); returns the cases table, the same on both.
pub(crate) fn same_on_one_and_two_threads(d: &Path, spec: &str, plots: bool) -> DataFrame {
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

/// Runs `args` in `d` with `DRILLSWEEP_TEST_PAUSE=pause`, waits for the
/// run to say it paused (`chunks/paused`), and kills it (SIGKILL).
pub(crate) fn kill_at(d: &Path, args: &[&str], pause: &str, chunks: &Path) {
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

/// One bad input: the arguments, and what the message must name.
pub(crate) struct Bad {
    pub(crate) args: &'static [&'static str],
    pub(crate) needles: &'static [&'static str],
}

/// Runs `args` in `d`, which must be refused as bad input (exit 2, no
/// panic) with a message holding every needle.
/// Runs `args` in `d`, which must be refused (exit 2, no panic) with a
/// message holding every needle; the message, for further checks.
pub(crate) fn refused(d: &Path, args: &[&str], needles: &[&str]) -> String {
    let o = run(args, d);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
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
    err
}

pub(crate) fn fails_with(d: &Path, spec: &str, needles: &[&str]) {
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

pub(crate) fn check_png(p: &Path) {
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

pub(crate) fn check_svg(p: &Path) {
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

/// x_max_max_m per depth of one direction.
pub(crate) fn xmax_by_depth(p: &Path, direction: &str) -> Vec<(f64, f64)> {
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

pub(crate) fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name)
        .display()
        .to_string()
}

pub(crate) fn log_spec(path: &str, columns: &str, units: &str, extra: &str) -> String {
    log_spec_over(path, columns, units, extra, &LOG_SPAN)
}

/// Where a log spec's depth sweep runs and its one rock interval lies.
pub(crate) struct LogSpan {
    /// The sweep's depths, m.
    pub depths_m: (f64, f64),
    /// The shale interval's depths, m, and its k_c, N/m.
    pub shale: (f64, f64, f64),
}

/// [`log_spec`]'s span: 1500-1508 m in shale of k_c 6e6 from 1400 to 1600 m.
pub(crate) const LOG_SPAN: LogSpan = LogSpan {
    depths_m: (1500.0, 1508.0),
    shale: (1400.0, 1600.0, 6e6),
};

/// A depth sweep over a log at `path` (`columns`, `units`: inline TOML
/// tables), `extra` lines in its `[depth.well]`, over `span`.
pub(crate) fn log_spec_over(
    path: &str,
    columns: &str,
    units: &str,
    extra: &str,
    span: &LogSpan,
) -> String {
    let (from, to) = span.depths_m;
    let (top, bottom, k_c) = span.shale;
    format!(
        r#"
name = "log"
[window]
duration_s = 20.0
transient_s = 10.0
[depth]
from_m = {from:?}
to_m = {to:?}
step_m = 1.0
continuation = "independent"
[depth.well]
{extra}
[[depth.well.intervals]]
from_m = {top:?}
to_m = {bottom:?}
lithology = "shale"
k_c_n_per_m = {k_c:e}
[depth.well.log]
path = "{path}"
columns = {columns}
units = {units}
"#
    )
}

/// A continuation spec: steady rotation and the cycle family over the
/// issue's point (1800 m shale, 10 klbf, s0 = 0).
pub(crate) const CONTINUE_SPEC: &str = r#"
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
