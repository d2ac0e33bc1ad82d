//! Sweep specifications: TOML files under `sweeps/`.
//!
//! Unknown keys are rejected; a parse error names the file, the line and
//! the field. Paths inside a spec (well logs, parameter files) are relative
//! to the spec file.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use drillsweep_model::{Criteria, SolverOptions, Window};
use serde::{Deserialize, Serialize};

use crate::well::WellSpec;

/// A whole sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Name of the sweep; the default output folder is `results/<name>`.
    pub name: String,
    /// A parameter file (TOML, as for `simulate --params`), applied first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub params_file: Option<PathBuf>,
    /// Parameter overrides, as a nested table with the structure of the
    /// parameter file (`[params.bit_rock] mu_e = 0.8`), applied after
    /// `params_file`.
    #[serde(default)]
    pub params: toml::Table,
    /// Simulated window of each case.
    #[serde(default)]
    pub window: WindowSpec,
    /// Solver options.
    #[serde(default)]
    pub solver: SolverOptions,
    /// Classification thresholds.
    #[serde(default)]
    pub criteria: Criteria,
    /// A depth sweep (bifurcation diagram).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth: Option<DepthSpec>,
    /// A grid over operating and model parameters (regime map).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<GridSpec>,
}

/// The simulated window, with an optional shorter one for cases continued
/// from the previous depth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindowSpec {
    /// Total simulated time of a case, s.
    pub duration_s: f64,
    /// Transient discarded before the steady-state window, s.
    pub transient_s: f64,
    /// Duration of a case continued from the previous depth, s (default:
    /// `duration_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continued_duration_s: Option<f64>,
    /// Transient of a continued case, s (default: `transient_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continued_transient_s: Option<f64>,
}

impl Default for WindowSpec {
    fn default() -> Self {
        let w = Window::default();
        Self {
            duration_s: w.duration_s,
            transient_s: w.transient_s,
            continued_duration_s: None,
            continued_transient_s: None,
        }
    }
}

impl WindowSpec {
    /// The window of a case started from the sweep's initial state.
    pub fn first(&self) -> Window {
        Window {
            duration_s: self.duration_s,
            transient_s: self.transient_s,
        }
    }

    /// The window of a case continued from the previous depth.
    pub fn continued(&self) -> Window {
        Window {
            duration_s: self.continued_duration_s.unwrap_or(self.duration_s),
            transient_s: self.continued_transient_s.unwrap_or(self.transient_s),
        }
    }
}

/// Initial state of the cases (or of each continuation chain).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum StartSpec {
    /// The table starts turning a still bit.
    #[default]
    Rest,
    /// The bit turns at omega_mr, wound up to the static torque.
    Rotating,
}

impl StartSpec {
    /// The model's initial state.
    pub fn initial(self) -> drillsweep_model::InitialState {
        match self {
            Self::Rest => drillsweep_model::InitialState::Rest,
            Self::Rotating => drillsweep_model::InitialState::Rotating,
        }
    }
}

/// How a depth sweep carries the state from one depth to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Continuation {
    /// Shallow to deep, each depth starting from the previous final state.
    Forward,
    /// Deep to shallow.
    Backward,
    /// Both directions (hysteresis).
    Both,
    /// Every depth from the initial state.
    Independent,
}

/// A depth sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepthSpec {
    /// First depth, m.
    pub from_m: f64,
    /// Last depth, m (included when on the step grid).
    pub to_m: f64,
    /// Depth step, m (> 0). Ignored with `at_log_samples`.
    pub step_m: f64,
    /// One case at every distinct depth of the log between `from_m` and
    /// `to_m` (no resampling), instead of a regular step.
    #[serde(default)]
    pub at_log_samples: bool,
    /// Continuation mode.
    #[serde(default = "default_continuation")]
    pub continuation: Continuation,
    /// Initial state of each chain (or of every case, `independent`).
    #[serde(default)]
    pub start: StartSpec,
    /// Depths per parallel segment of a continuation chain (0: one segment
    /// per direction, fully sequential). Results depend on it (each segment
    /// is warmed up anew), never on threads or shards.
    #[serde(default = "default_segment")]
    pub segment_cases: usize,
    /// Depths run (and discarded) before each segment but the first, from
    /// the initial state, to arrive at the segment's start on the branch the
    /// chain follows.
    #[serde(default = "default_overlap")]
    pub overlap_cases: usize,
    /// Where the operating point and the formation come from.
    pub well: WellSpec,
}

fn default_continuation() -> Continuation {
    Continuation::Both
}
fn default_segment() -> usize {
    40
}
fn default_overlap() -> usize {
    5
}

/// A grid sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Initial state of every case.
    #[serde(default)]
    pub start: StartSpec,
    /// Largest number of cases accepted (a guard against typos).
    #[serde(default = "default_max_cases")]
    pub max_cases: u64,
    /// Cases per chunk (written together; the unit of resume and shards).
    #[serde(default = "default_chunk")]
    pub chunk_cases: usize,
    /// The axes; the first varies slowest.
    pub axis: Vec<AxisSpec>,
}

fn default_max_cases() -> u64 {
    1_000_000
}
fn default_chunk() -> usize {
    16
}

/// One axis of a grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// What the axis sweeps: `omega_mr_rpm`, `omega_mr_rad_s`, `f_b_n`,
    /// `f_b_kn`, `f_b_klbf`, `f_b_kkgf`, `k_c_n_per_m`, `depth_m`, `depth_ft`,
    /// or any numeric model parameter by its dotted path (`bit_rock.mu_e`).
    pub name: String,
    /// Explicit values.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<f64>>,
    /// Range start (with `stop` and `count`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// Range stop, included.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<f64>,
    /// Number of values of the range (>= 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// Spacing of the range.
    #[serde(default)]
    pub spacing: Spacing,
}

/// Spacing of a range axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    /// Evenly spaced.
    #[default]
    Linear,
    /// Evenly spaced in log10 (for k_c).
    Log,
}

impl AxisSpec {
    /// The axis values, built from integer indices.
    pub fn values(&self) -> Result<Vec<f64>> {
        let v = match (&self.values, self.start, self.stop, self.count) {
            (Some(v), None, None, None) => v.clone(),
            (None, Some(a), Some(b), Some(n)) => {
                if n == 0 {
                    bail!("axis `{}`: count must be >= 1", self.name);
                }
                range(a, b, n, self.spacing).with_context(|| format!("axis `{}`", self.name))?
            }
            _ => bail!(
                "axis `{}`: give either `values = [...]` or all of `start`, `stop` and `count`",
                self.name
            ),
        };
        if v.is_empty() {
            bail!("axis `{}`: no values", self.name);
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            bail!("axis `{}`: value {x} is not finite", self.name);
        }
        Ok(v)
    }
}

/// `n` values from `a` to `b` inclusive, `a + i (b - a)/(n - 1)`.
pub fn range(a: f64, b: f64, n: usize, spacing: Spacing) -> Result<Vec<f64>> {
    if !(a.is_finite() && b.is_finite()) {
        bail!("range bounds must be finite");
    }
    let lin = |a: f64, b: f64| -> Vec<f64> {
        if n == 1 {
            vec![a]
        } else {
            (0..n)
                .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                .collect()
        }
    };
    Ok(match spacing {
        Spacing::Linear => lin(a, b),
        Spacing::Log => {
            if a <= 0.0 || b <= 0.0 {
                bail!("log spacing needs positive bounds");
            }
            lin(a.log10(), b.log10())
                .into_iter()
                .map(|e| 10f64.powf(e))
                .collect()
        }
    })
}

/// Depths `from + i step` up to `to` (inclusive within 1e-9 step).
pub fn depth_steps(from_m: f64, to_m: f64, step_m: f64) -> Result<Vec<f64>> {
    if !(step_m.is_finite() && step_m > 0.0) {
        bail!("depth.step_m = {step_m}: expected a finite number > 0");
    }
    if !(from_m.is_finite() && to_m.is_finite() && to_m >= from_m) {
        bail!("depth: expected finite from_m <= to_m, got {from_m} and {to_m}");
    }
    let n = ((to_m - from_m) / step_m + 1e-9).floor() as usize + 1;
    Ok((0..n).map(|i| from_m + i as f64 * step_m).collect())
}

impl SweepSpec {
    /// Reads and checks a spec file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read sweep spec {}", path.display()))?;
        let mut spec: SweepSpec = toml::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim_end()))?;
        let base = path.parent().unwrap_or(Path::new("."));
        spec.resolve_paths(base);
        spec.check()
            .with_context(|| format!("{}", path.display()))?;
        Ok(spec)
    }

    fn resolve_paths(&mut self, base: &Path) {
        if let Some(p) = &mut self.params_file {
            *p = base.join(&*p);
        }
        if let Some(d) = &mut self.depth {
            d.well.resolve_paths(base);
        }
    }

    /// Structural checks that serde cannot express.
    pub fn check(&self) -> Result<()> {
        if self.name.trim().is_empty() || self.name.contains(['/', '\\']) {
            bail!(
                "name = {:?}: expected a non-empty name without slashes",
                self.name
            );
        }
        match (&self.depth, &self.grid) {
            (Some(_), Some(_)) => bail!("a spec has either a [depth] or a [grid] table, not both"),
            (None, None) => bail!("missing [depth] or [grid] table: the spec sweeps nothing"),
            _ => {}
        }
        let w = &self.window;
        for (name, dur, tr) in [
            ("window", w.duration_s, w.transient_s),
            (
                "window (continued)",
                w.continued().duration_s,
                w.continued().transient_s,
            ),
        ] {
            if !(dur.is_finite() && dur > 0.0) {
                bail!("{name}: duration_s = {dur}: expected a finite number > 0");
            }
            if !(tr.is_finite() && tr >= 0.0 && tr < dur) {
                bail!("{name}: transient_s = {tr}: expected >= 0 and less than duration_s ({dur})");
            }
        }
        if let Some(d) = &self.depth {
            depth_steps(d.from_m, d.to_m, d.step_m)?;
        }
        if let Some(g) = &self.grid {
            if g.axis.is_empty() {
                bail!("grid: at least one [[grid.axis]] is needed");
            }
            if g.chunk_cases == 0 {
                bail!("grid.chunk_cases: expected >= 1");
            }
            let mut total: u64 = 1;
            for a in &g.axis {
                crate::plan::AxisKind::parse(&a.name)?;
                total = total.saturating_mul(a.values()?.len() as u64);
            }
            if total > g.max_cases {
                bail!(
                    "grid: {total} cases exceed grid.max_cases = {}; raise max_cases or use fewer values",
                    g.max_cases
                );
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_come_from_indices() {
        let v = range(60.0, 200.0, 15, Spacing::Linear).unwrap();
        assert_eq!(v.len(), 15);
        assert_eq!(v[0], 60.0);
        assert_eq!(v[14], 200.0);
        assert!((v[1] - 70.0).abs() < 1e-12);
        let l = range(1e6, 1e8, 3, Spacing::Log).unwrap();
        assert!((l[1] - 1e7).abs() < 1e-3);
        let d = depth_steps(1470.0, 1810.0, 1.0).unwrap();
        assert_eq!(d.len(), 341);
        assert_eq!(*d.last().unwrap(), 1810.0);
        assert!(depth_steps(0.0, 1.0, -1.0).is_err());
    }
}
