//! Stability of smooth drilling: the steady-rotation solution and its
//! Floquet multipliers.
//!
//! The right-hand side is periodic in t with the surface period
//! `T = 2 pi / (n_b omega_mr)`. Steady rotation is the orbit of that period
//! near the rotating start (the bit at the table speed, wound up to the
//! static torque): a fixed point of the stroboscopic map `P` over one T.
//! It is found by Newton's method on `P(y) - y = 0`, with the monodromy
//! matrix `M = dP/dy` from the variational equations `Phi' = J Phi`
//! (`J` the analytic Jacobian of [`DrillString::rhs_jac`]), integrated with
//! the state by the classical fourth-order Runge-Kutta method at a fixed
//! step (at most a twentieth of the shortest period of the case, at least
//! 64 steps per T: steady rotation is far from the stiff stick phase). The
//! eigenvalues of `M` are the Floquet multipliers; the rotation is linearly
//! stable when all lie inside the unit circle. With `s0 = 0` the system is
//! autonomous, steady rotation is an equilibrium and the multipliers are
//! `exp(lambda T)` of its eigenvalues `lambda`.
//!
//! The solution is accepted only as smooth drilling: the bit never slower
//! than the stick speed over the period.

use std::f64::consts::PI;

use nalgebra::Matrix4;
use serde::{Deserialize, Serialize};

use crate::params::Params;
use crate::start::{InitialState, initial_state};
use crate::system::{DrillString, State};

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
}

/// State and monodromy after one surface period from `y` at `t0`.
fn flow_with_variations(
    sys: &DrillString,
    t0: f64,
    y: State,
    period: f64,
    n: usize,
) -> (State, Matrix4<f64>, f64) {
    let h = period / n as f64;
    let mut y = y;
    let mut phi = Matrix4::<f64>::identity();
    let mut w_min = y[3];
    let f = |t: f64, y: &State, phi: &Matrix4<f64>| {
        let (f, j, _) = sys.rhs_jac(t, y);
        (f, j * phi)
    };
    for i in 0..n {
        let t = t0 + i as f64 * h;
        let (k1, l1) = f(t, &y, &phi);
        let (k2, l2) = f(t + 0.5 * h, &(y + 0.5 * h * k1), &(phi + 0.5 * h * l1));
        let (k3, l3) = f(t + 0.5 * h, &(y + 0.5 * h * k2), &(phi + 0.5 * h * l2));
        let (k4, l4) = f(t + h, &(y + h * k3), &(phi + h * l3));
        y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        phi += h / 6.0 * (l1 + 2.0 * l2 + 2.0 * l3 + l4);
        w_min = w_min.min(y[3]);
    }
    (y, phi, w_min)
}

/// The steady-rotation solution of `p` by Newton shooting on the
/// stroboscopic map, and its stability; `None` where Newton does not
/// converge in 20 iterations or the solution sticks (slower than
/// `stick_speed_rad_s`).
pub fn rotation_stability(p: &Params, stick_speed_rad_s: f64) -> Option<RotationStability> {
    let sys = DrillString::new(p, 0.0);
    let (mut y, _) = initial_state(p, &InitialState::Rotating);
    let w_forcing = sys.n_b * sys.omega_rad_s;
    if w_forcing.is_nan() || w_forcing <= 0.0 {
        return None;
    }
    let period = 2.0 * PI / w_forcing;
    let sc = sys.scales();
    let w_max = sc.w_axial_rad_s.max(sc.w_tors_rad_s).max(w_forcing);
    let n = ((period * w_max / (2.0 * PI) * 20.0).ceil() as usize).max(64);
    // Newton scaled like the settling section.
    let scale = sc.state(sys.omega_rad_s);
    for it in 1..=20 {
        let (y1, m, w_min) = flow_with_variations(&sys, 0.0, y, period, n);
        let r = y1 - y;
        let res = r.component_div(&scale).amax();
        if !res.is_finite() {
            return None;
        }
        if res < 1e-10 {
            if w_min <= stick_speed_rad_s {
                return None;
            }
            let max_multiplier = m
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            return Some(RotationStability {
                stable: max_multiplier < 1.0,
                max_multiplier,
                bit_speed_min_rad_s: w_min,
                iterations: it,
            });
        }
        let a = m - Matrix4::identity();
        let dy = a.lu().solve(&(-r))?;
        y += dy;
    }
    None
}
