//! From a spec to a plan: the cases (computed on demand from an index, never
//! stored), and the batches of work (chunks of a grid, segments of a
//! continuation chain) that are run in parallel, written together, resumed
//! and sharded.

use anyhow::{Context, Result, bail};
use drillsweep_model::bitrock::estimate_k_c;
use drillsweep_model::units::{ft_to_m, kkgf_to_n, klbf_to_n, kn_to_n, rpm_to_rad_s};
use drillsweep_model::{CensusOptions, Criteria, Params, SolverOptions};

use crate::case::{CaseInput, Direction};
use crate::input::axis::{AxisKind, DEFAULT_CHUNK_CASES};
use crate::input::params_io::params_with;
use crate::input::spec::{
    Continuation, DepthSpec, GridSpec, StartSpec, SweepSpec, WindowSpec, depth_steps,
};
use crate::input::well::{Well, WellPoint};
use crate::run::refine::{Node, REFINE_LEVEL, Refine};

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
    /// Points a grid's refinement adds: their ids and lattice nodes.
    Nodes(Vec<(u64, Node)>),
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
    /// The census of every case, if asked for.
    pub census: Option<CensusOptions>,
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
    /// The refinement of a grid's map.
    pub refine: Option<Refine>,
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
            census: spec.census,
            start: StartSpec::Rest,
            batches: Vec::new(),
            total_cases: 0,
            extra_columns: Vec::new(),
            is_depth: false,
            well: None,
            refine: None,
            kind: Kind::Grid { axes: Vec::new() },
        };
        if let Some(g) = &spec.grid {
            plan.plan_grid(g)?;
        } else if let Some(d) = &spec.depth {
            plan.plan_depths(d)?;
        }
        Ok(plan)
    }

    /// A grid: chunks of consecutive case ids.
    fn plan_grid(&mut self, g: &GridSpec) -> Result<()> {
        let mut axes = Vec::new();
        for a in &g.axis {
            let k = AxisKind::parse(&a.name)?;
            if !k.is_base_column() {
                self.extra_columns.push(k.column().to_owned());
            }
            let values = a.values()?;
            // Each value of a typed axis must make valid parameters on its
            // own: refused here, not as a table of error rows.
            if !matches!(k, AxisKind::Param(_)) {
                for &v in &values {
                    let mut p = self.base.clone();
                    apply_axis(&mut p, &k, v);
                    p.validate()
                        .with_context(|| format!("grid axis `{}` value {v}", a.name))?;
                }
            }
            axes.push((k, values));
        }
        let total: u64 = axes.iter().map(|a| a.1.len() as u64).product();
        if g.refine > 0 {
            self.refine = Some(Refine::new(
                g.refine,
                axes.iter().map(|a| a.1.len()).collect(),
                g.chunk_cases,
            ));
            self.extra_columns.push(REFINE_LEVEL.to_owned());
        }
        self.batches = chunks(0, total, g.chunk_cases as u64);
        self.total_cases = total;
        self.start = g.start;
        self.kind = Kind::Grid { axes };
        Ok(())
    }

    /// A depth sweep: the depths and what the well says at each, then the
    /// batches of each direction.
    fn plan_depths(&mut self, d: &DepthSpec) -> Result<()> {
        // The string must reach the deepest and shallowest depth: refused
        // before any case, not as a table of error rows.
        for (field, z) in [("from_m", d.from_m), ("to_m", d.to_m)] {
            let mut p = self.base.clone();
            p.operating.depth_m = z;
            p.validate()
                .with_context(|| format!("depth.{field} = {z} m"))?;
        }
        let well = d.well.load()?;
        let (depths, mut points) = depths_and_points(d, &well)?;
        if well.estimates_k_c() {
            for p in &mut points {
                estimate_point_k_c(&self.base, p);
            }
        }
        let n = depths.len();
        let dirs = match d.continuation {
            Continuation::Forward => vec![Direction::Forward],
            Continuation::Backward => vec![Direction::Backward],
            Continuation::Both => vec![Direction::Forward, Direction::Backward],
            Continuation::Independent => vec![Direction::Independent],
        };
        for (di, dir) in dirs.iter().enumerate() {
            self.batches
                .extend(depth_batches(*dir, (di * n) as u64, n, d));
        }
        self.total_cases = (n * dirs.len()) as u64;
        self.start = d.start;
        self.is_depth = true;
        self.well = Some(well);
        self.kind = Kind::Depth {
            depths,
            points,
            dirs,
        };
        Ok(())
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

    /// Each depth of a depth sweep once: its case in the sweep's first
    /// direction (none for a grid).
    pub fn depth_cases(&self) -> Vec<CaseInput> {
        match &self.kind {
            Kind::Depth { depths, .. } => (0..depths.len() as u64).map(|i| self.case(i)).collect(),
            Kind::Grid { .. } => Vec::new(),
        }
    }

    /// The case of a grid refinement's lattice node, with id `id`.
    pub fn node_case(&self, id: u64, node: &Node) -> CaseInput {
        let (Kind::Grid { axes }, Some(r)) = (&self.kind, &self.refine) else {
            unreachable!("nodes are points of a refined grid")
        };
        let values: Vec<f64> = axes
            .iter()
            .enumerate()
            .map(|(k, (_, vals))| {
                let (i, f) = r.position(k, node[k]);
                if f == 0.0 {
                    vals[i]
                } else {
                    vals[i] + (vals[i + 1] - vals[i]) * f
                }
            })
            .collect();
        self.grid_case(axes, id, &values, f64::from(r.level_of(node)))
    }

    /// The grid case with these axis values.
    fn grid_case(
        &self,
        axes: &[(AxisKind, Vec<f64>)],
        id: u64,
        values: &[f64],
        level: f64,
    ) -> CaseInput {
        // Named parameters first (through their TOML table), typed axes on top.
        let mut problem = None;
        let named: Vec<(&str, f64)> = axes
            .iter()
            .enumerate()
            .filter_map(|(k, (kind, _))| match kind {
                AxisKind::Param(path) => Some((path.as_str(), values[k])),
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
        for (k, (kind, _)) in axes.iter().enumerate() {
            let v = values[k];
            apply_axis(&mut p, kind, v);
            if !kind.is_base_column() {
                extra.push(v);
            }
        }
        if self.refine.is_some() {
            extra.push(level);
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

    /// The case with id `id`.
    pub fn case(&self, id: u64) -> CaseInput {
        match &self.kind {
            Kind::Grid { axes } => {
                let mut rem = id;
                let mut values = vec![0.0; axes.len()];
                for (k, a) in axes.iter().enumerate().rev() {
                    let n = a.1.len() as u64;
                    values[k] = a.1[(rem % n) as usize];
                    rem /= n;
                }
                self.grid_case(axes, id, &values, 0.0)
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
                CaseInput {
                    id,
                    direction: dir,
                    params: depth_params(&self.base, depths[i], pt),
                    extra: Vec::new(),
                    well: Some(pt.clone()),
                    problem: pt.problem.clone(),
                }
            }
        }
    }
}

/// A well's estimated k_c at a point (a well with `k_c_source =
/// "estimate"`), from its operating point and the base parameters.
pub fn estimate_point_k_c(base: &Params, pt: &mut WellPoint) {
    pt.k_c_n_per_m = estimate_k_c(base, pt.f_b_n, pt.omega_rad_s).map(|e| e.k_c_n_per_m);
}

/// The parameters of a depth sweep's case at `depth_m`: the base with
/// what the well says there.
pub fn depth_params(base: &Params, depth_m: f64, pt: &WellPoint) -> Params {
    let mut p = base.clone();
    p.operating.depth_m = depth_m;
    p.operating.f_b_n = pt.f_b_n;
    p.operating.omega_mr_rad_s = pt.omega_rad_s;
    if let Some(k) = pt.k_c_n_per_m {
        p.formation.k_c_n_per_m = k;
    }
    p.formation.lithology = pt.lithology.clone();
    p
}

/// Sets what a typed axis sweeps (named parameters go through the table).
fn apply_axis(p: &mut Params, kind: &AxisKind, v: f64) {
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
}

/// Batches of at most `chunk` consecutive ids from `first` on, `n` in all.
fn chunks(first: u64, n: u64, chunk: u64) -> Vec<Batch> {
    (0..n.div_ceil(chunk))
        .map(|i| Batch::Cases(first + i * chunk, first + ((i + 1) * chunk).min(n)))
        .collect()
}

/// The depths of a depth sweep and what the well says at each: a regular
/// step with the log's median over each step, or every logged depth with
/// exactly its own samples.
fn depths_and_points(d: &DepthSpec, well: &Well) -> Result<(Vec<f64>, Vec<WellPoint>)> {
    if d.at_log_samples {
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
        let pts = z.iter().map(|&x| well.at(x, 0.0)).collect();
        Ok((z, pts))
    } else {
        let z = depth_steps(d.from_m, d.to_m, d.step_m)?;
        let half = d.step_m / 2.0;
        let pts = z.iter().map(|&x| well.at(x, half)).collect();
        Ok((z, pts))
    }
}

/// The batches of one direction of a depth sweep over `n` depths whose
/// case ids start at `first`: chunks of independent cases, or continuation
/// segments of `segment_cases` depths, each after its warm-up.
fn depth_batches(dir: Direction, first: u64, n: usize, d: &DepthSpec) -> Vec<Batch> {
    let seg = if d.segment_cases == 0 {
        n
    } else {
        d.segment_cases
    };
    match dir {
        Direction::Independent => chunks(first, n as u64, DEFAULT_CHUNK_CASES as u64),
        Direction::Forward => (0..n)
            .step_by(seg)
            .map(|s| {
                let e = (s + seg).min(n);
                let w0 = s.saturating_sub(d.overlap_cases);
                Batch::Chain {
                    direction: dir,
                    warmup: (w0..s).collect(),
                    depths: (s..e).collect(),
                }
            })
            .collect(),
        // Segments listed shallow first (case-id order); each runs deep to
        // shallow.
        Direction::Backward => (0..n)
            .step_by(seg)
            .map(|s| {
                let e = (s + seg).min(n);
                let w1 = (e + d.overlap_cases).min(n);
                Batch::Chain {
                    direction: dir,
                    warmup: (e..w1).rev().collect(),
                    depths: (s..e).rev().collect(),
                }
            })
            .collect(),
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
