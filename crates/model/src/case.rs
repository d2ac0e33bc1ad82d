//! What defines one run and what it reduces to: the [`Case`] (parameters,
//! start, [`Window`], solver, criteria), the [`SimError`] of a case that
//! cannot run and the [`Summary`] of one that did.

use serde::{Deserialize, Serialize};

use crate::integrate::{SolveError, SolverOptions, SolverStats};
use crate::observe::{Criteria, Regime};
use crate::params::{ParamError, Params};
use crate::settle::{Settle, Settling, WindowMode};
use crate::stability::RotationStability;
use crate::start::{BitState, InitialState};

/// What is simulated of a case and which part is summarised.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Window {
    /// Settled (default) or fixed.
    #[serde(default)]
    pub mode: WindowMode,
    /// Fixed mode: total simulated time, s (paper: 200 s).
    pub duration_s: f64,
    /// Fixed mode: transient discarded before the summary, s (paper: 150 s).
    pub transient_s: f64,
    /// Settled mode: the settling detection.
    #[serde(default)]
    pub settle: Settle,
}

impl Default for Window {
    /// The settled mode with its defaults.
    fn default() -> Self {
        Self {
            mode: WindowMode::Settled,
            ..Self::paper()
        }
    }
}

impl Window {
    /// The paper's window: 200 s, summarised from 150 s (fixed mode).
    pub fn paper() -> Self {
        Self::fixed(200.0, 150.0)
    }

    /// A fixed window of `duration_s`, summarised after `transient_s`.
    pub fn fixed(duration_s: f64, transient_s: f64) -> Self {
        Self {
            mode: WindowMode::Fixed,
            duration_s,
            transient_s,
            settle: Settle::default(),
        }
    }
}

/// Everything that defines one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// Model parameters.
    pub params: Params,
    /// Initial state.
    pub start: InitialState,
    /// Time window.
    pub window: Window,
    /// Solver options.
    pub solver: SolverOptions,
    /// Classification thresholds.
    pub criteria: Criteria,
}

impl Case {
    /// A case with default window, solver and criteria.
    pub fn new(params: Params, start: InitialState) -> Self {
        Self {
            params,
            start,
            window: Window::default(),
            solver: SolverOptions::default(),
            criteria: Criteria::default(),
        }
    }
}

/// Why a case could not be simulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A parameter is invalid.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The window is invalid.
    #[error("window: {0}")]
    Window(&'static str),
    /// A solver option is invalid.
    #[error("solver: {0}")]
    Solver(&'static str),
    /// A classification threshold is invalid.
    #[error("criteria: {0}")]
    Criteria(&'static str),
    /// The integration failed.
    #[error("integration failed: {0}")]
    Solve(#[from] SolveError),
}

/// The steady-state summary of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Regime.
    pub regime: Regime,
    /// Stick-slip seen in the window.
    pub stick: bool,
    /// Bit-bounce seen in the window.
    pub bounce: bool,
    /// Fraction of the window with `phi' <= stick speed`.
    pub stick_fraction: f64,
    /// Fraction of the window with `x <= s0 sin(n_b phi)`.
    pub bounce_fraction: f64,
    /// Stick-slip severity `(max phi' - min phi') / (2 omega_mr)`.
    pub ssi: f64,
    /// Entries into stick in the window.
    pub stick_events: u64,
    /// Losses of contact in the window.
    pub contact_losses: u64,
    /// Local maxima of x in the window, m, in time order.
    pub x_max_m: Vec<f64>,
    /// Times of those maxima, s.
    pub x_max_t_s: Vec<f64>,
    /// Smallest bit speed, rad/s.
    pub bit_speed_min_rad_s: f64,
    /// Largest bit speed, rad/s.
    pub bit_speed_max_rad_s: f64,
    /// Mean bit speed, rad/s.
    pub bit_speed_mean_rad_s: f64,
    /// Smallest gap `x - s0 sin(n_b phi)`, m (negative: the bit left the rock).
    pub min_gap_m: f64,
    /// Mean weight on bit, N.
    pub wob_mean_n: f64,
    /// Mean torque on bit, N m.
    pub tob_mean_n_m: f64,
    /// Mean rotary power at the bit, W.
    pub bit_power_mean_w: f64,
    /// Rate of penetration: time mean of eq. 8 with the instantaneous WOB
    /// and bit speed (zero off bottom and in stick), m/h.
    pub rop_m_per_h: f64,
    /// Eq. 8 at the nominal operating point, m/h.
    pub rop_nominal_m_per_h: f64,
    /// Mechanical specific energy `WOB/A + P/(A ROP)` with A the hole area
    /// and P the mean bit power (`2 pi N T` for a steady torque), Pa.
    /// `None` when the bit does not drill (ROP = 0).
    pub mse_pa: Option<f64>,
    /// Solver work.
    pub stats: SolverStats,
    /// State at the end of the run (for continuation).
    pub final_state: BitState,
    /// What the settling detection found, and the summarised window.
    pub settling: Settling,
    /// The steady-rotation solution and its Floquet stability (None where
    /// Newton shooting finds no smooth rotation).
    pub rotation: Option<RotationStability>,
    /// Scaled section points on the attractor (settled window; empty in the
    /// fixed one, and for a quiet or unsettled motion): what a continued
    /// depth ([`crate::simulate_continued`]) and a census start compare themselves
    /// with.
    #[serde(skip)]
    pub section: Vec<[f64; 3]>,
}

/// Longest simulated time a window may ask for, s (about 28 hours of
/// drilling: a guard against typos such as `1e9`).
pub const MAX_SIMULATED_S: f64 = 1e5;

impl Window {
    /// Checks the window; the message names the field.
    pub fn check(&self) -> Result<(), &'static str> {
        match self.mode {
            WindowMode::Fixed => {
                if !(self.duration_s.is_finite()
                    && self.duration_s > 0.0
                    && self.duration_s <= MAX_SIMULATED_S)
                {
                    return Err("duration_s must be a number > 0 and at most 1e5 s");
                }
                if !(self.transient_s.is_finite()
                    && self.transient_s >= 0.0
                    && self.transient_s < self.duration_s)
                {
                    return Err("transient_s must be >= 0 and less than duration_s");
                }
                Ok(())
            }
            WindowMode::Settled => {
                self.settle.check()?;
                if self.settle.max_duration_s > MAX_SIMULATED_S {
                    return Err("settle.max_duration_s must be at most 1e5 s");
                }
                if self.settle.chaos_confirm_to_s > MAX_SIMULATED_S {
                    return Err("settle.chaos_confirm_to_s must be at most 1e5 s");
                }
                Ok(())
            }
        }
    }
}
