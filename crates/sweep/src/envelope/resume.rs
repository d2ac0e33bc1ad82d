//! Envelope runs that survive a kill: the (depth, WOB) pairs run in
//! batches of [`PAIRS_PER_BATCH`], each batch's rows written to
//! `DIR/.pairs/batch-NNNNNN.json` (temporary name, then rename) as soon as
//! it finishes. `--resume` checks that the folder's plan is the same job
//! and computes only the batches that are not there; the tables are then
//! assembled from every batch, in pair order, as one uninterrupted run
//! makes them.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use rayon::prelude::*;
use serde_json::{Value, json};

use super::pairs::pair;
use super::{Job, Row, pairs};
use crate::output::manifest::{write_json, write_text};
use crate::run::exec::{TestPause, test_pause, worker_pool};
use crate::run::shard::Shard;

/// A row and the index of its (depth, WOB) pair in the job.
pub type Indexed = (u32, Row);

/// Whether pair `i` belongs to `shard` (whole batches are dealt round-robin).
pub fn in_shard(i: usize, shard: Shard) -> bool {
    shard.holds(i / PAIRS_PER_BATCH)
}

/// Pairs per batch (the grain of resume; a pair takes seconds).
pub const PAIRS_PER_BATCH: usize = 4;

fn chunks(out: &Path) -> PathBuf {
    out.join(".pairs")
}

fn batch_path(dir: &Path, b: usize) -> PathBuf {
    dir.join(format!("batch-{b:06}.json"))
}

fn read_batch(p: &Path) -> Option<Vec<Indexed>> {
    serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()
}

/// Refuses a folder holding a finished envelope unless `force`.
pub fn refuse_finished(out: &Path, force: bool) -> Result<()> {
    if out.join("manifest.json").exists() && !force {
        bail!(
            "{} already holds results: use --force to replace them, or another --out",
            out.display()
        );
    }
    Ok(())
}

/// The rows of every pair of `job` in `shard`, with their pair indices,
/// computed into `out/.pairs/` (or read back from it on `resume`).
pub fn rows(
    job: &Job,
    out: &Path,
    threads: Option<usize>,
    force: bool,
    resume: bool,
    shard: Shard,
    resolved: &Value,
) -> Result<Vec<Indexed>> {
    let dir = chunks(out);
    let fingerprint = json!({
        "envelope": resolved,
        "pairs_per_batch": PAIRS_PER_BATCH,
        "shard": [shard.index, shard.count],
    });
    // An unfinished run is one with batches: a run started with --force
    // over a finished one keeps the old tables and manifest until its own
    // final write, and --resume continues it; one that failed before its
    // first batch (a full disk on its plan) left nothing to resume.
    let has_batches = std::fs::read_dir(&dir).is_ok_and(|r| {
        r.flatten()
            .any(|e| e.file_name().to_string_lossy().starts_with("batch-"))
    });
    if !has_batches {
        refuse_finished(out, force)?;
    }
    if dir.exists() && !has_batches {
        std::fs::remove_dir_all(&dir)
            .with_context(|| format!("cannot remove {}", dir.display()))?;
    }
    if dir.exists() {
        if force {
            std::fs::remove_dir_all(&dir)
                .with_context(|| format!("cannot remove {}", dir.display()))?;
        } else if !resume {
            bail!(
                "{} holds an unfinished envelope: pass --resume to continue it, or --force to start over",
                out.display()
            );
        } else {
            let old: Value = serde_json::from_str(
                &std::fs::read_to_string(dir.join("plan.json")).unwrap_or_default(),
            )
            .unwrap_or(Value::Null);
            if old != fingerprint {
                bail!(
                    "{}: --resume with a different envelope than the interrupted one; use --force to start over",
                    out.display()
                );
            }
        }
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_json(&dir.join("plan.json"), &fingerprint)?;
    let all = pairs(job);
    let batches: Vec<_> = all.chunks(PAIRS_PER_BATCH).collect();
    let mine: Vec<usize> = (0..batches.len()).filter(|&b| shard.holds(b)).collect();
    let pending: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|&b| read_batch(&batch_path(&dir, b)).is_none())
        .collect();
    let pool = worker_pool(threads)?;
    let written = std::sync::atomic::AtomicUsize::new(0);
    pool.install(|| {
        pending.par_iter().try_for_each(|&b| -> Result<()> {
            let rows: Vec<Indexed> = batches[b]
                .iter()
                .enumerate()
                .flat_map(|(k, &(d, w, p))| {
                    let i = (b * PAIRS_PER_BATCH + k) as u32;
                    pair(job, i, d, w, p).into_iter().map(move |r| (i, r))
                })
                .collect();
            write_text(&batch_path(&dir, b), &serde_json::to_string(&rows)?)?;
            let n = written.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1;
            test_pause(&dir, TestPause::AfterBatches(n));
            Ok(())
        })
    })?;
    let mut rows = Vec::new();
    for &b in &mine {
        let p = batch_path(&dir, b);
        rows.extend(read_batch(&p).with_context(|| format!("cannot read {}", p.display()))?);
    }
    Ok(rows)
}

/// Removes the batches once the tables are written.
pub fn finish(out: &Path) -> Result<()> {
    let dir = chunks(out);
    std::fs::remove_dir_all(&dir).with_context(|| format!("cannot remove {}", dir.display()))
}
