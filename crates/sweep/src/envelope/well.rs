//! An envelope along a well: the well cut into [`Stretch`]es of one
//! operating point each (or sampled every so many metres), each with the
//! parameters at its middle.

use std::path::Path;

use anyhow::{Context, Result, bail};
use drillsweep_model::Params;

use crate::continuation::well::WellPath;
use crate::input::params_io::Overrides;

/// Most (depth, WOB) pairs of one run (along a well: its stretches or
/// samples).
pub const MAX_PAIRS: usize = 10_000;

/// Most logged depths of an envelope at every sample (whose pairs are
/// interpolated, not each computed).
pub const MAX_SAMPLES: usize = 1_000_000;

/// The top of the rotary-speed range along a well whose rig turns at up
/// to `fastest` rpm: `to`, or 10 % above `fastest` (up to a multiple of
/// 10 rpm) where that is higher, so that every sample's speed is inside.
pub fn rpm_top(fastest: f64, to: f64) -> f64 {
    if 1.1 * fastest > to {
        10.0 * (1.1 * fastest / 10.0).ceil()
    } else {
        to
    }
}

/// A stretch of a well with one operating point: its envelope is computed
/// at its middle depth and its WOB, and the rig's logged speed is placed in
/// it.
#[derive(Debug, Clone)]
pub struct Stretch {
    /// Top and bottom of the stretch, m.
    pub from_m: f64,
    /// See `from_m`.
    pub to_m: f64,
    /// The parameters at the middle depth (the well's operating point).
    pub params: Params,
}

/// Where along a well the envelope is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Along {
    /// At every logged depth (every depth step where the well has no log).
    Samples,
    /// One per stretch of one operating point, at its middle.
    Stretches,
    /// Every this many metres.
    EveryM(f64),
}

impl Stretch {
    /// The places along a depth sweep's well where its envelope is taken.
    pub fn of_well(path: &Path, over: &Overrides, along: Along) -> Result<Vec<Self>> {
        match along {
            Along::Samples => Self::samples(&WellPath::load_samples(path, over)?),
            Along::Stretches => Self::of_path(&WellPath::load(path, over)?),
            Along::EveryM(step) => Self::every(&WellPath::load(path, over)?, step),
        }
        .with_context(|| format!("{}", path.display()))
    }

    /// Every depth of a well's path, each standing for the metres half way
    /// to its neighbours.
    pub fn samples(w: &WellPath) -> Result<Vec<Self>> {
        let pts = w.points();
        if pts.len() > MAX_SAMPLES {
            bail!(
                "{} logged depths, more than the {MAX_SAMPLES} accepted",
                pts.len()
            );
        }
        Ok(Self::around(pts))
    }

    /// Depths in order, each with its parameters, as stretches each
    /// standing for the metres half way to its neighbours.
    pub fn around(pts: &[(f64, Params)]) -> Vec<Self> {
        pts.iter()
            .enumerate()
            .map(|(i, (z, p))| {
                let before = if i > 0 { pts[i - 1].0 } else { *z };
                let after = pts.get(i + 1).map_or(*z, |q| q.0);
                Self {
                    from_m: 0.5 * (before + z),
                    to_m: 0.5 * (z + after),
                    params: p.clone(),
                }
            })
            .collect()
    }

    /// Samples of a well every `step_m` (each standing for `step_m` of
    /// it, its operating point the well's at the sample's depth): for logs,
    /// whose operating point jumps from one metre to the next.
    pub fn every(w: &WellPath, step_m: f64) -> Result<Vec<Self>> {
        if !(step_m.is_finite() && step_m > 0.0) {
            bail!("--every-m {step_m}: expected a distance > 0");
        }
        let (a, b) = w.range();
        let n = ((b - a) / step_m).floor() as usize + 1;
        if n > MAX_PAIRS {
            bail!("--every-m {step_m}: {n} samples, more than the {MAX_PAIRS} accepted");
        }
        (0..n)
            .map(|k| {
                let d = a + k as f64 * step_m;
                let params = w.at(d).map_err(|e| anyhow::anyhow!("{e}"))?;
                Ok(Self {
                    from_m: (d - 0.5 * step_m).max(a),
                    to_m: (d + 0.5 * step_m).min(b),
                    params,
                })
            })
            .collect()
    }

    /// The stretches of a well's path.
    pub fn of_path(w: &WellPath) -> Result<Vec<Self>> {
        let (a, b) = w.range();
        w.stretches(a, b, crate::continuation::WELL_JUMP)
            .into_iter()
            .map(|(from, to)| {
                let params = w
                    .at(0.5 * (from + to))
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                Ok(Self {
                    from_m: from,
                    to_m: to,
                    params,
                })
            })
            .collect()
    }

    /// The rig's rotary speed here, rpm.
    pub fn rig_rpm(&self) -> f64 {
        drillsweep_model::units::rad_s_to_rpm(self.params.operating.omega_mr_rad_s)
    }
}
