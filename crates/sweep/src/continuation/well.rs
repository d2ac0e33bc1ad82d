//! Continuation in depth along a well: the operating point (WOB, rotary
//! speed, rock stiffness, lithology) that a depth sweep's well gives at each
//! of its depths, linearly interpolated in between, so that both families
//! can be followed down the well as the string lengthens and the operating
//! point changes.

use std::path::Path;

use anyhow::{Context, Result, bail};
use drillsweep_model::Params;
use drillsweep_model::bifurcation::ParamAxis;

use crate::input::params_io::Overrides;
use crate::input::spec::SweepSpec;
use crate::run::plan::Plan;

/// The operating points of a well at its depths, in depth order.
#[derive(Debug, Clone)]
pub struct WellPath {
    /// The depth sweep's name.
    pub name: String,
    points: Vec<(f64, Params)>,
}

impl WellPath {
    /// The depths of the depth sweep `path` that can be simulated (a
    /// logged depth without samples is left out), with `over` (a
    /// parameter file, a table, `--set`s) applied over its own parameters.
    pub fn load(path: &Path, over: &Overrides) -> Result<Self> {
        Self::load_as(path, over, false)
    }

    /// Every logged depth of the depth sweep `path`'s log (as
    /// `depth.at_log_samples = true` gives them, whatever its own depth
    /// step), or its depth steps where it has no log.
    pub fn load_samples(path: &Path, over: &Overrides) -> Result<Self> {
        Self::load_as(path, over, true)
    }

    fn load_as(path: &Path, over: &Overrides, samples: bool) -> Result<Self> {
        let mut spec = SweepSpec::load(path)?;
        if spec.depth.is_none() {
            bail!("{}: --well needs a depth sweep spec", path.display());
        }
        if samples {
            spec = Self::at_every_sample(spec);
        }
        let own = Overrides {
            file: spec.params_file.clone(),
            table: spec.params.clone(),
            sets: vec![],
        };
        let params = over
            .over(&own)
            .with_context(|| format!("{}: parameters", path.display()))?;
        Self::from_spec(&spec, params).with_context(|| format!("{}", path.display()))
    }

    /// The spec with a depth at every logged depth of its log, where it has
    /// one (`depth.at_log_samples = true`).
    pub fn at_every_sample(mut spec: SweepSpec) -> SweepSpec {
        if let Some(d) = spec.depth.as_mut() {
            d.at_log_samples |= d.well.log.is_some();
        }
        spec
    }

    /// Its depths and the parameters at each, in depth order.
    pub fn points(&self) -> &[(f64, Params)] {
        &self.points
    }

    /// The same from a loaded depth sweep spec and its parameters.
    pub fn from_spec(spec: &SweepSpec, params: Params) -> Result<Self> {
        let plan = Plan::new(spec, params)?;
        let mut points: Vec<(f64, Params)> = plan
            .depth_cases()
            .into_iter()
            .filter(|c| c.problem.is_none() && c.well.as_ref().is_none_or(|w| w.problem.is_none()))
            .map(|c| (c.params.operating.depth_m, c.params))
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        if points.len() < 2 {
            bail!("fewer than two depths to continue along");
        }
        Ok(Self {
            name: spec.name.clone(),
            points,
        })
    }

    /// The shallowest and deepest depth, m.
    pub fn range(&self) -> (f64, f64) {
        (self.points[0].0, self.points[self.points.len() - 1].0)
    }

    /// The parameters at depth `d`: the well's operating point
    /// interpolated between its two depths about `d`.
    pub fn at(&self, d: f64) -> Result<Params, String> {
        let (lo, hi) = self.range();
        // A metre beyond either end (the continuation's derivative in depth
        // looks a step past the last point) keeps the end's operating point.
        if !(d >= lo - 1.0 && d <= hi + 1.0) {
            return Err(format!("depth {d} m is outside the well's {lo} to {hi} m"));
        }
        let i = self
            .points
            .partition_point(|(z, _)| *z <= d)
            .clamp(1, self.points.len() - 1);
        let ((z0, p0), (z1, p1)) = (&self.points[i - 1], &self.points[i]);
        let f = if z1 > z0 { (d - z0) / (z1 - z0) } else { 0.0 };
        let lerp = |a: f64, b: f64| a + f * (b - a);
        let mut p = if f < 0.5 { p0.clone() } else { p1.clone() };
        p.operating.depth_m = d;
        p.operating.f_b_n = lerp(p0.operating.f_b_n, p1.operating.f_b_n);
        p.operating.omega_mr_rad_s = lerp(p0.operating.omega_mr_rad_s, p1.operating.omega_mr_rad_s);
        p.formation.k_c_n_per_m = lerp(p0.formation.k_c_n_per_m, p1.formation.k_c_n_per_m);
        Ok(p)
    }

    /// The stretches of `[from, to]` (m) over which the operating point
    /// changes smoothly: split where WOB, rotary speed or rock stiffness
    /// jump by more than `jump` (relative) from one depth to the next, or
    /// the lithology changes (an interval boundary): a branch is followed
    /// within a stretch, not across a jump.
    pub fn stretches(&self, from: f64, to: f64, jump: f64) -> Vec<(f64, f64)> {
        let (a, b) = (from.min(to), from.max(to));
        let rel = |x: f64, y: f64| (x - y).abs() / x.abs().max(y.abs()).max(1e-300);
        let pts: Vec<&(f64, Params)> = self
            .points
            .iter()
            .filter(|(z, _)| *z >= a && *z <= b)
            .collect();
        let mut out = Vec::new();
        let mut start = a;
        for w in pts.windows(2) {
            let ((z0, p0), (z1, p1)) = (w[0], w[1]);
            let (o0, o1) = (&p0.operating, &p1.operating);
            let cut = rel(o0.f_b_n, o1.f_b_n) > jump
                || rel(o0.omega_mr_rad_s, o1.omega_mr_rad_s) > jump
                || rel(p0.formation.k_c_n_per_m, p1.formation.k_c_n_per_m) > jump
                || p0.formation.lithology != p1.formation.lithology;
            if cut {
                if *z0 > start {
                    out.push((start, *z0));
                }
                start = *z1;
            }
        }
        if b > start {
            out.push((start, b));
        }
        out
    }

    /// Depth as the continued parameter, the operating point following the
    /// well.
    pub fn axis(&self) -> ParamAxis {
        let me = self.clone();
        ParamAxis::new("depth_m", move |p, d| {
            *p = me.at(d)?;
            Ok(())
        })
    }

    /// The same within one stretch `[a, b]` (m): the operating point of its
    /// own depths only, that of its ends beyond them (a step past an end
    /// does not interpolate into the next stretch's jump).
    pub fn axis_within(&self, a: f64, b: f64) -> ParamAxis {
        let points: Vec<(f64, Params)> = self
            .points
            .iter()
            .filter(|(z, _)| *z >= a && *z <= b)
            .cloned()
            .collect();
        if points.len() < 2 {
            return self.axis();
        }
        let me = Self {
            name: self.name.clone(),
            points,
        };
        ParamAxis::new("depth_m", move |p, d| {
            let (lo, hi) = me.range();
            *p = me.at(d.clamp(lo, hi))?;
            p.operating.depth_m = d;
            Ok(())
        })
    }
}
