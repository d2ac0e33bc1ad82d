//! The levels of a grid's refinement, run after the grid by either runner
//! (the result folder's, `exec.rs`, or the in-memory one, `memory.rs`).

use std::collections::BTreeMap;

use anyhow::Result;
use polars::prelude::DataFrame;

use crate::run::plan::{Batch, Plan};
use crate::run::refine::{Node, Refine, signatures};

/// The cases and attractors frames of one batch.
pub type BatchFrames = (DataFrame, Option<DataFrame>);

/// Runs the levels after the grid. `base` holds the grid's signatures by
/// case id; `run_level` runs one level's batches and returns each batch's
/// frames (computed, or read back on resume). Returns the number of cases
/// the levels added.
pub fn run_levels(
    plan: &Plan,
    r: &Refine,
    base: BTreeMap<u64, String>,
    mut run_level: impl FnMut(Vec<Batch>) -> Result<Vec<BatchFrames>>,
) -> Result<u64> {
    let mut sig: BTreeMap<Node, String> = base
        .into_iter()
        .map(|(id, s)| (r.base_node(id), s))
        .collect();
    let mut cells = r.base_cells();
    let mut next_id = plan.total_cases;
    for _ in 1..=r.levels {
        let (kids, new) = r.next(&cells, &sig);
        if new.is_empty() {
            break;
        }
        let ids: Vec<(u64, Node)> = new
            .into_iter()
            .enumerate()
            .map(|(j, n)| (next_id + j as u64, n))
            .collect();
        next_id += ids.len() as u64;
        let batches = ids
            .chunks(r.chunk)
            .map(|c| Batch::Nodes(c.to_vec()))
            .collect();
        let node_of: BTreeMap<u64, Node> = ids.into_iter().collect();
        for (cases, attractors) in run_level(batches)? {
            for (id, s) in signatures(&cases, attractors.as_ref())? {
                if let Some(n) = node_of.get(&id) {
                    sig.insert(n.clone(), s);
                }
            }
        }
        cells = kids;
    }
    Ok(next_id - plan.total_cases)
}
