//! The objective of a calibration: mismatched labels plus a soft margin.

use anyhow::Result;
use drillsweep_model::census::{Attractor, census};
use drillsweep_model::params::FrictionLaw;
use drillsweep_model::reference::with_operating_point;
use drillsweep_model::units::{klbf_to_n, rpm_to_rad_s};
use drillsweep_model::{Case, Params, Regime, Summary, simulate};

use crate::calibrate::spec::{CalibrationSpec, Claim, Label};
use crate::input::params_io::{from_table, set_path};

/// A calibration problem: the box, the base parameters and the labels.
pub struct Problem {
    /// The spec.
    pub spec: CalibrationSpec,
    /// Base parameters as a TOML table.
    pub base: toml::Table,
    /// The labelled cases and their regimes.
    pub labels: Vec<(Label, Regime)>,
}

/// The outcome of one labelled case.
#[derive(Debug, Clone)]
pub struct LabelResult {
    /// The summary (for a census claim: of the attractor that decides it),
    /// or why the case failed.
    pub summary: std::result::Result<Summary, String>,
    /// The wanted regime.
    pub want: Regime,
    /// Whether the label's claim holds.
    pub matched: bool,
}

/// The objective at one point of the box.
#[derive(Debug, Clone)]
pub struct Eval {
    /// Labels not reproduced.
    pub mismatches: usize,
    /// Mismatches plus the soft margin term.
    pub objective: f64,
    /// Each label's outcome.
    pub results: Vec<LabelResult>,
}

impl Problem {
    /// The value of bound `k` at unit coordinate `u`.
    pub fn value(&self, k: usize, u: f64) -> f64 {
        let b = &self.spec.bound[k];
        let u = u.clamp(0.0, 1.0);
        if b.log {
            10f64.powf(b.min.log10() + u * (b.max.log10() - b.min.log10()))
        } else {
            b.min + u * (b.max - b.min)
        }
    }

    /// The parameters at a point of the unit cube.
    pub fn params(&self, law: FrictionLaw, u: &[f64]) -> Result<Params> {
        let mut t = self.base.clone();
        let mut ratio = None;
        for (k, b) in self.spec.bound.iter().enumerate() {
            let v = self.value(k, u[k]);
            if b.param == "mu_d_ratio" {
                ratio = Some(v);
            } else {
                set_path(&mut t, &b.param, toml::Value::Float(v));
            }
        }
        let mut p = from_table(t)?;
        p.laws.friction = law;
        if let Some(r) = ratio {
            p.bit_rock.mu_d = r * p.bit_rock.mu_e;
        }
        Ok(p)
    }

    /// One label's outcome: its case from the spec's start, or (for a
    /// claim on the attractors) its census, summarised by the attractor
    /// that decides the claim.
    fn outcome(&self, case: &Case, claim: Claim, want: Regime) -> LabelResult {
        let from_start = || {
            let summary = simulate(case, None).map_err(|e| e.to_string());
            let matched = summary.as_ref().is_ok_and(|s| s.regime == want);
            LabelResult {
                summary,
                want,
                matched,
            }
        };
        if claim == Claim::FromStart {
            return from_start();
        }
        match census(case, &self.spec.census) {
            Err(e) => LabelResult {
                summary: Err(e.to_string()),
                want,
                matched: false,
            },
            Ok(c) => {
                let has = |a: &Attractor| a.summary.regime == want;
                let (matched, decisive) = match claim {
                    Claim::Exists => (
                        c.attractors.iter().any(has),
                        c.attractors
                            .iter()
                            .find(|a| has(a))
                            .or(c.attractors.first()),
                    ),
                    _ => (
                        !c.attractors.is_empty() && c.attractors.iter().all(has),
                        c.attractors
                            .iter()
                            .find(|a| !has(a))
                            .or(c.attractors.first()),
                    ),
                };
                LabelResult {
                    summary: decisive
                        .map(|a| a.summary.clone())
                        .ok_or_else(|| "the census found no attractor".to_owned()),
                    want,
                    matched,
                }
            }
        }
    }

    /// Simulates every label at a point of the unit cube.
    pub fn evaluate(&self, law: FrictionLaw, u: &[f64]) -> Eval {
        let p = match self.params(law, u) {
            Ok(p) => p,
            Err(_) => {
                return Eval {
                    mismatches: self.labels.len(),
                    objective: 2.0 * self.labels.len() as f64,
                    results: vec![],
                };
            }
        };
        let results: Vec<LabelResult> = self
            .labels
            .iter()
            .map(|(l, want)| {
                let q = with_operating_point(
                    &p,
                    l.depth_m,
                    l.rpm,
                    l.wob_klbf,
                    l.k_c_n_per_m,
                    &l.lithology,
                );
                let case = Case {
                    params: q,
                    start: self.spec.start.initial(),
                    window: self.spec.window.first(),
                    solver: self.spec.solver.clone(),
                    criteria: self.spec.criteria.clone(),
                };
                self.outcome(&case, l.claim, *want)
            })
            .collect();
        let mut mismatches = 0;
        let mut soft = 0.0;
        for (r, (l, _)) in results.iter().zip(&self.labels) {
            match &r.summary {
                Err(_) => {
                    mismatches += 1;
                    soft += 1.0;
                }
                Ok(s) => {
                    if !r.matched {
                        mismatches += 1;
                    }
                    let omega = rpm_to_rad_s(l.rpm);
                    let x_s = klbf_to_n(l.wob_klbf) / l.k_c_n_per_m;
                    let st = margin(
                        r.want.has_stick(),
                        s.stick,
                        s.stick_fraction,
                        s.bit_speed_min_rad_s / omega,
                    );
                    let bo = margin(
                        r.want.has_bounce(),
                        s.bounce,
                        s.bounce_fraction,
                        s.min_gap_m / x_s,
                    );
                    soft += 0.5 * (st + bo);
                }
            }
        }
        let n = self.labels.len() as f64;
        Eval {
            mismatches,
            objective: mismatches as f64 + soft / n * 0.999,
            results,
        }
    }
}

/// The soft term of one phenomenon (stick or bounce) of one label, in
/// [0, 1]: zero when the label is met; where the phenomenon is wanted and
/// missing, how far the case stays from it (`distance`, already relative);
/// where it is unwanted and present, 0.2 plus 0.8 of its time fraction.
fn margin(wanted: bool, seen: bool, fraction: f64, distance: f64) -> f64 {
    match (wanted, seen) {
        (true, false) => distance.clamp(0.0, 1.0),
        (false, true) => 0.2 + 0.8 * fraction,
        _ => 0.0,
    }
}
