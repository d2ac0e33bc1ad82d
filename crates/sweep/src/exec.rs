//! Runs a plan: units of work fanned out over rayon workers, each unit's
//! rows written as soon as it finishes (chunk files under `DIR/.chunks/`),
//! resumable after a crash or a kill, shardable across machines.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, bail};
use drillsweep_model::{Case, InitialState, simulate};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde_json::{Value, json};

use crate::plan::{CaseInput, Plan, UnitKind};
use crate::table::{
    CaseRow, cases_frame, concat_parquet, maxima_frame, maxima_rows, parquet_readable, write_chunk,
};

/// A shard: this process runs the units with `index % count == index_k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `K/N` (0-based K).
    pub fn parse(s: &str) -> Result<Self> {
        let (k, n) = s
            .split_once('/')
            .with_context(|| format!("--shard {s:?}: expected K/N, for example 0/4"))?;
        let k: usize = k
            .trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .with_context(|| format!("--shard {s:?}: N is not a whole number"))?;
        if n == 0 || k >= n {
            bail!("--shard {s:?}: expected 0 <= K < N");
        }
        Ok(Self { index: k, count: n })
    }

    /// From the environment of a Slurm job array (`SLURM_ARRAY_TASK_ID`,
    /// `SLURM_ARRAY_TASK_COUNT`, `SLURM_ARRAY_TASK_MIN`) or a Kubernetes
    /// indexed Job (`JOB_COMPLETION_INDEX` with `DRILLSWEEP_SHARD_COUNT`).
    pub fn from_env() -> Result<Option<Self>> {
        let get = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
        let num = |k: &str, v: String| -> Result<usize> {
            v.trim()
                .parse()
                .with_context(|| format!("environment {k}={v:?}: not a whole number"))
        };
        if let (Some(id), Some(count)) = (get("SLURM_ARRAY_TASK_ID"), get("SLURM_ARRAY_TASK_COUNT"))
        {
            let min = match get("SLURM_ARRAY_TASK_MIN") {
                Some(m) => num("SLURM_ARRAY_TASK_MIN", m)?,
                None => 0,
            };
            let id = num("SLURM_ARRAY_TASK_ID", id)?;
            let count = num("SLURM_ARRAY_TASK_COUNT", count)?;
            return Self::parse(&format!("{}/{count}", id.saturating_sub(min))).map(Some);
        }
        if let Some(id) = get("JOB_COMPLETION_INDEX") {
            let count = get("DRILLSWEEP_SHARD_COUNT").context(
                "JOB_COMPLETION_INDEX is set: set DRILLSWEEP_SHARD_COUNT to the Job's completions",
            )?;
            return Self::parse(&format!("{id}/{count}")).map(Some);
        }
        Ok(None)
    }
}

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Worker threads (None: all cores).
    pub threads: Option<usize>,
    /// The shard.
    pub shard: Shard,
    /// Continue an interrupted run.
    pub resume: bool,
    /// Replace what the folder holds.
    pub force: bool,
    /// No progress bar.
    pub quiet: bool,
}

/// Counts of a finished run.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// Cases in this shard.
    pub planned: u64,
    /// Cases with a row.
    pub done: u64,
    /// Rows with status error.
    pub failed: u64,
}

fn unit_cases(u: &UnitKind) -> u64 {
    match u {
        UnitKind::Cases(a, b) => b - a,
        UnitKind::Chain { depths, .. } => depths.len() as u64,
    }
}

/// Simulates one case, never panicking out: a failure is the row's error.
pub fn run_case(plan: &Plan, input: CaseInput, start: InitialState, continued: bool) -> CaseRow {
    let t = Instant::now();
    let result = match &input.problem {
        Some(p) => Err(p.clone()),
        None => {
            let case = Case {
                params: input.params.clone(),
                start,
                window: if continued {
                    plan.window.continued()
                } else {
                    plan.window.first()
                },
                solver: plan.solver.clone(),
                criteria: plan.criteria.clone(),
            };
            match std::panic::catch_unwind(|| simulate(&case, None)) {
                Ok(Ok(s)) => Ok(s),
                Ok(Err(e)) => Err(e.to_string()),
                Err(_) => Err("internal error: the simulation panicked".to_owned()),
            }
        }
    };
    CaseRow {
        input,
        result,
        wall_ms: t.elapsed().as_secs_f64() * 1e3,
    }
}

/// Runs one unit of work.
pub fn run_unit(plan: &Plan, unit: &UnitKind) -> Vec<CaseRow> {
    let first = plan.start.initial();
    match unit {
        UnitKind::Cases(a, b) => (*a..*b)
            .map(|id| run_case(plan, plan.case(id), first, false))
            .collect(),
        UnitKind::Chain {
            direction,
            warmup,
            depths,
        } => {
            let mut state: Option<InitialState> = None;
            let mut rows = Vec::with_capacity(depths.len());
            for (k, &i) in warmup.iter().chain(depths).enumerate() {
                let input = plan.case(plan.depth_case_id(*direction, i));
                let row = run_case(plan, input, state.unwrap_or(first), state.is_some());
                // A failed case restarts the chain from the initial state.
                state = row
                    .result
                    .as_ref()
                    .ok()
                    .map(|s| InitialState::Given(s.final_state));
                if k >= warmup.len() {
                    rows.push(row);
                }
            }
            rows.sort_by_key(|r| r.input.id);
            rows
        }
    }
}

fn chunk_path(dir: &Path, table: &str, unit: usize) -> PathBuf {
    dir.join(format!("{table}-{unit:06}.parquet"))
}

/// Seconds since the Unix epoch as an ISO 8601 UTC time.
pub fn iso_time(t: SystemTime) -> String {
    let secs = t.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil from days (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Writes JSON atomically.
pub fn write_json(path: &Path, v: &Value) -> Result<()> {
    let tmp = crate::table::tmp_path(path);
    std::fs::write(&tmp, serde_json::to_string_pretty(v)? + "\n")
        .with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot rename to {}", path.display()))?;
    Ok(())
}

/// The version and commit of this build.
pub fn version_info() -> Value {
    json!({
        "drillsweep_version": env!("CARGO_PKG_VERSION"),
        "git_commit": option_env!("DRILLSWEEP_GIT_COMMIT").unwrap_or("unknown"),
    })
}

/// Runs the plan into `opts.out`.
pub fn run(plan: &Plan, resolved_spec: &Value, opts: &RunOptions) -> Result<Outcome> {
    let out = &opts.out;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let chunks = out.join(".chunks");
    let fingerprint =
        json!({ "spec": resolved_spec, "shard": [opts.shard.index, opts.shard.count] });
    let plan_file = chunks.join("plan.json");
    let cases_file = out.join("cases.parquet");
    let maxima_file = out.join("maxima.parquet");
    if opts.force {
        if chunks.exists() {
            std::fs::remove_dir_all(&chunks)?;
        }
    } else if chunks.exists() {
        if !opts.resume {
            bail!(
                "{} holds an unfinished run: pass --resume to continue it, or --force to start over",
                out.display()
            );
        }
        let old: Value =
            serde_json::from_str(&std::fs::read_to_string(&plan_file).unwrap_or_default())
                .unwrap_or(Value::Null);
        if old != fingerprint {
            bail!(
                "{}: --resume with a different spec, parameters or shard than the interrupted run; use --force to start over",
                out.display()
            );
        }
    } else if cases_file.exists() && !opts.resume {
        bail!(
            "{} already holds results: pass --force to replace them",
            out.display()
        );
    } else if cases_file.exists() {
        // --resume of a finished run: nothing to compute.
        let m: Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("manifest.json")).unwrap_or_default(),
        )
        .unwrap_or(Value::Null);
        if m["status"] == "complete" && m["spec"] == *resolved_spec {
            eprintln!("{}: already complete, nothing to resume", out.display());
            let n = |k: &str| m["cases"][k].as_u64().unwrap_or(0);
            return Ok(Outcome {
                planned: n("planned"),
                done: n("done"),
                failed: n("failed"),
            });
        }
        bail!(
            "{} holds results of a different spec or parameters: use --force to replace them",
            out.display()
        );
    }
    // Past the checks above, chunks left in the folder belong to this run.
    let resuming = chunks.exists();
    std::fs::create_dir_all(&chunks)?;
    write_json(&plan_file, &fingerprint)?;
    let started = SystemTime::now();
    let mut manifest = json!({
        "status": "running",
        "version": version_info(),
        "spec": resolved_spec,
        "shard": { "index": opts.shard.index, "count": opts.shard.count },
        "started_at": iso_time(started),
    });
    if let Some(log) = plan.well.as_ref().and_then(|w| w.log()) {
        manifest["log_import"] =
            json!({ "file": log.path.display().to_string(), "report": log.report });
    }
    write_json(&out.join("manifest.json"), &manifest)?;

    let mine: Vec<usize> = (0..plan.units.len())
        .filter(|i| i % opts.shard.count == opts.shard.index)
        .collect();
    let planned: u64 = mine.iter().map(|&i| unit_cases(&plan.units[i])).sum();
    // On --resume a unit is done when both chunks read (a power loss can
    // leave a renamed but empty file; such a unit runs again); a new run
    // has no chunks to look at.
    let done = |i: usize| {
        resuming
            && parquet_readable(&chunk_path(&chunks, "cases", i))
            && parquet_readable(&chunk_path(&chunks, "maxima", i))
    };
    let pending: Vec<usize> = mine.iter().copied().filter(|&i| !done(i)).collect();
    let already: u64 = planned
        - pending
            .iter()
            .map(|&i| unit_cases(&plan.units[i]))
            .sum::<u64>();

    let bar = if opts.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::with_draw_target(Some(planned), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} cases  {per_sec}  ETA {eta}  {msg}",
            )
            .expect("template"),
        );
        b
    };
    bar.set_position(already);
    let failures = AtomicU64::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    let extra = &plan.extra_columns;
    let run_and_write = |u: usize| -> Result<()> {
        let rows = run_unit(plan, &plan.units[u]);
        let failed = rows.iter().filter(|r| r.result.is_err()).count() as u64;
        let mut m = maxima_frame(&maxima_rows(&rows))?;
        write_chunk(&chunk_path(&chunks, "maxima", u), &mut m)?;
        let mut c = cases_frame(&rows, extra, plan.is_depth)?;
        // The cases chunk is written last: its presence marks the unit done.
        write_chunk(&chunk_path(&chunks, "cases", u), &mut c)?;
        let f = failures.fetch_add(failed, Ordering::Relaxed) + failed;
        bar.inc(rows.len() as u64);
        if f > 0 {
            bar.set_message(format!("{f} failed"));
        }
        Ok(())
    };
    // Units are handed out in order from a shared counter (dynamic
    // scheduling): a thread takes the next unit whenever it is free, so the
    // threads finish within one unit of each other.
    // An error (a chunk that cannot be written) stops the other threads at
    // their next unit.
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    pool.install(|| {
        (0..pool.current_num_threads())
            .into_par_iter()
            .try_for_each(|_| -> Result<()> {
                while !stop.load(Ordering::Relaxed) {
                    let Some(&u) = pending.get(next.fetch_add(1, Ordering::Relaxed)) else {
                        break;
                    };
                    run_and_write(u).inspect_err(|_| stop.store(true, Ordering::Relaxed))?;
                }
                Ok(())
            })
    })?;
    bar.finish_and_clear();

    let case_chunks: Vec<PathBuf> = mine
        .iter()
        .map(|&i| chunk_path(&chunks, "cases", i))
        .collect();
    let max_chunks: Vec<PathBuf> = mine
        .iter()
        .map(|&i| chunk_path(&chunks, "maxima", i))
        .collect();
    let mut failed = 0u64;
    // On the run's pool, so that --threads holds for the merge too.
    let done = pool.install(|| -> Result<u64> {
        let done = concat_parquet(
            &case_chunks,
            &cases_file,
            cases_frame(&[], extra, plan.is_depth)?,
            |df| {
                failed += df
                    .column("status")?
                    .str()?
                    .iter()
                    .filter(|s| *s == Some("error"))
                    .count() as u64;
                Ok(())
            },
        )? as u64;
        concat_parquet(&max_chunks, &maxima_file, maxima_frame(&[])?, |_| Ok(()))?;
        Ok(done)
    })?;
    manifest["status"] = json!("complete");
    manifest["cases"] = json!({ "planned": planned, "done": done, "failed": failed, "total_in_sweep": plan.total_cases });
    manifest["finished_at"] = json!(iso_time(SystemTime::now()));
    manifest["wall_s"] = json!(started.elapsed().map_or(0.0, |d| d.as_secs_f64()));
    manifest["threads"] = json!(pool.current_num_threads());
    write_json(&out.join("manifest.json"), &manifest)?;
    std::fs::remove_dir_all(&chunks).ok();
    Ok(Outcome {
        planned,
        done,
        failed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse() {
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
        assert!(Shard::parse("5/5").is_err());
        assert!(Shard::parse("x").is_err());
    }

    #[test]
    fn iso_times() {
        assert_eq!(iso_time(UNIX_EPOCH), "1970-01-01T00:00:00Z");
        let t = UNIX_EPOCH + std::time::Duration::from_secs(1_781_000_000);
        assert_eq!(iso_time(t), "2026-06-09T10:13:20Z");
    }
}
