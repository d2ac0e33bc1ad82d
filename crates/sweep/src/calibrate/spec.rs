//! Calibration specs: the searched parameters and their bounds, and the
//! labelled cases (given, the paper's four, or a well's labelled intervals).

use std::path::Path;

use anyhow::{Context, Result, bail};
use drillsweep_model::params::FrictionLaw;
use drillsweep_model::reference::PAPER_POINTS;
use drillsweep_model::{CensusOptions, Criteria, Regime, SolverOptions, WindowMode};
use serde::{Deserialize, Serialize};

use crate::input::params_io::default_at;
use crate::input::spec::{StartSpec, SweepSpec, WindowSpec};

/// A calibration spec.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSpec {
    /// Name; output in `results/<name>`.
    pub name: String,
    /// Seed of the sample.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Random draws per friction law.
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Nelder-Mead runs, from the best draws.
    #[serde(default = "default_refine")]
    pub refine_best: usize,
    /// Objective evaluations per Nelder-Mead run.
    #[serde(default = "default_iters")]
    pub refine_evaluations: usize,
    /// Friction laws to try.
    #[serde(default = "default_laws")]
    pub friction_laws: Vec<FrictionLaw>,
    /// Initial state of every labelled case.
    #[serde(default)]
    pub start: StartSpec,
    /// Simulated window of every labelled case.
    #[serde(default)]
    pub window: WindowSpec,
    /// Solver options.
    #[serde(default)]
    pub solver: SolverOptions,
    /// Classification thresholds (the paper's; not to be bent to fit).
    #[serde(default)]
    pub criteria: Criteria,
    /// Base parameter overrides (as in a sweep spec).
    #[serde(default)]
    pub params: toml::Table,
    /// The searched parameters and their plausible bounds.
    pub bound: Vec<Bound>,
    /// Labelled cases (default: the paper's four operating points, unless
    /// `labels_from_well` gives others).
    #[serde(default)]
    pub label: Vec<Label>,
    /// Labelled cases from the depth intervals of a depth sweep's well,
    /// with the regime the rig reported there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels_from_well: Option<WellLabels>,
    /// The census run for labels that claim `exists` or `only` (default:
    /// 4 random starts, seed 1).
    #[serde(default = "default_census")]
    pub census: CensusOptions,
}

fn default_census() -> CensusOptions {
    CensusOptions {
        random_starts: 4,
        ..CensusOptions::default()
    }
}

/// What a label says of its case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Claim {
    /// The spec's start (from rest by default) gives this regime.
    #[default]
    FromStart,
    /// This regime exists here: some attractor of the case's census has it.
    Exists,
    /// Only this regime here: every attractor of the census has it.
    Only,
}

fn default_seed() -> u64 {
    1
}
fn default_samples() -> usize {
    256
}
fn default_refine() -> usize {
    3
}
fn default_iters() -> usize {
    80
}
fn default_laws() -> Vec<FrictionLaw> {
    vec![FrictionLaw::StribeckFloor, FrictionLaw::Printed]
}

/// Bounds of one searched parameter.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    /// Dotted parameter path, or `mu_d_ratio` for `mu_d / mu_e` (keeps
    /// `mu_d <= mu_e` inside the box).
    pub param: String,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// Search in log10.
    #[serde(default)]
    pub log: bool,
    /// Why these bounds are plausible.
    #[serde(default)]
    pub why: String,
}

/// Labels taken from a well: every `step_m` inside each labelled interval
/// of the well of `spec` (a depth-sweep spec), with the operating point and
/// formation the well gives there.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WellLabels {
    /// A depth-sweep spec (relative to the calibration spec).
    pub spec: std::path::PathBuf,
    /// Spacing of the labelled depths inside each interval, m.
    #[serde(default = "default_label_step")]
    pub step_m: f64,
}

fn default_label_step() -> f64 {
    5.0
}

/// Labelled cases from the label intervals of a depth sweep's well.
fn well_labels(w: &WellLabels, base: &Path) -> Result<Vec<Label>> {
    let path = base.join(&w.spec);
    let spec = SweepSpec::load(&path)?;
    let d = spec
        .depth
        .as_ref()
        .with_context(|| format!("{}: not a depth sweep", path.display()))?;
    if !(w.step_m.is_finite() && w.step_m > 0.0) {
        bail!("labels_from_well.step_m = {}: expected > 0", w.step_m);
    }
    let well = d.well.load()?;
    let mut out = Vec::new();
    for (a, b, regime) in well.labels() {
        let n = ((b - a) / w.step_m + 1e-9).floor() as usize;
        for i in 0..=n {
            let z = a + i as f64 * w.step_m;
            let pt = well.at(z, d.step_m / 2.0);
            if pt.problem.is_some() || pt.k_c_n_per_m.is_none() {
                continue;
            }
            out.push(Label {
                name: format!("{z:.1}m"),
                depth_m: z,
                rpm: drillsweep_model::units::rad_s_to_rpm(pt.omega_rad_s),
                wob_klbf: drillsweep_model::units::n_to_klbf(pt.f_b_n),
                k_c_n_per_m: pt.k_c_n_per_m.unwrap_or(f64::NAN),
                lithology: pt.lithology.clone(),
                regime: regime.as_str().to_owned(),
                claim: Claim::FromStart,
            });
        }
    }
    if out.is_empty() {
        bail!(
            "{}: the well has no labelled depths with data",
            path.display()
        );
    }
    Ok(out)
}

/// A labelled case.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Label {
    /// Name.
    pub name: String,
    /// Depth, m.
    pub depth_m: f64,
    /// Rotary speed, rpm.
    pub rpm: f64,
    /// WOB, klbf.
    pub wob_klbf: f64,
    /// Rock stiffness, N/m.
    pub k_c_n_per_m: f64,
    /// Lithology.
    #[serde(default)]
    pub lithology: String,
    /// Reported regime.
    pub regime: String,
    /// What the label claims (`from_start`, `exists` or `only`).
    #[serde(default)]
    pub claim: Claim,
}

fn paper_labels() -> Vec<Label> {
    PAPER_POINTS
        .iter()
        .map(|p| Label {
            name: p.name.to_owned(),
            depth_m: p.depth_m,
            rpm: p.omega_rpm,
            wob_klbf: p.f_b_klbf,
            k_c_n_per_m: p.k_c_n_per_m,
            lithology: p.lithology.to_owned(),
            regime: p.published.as_str().to_owned(),
            claim: Claim::FromStart,
        })
        .collect()
}

impl CalibrationSpec {
    /// Reads and checks a calibration spec; returns it with its labels
    /// resolved (given, from the well, or the paper's four) and parsed.
    pub fn load(path: &Path) -> Result<(Self, Vec<(Label, Regime)>)> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read calibration spec {}", path.display()))?;
        let mut spec: CalibrationSpec = toml::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim_end()))?;
        if let Some(w) = &spec.labels_from_well {
            let base = path.parent().unwrap_or(Path::new("."));
            spec.label.extend(well_labels(w, base)?);
        }
        if spec.label.is_empty() {
            spec.label = paper_labels();
        }
        spec.check_bounds()
            .with_context(|| format!("{}", path.display()))?;
        if spec.label.iter().any(|l| l.claim != Claim::FromStart)
            && spec.window.mode() != WindowMode::Settled
        {
            bail!(
                "{}: labels that claim `exists` or `only` need the settled window (a census)",
                path.display()
            );
        }
        let labels = spec
            .label
            .iter()
            .map(|l| {
                let r = Regime::parse_reported(&l.regime).with_context(|| {
                    format!(
                        "{}: label `{}`: unknown regime {:?}",
                        path.display(),
                        l.name,
                        l.regime
                    )
                })?;
                Ok((l.clone(), r))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok((spec, labels))
    }

    fn check_bounds(&self) -> Result<()> {
        if self.bound.is_empty() {
            bail!("at least one [[bound]] is needed");
        }
        for b in &self.bound {
            if !(b.min.is_finite() && b.max.is_finite() && b.min < b.max) || (b.log && b.min <= 0.0)
            {
                bail!(
                    "bound `{}`: expected finite min < max (and min > 0 for log)",
                    b.param
                );
            }
            if b.param != "mu_d_ratio"
                && !matches!(default_at(&b.param), Some(toml::Value::Float(_)))
            {
                bail!("bound `{}`: not a numeric parameter", b.param);
            }
        }
        Ok(())
    }
}
