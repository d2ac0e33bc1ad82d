//! Stability of smooth drilling: the steady-rotation solution and its
//! Floquet multipliers.
//!
//! The right-hand side is periodic in t with the surface period
//! `T = 2 pi / (n_b omega_mr)`. Steady rotation is the orbit of that period
//! near the rotating start (the bit at the table speed, wound up to the
//! static torque): a fixed point of the stroboscopic map `P` over one T.
//! It is found by Newton's method on `P(y) - y = 0`, with the monodromy
//! matrix `M = dP/dy` from the variational equations `Phi' = J Phi`
//! (`J` the analytic Jacobian of [`crate::system::DrillString::rhs_jac`]):
//! the very problem the bifurcation engine continues
//! ([`crate::bifurcation::problems::Forced`]), so the shooting is written
//! once. The eigenvalues of `M` are the Floquet multipliers; the rotation
//! is linearly stable when all lie inside the unit circle. With `s0 = 0`
//! the system is autonomous, steady rotation is an equilibrium
//! ([`crate::bifurcation::problems::Equilibrium`]) and the multipliers are
//! `exp(lambda T)` of its eigenvalues `lambda`.
//!
//! The solution is accepted only as smooth drilling: the bit never slower
//! than the stick speed over the period.

use serde::{Deserialize, Serialize};

use crate::params::Params;

/// The steady-rotation solution of a case and its stability.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RotationStability {
    /// Whether every Floquet multiplier lies inside the unit circle.
    pub stable: bool,
    /// The largest modulus of the Floquet multipliers.
    pub max_multiplier: f64,
    /// The smallest bit speed over the period, rad/s.
    pub bit_speed_min_rad_s: f64,
    /// Newton iterations taken.
    pub iterations: u32,
    /// The orbit's state `(x m, x' m/s, twist rad, phi' rad/s)` where the
    /// table angle is a whole number of surface periods (`n_b phi_mr` a
    /// multiple of 2 pi); the equilibrium where `s0 = 0`.
    pub state: [f64; 4],
    /// The surface period `2 pi / (n_b omega_mr)`, s: the orbit's period,
    /// over which the multipliers are taken.
    pub period_s: f64,
    /// The argument of the largest multiplier, rad in [0, pi]: how far the
    /// slowest mode turns per period (0 for a real multiplier).
    pub max_multiplier_angle_rad: f64,
}

/// The steady-rotation solution of `p` and its stability: Newton on the
/// problem the continuation follows
/// ([`crate::bifurcation::steady_rotation_at`]: the equilibrium where
/// `s0 = 0`, the stroboscopic map of the surface period otherwise, with the
/// monodromy from the variational equations at rtol 1e-9); `None` where
/// Newton does not converge or the solution sticks (slower than
/// `stick_speed_rad_s`).
pub fn rotation_stability(p: &Params, stick_speed_rad_s: f64) -> Option<RotationStability> {
    let pt = crate::bifurcation::steady_rotation_at(p, 1e-9, stick_speed_rad_s)?;
    if pt.bit_speed_min_rad_s <= stick_speed_rad_s {
        return None;
    }
    let angle = pt
        .multipliers
        .iter()
        .max_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)))
        .map_or(0.0, |m| m.1.atan2(m.0).abs());
    Some(RotationStability {
        stable: pt.stable,
        max_multiplier: pt.max_multiplier,
        bit_speed_min_rad_s: pt.bit_speed_min_rad_s,
        iterations: pt.newton_iterations,
        state: pt.state,
        period_s: pt.period_s,
        max_multiplier_angle_rad: angle,
    })
}
