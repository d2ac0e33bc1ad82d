//! From a spec to a plan: the cases (computed on demand from an index, never
//! stored), and the batches of work (chunks of a grid, segments of a
//! continuation chain) that are run in parallel, written together, resumed
//! and sharded.

use anyhow::{Context, Result, bail};
use drillsweep_model::bitrock::estimate_k_c;
use drillsweep_model::units::{ft_to_m, kkgf_to_n, klbf_to_n, kn_to_n, rpm_to_rad_s};
use drillsweep_model::{Criteria, Params, SolverOptions};

use crate::case::{CaseInput, Direction};
use crate::input::axis::{AxisKind, DEFAULT_CHUNK_CASES};
use crate::input::params_io::params_with;
use crate::input::spec::{Continuation, StartSpec, SweepSpec, WindowSpec, depth_steps};
use crate::input::well::{Well, WellPoint};

/// A batch of work: the cases one worker runs in one go and writes
/// together (one pair of chunk files), the grain of resume and shards.
#[derive(Debug, Clone, PartialEq)]
pub enum Batch {
    /// Independent cases `start..end`.
    Cases(u64, u64),
    /// A continuation segment: `warmup` depths (indices) run and discarded,
    /// then `depths` in order, each continuing from the one before.
    Chain {
        /// Direction.
        direction: Direction,
        /// Depth indices of the warm-up.
        warmup: Vec<usize>,
        /// Depth indices of the cases.
        depths: Vec<usize>,
    },
}

enum Kind {
    Grid {
        axes: Vec<(AxisKind, Vec<f64>)>,
    },
    Depth {
        depths: Vec<f64>,
        points: Vec<WellPoint>,
        dirs: Vec<Direction>,
    },
}

/// The plan of a sweep.
pub struct Plan {
    /// Sweep name.
    pub name: String,
    /// Base parameters (defaults, file, spec table, `--set`).
    pub base: Params,
    base_table: toml::Table,
    /// Window.
    pub window: WindowSpec,
    /// Solver.
    pub solver: SolverOptions,
    /// Criteria.
    pub criteria: Criteria,
    /// Start of each case or chain.
    pub start: StartSpec,
    /// Batches of work, in case-id order.
    pub batches: Vec<Batch>,
    /// Total cases.
    pub total_cases: u64,
    /// Names of the extra axis columns.
    pub extra_columns: Vec<String>,
    /// Whether this is a depth sweep.
    pub is_depth: bool,
    /// The well, for depth sweeps.
    pub well: Option<Well>,
    kind: Kind,
}

impl Plan {
    /// Builds the plan of a checked spec with its base parameters.
    pub fn new(spec: &SweepSpec, base: Params) -> Result<Self> {
        let base_table = toml::Table::try_from(&base)?;
        let mut plan = Plan {
            name: spec.name.clone(),
            base,
            base_table,
            window: spec.window,
            solver: spec.solver.clone(),
            criteria: spec.criteria.clone(),
            start: StartSpec::Rest,
            batches: Vec::new(),
            total_cases: 0,
            extra_columns: Vec::new(),
            is_depth: false,
            well: None,
            kind: Kind::Grid { axes: Vec::new() },
        };
        if let Some(g) = &spec.grid {
            let mut axes = Vec::new();
            for a in &g.axis {
                let k = AxisKind::parse(&a.name)?;
                if !k.is_base_column() {
                    plan.extra_columns.push(k.column().to_owned());
                }
                axes.push((k, a.values()?));
            }
            let total: u64 = axes.iter().map(|a| a.1.len() as u64).product();
            let chunk = g.chunk_cases as u64;
            plan.batches = (0..total.div_ceil(chunk))
                .map(|i| Batch::Cases(i * chunk, ((i + 1) * chunk).min(total)))
                .collect();
            plan.total_cases = total;
            plan.start = g.start;
            plan.kind = Kind::Grid { axes };
        } else if let Some(d) = &spec.depth {
            let well = d.well.load()?;
            let (depths, mut points): (Vec<f64>, Vec<WellPoint>) = if d.at_log_samples {
                let log = well
                    .log()
                    .context("depth.at_log_samples needs a [depth.well.log]")?;
                let mut z: Vec<f64> = log
                    .samples
                    .iter()
                    .map(|s| s.depth_m)
                    .filter(|z| (d.from_m..=d.to_m).contains(z))
                    .collect();
                z.dedup();
                if z.is_empty() {
                    bail!(
                        "depth.at_log_samples: no log samples between {} and {} m",
                        d.from_m,
                        d.to_m
                    );
                }
                // Each depth's bin holds exactly its own samples.
                let pts = z.iter().map(|&x| well.at(x, 0.0)).collect();
                (z, pts)
            } else {
                let z = depth_steps(d.from_m, d.to_m, d.step_m)?;
                let half = d.step_m / 2.0;
                let pts = z.iter().map(|&x| well.at(x, half)).collect();
                (z, pts)
            };
            if well.estimates_k_c() {
                for p in &mut points {
                    p.k_c_n_per_m =
                        estimate_k_c(&plan.base, p.f_b_n, p.omega_rad_s).map(|e| e.k_c_n_per_m);
                }
            }
            let n = depths.len();
            let dirs = match d.continuation {
                Continuation::Forward => vec![Direction::Forward],
                Continuation::Backward => vec![Direction::Backward],
                Continuation::Both => vec![Direction::Forward, Direction::Backward],
                Continuation::Independent => vec![Direction::Independent],
            };
            let seg = if d.segment_cases == 0 {
                n
            } else {
                d.segment_cases
            };
            for (di, dir) in dirs.iter().enumerate() {
                let off = (di * n) as u64;
                match dir {
                    Direction::Independent => {
                        let chunk = DEFAULT_CHUNK_CASES as u64;
                        for i in 0..(n as u64).div_ceil(chunk) {
                            plan.batches.push(Batch::Cases(
                                off + i * chunk,
                                off + ((i + 1) * chunk).min(n as u64),
                            ));
                        }
                    }
                    Direction::Forward => {
                        for s in (0..n).step_by(seg) {
                            let e = (s + seg).min(n);
                            let w0 = s.saturating_sub(d.overlap_cases);
                            plan.batches.push(Batch::Chain {
                                direction: *dir,
                                warmup: (w0..s).collect(),
                                depths: (s..e).collect(),
                            });
                        }
                    }
                    Direction::Backward => {
                        // Segments listed shallow first (case-id order); each runs deep to shallow.
                        for s in (0..n).step_by(seg) {
                            let e = (s + seg).min(n);
                            let w1 = (e + d.overlap_cases).min(n);
                            plan.batches.push(Batch::Chain {
                                direction: *dir,
                                warmup: (e..w1).rev().collect(),
                                depths: (s..e).rev().collect(),
                            });
                        }
                    }
                }
            }
            plan.total_cases = (n * dirs.len()) as u64;
            plan.start = d.start;
            plan.is_depth = true;
            plan.well = Some(well);
            plan.kind = Kind::Depth {
                depths,
                points,
                dirs,
            };
        }
        Ok(plan)
    }

    /// Case id of depth index `i` in direction `dir`.
    pub fn depth_case_id(&self, dir: Direction, i: usize) -> u64 {
        match &self.kind {
            Kind::Depth { depths, dirs, .. } => {
                let di = dirs
                    .iter()
                    .position(|d| *d == dir)
                    .expect("direction of the plan");
                (di * depths.len() + i) as u64
            }
            Kind::Grid { .. } => unreachable!("grid plans have no depth ids"),
        }
    }

    /// The case with id `id`.
    pub fn case(&self, id: u64) -> CaseInput {
        match &self.kind {
            Kind::Grid { axes } => {
                let mut rem = id;
                let mut idx = vec![0usize; axes.len()];
                for (k, a) in axes.iter().enumerate().rev() {
                    let n = a.1.len() as u64;
                    idx[k] = (rem % n) as usize;
                    rem /= n;
                }
                // Named parameters first (through their TOML table), typed axes on top.
                let mut problem = None;
                let named: Vec<(&str, f64)> = axes
                    .iter()
                    .enumerate()
                    .filter_map(|(k, (kind, vals))| match kind {
                        AxisKind::Param(path) => Some((path.as_str(), vals[idx[k]])),
                        _ => None,
                    })
                    .collect();
                let mut p = if named.is_empty() {
                    self.base.clone()
                } else {
                    params_with(&self.base_table, &named).unwrap_or_else(|e| {
                        problem = Some(format!("axis value: {e}"));
                        self.base.clone()
                    })
                };
                let mut extra = Vec::new();
                for (k, (kind, vals)) in axes.iter().enumerate() {
                    let v = vals[idx[k]];
                    match kind {
                        AxisKind::OmegaRpm => p.operating.omega_mr_rad_s = rpm_to_rad_s(v),
                        AxisKind::OmegaRadS => p.operating.omega_mr_rad_s = v,
                        AxisKind::FbN => p.operating.f_b_n = v,
                        AxisKind::FbKn => p.operating.f_b_n = kn_to_n(v),
                        AxisKind::FbKlbf => p.operating.f_b_n = klbf_to_n(v),
                        AxisKind::FbKkgf => p.operating.f_b_n = kkgf_to_n(v),
                        AxisKind::KcNPerM => p.formation.k_c_n_per_m = v,
                        AxisKind::DepthM => p.operating.depth_m = v,
                        AxisKind::DepthFt => p.operating.depth_m = ft_to_m(v),
                        AxisKind::Param(_) => {}
                    }
                    if !kind.is_base_column() {
                        extra.push(v);
                    }
                }
                CaseInput {
                    id,
                    direction: Direction::Independent,
                    params: p,
                    extra,
                    well: None,
                    problem,
                }
            }
            Kind::Depth {
                depths,
                points,
                dirs,
            } => {
                let n = depths.len() as u64;
                let dir = dirs[(id / n) as usize];
                let i = (id % n) as usize;
                let pt = &points[i];
                let mut p = self.base.clone();
                p.operating.depth_m = depths[i];
                p.operating.f_b_n = pt.f_b_n;
                p.operating.omega_mr_rad_s = pt.omega_rad_s;
                if let Some(k) = pt.k_c_n_per_m {
                    p.formation.k_c_n_per_m = k;
                }
                p.formation.lithology = pt.lithology.clone();
                CaseInput {
                    id,
                    direction: dir,
                    params: p,
                    extra: Vec::new(),
                    well: Some(pt.clone()),
                    problem: pt.problem.clone(),
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    /// The plan and the model are shared by reference across rayon workers.
    #[test]
    fn shared_types_are_send_and_sync() {
        fn assert_send_sync<T: Send + Sync>() {}
        assert_send_sync::<super::Plan>();
        assert_send_sync::<drillsweep_model::Params>();
        assert_send_sync::<drillsweep_model::DrillString>();
        assert_send_sync::<drillsweep_model::Case>();
    }
}
