//! The continuation spec: a TOML file with a `[continue]` section (run by
//! `drillsweep run`), or the same built from the flags of `drillsweep
//! continue`.
//!
//! ```toml
//! name = "continue-shale-1800m"
//! [params.operating]
//! depth_m = 1800.0
//! [params.formation]
//! s0_m = 0.0
//! [continue]
//! param = "omega_mr_rpm"   # any grid axis name or parameter path
//! from = 20.0
//! to = 200.0
//! [continue.second]        # optional: two-parameter curves
//! name = "f_b_klbf"
//! start = 2.0
//! stop = 20.0
//! count = 10
//! ```

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use drillsweep_model::bifurcation::ContinuationSettings;
use serde::{Deserialize, Serialize};

use super::Job;
use crate::input::axis::{AxisKind, AxisSpec};
use crate::input::params_io::{Overrides, build_params};
use crate::input::spec::check_name;

/// Most values of the second parameter.
pub const MAX_SECOND_VALUES: u64 = 10_000;

/// Which family a run starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum StartFamily {
    /// Steady rotation from the rotating start at `from`, and the cycle
    /// family from each Hopf point found on it. **Default.**
    #[default]
    SteadyRotation,
    /// The cycle a run from rest settles on at `from` (stick-slip, say),
    /// continued towards `to`; steady rotation beside it.
    Cycle,
    /// The lobed model's stick-slip torus (`s0 > 0`): the stick-slip cycle
    /// a run from rest settles on at `from` with the surface flat (`s0 =
    /// 0`), continued in `s0` to the case's value (a branch in `s0_m`),
    /// then towards `to` (past resonances, in pieces); steady rotation
    /// beside it.
    Torus,
    /// The lobed model's torus born at the Neimark-Sacker point of steady
    /// rotation (`s0 > 0`): the cycles born at the flat model's Hopf point
    /// in the range, the first 0.5 % of the range from it continued in
    /// `s0`, then towards `to` (an unstable torus that meets the stable one
    /// at their fold); steady rotation beside it.
    TorusFromNs,
}

impl StartFamily {
    /// The name in a spec (`continue.start`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::SteadyRotation => "steady_rotation",
            Self::Cycle => "cycle",
            Self::Torus => "torus",
            Self::TorusFromNs => "torus_from_ns",
        }
    }
}

/// A continuation spec file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinueSpec {
    /// Name; the default output folder is `results/<name>`.
    pub name: String,
    /// A parameter file, applied first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub params_file: Option<PathBuf>,
    /// Parameter overrides (the operating point included).
    #[serde(default)]
    pub params: toml::Table,
    /// The continuation.
    #[serde(rename = "continue")]
    pub cont: ContinueSection,
}

/// The `[continue]` section.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinueSection {
    /// The continued parameter: a grid axis name (`omega_mr_rpm`,
    /// `f_b_klbf`, `depth_m`, `k_c_n_per_m`, ...) or a parameter path.
    pub param: String,
    /// First value, in the parameter's units.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// The family the run starts from.
    #[serde(default)]
    pub start: StartFamily,
    /// The second parameter of two-parameter curves, with its values.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub second: Option<AxisSpec>,
    /// Continue in depth along this depth sweep's well (its operating point
    /// at each depth, interpolated between them): `param` must be
    /// `depth_m`. Relative to the spec. The spec's `params_file` and
    /// `[params]` apply over the well's own parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub well: Option<PathBuf>,
    /// Most points per branch (default 400).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_points: Option<usize>,
    /// Relative tolerance of the shooting flows (default 1e-10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// First step in scaled arclength (default 0.01).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ds: Option<f64>,
    /// Largest step (default 0.04).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ds_max: Option<f64>,
}

impl ContinueSpec {
    /// Whether a TOML text is a continuation spec (has a `[continue]`
    /// table).
    pub fn is_continuation(text: &str) -> bool {
        toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("continue"))
    }

    /// Reads a spec file; paths in it are relative to it.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read continuation spec {}", path.display()))?;
        let mut spec: Self = toml::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim_end()))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        if let Some(p) = &mut spec.params_file {
            *p = dir.join(&*p);
        }
        if let Some(w) = &mut spec.cont.well {
            *w = dir.join(&*w);
        }
        spec.job(&[])
            .with_context(|| format!("{}", path.display()))?;
        Ok(spec)
    }

    /// The settings of every branch.
    pub fn settings(&self) -> ContinuationSettings {
        let d = ContinuationSettings::default();
        let c = &self.cont;
        ContinuationSettings {
            from: c.from,
            to: c.to,
            max_points: c.max_points.unwrap_or(d.max_points),
            rtol: c.rtol.unwrap_or(d.rtol),
            ds: c.ds.unwrap_or(d.ds),
            ds_max: c.ds_max.unwrap_or(d.ds_max.max(c.ds.unwrap_or(d.ds))),
            ..d
        }
    }

    /// The checked job, with `sets` applied after the spec's parameters.
    pub fn job(&self, sets: &[String]) -> Result<Job> {
        check_name(&self.name)?;
        let params = build_params(self.params_file.as_deref(), &self.params, sets)?;
        let axis = AxisKind::parse(&self.cont.param)
            .map_err(|e| anyhow::anyhow!("continue.param: {e:#}"))?;
        let settings = self.settings();
        settings
            .check()
            .map_err(|e| anyhow::anyhow!("continue: {e}"))?;
        let well = match &self.cont.well {
            Some(w) => {
                if axis != AxisKind::DepthM {
                    bail!(
                        "continue.well: the continued parameter along a well is depth_m, not {}",
                        self.cont.param
                    );
                }
                if self.cont.second.is_some() {
                    bail!("continue.well: no second parameter along a well");
                }
                // The spec's own parameters apply over the well's, as its
                // `--set`s do.
                let over = Overrides {
                    file: self.params_file.clone(),
                    table: self.params.clone(),
                    sets: sets.to_vec(),
                };
                Some(super::well::WellPath::load(w, &over).context("continue.well")?)
            }
            None => None,
        };
        // Both ends must give valid parameters.
        let ax = match &well {
            Some(w) => w.axis(),
            None => axis.param_axis(),
        };
        for (key, v) in [("from", settings.from), ("to", settings.to)] {
            ax.params_at(&params, v)
                .map_err(|e| anyhow::anyhow!("continue.{key} = {v}: {e}"))?;
        }
        let second = match &self.cont.second {
            Some(a) => {
                let kind = AxisKind::parse(&a.name)
                    .map_err(|e| anyhow::anyhow!("continue.second: {e:#}"))?;
                if kind.column() == axis.column() {
                    bail!(
                        "continue.second.name = {:?}: the second parameter must differ from the first",
                        a.name
                    );
                }
                let n = a.count().context("continue.second")?;
                if n > MAX_SECOND_VALUES {
                    bail!(
                        "continue.second: {n} values, more than the {MAX_SECOND_VALUES} accepted"
                    );
                }
                let values = a.values().context("continue.second")?;
                let sax = kind.param_axis();
                for v in &values {
                    sax.params_at(&params, *v)
                        .map_err(|e| anyhow::anyhow!("continue.second value {v}: {e}"))?;
                }
                Some((kind, values))
            }
            None => None,
        };
        if self.cont.start == StartFamily::Cycle && params.formation.s0_m != 0.0 {
            bail!(
                "continue.start = \"cycle\" needs formation.s0_m = 0 (with the lobed surface stick-slip is a torus, not a cycle: start = \"torus\")"
            );
        }
        if matches!(
            self.cont.start,
            StartFamily::Torus | StartFamily::TorusFromNs
        ) && params.formation.s0_m <= 0.0
        {
            bail!(
                "continue.start = \"{}\" needs formation.s0_m > 0 (with a flat surface stick-slip is a cycle: start = \"cycle\")",
                self.cont.start.as_str()
            );
        }
        Ok(Job {
            name: self.name.clone(),
            params,
            axis,
            second,
            settings,
            start: self.cont.start,
            well,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::StartFamily;

    #[test]
    fn a_starts_name_is_the_one_a_spec_reads() {
        for s in [
            StartFamily::SteadyRotation,
            StartFamily::Cycle,
            StartFamily::Torus,
            StartFamily::TorusFromNs,
        ] {
            assert_eq!(serde_json::to_value(s).unwrap(), s.as_str());
        }
    }
}
