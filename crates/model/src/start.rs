//! How a run starts: from rest, rotating, or a given state (continuation).

use serde::{Deserialize, Serialize};

use crate::params::Params;
use crate::system::{DrillString, State};

/// The state of the string at an instant, enough to continue a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BitState {
    /// Axial displacement x, m.
    pub x_m: f64,
    /// Axial velocity x', m/s.
    pub v_m_s: f64,
    /// Twist phi - phi_mr, rad (negative when the table leads the bit).
    pub twist_rad: f64,
    /// Bit speed phi', rad/s.
    pub phi_dot_rad_s: f64,
    /// Rotary-table angle modulo 2 pi, rad (keeps the phase of the surface
    /// profile `s0 sin(n_b phi)` across a continuation).
    pub phi_mr_rad: f64,
}

/// How a run starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialState {
    /// The bit rests on the rock at its static penetration (WOB = F_b), the
    /// string untwisted and still; the table starts turning at omega_mr.
    Rest,
    /// The bit turns at omega_mr, the string wound up to the static torque
    /// `k_t theta = -(TOB(F_b, omega_mr) + c_t omega_mr)`.
    Rotating,
    /// A given state (continuation from a previous run).
    Given(BitState),
}

/// The initial state vector and table angle of a start.
pub fn initial_state(p: &Params, start: &InitialState) -> (State, f64) {
    let sys = DrillString::new(p, 0.0);
    let x_s = sys.static_x_m();
    match start {
        InitialState::Rest => (State::new(x_s, 0.0, 0.0, 0.0), 0.0),
        InitialState::Rotating => (
            State::new(x_s, 0.0, sys.static_twist_rad(), sys.omega_rad_s),
            0.0,
        ),
        InitialState::Given(s) => (
            State::new(s.x_m, s.v_m_s, s.twist_rad, s.phi_dot_rad_s),
            s.phi_mr_rad,
        ),
    }
}
