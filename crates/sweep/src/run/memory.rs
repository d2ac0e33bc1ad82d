//! A run held in memory, for embedding (the Python package): the plan's
//! batches on a pool of its own, each batch's rows turned into frames as
//! it finishes (as the result folder's chunks are), and the frames joined
//! in batch order, so that the tables equal those `run` writes. No chunks
//! and no resume: such a run finishes or is interrupted, and an
//! interrupted one returns [`Interrupted`] once every worker has stopped.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::{Context, Result};
use polars::prelude::DataFrame;
use rayon::prelude::*;

use crate::output::table::{attractors_frame, cases_frame, maxima_frame, maxima_rows};
use crate::run::exec::{Progress, batch_cases, check_threads, run_batch_until};
use crate::run::levels::run_levels;
use crate::run::plan::{Batch, Plan};
use crate::run::refine::signatures;

/// The name of the workers' threads (`NAME-0`, `NAME-1`, ...), as the
/// operating system lists them.
pub const WORKER_NAME: &str = "drillsweep";

/// The run was stopped through [`Progress::cancel`].
#[derive(Debug, thiserror::Error)]
#[error("interrupted")]
pub struct Interrupted;

/// The tables of a finished run.
#[derive(Debug, Clone)]
pub struct Tables {
    /// One row per case (`cases.parquet`).
    pub cases: DataFrame,
    /// The x_max points (`maxima.parquet`).
    pub maxima: DataFrame,
    /// The census's attractors (`attractors.parquet`), with a census.
    pub attractors: Option<DataFrame>,
    /// Cases whose row has status `error`.
    pub failed: u64,
    /// Worker threads used.
    pub threads: usize,
}

struct Frames {
    cases: DataFrame,
    maxima: DataFrame,
    attractors: Option<DataFrame>,
    failed: u64,
}

fn join(parts: impl Iterator<Item = DataFrame>, empty: DataFrame) -> Result<DataFrame> {
    let mut all = empty;
    for p in parts {
        all.vstack_mut_owned(p)?;
    }
    all.rechunk_mut();
    Ok(all)
}

/// Runs `batches` on `pool`, returning each batch's frames in batch order
/// (None: cancelled).
fn run_batches(
    plan: &Plan,
    batches: &[Batch],
    pool: &rayon::ThreadPool,
    progress: &Progress,
) -> Result<Option<Vec<Frames>>> {
    let census = plan.census.is_some();
    let extra = &plan.extra_columns;
    let done: Mutex<Vec<(usize, Frames)>> = Mutex::new(Vec::new());
    let next = AtomicUsize::new(0);
    let work = |u: usize| -> Result<bool> {
        let Some(rows) = run_batch_until(plan, &batches[u], progress) else {
            return Ok(false);
        };
        let f = Frames {
            failed: rows.iter().filter(|r| r.result.is_err()).count() as u64,
            maxima: maxima_frame(&maxima_rows(&rows))?,
            attractors: if census {
                Some(attractors_frame(&rows)?)
            } else {
                None
            },
            cases: cases_frame(&rows, extra, plan.is_depth, census)?,
        };
        done.lock().expect("no worker panics").push((u, f));
        Ok(true)
    };
    // Dynamic scheduling, as the folder run's.
    pool.install(|| {
        (0..pool.current_num_threads())
            .into_par_iter()
            .try_for_each(|_| -> Result<()> {
                loop {
                    let u = next.fetch_add(1, Ordering::Relaxed);
                    if u >= batches.len()
                        || !work(u).inspect_err(|_| {
                            progress.cancel.store(true, Ordering::Relaxed);
                        })?
                    {
                        break;
                    }
                }
                Ok(())
            })
    })?;
    if progress.cancel.load(Ordering::Relaxed) {
        return Ok(None);
    }
    let mut parts = done.into_inner().expect("no worker panics");
    parts.sort_by_key(|(u, _)| *u);
    Ok(Some(parts.into_iter().map(|(_, f)| f).collect()))
}

/// Runs every batch of `plan` (and a grid's refinement levels) on
/// `threads` workers (None or 0: all cores). The workers are joined before
/// it returns, interrupted or not.
pub fn run_tables(plan: &Plan, threads: Option<usize>, progress: &Progress) -> Result<Tables> {
    let census = plan.census.is_some();
    let extra = &plan.extra_columns;
    progress
        .cases_planned
        .store(plan.total_cases, Ordering::Relaxed);
    let (parts, threads) = rayon::ThreadPoolBuilder::new()
        .num_threads(check_threads(threads)?)
        .thread_name(|i| format!("{WORKER_NAME}-{i}"))
        .build_scoped(
            |t| t.run(),
            |pool| -> Result<(Option<Vec<Frames>>, usize)> {
                let Some(mut parts) = run_batches(plan, &plan.batches, pool, progress)? else {
                    return Ok((None, 0));
                };
                if let Some(r) = &plan.refine {
                    let mut base = std::collections::BTreeMap::new();
                    for f in &parts {
                        base.extend(signatures(&f.cases, f.attractors.as_ref())?);
                    }
                    let res = run_levels(plan, r, base, |level| {
                        let n: u64 = level.iter().map(batch_cases).sum();
                        progress.cases_planned.fetch_add(n, Ordering::Relaxed);
                        let Some(fs) = run_batches(plan, &level, pool, progress)? else {
                            return Err(Interrupted.into());
                        };
                        let frames = fs
                            .iter()
                            .map(|f| (f.cases.clone(), f.attractors.clone()))
                            .collect();
                        parts.extend(fs);
                        Ok(frames)
                    });
                    match res {
                        Ok(_) => {}
                        Err(e) if e.downcast_ref::<Interrupted>().is_some() => {
                            return Ok((None, 0));
                        }
                        Err(e) => return Err(e),
                    }
                }
                Ok((Some(parts), pool.current_num_threads()))
            },
        )
        .context("cannot start the worker threads")??;
    let Some(parts) = parts else {
        return Err(Interrupted.into());
    };
    let failed = parts.iter().map(|f| f.failed).sum();
    let mut cases = Vec::with_capacity(parts.len());
    let mut maxima = Vec::with_capacity(parts.len());
    let mut attractors = Vec::with_capacity(parts.len());
    for f in parts {
        cases.push(f.cases);
        maxima.push(f.maxima);
        attractors.extend(f.attractors);
    }
    Ok(Tables {
        cases: join(
            cases.into_iter(),
            cases_frame(&[], extra, plan.is_depth, census)?,
        )?,
        maxima: join(maxima.into_iter(), maxima_frame(&[])?)?,
        attractors: if census {
            Some(join(attractors.into_iter(), attractors_frame(&[])?)?)
        } else {
            None
        },
        failed,
        threads,
    })
}
