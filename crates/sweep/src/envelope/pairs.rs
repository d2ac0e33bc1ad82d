//! One (depth, WOB) pair's envelope
//! ([`drillsweep_model::envelope::envelope`]), each interval checked by an
//! attractor census at its middle, into [`Row`]s; and every pair of a job on
//! the rayon pool (each pair on its own, so the rows do not depend on the
//! thread count).

use anyhow::Result;
use drillsweep_model::Params;
use drillsweep_model::bifurcation::ContinuationSettings;
use drillsweep_model::envelope::{EnvelopeClass, Interval, envelope_with};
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

/// How a pair's intervals were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Both families continued over the range at the pair itself.
    Full,
    /// Interpolated between the nodes about it ([`drillsweep_model::envelope::atlas`]).
    Tracked,
    /// One family interpolated, the other computed at the pair itself
    /// (`method_reason` says which and why).
    Mixed,
}

impl Method {
    /// The name in the tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Full => "full",
            Self::Tracked => "tracked",
            Self::Mixed => "mixed",
        }
    }
}

/// One interval with its check.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Row {
    /// The index of its pair (its sample or stretch along a well) in the
    /// job.
    pub pair: u32,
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
    /// How its intervals were obtained.
    pub method: Method,
    /// Why a pair of a tracked run was computed in full.
    pub method_reason: Option<String>,
}

/// Whether a census's attractor regimes fit a class.
fn agrees(class: EnvelopeClass, regimes: &[Regime]) -> bool {
    let normal = regimes.contains(&Regime::Normal);
    let stick = regimes.iter().any(|r| r.has_stick());
    let bounce = regimes.iter().any(|r| r.has_bounce());
    let (n, s, b) = class.expects();
    n.is_none_or(|x| x == normal) && s.is_none_or(|x| x == stick) && b.is_none_or(|x| x == bounce)
}

/// The continuation settings of the envelope's branches.
pub fn settings_of(job: &Job) -> ContinuationSettings {
    ContinuationSettings {
        from: job.rpm_from,
        to: job.rpm_to,
        rtol: ENVELOPE_RTOL,
        newton_tol: ENVELOPE_NEWTON_TOL,
        ..ContinuationSettings::default()
    }
}

/// The census check at the middle of one interval of `p`'s envelope: the
/// attractors' regimes and whether they fit the class.
fn check(job: &Job, p: &Params, iv: &Interval) -> (Option<String>, Option<bool>) {
    if job.check_starts == 0 {
        return (None, None);
    }
    let mut q = p.clone();
    q.operating.omega_mr_rad_s = rpm_to_rad_s(0.5 * (iv.rpm_from + iv.rpm_to));
    let opts = CensusOptions {
        random_starts: job.check_starts,
        seed: 1,
        early_stop: true,
    };
    match census(&Case::new(q, InitialState::Rest), &opts) {
        Ok(c) => {
            let mut r: Vec<Regime> = c.attractors.iter().map(|a| a.summary.regime).collect();
            r.retain(|r| *r != Regime::Unsettled);
            let mut names: Vec<&str> = r.iter().map(|r| r.as_str()).collect();
            names.sort_unstable();
            names.dedup();
            (Some(names.join(",")), Some(agrees(iv.class, &r)))
        }
        Err(e) => (Some(format!("census failed: {e}")), None),
    }
}

/// One pair's rows, computed in full: its intervals (each with its check)
/// or its error row.
pub fn pair(
    job: &Job,
    index: u32,
    depth_m: f64,
    wob_klbf: f64,
    given: Option<&Params>,
) -> Vec<Row> {
    // The rock of the row: the stretch's (along a well) or the job's.
    let rock = given.unwrap_or(&job.params).formation.clone();
    let fail = |e: String| {
        vec![Row {
            pair: index,
            depth_m,
            wob_klbf,
            k_c_n_per_m: rock.k_c_n_per_m,
            lithology: rock.lithology.clone(),
            interval: None,
            check_rpm: None,
            check_regimes: None,
            check_agrees: None,
            error: Some(e),
            method: Method::Full,
            method_reason: None,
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
    let settings = settings_of(job);
    let env = match envelope_with(&p, &settings, job.stick_slip_edge) {
        Ok(e) => e,
        Err(e) => return fail(e.to_string()),
    };
    env.intervals
        .iter()
        .map(|iv| {
            let (regimes, ok) = check(job, &p, iv);
            Row {
                pair: index,
                depth_m,
                wob_klbf,
                k_c_n_per_m: rock.k_c_n_per_m,
                lithology: rock.lithology.clone(),
                interval: Some(*iv),
                check_rpm: (job.check_starts > 0).then_some(0.5 * (iv.rpm_from + iv.rpm_to)),
                check_regimes: regimes,
                check_agrees: ok,
                error: None,
                method: Method::Full,
                method_reason: None,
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

/// Computes every pair in full on `threads` workers (0 or None: all
/// cores).
pub fn compute(job: &Job, threads: Option<usize>) -> Result<Vec<Row>> {
    let pool = crate::run::exec::worker_pool(threads)?;
    let pairs = pairs(job);
    Ok(pool.install(|| {
        pairs
            .par_iter()
            .enumerate()
            .map(|(i, &(d, w, p))| pair(job, i as u32, d, w, p))
            .collect::<Vec<_>>()
            .into_iter()
            .flatten()
            .collect()
    }))
}
