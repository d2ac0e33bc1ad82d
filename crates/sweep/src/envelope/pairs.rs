//! One (depth, WOB) pair's envelope
//! ([`drillsweep_model::envelope::envelope`]), each interval checked by an
//! attractor census at its middle, into [`Row`]s; and every pair of a job on
//! the rayon pool (each pair on its own, so the rows do not depend on the
//! thread count).

use anyhow::Result;
use drillsweep_model::Params;
use drillsweep_model::bifurcation::ContinuationSettings;
use drillsweep_model::envelope::{EnvelopeClass, Interval, envelope};
use drillsweep_model::units::rpm_to_rad_s;
use drillsweep_model::{Case, CensusOptions, InitialState, Regime, census};
use rayon::prelude::*;

use super::spec::Job;

/// The shooting tolerance of the envelope's branches: at 1800 m, WOB 2 to 20
/// klbf, every interval's end moves by at most 9e-4 rpm from its value at
/// the continuation's default 1e-10, for a quarter less time
/// (docs/envelope.md).
pub const ENVELOPE_RTOL: f64 = 1e-8;

/// The Newton tolerance that goes with [`ENVELOPE_RTOL`].
pub const ENVELOPE_NEWTON_TOL: f64 = 1e-6;

/// One interval with its check.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Row {
    /// Depth, m.
    pub depth_m: f64,
    /// WOB, klbf.
    pub wob_klbf: f64,
    /// The rock contact stiffness the envelope was taken at, N/m.
    pub k_c_n_per_m: f64,
    /// The formation's lithology there.
    pub lithology: String,
    /// The interval (None: the pair failed, see `error`).
    pub interval: Option<Interval>,
    /// The check point, rpm.
    pub check_rpm: Option<f64>,
    /// The regimes of the census's attractors there, sorted, comma-joined.
    pub check_regimes: Option<String>,
    /// Whether they are what the class says.
    pub check_agrees: Option<bool>,
    /// Why the pair failed.
    pub error: Option<String>,
}

/// Whether a census's attractor regimes fit a class.
fn agrees(class: EnvelopeClass, regimes: &[Regime]) -> bool {
    let normal = regimes.contains(&Regime::Normal);
    let stick = regimes.iter().any(|r| r.has_stick());
    let bounce = regimes.iter().any(|r| r.has_bounce());
    let (n, s, b) = class.expects();
    n.is_none_or(|x| x == normal) && s.is_none_or(|x| x == stick) && b.is_none_or(|x| x == bounce)
}

fn pair(job: &Job, depth_m: f64, wob_klbf: f64, given: Option<&Params>) -> Vec<Row> {
    // The rock of the row: the stretch's (along a well) or the job's.
    let rock = given.unwrap_or(&job.params).formation.clone();
    let fail = |e: String| {
        vec![Row {
            depth_m,
            wob_klbf,
            k_c_n_per_m: rock.k_c_n_per_m,
            lithology: rock.lithology.clone(),
            interval: None,
            check_rpm: None,
            check_regimes: None,
            check_agrees: None,
            error: Some(e),
        }]
    };
    let p = match given {
        Some(p) => {
            let mut p = p.clone();
            p.operating.omega_mr_rad_s = rpm_to_rad_s(job.rpm_from);
            p
        }
        None => match job.pair_params(depth_m, wob_klbf) {
            Ok(p) => p,
            Err(e) => return fail(format!("{e:#}")),
        },
    };
    let settings = ContinuationSettings {
        from: job.rpm_from,
        to: job.rpm_to,
        rtol: ENVELOPE_RTOL,
        newton_tol: ENVELOPE_NEWTON_TOL,
        ..ContinuationSettings::default()
    };
    let env = match envelope(&p, &settings) {
        Ok(e) => e,
        Err(e) => return fail(e.to_string()),
    };
    env.intervals
        .iter()
        .map(|iv| {
            let mid = 0.5 * (iv.rpm_from + iv.rpm_to);
            let (regimes, ok) = if job.check_starts > 0 {
                let mut q = p.clone();
                q.operating.omega_mr_rad_s = rpm_to_rad_s(mid);
                let opts = CensusOptions {
                    random_starts: job.check_starts,
                    seed: 1,
                    early_stop: true,
                };
                match census(&Case::new(q, InitialState::Rest), &opts) {
                    Ok(c) => {
                        let mut r: Vec<Regime> =
                            c.attractors.iter().map(|a| a.summary.regime).collect();
                        r.retain(|r| *r != Regime::Unsettled);
                        let mut names: Vec<&str> = r.iter().map(|r| r.as_str()).collect();
                        names.sort_unstable();
                        names.dedup();
                        (Some(names.join(",")), Some(agrees(iv.class, &r)))
                    }
                    Err(e) => (Some(format!("census failed: {e}")), None),
                }
            } else {
                (None, None)
            };
            Row {
                depth_m,
                wob_klbf,
                k_c_n_per_m: rock.k_c_n_per_m,
                lithology: rock.lithology.clone(),
                interval: Some(*iv),
                check_rpm: (job.check_starts > 0).then_some(mid),
                check_regimes: regimes,
                check_agrees: ok,
                error: None,
            }
        })
        .collect()
}

/// The (depth, WOB) pairs of the job, in table order, with a stretch's
/// parameters.
pub fn pairs(job: &Job) -> Vec<(f64, f64, Option<&Params>)> {
    match &job.well {
        Some(w) => w
            .iter()
            .map(|s| {
                let o = &s.params.operating;
                (
                    o.depth_m,
                    drillsweep_model::units::n_to_klbf(o.f_b_n),
                    Some(&s.params),
                )
            })
            .collect(),
        None => job
            .depths_m
            .iter()
            .flat_map(|&d| job.wobs_klbf.iter().map(move |&w| (d, w, None)))
            .collect(),
    }
}

/// The rows of some pairs (each pair's intervals, or its error row).
pub fn rows_of(job: &Job, pairs: &[(f64, f64, Option<&Params>)]) -> Vec<Row> {
    pairs
        .iter()
        .flat_map(|&(d, w, p)| pair(job, d, w, p))
        .collect()
}

/// Computes every pair on `threads` workers (0 or None: all cores).
pub fn compute(job: &Job, threads: Option<usize>) -> Result<Vec<Row>> {
    let pool = crate::run::exec::worker_pool(threads)?;
    let pairs = pairs(job);
    Ok(pool.install(|| {
        pairs
            .par_iter()
            .map(|&(d, w, p)| pair(job, d, w, p))
            .collect::<Vec<_>>()
            .into_iter()
            .flatten()
            .collect()
    }))
}
