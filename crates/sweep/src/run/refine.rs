//! Refinement of a grid's map (`[grid] refine = N`, `grid --refine N`).
//!
//! The grid's first two axes with several values are refined (one, if only
//! one has several); the other axes are held at each of their values, so
//! each two-dimensional slice is refined on its own. Points live on a
//! lattice whose step is 1/2^N of the base step: a base cell has size 2^N.
//! At each level every cell whose corners disagree (in regime, in the
//! census's set of attractor regimes, or in `rotation_stable`) is split in
//! four, and the lattice points it adds that are not yet known become new
//! cases. Which cells split depends only on the rows of the cases (each
//! deterministic), and new cases take ids after the grid's in lattice
//! order, level by level: the same rows on any number of threads.

use std::collections::{BTreeMap, BTreeSet};

use anyhow::Result;
use polars::prelude::DataFrame;

pub use crate::output::table::REFINE_LEVEL;
use crate::output::table::strings;

/// A lattice point: on a refined axis its position in units of 1/2^N of
/// the base step, on another axis the index of its value.
pub type Node = Vec<u64>;

/// A cell: its lower corner and its size (lattice units) on refined axes.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Cell {
    lower: Node,
    size: u64,
}

/// The refinement of a grid.
#[derive(Debug, Clone)]
pub struct Refine {
    /// Levels (N).
    pub levels: u32,
    /// The refined axes (positions among the grid's axes).
    pub axes: Vec<usize>,
    /// Values on each axis.
    pub counts: Vec<usize>,
    /// Cases per batch of new points.
    pub chunk: usize,
}

impl Refine {
    /// The refinement of a grid with `counts` values per axis.
    pub fn new(levels: u32, counts: Vec<usize>, chunk: usize) -> Self {
        let axes = (0..counts.len())
            .filter(|&k| counts[k] >= 2)
            .take(2)
            .collect();
        Refine {
            levels,
            axes,
            counts,
            chunk: chunk.max(1),
        }
    }

    fn scale(&self) -> u64 {
        1 << self.levels
    }

    fn refined(&self, k: usize) -> bool {
        self.axes.contains(&k)
    }

    /// The node of base case `id` (the last axis varies fastest).
    pub fn base_node(&self, id: u64) -> Node {
        let mut rem = id;
        let mut node = vec![0; self.counts.len()];
        for k in (0..self.counts.len()).rev() {
            let n = self.counts[k] as u64;
            let i = rem % n;
            rem /= n;
            node[k] = if self.refined(k) { i * self.scale() } else { i };
        }
        node
    }

    /// Where coordinate `c` of axis `k` lies: the index of the value below
    /// and the fraction of the step to the next one.
    pub fn position(&self, k: usize, c: u64) -> (usize, f64) {
        if !self.refined(k) {
            return (c as usize, 0.0);
        }
        let s = self.scale();
        ((c / s) as usize, (c % s) as f64 / s as f64)
    }

    /// The level at which a node first appears (0: a grid point).
    pub fn level_of(&self, node: &Node) -> u32 {
        let finest = self
            .axes
            .iter()
            .map(|&k| node[k].trailing_zeros().min(self.levels))
            .min()
            .unwrap_or(self.levels);
        self.levels - finest
    }

    /// The base grid's cells.
    pub fn base_cells(&self) -> Vec<Cell> {
        let total: u64 = self.counts.iter().map(|&n| n as u64).product();
        (0..total)
            .map(|id| self.base_node(id))
            .filter(|n| {
                self.axes
                    .iter()
                    .all(|&k| n[k] / self.scale() + 1 < self.counts[k] as u64)
            })
            .map(|lower| Cell {
                lower,
                size: self.scale(),
            })
            .collect()
    }

    /// The lattice points of a cell at spacing `step` (its corners when
    /// `step` is its size).
    fn points(&self, cell: &Cell, step: u64) -> Vec<Node> {
        let per = cell.size / step + 1;
        let mut out = vec![cell.lower.clone()];
        for &k in &self.axes {
            out = out
                .into_iter()
                .flat_map(|n| {
                    (0..per).map(move |j| {
                        let mut m = n.clone();
                        m[k] += j * step;
                        m
                    })
                })
                .collect();
        }
        out
    }

    /// One level: the cells of `cells` whose corners disagree in `sig` are
    /// split; returns their children and the lattice points they add that
    /// `sig` does not hold yet (sorted).
    pub fn next(&self, cells: &[Cell], sig: &BTreeMap<Node, String>) -> (Vec<Cell>, Vec<Node>) {
        let mut children = Vec::new();
        let mut new = BTreeSet::new();
        for c in cells {
            if c.size < 2 {
                continue;
            }
            let corners = self.points(c, c.size);
            let first = sig.get(&corners[0]);
            if corners.iter().all(|n| sig.get(n) == first) && first.is_some() {
                continue;
            }
            let half = c.size / 2;
            for p in self.points(c, half) {
                if !sig.contains_key(&p) {
                    new.insert(p);
                }
            }
            let mut kids = vec![c.lower.clone()];
            for &k in &self.axes {
                kids = kids
                    .into_iter()
                    .flat_map(|n| {
                        [0, half].into_iter().map(move |o| {
                            let mut m = n.clone();
                            m[k] += o;
                            m
                        })
                    })
                    .collect();
            }
            children.extend(kids.into_iter().map(|lower| Cell { lower, size: half }));
        }
        (children, new.into_iter().collect())
    }
}

/// What must agree at a cell's corners: the regime, `rotation_stable` and
/// the set of the census's attractor regimes, for each case id of the
/// tables (a failed case is its own class).
pub fn signatures(
    cases: &DataFrame,
    attractors: Option<&DataFrame>,
) -> Result<BTreeMap<u64, String>> {
    let ids: Vec<Option<u64>> = cases.column("case_id")?.u64()?.iter().collect();
    let status = strings(cases, "status")?;
    let regime = strings(cases, "regime")?;
    let stable: Vec<Option<bool>> = cases.column("rotation_stable")?.bool()?.iter().collect();
    let mut sets: BTreeMap<u64, BTreeSet<String>> = BTreeMap::new();
    if let Some(a) = attractors {
        let aid: Vec<Option<u64>> = a.column("case_id")?.u64()?.iter().collect();
        for (id, r) in aid.into_iter().zip(strings(a, "regime")?) {
            if let (Some(id), Some(r)) = (id, r) {
                sets.entry(id).or_default().insert(r);
            }
        }
    }
    let mut out = BTreeMap::new();
    for (k, id) in ids.into_iter().enumerate() {
        let Some(id) = id else { continue };
        let s = if status[k].as_deref() == Some("ok") {
            let set: Vec<String> = sets.remove(&id).unwrap_or_default().into_iter().collect();
            format!(
                "{}|{:?}|{}",
                regime[k].as_deref().unwrap_or("-"),
                stable[k],
                set.join(",")
            )
        } else {
            "error".to_owned()
        };
        out.insert(id, s);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 x 2 grid refined twice where one corner differs: only the cells
    /// touching it split, new points are the cells' lattice points, and a
    /// second level splits only the children that still disagree.
    #[test]
    fn disagreeing_cells_split_and_only_they() {
        let r = Refine::new(2, vec![3, 2], 64);
        assert_eq!(r.axes, vec![0, 1]);
        assert_eq!(r.base_node(5), vec![8, 4]);
        let cells = r.base_cells();
        assert_eq!(cells.len(), 2);
        let mut sig = BTreeMap::new();
        for id in 0..6 {
            let label = if id == 5 { "b" } else { "a" };
            sig.insert(r.base_node(id), label.to_owned());
        }
        let (kids, new) = r.next(&cells, &sig);
        // Only the cell (4..8, 0..4) has the odd corner (8, 4).
        assert_eq!(kids.len(), 4);
        assert_eq!(new.len(), 5);
        assert!(new.iter().all(|n| r.level_of(n) == 1));
        assert!(new.contains(&vec![6, 2]));
        // The new points take the majority class except next to (8, 4).
        for n in &new {
            let label = if n == &vec![8, 2] || n == &vec![6, 4] {
                "b"
            } else {
                "a"
            };
            sig.insert(n.clone(), label.to_owned());
        }
        let (kids2, new2) = r.next(&kids, &sig);
        // The child (6..8, 2..4) has corners a, b, b, b; the children
        // (4..6, 2..4) and (6..8, 0..2) have one b corner each.
        assert_eq!(kids2.len(), 12);
        assert!(new2.iter().all(|n| r.level_of(n) == 2));
        assert_eq!(r.position(0, 7), (1, 0.75));
    }

    /// One axis with several values: intervals are halved.
    #[test]
    fn one_axis_refines_intervals() {
        let r = Refine::new(1, vec![1, 3], 64);
        assert_eq!(r.axes, vec![1]);
        let cells = r.base_cells();
        assert_eq!(cells.len(), 2);
        let mut sig = BTreeMap::new();
        for (id, l) in [(0, "a"), (1, "a"), (2, "b")] {
            sig.insert(r.base_node(id), l.to_owned());
        }
        let (kids, new) = r.next(&cells, &sig);
        assert_eq!(kids.len(), 2);
        assert_eq!(new, vec![vec![0, 3]]);
    }
}
