//! What a settled run can decide: a run sitting on linearly unstable
//! steady rotation is no attractor (the simulator kicks it off, see
//! [`crate::simulate::simulate`]), and a smooth oscillation about weakly
//! damped stable rotation still there at the cap cannot be told from that
//! slow transient ([`undecided`]).

use crate::case::{Case, Summary};
use crate::observe::Regime;
use crate::settle::{AttractorKind, WindowMode};
use crate::stability::RotationStability;

/// The slowest decay time of an oscillation about linearly stable steady
/// rotation, s, where it is longer than a third of the settled window's
/// cap: a smooth oscillation that has not died out by the cap may be that
/// transient, not an attractor (it decays by less than e^-3 over the cap).
pub fn undecidable_decay_s(case: &Case, rotation: Option<RotationStability>) -> Option<f64> {
    let r = rotation.filter(|r| r.stable && r.max_multiplier > 0.0)?;
    let tau = r.period_s / -r.max_multiplier.ln();
    (tau.is_finite() && tau > case.window.settle.max_duration_s / 3.0).then_some(tau)
}

/// Whether a settled summary is a smooth oscillation the run cannot tell
/// from a slow transient towards stable steady rotation (see
/// [`undecidable_decay_s`]): its decay time if so.
pub fn undecided(case: &Case, s: &Summary, rotation: Option<RotationStability>) -> Option<f64> {
    let omega = case.params.operating.omega_mr_rad_s;
    if case.window.mode != WindowMode::Settled
        || !s.settling.kind.is_settled()
        || s.regime != Regime::Normal
        || on_steady_rotation(s, omega)
    {
        return None;
    }
    undecidable_decay_s(case, rotation)
}

/// A settled smooth oscillation the run cannot decide becomes `unsettled`
/// with its reason.
pub(crate) fn decide(case: &Case, mut s: Summary) -> Summary {
    if let Some(tau) = undecided(case, &s, s.rotation) {
        s.settling.kind = AttractorKind::Unsettled;
        s.settling.undecided_decay_s = Some(tau);
        s.regime = Regime::Unsettled;
    }
    s
}

/// The kick, as a fraction of the table speed, added to the bit speed of a
/// run found sitting on linearly unstable steady rotation: large enough to
/// leave it within a few hundred surface periods at the weakest
/// instability the Floquet test resolves, small enough not to jump over a
/// nearby attractor's basin (the census groups bit-speed ranges to
/// [`crate::settle::SAME_SPEED`], twice this).
pub const UNSTABLE_ROTATION_KICK: f64 = 0.01;

/// Whether a summary is smooth rotation at the table speed: regime normal
/// and the bit speed within [`crate::settle::SAME_SPEED`] of the table
/// speed all along.
pub fn on_steady_rotation(s: &Summary, omega_rad_s: f64) -> bool {
    s.regime == Regime::Normal
        && crate::settle::about_table_speed(
            s.bit_speed_min_rad_s,
            s.bit_speed_max_rad_s,
            omega_rad_s,
        )
}
