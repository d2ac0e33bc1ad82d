//! Sweep specifications: TOML files under `sweeps/`.
//!
//! Unknown keys are rejected; a parse error names the file, the line and
//! the field. Paths inside a spec (well logs, parameter files) are relative
//! to the spec file.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use drillsweep_model::{CensusOptions, Criteria, Settle, SolverOptions, Window, WindowMode};
use serde::{Deserialize, Serialize};

use crate::input::axis::{AxisKind, AxisSpec, DEFAULT_CHUNK_CASES, DEFAULT_MAX_CASES};
use crate::input::well::WellSpec;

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
    /// An attractor census of every case (`[census] random_starts = 16`;
    /// off without the table): every coexisting attractor with its basin
    /// fraction, in `attractors.parquet` (docs/census.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub census: Option<CensusOptions>,
    /// Depth sweeps: the operating envelope along the well after the sweep
    /// (`[envelope]`; docs/envelope.md), into the same folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope: Option<EnvelopeSpec>,
}

/// The `[envelope]` table of a depth sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeSpec {
    /// The rotary-speed range searched, rpm.
    #[serde(default = "default_envelope_rpm", deserialize_with = "two_values")]
    pub rpm: [f64; 2],
    /// Random starts of each interval's census check (0: none): at the
    /// verified samples (the envelope at every sample is interpolated, and
    /// checked against full envelopes there).
    #[serde(default = "default_envelope_checks")]
    pub check_starts: u32,
    /// Samples, picked at random (seed 1), computed in full as well and
    /// compared with the interpolated envelope (`verify.parquet`).
    #[serde(default)]
    pub verify_samples: u32,
    /// Where the stick-slip edge comes from with a lobed surface:
    /// `"flat_cycles"` (the default: the fold of the cycles without the
    /// lobes), `"runs"` or `"torus"` (the lobed model's own edge at the
    /// samples whose rig speed lies within 25 % below the flat fold;
    /// docs/envelope.md).
    #[serde(default)]
    pub stick_slip_edge: drillsweep_model::envelope::StickSlipEdge,
}

/// A two-value range `[from, to]` of a spec, refused with any other
/// number of values (a fixed-size array alone would take the first two of
/// three).
pub fn two_values<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    match v[..] {
        [a, b] => Ok([a, b]),
        _ => Err(serde::de::Error::custom(format!(
            "expected two values [from, to], got {}",
            v.len()
        ))),
    }
}

fn default_envelope_rpm() -> [f64; 2] {
    [20.0, 200.0]
}

fn default_envelope_checks() -> u32 {
    4
}

/// The window of each case: settled (the default) or fixed, with an
/// optional shorter fixed window for cases continued from the previous
/// depth.
///
/// `mode` defaults to `settled`, unless `duration_s` or `transient_s` is
/// given, which asks for the fixed window (so that specs written for it
/// keep their meaning). `[window] mode = "fixed"` alone is the paper's
/// preset: 200 s from the start, summarised from 150 s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct WindowSpec {
    /// `settled` or `fixed` (default: see above).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<WindowMode>,
    /// Fixed mode: total simulated time of a case, s (default 200).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Fixed mode: transient discarded before the summary, s (default 150).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transient_s: Option<f64>,
    /// Fixed mode: duration of a case continued from the previous depth, s
    /// (default: `duration_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continued_duration_s: Option<f64>,
    /// Fixed mode: transient of a continued case, s (default:
    /// `transient_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub continued_transient_s: Option<f64>,
    /// Settled mode: the settling detection (`[window.settle]`).
    #[serde(default)]
    pub settle: Settle,
    /// Whether the spec gave a `[window.settle]` table (refused with the
    /// fixed window, which would ignore it).
    #[serde(skip)]
    pub settle_given: bool,
}

impl WindowSpec {
    /// The mode: as given, or fixed when a duration or transient is given.
    pub fn mode(&self) -> WindowMode {
        self.mode
            .unwrap_or(if self.duration_s.is_some() || self.transient_s.is_some() {
                WindowMode::Fixed
            } else {
                WindowMode::Settled
            })
    }

    fn window(&self, duration_s: f64, transient_s: f64) -> Window {
        Window {
            mode: self.mode(),
            duration_s,
            transient_s,
            settle: self.settle,
        }
    }

    /// The window of a case started from the sweep's initial state.
    pub fn first(&self) -> Window {
        let paper = Window::paper();
        self.window(
            self.duration_s.unwrap_or(paper.duration_s),
            self.transient_s.unwrap_or(paper.transient_s),
        )
    }

    /// The window of a case continued from the previous depth.
    pub fn continued(&self) -> Window {
        let first = self.first();
        self.window(
            self.continued_duration_s.unwrap_or(first.duration_s),
            self.continued_transient_s.unwrap_or(first.transient_s),
        )
    }

    /// Checks the window; messages name the field.
    pub fn check(&self) -> Result<()> {
        if self.mode() == WindowMode::Fixed && self.settle_given {
            bail!(
                "window: a [window.settle] table sets the settled window, but mode is \"fixed\" (given, or implied by duration_s or transient_s): remove one"
            );
        }
        if self.mode() == WindowMode::Fixed {
            // The model's own check, naming the window and the values.
            for (name, w) in [
                ("window", self.first()),
                ("window (continued)", self.continued()),
            ] {
                w.check().map_err(|e| {
                    anyhow::anyhow!(
                        "{name}: {e} (duration_s = {}, transient_s = {})",
                        w.duration_s,
                        w.transient_s
                    )
                })?;
            }
        } else {
            if self.duration_s.is_some() || self.transient_s.is_some() {
                bail!(
                    "window: duration_s and transient_s belong to mode = \"fixed\"; the settled mode is set in [window.settle] (max_duration_s, tolerance, ...)"
                );
            }
            self.first()
                .check()
                .map_err(|e| anyhow::anyhow!("window.{e}"))?;
            let st = &self.settle;
            if st.min_summary_s > st.max_duration_s {
                bail!(
                    "window.settle.min_summary_s = {} is longer than max_duration_s = {}: the summary window must fit under the cap",
                    st.min_summary_s,
                    st.max_duration_s
                );
            }
        }
        Ok(())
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
    /// Refinement levels of the map (docs/sweeps.md): after the grid, every
    /// cell of the first two axes with several values whose corners
    /// disagree (regime, set of attractors, `rotation_stable`) is split in
    /// four, up to this many times. 0: none.
    #[serde(default)]
    pub refine: u32,
}

/// Most refinement levels accepted (each halves the cell size).
pub const MAX_REFINE: u32 = 8;

fn default_max_cases() -> u64 {
    DEFAULT_MAX_CASES
}
fn default_chunk() -> usize {
    DEFAULT_CHUNK_CASES
}

/// Most random starts a census accepts (a guard against typos).
pub const MAX_CENSUS_STARTS: u32 = 4096;

/// Largest number of depths a depth sweep accepts (per direction).
pub const MAX_DEPTHS: u64 = 1_000_000;

/// Depths `from + i step` up to `to` (inclusive within 1e-9 step). Refuses
/// more than [`MAX_DEPTHS`] depths before building any.
pub fn depth_steps(from_m: f64, to_m: f64, step_m: f64) -> Result<Vec<f64>> {
    let n = depth_count(from_m, to_m, step_m)?;
    Ok((0..n).map(|i| from_m + i as f64 * step_m).collect())
}

/// The number of depths of [`depth_steps`], checked against [`MAX_DEPTHS`].
pub fn depth_count(from_m: f64, to_m: f64, step_m: f64) -> Result<usize> {
    if !(step_m.is_finite() && step_m > 0.0) {
        bail!("depth.step_m = {step_m}: expected a finite number > 0");
    }
    if !(from_m.is_finite() && to_m.is_finite() && to_m >= from_m) {
        bail!("depth: expected finite from_m <= to_m, got {from_m:?} and {to_m:?}");
    }
    let n = ((to_m - from_m) / step_m + 1e-9).floor() + 1.0;
    if n.is_nan() || n > MAX_DEPTHS as f64 {
        bail!(
            "depth: {from_m:?} to {to_m:?} m every {step_m:?} m is {n:.3e} depths, more than the {MAX_DEPTHS} a sweep accepts; use a larger step_m or a shorter interval"
        );
    }
    Ok(n as usize)
}

/// Checks a run's name, which is its folder under `results/`: letters
/// (any script: `grille-é-日本`), digits, `-`, `_` and `.`, not starting
/// with `.`, at most 128 characters.
pub fn check_name(name: &str) -> Result<()> {
    let plain = |c: char| c.is_alphanumeric() || "-_.".contains(c);
    if name.is_empty()
        || name.starts_with('.')
        || !name.chars().all(plain)
        || name.chars().count() > 128
    {
        bail!(
            "name = {name:?}: expected a folder name of letters, digits, '-', '_' and '.' (at most 128), not starting with '.'"
        );
    }
    Ok(())
}

impl SweepSpec {
    /// Reads and checks a spec file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read sweep spec {}", path.display()))?;
        let mut spec: SweepSpec = toml::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim_end()))?;
        spec.window.settle_given = toml::from_str::<toml::Table>(&text)
            .is_ok_and(|t| t.get("window").and_then(|w| w.get("settle")).is_some());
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
        check_name(&self.name)?;
        match (&self.depth, &self.grid) {
            (Some(_), Some(_)) => bail!("a spec has either a [depth] or a [grid] table, not both"),
            (None, None) => bail!("missing [depth] or [grid] table: the spec sweeps nothing"),
            _ => {}
        }
        self.window.check()?;
        if let Some(e) = &self.envelope {
            if self.depth.is_none() {
                bail!("[envelope] belongs to a depth sweep (it follows the well)");
            }
            let [a, b] = e.rpm;
            if !(a.is_finite() && b.is_finite() && a > 0.0 && b > a) {
                bail!("envelope.rpm = [{a}, {b}]: expected [A, B] with 0 < A < B");
            }
            if e.check_starts > MAX_CENSUS_STARTS {
                bail!(
                    "envelope.check_starts = {}: expected 0 to {MAX_CENSUS_STARTS}",
                    e.check_starts
                );
            }
        }
        if let Some(c) = &self.census {
            if self.window.mode() != WindowMode::Settled {
                bail!(
                    "[census] needs the settled window: remove window.duration_s and transient_s, or set mode = \"settled\""
                );
            }
            if c.random_starts > 4096 {
                bail!(
                    "census.random_starts = {}: expected at most 4096",
                    c.random_starts
                );
            }
        }
        self.solver
            .check()
            .map_err(|e| anyhow::anyhow!("solver.{e}"))?;
        self.criteria
            .check()
            .map_err(|e| anyhow::anyhow!("criteria.{e}"))?;
        if let Some(d) = &self.depth {
            depth_count(d.from_m, d.to_m, d.step_m)?;
        }
        if let Some(g) = &self.grid {
            if g.axis.is_empty() {
                bail!("grid: at least one [[grid.axis]] is needed");
            }
            if g.chunk_cases == 0 {
                bail!("grid.chunk_cases: expected >= 1");
            }
            // Counted before any axis builds its values.
            let mut total: u64 = 1;
            for a in &g.axis {
                AxisKind::parse(&a.name)?;
                total = total.saturating_mul(a.count()?);
            }
            if total > g.max_cases {
                bail!(
                    "grid: {total} cases exceed grid.max_cases = {}; raise max_cases or use fewer values",
                    g.max_cases
                );
            }
            for a in &g.axis {
                a.values()?;
            }
            if g.refine > MAX_REFINE {
                bail!(
                    "grid.refine = {}: expected 0 to {MAX_REFINE} levels",
                    g.refine
                );
            }
            if g.refine > 0 {
                let counts = g
                    .axis
                    .iter()
                    .map(AxisSpec::count)
                    .collect::<Result<Vec<_>>>()?;
                if !counts.iter().any(|&n| n >= 2) {
                    bail!(
                        "grid.refine = {}: needs an axis with at least two values",
                        g.refine
                    );
                }
                // Every cell split at every level: the most cases it can add.
                let scale = 1u64 << g.refine;
                let mut most: u64 = 1;
                let mut refined = 0;
                for &n in &counts {
                    let m = if n >= 2 && refined < 2 {
                        refined += 1;
                        (n - 1).saturating_mul(scale).saturating_add(1)
                    } else {
                        n
                    };
                    most = most.saturating_mul(m);
                }
                if most > g.max_cases {
                    bail!(
                        "grid.refine = {}: up to {most} cases if every cell were refined, more than grid.max_cases = {}; raise max_cases or refine less",
                        g.refine,
                        g.max_cases
                    );
                }
            }
        }
        Ok(())
    }
}

/// The pieces of a grid given on the command line (`drillsweep grid`).
#[derive(Debug, Clone)]
pub struct QuickGrid {
    /// Name of the grid.
    pub name: String,
    /// A parameter file.
    pub params_file: Option<PathBuf>,
    /// The window of every case.
    pub window: WindowSpec,
    /// Solver options.
    pub solver: SolverOptions,
    /// Initial state of every case.
    pub start: StartSpec,
    /// Largest number of cases accepted.
    pub max_cases: u64,
    /// The axes, `(name, text)` with the text as in [`AxisSpec::parse_cli`].
    pub axes: Vec<(String, String)>,
    /// A census of every case.
    pub census: Option<CensusOptions>,
    /// Refinement levels (`--refine`).
    pub refine: u32,
}

impl QuickGrid {
    /// The checked spec of the grid.
    pub fn spec(self) -> Result<SweepSpec> {
        if self.axes.is_empty() {
            bail!(
                "grid: give at least one axis (--rpm, --wob-klbf, --kc-n-per-m, --depth-m, --axis)"
            );
        }
        let axis = self
            .axes
            .iter()
            .map(|(n, v)| AxisSpec::parse_cli(n, v))
            .collect::<Result<Vec<_>>>()?;
        let spec = SweepSpec {
            name: self.name,
            params_file: self.params_file,
            params: toml::Table::new(),
            window: self.window,
            solver: self.solver,
            criteria: Criteria::default(),
            depth: None,
            census: self.census,
            envelope: None,
            grid: Some(GridSpec {
                start: self.start,
                max_cases: self.max_cases,
                chunk_cases: DEFAULT_CHUNK_CASES,
                axis,
                refine: self.refine,
            }),
        };
        spec.check()?;
        Ok(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_steps_come_from_indices() {
        let d = depth_steps(1470.0, 1810.0, 1.0).unwrap();
        assert_eq!(d.len(), 341);
        assert_eq!(*d.last().unwrap(), 1810.0);
        assert!(depth_steps(0.0, 1.0, -1.0).is_err());
        assert!(depth_count(0.0, 1e300, 1.0).is_err());
        assert!(depth_count(0.0, 1.0, 1e-9).is_err());
    }
}
