//! What an envelope run is: its [`Job`] (a grid of depths and WOBs, or a
//! well's stretches), checked before anything runs, with messages that
//! name the flag or the `[envelope]` key.

use anyhow::{Context, Result, bail};
use drillsweep_model::Params;
use drillsweep_model::units::{klbf_to_n, rpm_to_rad_s};

use drillsweep_model::envelope::StickSlipEdge;
use drillsweep_model::envelope::atlas::AtlasSettings;

use super::well::{MAX_PAIRS, Stretch};

/// A resolved envelope job.
#[derive(Debug, Clone)]
pub struct Job {
    /// Name (output folder under `results/`).
    pub name: String,
    /// Base parameters (rock, string, laws).
    pub params: Params,
    /// Depths, m.
    pub depths_m: Vec<f64>,
    /// Weights on bit, klbf.
    pub wobs_klbf: Vec<f64>,
    /// The rotary-speed range searched, rpm.
    pub rpm_from: f64,
    /// Its top, rpm.
    pub rpm_to: f64,
    /// Random starts of each check point's census (0: no checks).
    pub check_starts: u32,
    /// Along a well instead of `depths_m` x `wobs_klbf`: one pair per
    /// sample or stretch of its operating point (see [`Stretch`]).
    pub well: Option<Vec<Stretch>>,
    /// Along a well: its pairs interpolated between the families' edges on
    /// lattices of nodes with these spacings
    /// ([`drillsweep_model::envelope::atlas`]) instead of each computed in
    /// full.
    pub tracked: Option<AtlasSettings>,
    /// With `tracked`: how many samples, picked at random (seed 1), to
    /// compute in full as well and compare (`verify.parquet`).
    pub verify_samples: u32,
    /// Where the stick-slip edge of each pair computed in full comes from.
    /// With `tracked` and [`StickSlipEdge::Torus`] or
    /// [`StickSlipEdge::Runs`]: the samples whose rig speed lies where the
    /// lobed edge could change its class take it, the others interpolate
    /// the flat edge (`tracked.rs`).
    pub stick_slip_edge: StickSlipEdge,
}

impl Job {
    /// Checks the job; messages name the flag.
    pub fn check(&self) -> Result<()> {
        self.check_settings()?;
        self.check_places()
    }

    /// Checks all but its places (those of a followed log are not known
    /// yet); messages name the flag.
    pub fn check_settings(&self) -> Result<()> {
        crate::input::spec::check_name(&self.name)?;
        if !(self.rpm_from.is_finite()
            && self.rpm_to.is_finite()
            && self.rpm_from > 0.0
            && self.rpm_to > self.rpm_from)
        {
            bail!(
                "--rpm {}:{}: expected A:B with 0 < A < B",
                self.rpm_from,
                self.rpm_to
            );
        }
        if self.check_starts > crate::input::spec::MAX_CENSUS_STARTS {
            bail!(
                "--check-starts {}: expected 0 to {}",
                self.check_starts,
                crate::input::spec::MAX_CENSUS_STARTS
            );
        }
        if let Some(a) = &self.tracked {
            a.check()
                .map_err(|e| anyhow::anyhow!("the envelope's lattice: {e}"))?;
        }
        Ok(())
    }

    /// Checks the places the envelope is taken at.
    fn check_places(&self) -> Result<()> {
        if let Some(w) = &self.well {
            if w.is_empty() {
                bail!("--well: no stretch of the well to take an envelope of");
            }
            if self.tracked.is_none() && w.len() > MAX_PAIRS {
                bail!(
                    "--well: {} places, more than the {MAX_PAIRS} computed in full accepted",
                    w.len()
                );
            }
            return Ok(());
        }
        if self.depths_m.is_empty() {
            bail!("--depth-m: no depths");
        }
        if self.wobs_klbf.is_empty() {
            bail!("--wob-klbf: no weights on bit");
        }
        let n = self.depths_m.len() * self.wobs_klbf.len();
        if n > MAX_PAIRS {
            bail!("{n} (depth, WOB) pairs, more than the {MAX_PAIRS} accepted");
        }
        for &d in &self.depths_m {
            for &w in &self.wobs_klbf {
                self.pair_params(d, w)
                    .with_context(|| format!("depth {d} m, WOB {w} klbf"))?;
            }
        }
        Ok(())
    }

    pub(super) fn pair_params(&self, depth_m: f64, wob_klbf: f64) -> Result<Params> {
        let mut p = self.params.clone();
        p.operating.depth_m = depth_m;
        p.operating.f_b_n = klbf_to_n(wob_klbf);
        p.operating.omega_mr_rad_s = rpm_to_rad_s(self.rpm_from);
        p.validate()?;
        Ok(p)
    }
}

/// The job of a depth sweep's `[envelope]`: the envelope along its well.
pub fn job_beside(
    spec: &crate::input::spec::SweepSpec,
    e: &crate::input::spec::EnvelopeSpec,
    params: &Params,
) -> Result<Job> {
    // Every logged depth of its log (or its depth steps without one).
    use crate::continuation::well::WellPath;
    let samples = WellPath::from_spec(&WellPath::at_every_sample(spec.clone()), params.clone())
        .context("[envelope]")?;
    let job = Job {
        name: spec.name.clone(),
        params: params.clone(),
        depths_m: vec![],
        wobs_klbf: vec![],
        rpm_from: e.rpm[0],
        rpm_to: e.rpm[1],
        check_starts: e.check_starts,
        well: Some(Stretch::samples(&samples)?),
        tracked: Some(AtlasSettings::default()),
        verify_samples: e.verify_samples,
        stick_slip_edge: e.stick_slip_edge,
    };
    job.check().context("[envelope]")?;
    Ok(job)
}
