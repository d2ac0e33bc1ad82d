//! Runs a plan: batches of work fanned out over rayon workers, each batch's
//! rows written as soon as it finishes (chunk files under `DIR/.chunks/`),
//! resumable after a crash or a kill, shardable across machines.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::time::{Instant, SystemTime};

use anyhow::{Context, Result, bail};
use drillsweep_model::{
    BitState, Case, Census, InitialState, Summary, census_seeded, simulate, simulate_continued,
};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde_json::{Value, json};

use crate::case::{CaseInput, CaseRow};
use crate::output::manifest::{iso_time, version_info, write_json};
use crate::output::table::{
    attractors_frame, cases_frame, concat_parquet, maxima_frame, maxima_rows, parquet_readable,
    read_parquet, write_chunk,
};
use crate::run::levels::{BatchFrames, run_levels};
use crate::run::plan::{Batch, Plan};
use crate::run::refine::signatures;
use crate::run::shard::Shard;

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

/// The cases of a batch.
pub fn batch_cases(u: &Batch) -> u64 {
    match u {
        Batch::Cases(a, b) => b - a,
        Batch::Chain { depths, .. } => depths.len() as u64,
        Batch::Nodes(n) => n.len() as u64,
    }
}

/// Most worker threads accepted (a guard against typos: a thread each is
/// started at once).
pub const MAX_THREADS: usize = 1024;

/// The number of threads for rayon: none given or 0 means all cores (as
/// for rayon and ripgrep); more than [`MAX_THREADS`] is refused.
pub fn check_threads(threads: Option<usize>) -> Result<usize> {
    match threads {
        None => Ok(0),
        Some(n) if n <= MAX_THREADS => Ok(n),
        Some(n) => bail!("--threads {n}: expected 0 (all cores) to {MAX_THREADS}"),
    }
}

/// The rayon pool of a run's workers ([`check_threads`]).
pub fn worker_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(check_threads(threads)?)
        .build()
        .context("cannot start the worker threads")
}

/// The case's summary where it is the census's start from rest.
fn rest_summary<'a>(case: &Case, s: &'a Summary) -> Option<&'a Summary> {
    (case.start == InitialState::Rest).then_some(s)
}

/// Simulates one case, never panicking out: a failure is the row's error.
pub fn run_case(plan: &Plan, input: CaseInput, start: InitialState) -> CaseRow {
    run_case_seeded(plan, input, start, None, &[])
}

/// [`run_case`] along a well: `previous` is the summary of the depth this
/// one continues from (None: not continued), `seeds` the end states of the
/// previous depth's census attractors (global continuation).
pub fn run_case_seeded(
    plan: &Plan,
    input: CaseInput,
    start: InitialState,
    previous: Option<&Summary>,
    seeds: &[BitState],
) -> CaseRow {
    let continued = previous.is_some();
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
            let run = || -> Result<(Summary, Option<Census>), String> {
                let s = match previous {
                    Some(prev) => simulate_continued(&case, prev),
                    None => simulate(&case, None),
                }
                .map_err(|e| e.to_string())?;
                let c = match &plan.census {
                    Some(opts) => Some(
                        // From rest, the census's own start from rest is this run.
                        census_seeded(&case, opts, seeds, rest_summary(&case, &s))
                            .map_err(|e| format!("census: {e}"))?,
                    ),
                    None => None,
                };
                Ok((s, c))
            };
            match std::panic::catch_unwind(run) {
                Ok(r) => r,
                Err(_) => Err("internal error: the simulation panicked".to_owned()),
            }
        }
    };
    let (result, census) = match result {
        Ok((s, c)) => (Ok(s), c),
        Err(e) => (Err(e), None),
    };
    CaseRow {
        input,
        result,
        census,
        branches: None,
        wall_ms: t.elapsed().as_secs_f64() * 1e3,
    }
}

/// Runs one batch of work.
pub fn run_batch(plan: &Plan, batch: &Batch) -> Vec<CaseRow> {
    run_batch_until(plan, batch, &Progress::default()).unwrap_or_default()
}

/// What a run in progress shares with whoever waits on it: a flag that
/// stops it (checked before each case) and the number of cases done.
#[derive(Debug, Default)]
pub struct Progress {
    /// Set to stop the run before its next case.
    pub cancel: AtomicBool,
    /// Cases finished so far.
    pub cases_done: AtomicU64,
    /// Cases the run has (set when it starts).
    pub cases_planned: AtomicU64,
}

impl Progress {
    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// [`run_batch`], stopping before the next case once `progress.cancel` is
/// set (None: cancelled, the batch's rows dropped), counting each case
/// done.
pub fn run_batch_until(plan: &Plan, batch: &Batch, progress: &Progress) -> Option<Vec<CaseRow>> {
    let first = plan.start.initial();
    let tick = || {
        progress.cases_done.fetch_add(1, Ordering::Relaxed);
    };
    match batch {
        Batch::Cases(a, b) => {
            let mut rows = Vec::with_capacity((b - a) as usize);
            for id in *a..*b {
                if progress.cancelled() {
                    return None;
                }
                rows.push(run_case(plan, plan.case(id), first));
                tick();
            }
            Some(rows)
        }
        Batch::Nodes(nodes) => {
            let mut rows = Vec::with_capacity(nodes.len());
            for (id, node) in nodes {
                if progress.cancelled() {
                    return None;
                }
                rows.push(run_case(plan, plan.node_case(*id, node), first));
                tick();
            }
            Some(rows)
        }
        Batch::Chain {
            direction,
            warmup,
            depths,
        } => {
            let mut previous: Option<Summary> = None;
            // Global continuation of the census: the previous depth's
            // attractors (their end states) and their branch ids.
            let mut seeds: Vec<BitState> = Vec::new();
            let mut seed_branches: Vec<u64> = Vec::new();
            let mut rows = Vec::with_capacity(depths.len());
            for (k, &i) in warmup.iter().chain(depths).enumerate() {
                if progress.cancelled() {
                    return None;
                }
                let input = plan.case(plan.depth_case_id(*direction, i));
                let id = input.id;
                let start = previous
                    .as_ref()
                    .map_or(first, |s| InitialState::Given(s.final_state));
                let mut row = run_case_seeded(plan, input, start, previous.as_ref(), &seeds);
                if let Some(c) = &row.census {
                    let branches: Vec<u64> = c
                        .attractors
                        .iter()
                        .map(|a| match a.from_seed {
                            Some(j) => seed_branches[j],
                            None => id * 64 + u64::from(a.id),
                        })
                        .collect();
                    seeds = c.attractors.iter().map(|a| a.summary.final_state).collect();
                    seed_branches.clone_from(&branches);
                    row.branches = Some(branches);
                } else {
                    seeds.clear();
                    seed_branches.clear();
                }
                // A failed case restarts the chain from the initial state.
                previous = row.result.as_ref().ok().cloned();
                if k >= warmup.len() {
                    rows.push(row);
                    tick();
                }
            }
            rows.sort_by_key(|r| r.input.id);
            Some(rows)
        }
    }
}

fn chunk_path(dir: &Path, table: &str, batch: usize) -> PathBuf {
    dir.join(format!("{table}-{batch:06}.parquet"))
}

/// What the output folder holds before a run.
enum Folder {
    /// Nothing of this run: start afresh.
    Fresh,
    /// Chunks of an interrupted run of the same plan: compute the rest.
    Resuming,
    /// A finished run of the same spec (`--resume`): nothing to do.
    Complete(Outcome),
}

/// Decides what to do with the output folder, refusing to mix runs.
fn inspect_folder(
    out: &Path,
    fingerprint: &Value,
    resolved_spec: &Value,
    opts: &RunOptions,
) -> Result<Folder> {
    let chunks = out.join(".chunks");
    remove_leftovers(out)?;
    if opts.force {
        if chunks.exists() {
            std::fs::remove_dir_all(&chunks)
                .with_context(|| format!("cannot remove {}", chunks.display()))?;
        }
        return Ok(Folder::Fresh);
    }
    if chunks.exists() {
        if !opts.resume {
            bail!(
                "{} holds an unfinished run: pass --resume to continue it, or --force to start over",
                out.display()
            );
        }
        let old: Value = serde_json::from_str(
            &std::fs::read_to_string(chunks.join("plan.json")).unwrap_or_default(),
        )
        .unwrap_or(Value::Null);
        if old != *fingerprint {
            bail!(
                "{}: --resume with a different spec, parameters or shard than the interrupted run; use --force to start over",
                out.display()
            );
        }
        return Ok(Folder::Resuming);
    }
    if !out.join("cases.parquet").exists() {
        return Ok(Folder::Fresh);
    }
    if !opts.resume {
        bail!(
            "{} already holds results: pass --force to replace them",
            out.display()
        );
    }
    let m: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("manifest.json")).unwrap_or_default(),
    )
    .unwrap_or(Value::Null);
    let same_shard =
        m["shard"]["index"] == opts.shard.index && m["shard"]["count"] == opts.shard.count;
    if m["status"] == "complete" && m["spec"] == *resolved_spec && !same_shard {
        bail!(
            "{} holds the finished shard {}/{}, not {}/{}: give each shard its own --out",
            out.display(),
            m["shard"]["index"],
            m["shard"]["count"],
            opts.shard.index,
            opts.shard.count
        );
    }
    if m["status"] == "complete" && m["spec"] == *resolved_spec {
        eprintln!("{}: already complete, nothing to resume", out.display());
        let n = |k: &str| m["cases"][k].as_u64().unwrap_or(0);
        return Ok(Folder::Complete(Outcome {
            planned: n("planned"),
            done: n("done"),
            failed: n("failed"),
        }));
    }
    bail!(
        "{} holds results of a different spec or parameters: use --force to replace them",
        out.display()
    )
}

/// Removes what a kill can leave behind: temporary files of atomic writes
/// (`NAME.tmpPID`, never renamed), and the chunks of a run that finished
/// (its manifest says complete; the kill came while they were removed).
fn remove_leftovers(out: &Path) -> Result<()> {
    crate::output::manifest::remove_leftovers(out, |name| {
        crate::output::table::is_tmp_name(name) || name.starts_with(".chunks.done")
    })
}

/// Moments at which the end-to-end tests stop a run to kill it.
#[derive(PartialEq)]
pub enum TestPause {
    /// When this many batches have been written.
    AfterBatches(usize),
    /// After the final tables and the complete manifest, before the chunks
    /// are removed.
    BeforeCleanup,
    /// In a one-piece run's final write (a continuation, an envelope), when
    /// this file of it has been written.
    Written(&'static str),
    /// When a continuation has computed its branches, before it writes.
    Computed,
}

/// For the kill tests only: with `DRILLSWEEP_TEST_PAUSE=batches:N`,
/// `cleanup`, `computed` or `written:FILE` the run writes `dir/paused` at that moment
/// (`dir` the sweep's `.chunks`, an envelope's `.pairs`, a continuation's
/// folder) and waits there to be killed, so that a test kills it at a
/// point the program creates, not at a time it guesses.
pub fn test_pause(dir: &Path, at: TestPause) {
    let Ok(want) = std::env::var("DRILLSWEEP_TEST_PAUSE") else {
        return;
    };
    let hit = match (&at, want.split_once(':')) {
        (TestPause::AfterBatches(n), Some(("batches", k))) => k.parse() == Ok(*n),
        (TestPause::BeforeCleanup, None) => want == "cleanup",
        (TestPause::Computed, None) => want == "computed",
        (TestPause::Written(file), Some(("written", f))) => f == *file,
        _ => false,
    };
    if hit {
        std::fs::write(dir.join("paused"), b"").ok();
        loop {
            std::thread::sleep(std::time::Duration::from_secs(1));
        }
    }
}

/// The progress bar of `planned` things called `unit` (hidden when quiet
/// or not on a terminal).
pub fn progress_bar(quiet: bool, planned: u64, already: u64, unit: &str) -> ProgressBar {
    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::with_draw_target(Some(planned), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template(&format!(
                "{{spinner}} [{{elapsed_precise}}] {{wide_bar}} {{pos}}/{{len}} {unit}  {{per_sec}}  ETA {{eta}}  {{msg}}"
            ))
            .expect("template"),
        );
        b
    };
    bar.set_position(already);
    bar
}

/// Runs the `pending` batches on `pool`, each batch's chunks written as soon
/// as it finishes.
fn run_pending(
    plan: &Plan,
    batches: &[Batch],
    pool: &rayon::ThreadPool,
    chunks: &Path,
    pending: &[usize],
    bar: &ProgressBar,
    finished: &AtomicUsize,
) -> Result<()> {
    let failures = AtomicU64::new(0);
    let extra = &plan.extra_columns;
    let run_and_write = |u: usize| -> Result<()> {
        let rows = run_batch(plan, &batches[u]);
        let failed = rows.iter().filter(|r| r.result.is_err()).count() as u64;
        let mut m = maxima_frame(&maxima_rows(&rows))?;
        write_chunk(&chunk_path(chunks, "maxima", u), &mut m)?;
        if plan.census.is_some() {
            let mut a = attractors_frame(&rows)?;
            write_chunk(&chunk_path(chunks, "attractors", u), &mut a)?;
        }
        let mut c = cases_frame(&rows, extra, plan.is_depth, plan.census.is_some())?;
        // The cases chunk is written last: its presence marks the batch done.
        write_chunk(&chunk_path(chunks, "cases", u), &mut c)?;
        let f = failures.fetch_add(failed, Ordering::Relaxed) + failed;
        test_pause(
            chunks,
            TestPause::AfterBatches(finished.fetch_add(1, Ordering::SeqCst) + 1),
        );
        bar.inc(rows.len() as u64);
        if f > 0 {
            bar.set_message(format!("{f} failed"));
        }
        Ok(())
    };
    // Batches are handed out in order from a shared counter (dynamic
    // scheduling): a thread takes the next batch whenever it is free, so the
    // threads finish within one batch of each other.
    // An error (a chunk that cannot be written) stops the other threads at
    // their next batch.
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
    })
}

/// Concatenates this shard's chunks into the two tables; returns the rows
/// and the failed rows.
fn concat_chunks(
    plan: &Plan,
    pool: &rayon::ThreadPool,
    chunks: &Path,
    out: &Path,
    mine: &[usize],
) -> Result<(u64, u64)> {
    let paths = |table: &str| -> Vec<PathBuf> {
        mine.iter().map(|&i| chunk_path(chunks, table, i)).collect()
    };
    let extra = &plan.extra_columns;
    let mut failed = 0u64;
    // On the run's pool, so that --threads holds for the merge too.
    let done = pool.install(|| -> Result<u64> {
        let done = concat_parquet(
            &paths("cases"),
            &out.join("cases.parquet"),
            cases_frame(&[], extra, plan.is_depth, plan.census.is_some())?,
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
        concat_parquet(
            &paths("maxima"),
            &out.join("maxima.parquet"),
            maxima_frame(&[])?,
            |_| Ok(()),
        )?;
        if plan.census.is_some() {
            concat_parquet(
                &paths("attractors"),
                &out.join("attractors.parquet"),
                attractors_frame(&[])?,
                |_| Ok(()),
            )?;
        }
        Ok(done)
    })?;
    Ok((done, failed))
}

/// Refuses to shard a plan that runs in one piece (a refined grid).
pub fn check_shardable(plan: &Plan, shard: Shard) -> Result<()> {
    if plan.refine.is_some() && shard.count > 1 {
        bail!(
            "grid.refine: a refined grid runs in one piece (its levels need every case of the grid); run it without --shard"
        );
    }
    Ok(())
}

/// Runs the plan into `opts.out`.
pub fn run(plan: &Plan, resolved_spec: &Value, opts: &RunOptions) -> Result<Outcome> {
    check_shardable(plan, opts.shard)?;
    let out = &opts.out;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let chunks = out.join(".chunks");
    let fingerprint =
        json!({ "spec": resolved_spec, "shard": [opts.shard.index, opts.shard.count] });
    let resuming = match inspect_folder(out, &fingerprint, resolved_spec, opts)? {
        Folder::Complete(o) => return Ok(o),
        Folder::Resuming => true,
        Folder::Fresh => false,
    };
    std::fs::create_dir_all(&chunks)
        .with_context(|| format!("cannot create {}", chunks.display()))?;
    write_json(&chunks.join("plan.json"), &fingerprint)?;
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

    let mut batches = plan.batches.clone();
    let mut mine: Vec<usize> = (0..batches.len())
        .filter(|&i| opts.shard.holds(i))
        .collect();
    let mut planned: u64 = mine.iter().map(|&i| batch_cases(&batches[i])).sum();
    // On --resume a batch is done when both chunks read (a power loss can
    // leave a renamed but empty file; such a batch runs again); a new run
    // has no chunks to look at.
    let done = |i: usize| {
        resuming
            && parquet_readable(&chunk_path(&chunks, "cases", i))
            && parquet_readable(&chunk_path(&chunks, "maxima", i))
            && (plan.census.is_none() || parquet_readable(&chunk_path(&chunks, "attractors", i)))
    };
    let pending: Vec<usize> = mine.iter().copied().filter(|&i| !done(i)).collect();
    let already: u64 = planned
        - pending
            .iter()
            .map(|&i| batch_cases(&batches[i]))
            .sum::<u64>();
    let bar = progress_bar(opts.quiet, planned, already, "cases");
    let pool = worker_pool(opts.threads)?;
    // Batches written by this run (base and refinement levels alike).
    let finished = AtomicUsize::new(0);
    run_pending(plan, &batches, &pool, &chunks, &pending, &bar, &finished)?;
    if let Some(r) = &plan.refine {
        // The levels, each batch's chunks written (and on resume read back)
        // as the grid's; batch numbers go on after the grid's.
        let read = |i: usize| -> Result<BatchFrames> {
            let a = if plan.census.is_some() {
                Some(read_parquet(&chunk_path(&chunks, "attractors", i))?)
            } else {
                None
            };
            Ok((read_parquet(&chunk_path(&chunks, "cases", i))?, a))
        };
        let mut base = std::collections::BTreeMap::new();
        for i in 0..batches.len() {
            let (c, a) = read(i)?;
            base.extend(signatures(&c, a.as_ref())?);
        }
        let added = run_levels(plan, r, base, |level| {
            let first = batches.len();
            batches.extend(level);
            let idx: Vec<usize> = (first..batches.len()).collect();
            let n: u64 = idx.iter().map(|&i| batch_cases(&batches[i])).sum();
            bar.inc_length(n);
            let pending: Vec<usize> = idx.iter().copied().filter(|&i| !done(i)).collect();
            bar.inc(
                n - pending
                    .iter()
                    .map(|&i| batch_cases(&batches[i]))
                    .sum::<u64>(),
            );
            run_pending(plan, &batches, &pool, &chunks, &pending, &bar, &finished)?;
            idx.into_iter().map(read).collect()
        })?;
        planned += added;
        mine = (0..batches.len()).collect();
    }
    bar.finish_and_clear();

    let (done, failed) = concat_chunks(plan, &pool, &chunks, out, &mine)?;
    manifest["status"] = json!("complete");
    manifest["cases"] = json!({ "planned": planned, "done": done, "failed": failed, "total_in_sweep": plan.total_cases.max(planned) });
    manifest["finished_at"] = json!(iso_time(SystemTime::now()));
    manifest["wall_s"] = json!(started.elapsed().map_or(0.0, |d| d.as_secs_f64()));
    manifest["threads"] = json!(pool.current_num_threads());
    write_json(&out.join("manifest.json"), &manifest)?;
    // Renamed first (atomic), then removed: a kill during the removal
    // leaves a `.chunks.done` folder that the next run clears, never a
    // `.chunks` folder without its plan.
    test_pause(&chunks, TestPause::BeforeCleanup);
    let done_dir = out.join(format!(".chunks.done{}", std::process::id()));
    std::fs::rename(&chunks, &done_dir)
        .with_context(|| format!("cannot rename {}", chunks.display()))?;
    std::fs::remove_dir_all(&done_dir).ok();
    Ok(Outcome {
        planned,
        done,
        failed,
    })
}
