//! Where the lobed model's stick-slip ends, located by runs of the lobed
//! model itself: the stick-slip edge where its tori cannot be followed to
//! their end ([`super::StickSlipEdge::Runs`], and the fallback of
//! [`super::StickSlipEdge::Torus`]).
//!
//! The lobes turn the flat model's stick-slip cycle into a torus that ends
//! below the flat cycles' fold. Where that torus can be continued, its end
//! is exact ([`super::stable_torus_end`]). On a deep string over stiff
//! rock it often cannot: on Volve F-5 at 3,700 m, 15.7 klbf, k_c 4.6e7
//! the torus's circle loses its smoothness before `s0` reaches the case's
//! 1e-5 m, even with 61 points (docs/envelope.md). Runs still see the
//! stick-slip there, and they cost milliseconds. So the edge is searched
//! from the flat fold down: at each speed, a run from rest and a run
//! started on the flat model's stable cycle nearest that speed. The first
//! speed where either run is in stick-slip (its settled regime, or the
//! regime that persisted to the cap) is the lower end of a bracket, and
//! the bracket is bisected.
//!
//! It is a bound from below of where a stable stick-slip motion exists:
//! a thin basin near the end can hold neither start. Measured at 1800 m,
//! 10 klbf, k_c 1.09e7: 132.19 rpm, against the tori's end at 132.21 rpm;
//! along Volve F-5 censuses still find stick-slip up to a few rpm above it
//! (docs/envelope.md).

use crate::bifurcation::Branch;
use crate::params::Params;
use crate::simulate::{Case, InitialState, simulate};
use crate::start::BitState;
use crate::units::rpm_to_rad_s;

/// The scan's step down from the flat fold, as a fraction of its speed:
/// the lobed end lay 3 % below it at 1800 m, 10 klbf, and up to 16 %
/// below it along Volve F-5, so 0.5 % takes 6 to 32 steps.
pub const RUNS_STEP: f64 = 0.005;

/// How far below the flat fold the scan goes, as a fraction of its speed.
/// Past that the runs show no end near the fold, and the flat fold stays.
pub const RUNS_DOWN_TO: f64 = 0.5;

/// The bracket's width where the bisection stops, rpm.
pub const RUNS_BRACKET_RPM: f64 = 0.01;

/// Whether runs of `base` at `rpm` stick-slip: a run from rest, and with
/// `cycles` one from their stable cycle nearest `rpm` (its state on the
/// section `w = omega_mr`, the surface's phase 0). A run that fails
/// counts as no stick-slip.
fn sticks(base: &Params, cycles: Option<&Branch>, rpm: f64) -> bool {
    let mut p = base.clone();
    p.operating.omega_mr_rad_s = rpm_to_rad_s(rpm);
    let on_cycle = cycles
        .into_iter()
        .flat_map(|c| &c.points)
        .filter(|c| c.stable)
        .min_by(|a, b| {
            (a.param_value - rpm)
                .abs()
                .total_cmp(&(b.param_value - rpm).abs())
        })
        .map(|c| {
            InitialState::Given(BitState {
                x_m: c.state[0],
                v_m_s: c.state[1],
                twist_rad: c.state[2],
                phi_dot_rad_s: p.operating.omega_mr_rad_s,
                phi_mr_rad: 0.0,
            })
        });
    std::iter::once(InitialState::Rest)
        .chain(on_cycle)
        .any(|start| {
            simulate(&Case::new(p.clone(), start), None).is_ok_and(|s| {
                s.regime.has_stick()
                    || s.settling
                        .persistent
                        .as_ref()
                        .is_some_and(|q| q.regime.has_stick())
            })
        })
}

/// Where runs of the lobed model `base` stop stick-slipping below the
/// flat cycles' fold `flat_fold`, rpm (from rest, and with `cycles`, the
/// flat cycles, from the stable one nearest each speed as well):
/// the highest speed found with stick-slip, to [`RUNS_BRACKET_RPM`].
/// None where runs stick-slip at the flat fold itself (no end below it),
/// and where they do not stick-slip anywhere down to [`RUNS_DOWN_TO`]
/// below it.
pub fn lobed_end_by_runs(base: &Params, cycles: Option<&Branch>, flat_fold: f64) -> Option<f64> {
    if !(flat_fold.is_finite() && flat_fold > 0.0) || sticks(base, cycles, flat_fold) {
        return None;
    }
    let step = RUNS_STEP * flat_fold;
    let bottom = (1.0 - RUNS_DOWN_TO) * flat_fold;
    let mut hi = flat_fold;
    let mut lo = hi - step;
    while !sticks(base, cycles, lo) {
        hi = lo;
        lo -= step;
        if lo < bottom {
            return None;
        }
    }
    while hi - lo > RUNS_BRACKET_RPM {
        let mid = 0.5 * (lo + hi);
        if sticks(base, cycles, mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(lo)
}
