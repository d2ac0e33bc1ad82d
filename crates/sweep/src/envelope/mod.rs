//! `drillsweep envelope`: the safe operating envelope at each depth and
//! weight on bit ([`drillsweep_model::envelope`]), each
//! interval checked by an attractor census at its middle, into
//! `envelope.parquet`, `manifest.json` and a picture.
//!
//! The (depth, WOB) pairs run in parallel on the rayon pool; each pair is
//! computed on its own, so the table does not depend on the thread count.
//!
//! - [`spec`]: the [`Job`] and its checks (and the job of a depth sweep's
//!   `[envelope]`).
//! - [`well`]: a well's [`Stretch`]es, the pairs of an envelope along it.
//! - [`pairs`]: one pair's intervals and their census checks, as [`Row`]s;
//!   every pair on the pool.
//! - [`tables`]: the rows as `envelope.parquet` and `operating.parquet`,
//!   with the run's account.
//! - `resume`: the batches of pairs kept as they finish (`--resume`,
//!   shards).

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use drillsweep_model::Params;
use polars::prelude::*;
use serde_json::json;

pub mod follow;
pub mod pairs;
mod resume;
pub mod spec;
pub mod tables;
pub mod tracked;
pub mod well;
mod workers;

pub use self::pairs::{ENVELOPE_NEWTON_TOL, ENVELOPE_RTOL, Method, Row, compute, pairs};
pub use self::spec::{Job, job_beside};
pub use self::tables::{Computed, assemble, frame, operating_frame};
pub use self::well::{Along, MAX_PAIRS, MAX_SAMPLES, Stretch};
pub use crate::output::table::PAIR_INDEX;

/// What a run wrote.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Rows (intervals and failed pairs).
    pub rows: Vec<Row>,
    /// Check points that disagree with their interval's class.
    pub disagreements: usize,
    /// Pairs that failed.
    pub failed: usize,
}

/// Runs the job into `out` (refused when it holds results, unless
/// `force`), each batch of pairs kept as it finishes so that `resume`
/// computes only what a killed run had not (`resume.rs`). A shard (`K/N`,
/// N > 1) computes its batches only, and its tables carry `pair_index`
/// for `drillsweep merge` to put them in order.
pub fn run(
    job: &Job,
    out: &Path,
    threads: Option<usize>,
    force: bool,
    resume: bool,
    shard: crate::run::shard::Shard,
    resolved: &serde_json::Value,
) -> Result<Outcome> {
    let started = std::time::SystemTime::now();
    let t = Instant::now();
    if let Some(a) = &job.tracked {
        // At every sample: one piece, under a minute (nothing to resume).
        if shard.count > 1 {
            anyhow::bail!(
                "--shard with an envelope at every sample: it runs in one piece; shard a --per-stretch or --every-m envelope"
            );
        }
        resume::refuse_finished(out, force)?;
        std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
        let tr = tracked::compute(job, a, threads)?;
        let mut c = assemble(
            job,
            tr.rows,
            threads,
            resolved,
            started,
            t.elapsed().as_secs_f64(),
            Some(&tr.info),
        )?;
        c.write(out, "manifest.json")?;
        return Ok(c.outcome);
    }
    let indexed = resume::rows(job, out, threads, force, resume, shard, resolved)?;
    let index: Vec<u32> = indexed.iter().map(|(i, _)| *i).collect();
    let mut rows: Vec<Row> = indexed.into_iter().map(|(_, r)| r).collect();
    // A shard's operating table holds its own stretches only (their
    // indices along the well are its pair_index there).
    let sharded = shard.count > 1;
    let stretches: Vec<usize> = (0..job.well.as_ref().map_or(0, Vec::len))
        .filter(|&i| !sharded || resume::in_shard(i, shard))
        .collect();
    if sharded {
        // A shard's operating table counts its own stretches from 0.
        let local: std::collections::HashMap<u32, u32> = stretches
            .iter()
            .enumerate()
            .map(|(k, &i)| (i as u32, k as u32))
            .collect();
        for r in &mut rows {
            r.pair = local.get(&r.pair).copied().unwrap_or(r.pair);
        }
    }
    let mine;
    let view = if sharded && job.well.is_some() {
        let mut j = job.clone();
        j.well = job
            .well
            .as_ref()
            .map(|w| stretches.iter().map(|&i| w[i].clone()).collect());
        mine = j;
        &mine
    } else {
        job
    };
    let mut c = assemble(
        view,
        rows,
        threads,
        resolved,
        started,
        t.elapsed().as_secs_f64(),
        None,
    )?;
    if sharded {
        c.envelope
            .with_column(Column::new(PAIR_INDEX.into(), index))?;
        if let Some(o) = &mut c.operating {
            let idx: Vec<u32> = stretches.iter().map(|&i| i as u32).collect();
            o.with_column(Column::new(PAIR_INDEX.into(), idx))?;
        }
        c.account["shard"] = json!({ "index": shard.index, "count": shard.count });
    }
    c.write(out, "manifest.json")?;
    resume::finish(out)?;
    Ok(c.outcome)
}

/// The `[envelope]` of a depth sweep: along its well, into its folder
/// beside its tables (the account in `envelope.json`).
pub fn beside_sweep(
    spec: &crate::input::spec::SweepSpec,
    e: &crate::input::spec::EnvelopeSpec,
    params: &Params,
    out: &Path,
    threads: Option<usize>,
) -> Result<Outcome> {
    let t = Instant::now();
    let job = job_beside(spec, e, params)?;
    let o = write(
        &job,
        out,
        threads,
        &json!({ "envelope": e }),
        "envelope.json",
    )?;
    eprintln!(
        "{}: envelope at {} places along the well, {} intervals, {} check points disagree, in {:.1} s",
        spec.name,
        job.well.as_ref().map_or(0, Vec::len),
        o.rows.len() - o.failed,
        o.disagreements,
        t.elapsed().as_secs_f64()
    );
    Ok(o)
}

/// Computes the job's envelope on `threads` workers.
pub fn compute_all(
    job: &Job,
    threads: Option<usize>,
    resolved: &serde_json::Value,
) -> Result<Computed> {
    let started = std::time::SystemTime::now();
    let t = Instant::now();
    let (rows, info) = match &job.tracked {
        Some(a) => {
            let tr = tracked::compute(job, a, threads)?;
            (tr.rows, Some(tr.info))
        }
        None => (compute(job, threads)?, None),
    };
    assemble(
        job,
        rows,
        threads,
        resolved,
        started,
        t.elapsed().as_secs_f64(),
        info.as_ref(),
    )
}

fn write(
    job: &Job,
    out: &Path,
    threads: Option<usize>,
    resolved: &serde_json::Value,
    account: &str,
) -> Result<Outcome> {
    let mut c = compute_all(job, threads, resolved)?;
    c.write(out, account)?;
    Ok(c.outcome)
}
