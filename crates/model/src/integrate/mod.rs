//! Adaptive integrators for the drill-string equations, with dense output
//! for event location.
//!
//! Three methods are offered, and [`Method::Auto`] (the default) that picks
//! per step between an explicit one and RODAS4 (see the crate docs for the
//! measurements that chose it):
//! - [`Method::Rodas4`]: the 6-stage, order-4(3), L-stable, stiffly accurate
//!   Rosenbrock method of Hairer and Wanner (`rodas.f`, METH = 1), with the
//!   analytic 4x4 Jacobian of [`DrillString::rhs_jac`] and an LU on
//!   nalgebra's stack matrices. It steps through the stiff stick phase
//!   (eigenvalue near -1e4 1/s) at the accuracy-limited step.
//! - [`Method::Dopri5`]: the explicit Dormand-Prince 5(4) pair. Cheap per
//!   step, but stability-limited during stick.
//! - [`Method::Dop853`]: the explicit Dormand-Prince 8(5,3) method, twelve
//!   evaluations per step and far fewer steps at tight tolerances.
//!
//! All hand every accepted step to a [`StepObserver`] as a [`Step`]: the two
//! end points with their derivatives and the method's dense-output terms,
//! which define the interpolant (the cubic Hermite for RODAS4, fourth order
//! for Dormand-Prince 5, seventh for DOP853). Observers locate events on it by
//! root finding. No step allocates.

mod dop853;
pub(crate) mod dopri5;
mod rodas4;
mod step;

pub use step::Step;

use serde::{Deserialize, Serialize};

use crate::system::{DrillString, State};

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Per step: the explicit method [`SolverOptions::auto_explicit`] where
    /// it is stable at the step the error control asks for, RODAS4 where the
    /// stick phase makes the problem stiff (`h |df_w/dw|`, at the step's
    /// start or at the bit speed nearest zero the step may reach, above the
    /// explicit method's stability limit on the negative real axis, with a
    /// margin: 3 for Dormand-Prince 5, 5.5 for DOP853). **Default** (see
    /// the crate docs for the measurements).
    Auto,
    /// Rosenbrock RODAS4 with analytic Jacobian (stiff) on every step.
    Rodas4,
    /// Dormand-Prince 5(4) (explicit) on every step.
    Dopri5,
    /// Dormand-Prince 8(5,3) (explicit) on every step.
    Dop853,
}

/// The explicit method that [`Method::Auto`] uses on non-stiff steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Explicit {
    /// Dormand-Prince 5(4).
    Dopri5,
    /// Dormand-Prince 8(5,3).
    Dop853,
}

impl From<Explicit> for Stepper {
    fn from(e: Explicit) -> Self {
        match e {
            Explicit::Dopri5 => Self::Dopri5,
            Explicit::Dop853 => Self::Dop853,
        }
    }
}

/// Tolerances and limits of the step-size control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverOptions {
    /// Method.
    pub method: Method,
    /// The explicit method of [`Method::Auto`].
    pub auto_explicit: Explicit,
    /// What `rtol` is relative to.
    pub error_scale: ErrorScale,
    /// Relative tolerance (dimensionless). The default 3e-5, with
    /// [`Method::Auto`] on DOP853, the step error scale and a cap of half
    /// the shortest period, is the configuration with the smallest worst
    /// time over the floor on the four paper points among the 220 that
    /// `--bin floor` tries which give every paper point's summary to the
    /// stated accuracy (1e-7 m on the mean x maximum, 1e-3 on the severity
    /// and the time fractions) and the stick-slip and bit-bounce references
    /// their regime (and the first its fractions to 1e-3).
    pub rtol: f64,
    /// Absolute tolerance on x, m.
    pub atol_x_m: f64,
    /// Absolute tolerance on x', m/s.
    pub atol_v_m_s: f64,
    /// Absolute tolerance on the twist phi - phi_mr, rad.
    pub atol_twist_rad: f64,
    /// Absolute tolerance on phi', rad/s.
    pub atol_w_rad_s: f64,
    /// Largest step, s, as a fraction of the shortest period of the case
    /// (free axial, in-contact axial, torsional, and one surface peak). The
    /// cap keeps events from hiding inside one step: the observers look for
    /// sign changes on each half of a step, so the default 1/2 keeps every
    /// half within a quarter of the shortest period (at most one crossing of
    /// an event function that oscillates with it).
    pub max_step_period_fraction: f64,
    /// First trial step, s.
    pub initial_step_s: f64,
    /// Most steps (accepted and rejected) before giving up.
    pub max_steps: u64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            auto_explicit: Explicit::Dop853,
            error_scale: ErrorScale::Step,
            rtol: 3e-5,
            atol_x_m: 1e-10,
            atol_v_m_s: 1e-9,
            atol_twist_rad: 1e-8,
            atol_w_rad_s: 1e-7,
            max_step_period_fraction: 0.5,
            initial_step_s: 1e-5,
            max_steps: 20_000_000,
        }
    }
}

impl SolverOptions {
    /// Checks the options; the message names the field.
    pub fn check(&self) -> Result<(), &'static str> {
        if !(self.rtol.is_finite() && self.rtol > 0.0 && self.rtol < 1.0) {
            return Err("rtol must be in (0, 1)");
        }
        let atol = [
            self.atol_x_m,
            self.atol_v_m_s,
            self.atol_twist_rad,
            self.atol_w_rad_s,
        ];
        if atol.iter().any(|a| !(a.is_finite() && *a > 0.0)) {
            return Err(
                "absolute tolerances (atol_x_m, atol_v_m_s, atol_twist_rad, atol_w_rad_s) must be finite and > 0",
            );
        }
        if !(self.max_step_period_fraction.is_finite() && self.max_step_period_fraction > 0.0) {
            return Err("max_step_period_fraction must be a finite number > 0");
        }
        if !(self.initial_step_s.is_finite() && self.initial_step_s > 0.0) {
            return Err("initial_step_s must be a finite number > 0");
        }
        if self.max_steps == 0 {
            return Err("max_steps must be >= 1");
        }
        Ok(())
    }

    fn atol(&self) -> State {
        State::new(
            self.atol_x_m,
            self.atol_v_m_s,
            self.atol_twist_rad,
            self.atol_w_rad_s,
        )
    }
}

/// What the relative tolerance is relative to, per state component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorScale {
    /// `max(|y0|, |y1|)` of the step (Hairer's codes). **Default.** An
    /// oscillating component passing through zero (the axial velocity,
    /// once per period) gets a tolerance that shrinks to its absolute
    /// tolerance there; without the PI control of the step size that made a
    /// fifth of the explicit steps fail.
    Step,
    /// The largest `|y|` the component has had so far in the run (as in
    /// RKSUITE): relative to the amplitude of the motion, the same at every
    /// phase. With Dormand-Prince 5 it takes fewer steps than `Step` at the
    /// same accuracy of the summaries; with DOP853 and the PI control it
    /// needs a tighter rtol for the same accuracy at 1600 m, and it loosens
    /// the control of the bit speed in stick, where w is near zero but its
    /// largest value is twice the rotary speed (the stick fraction of the
    /// stick-slip reference is off by 1e-3 at rtol 1e-5; measured by `--bin
    /// floor`), so it is not the default.
    RunningMax,
}

/// Work done by a solver.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Jacobian evaluations.
    pub jac_evals: u64,
    /// LU decompositions.
    pub lu_decomps: u64,
}

/// Why an integration stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
pub enum SolveError {
    /// The state or its derivative stopped being finite.
    #[error("non-finite state at t = {t_s} s")]
    NonFinite {
        /// Time, s.
        t_s: f64,
    },
    /// The step size fell below the round-off of t.
    #[error("step size underflow at t = {t_s} s (h = {h_s} s)")]
    StepSizeTooSmall {
        /// Time, s.
        t_s: f64,
        /// Step, s.
        h_s: f64,
    },
    /// More than `max_steps` steps.
    #[error("too many steps ({steps}) at t = {t_s} s of the window")]
    TooManySteps {
        /// Time, s.
        t_s: f64,
        /// Steps taken.
        steps: u64,
    },
    /// The Newton-free Rosenbrock matrix was singular.
    #[error("singular iteration matrix at t = {t_s} s")]
    Singular {
        /// Time, s.
        t_s: f64,
    },
}

/// Receives every accepted step, in order.
pub trait StepObserver {
    /// Called once per accepted step that ends at or after [`Self::needed_from_s`].
    fn step(&mut self, sys: &DrillString, step: &Step);

    /// The observer needs no step that ends before this time, s: the
    /// integrator skips their dense output and the call (the transient).
    fn needed_from_s(&self) -> f64 {
        f64::NEG_INFINITY
    }

    /// Whether this step needs DOP853's dense output (seventh order, three
    /// more right-hand sides), asked before it is computed (a DOP853 step's
    /// `tail` is then zero: the cubic Hermite interpolant of its ends). An
    /// observer that needs the interpolant only near an event says no
    /// elsewhere and is then called with the Hermite cubic. Default: yes.
    fn needs_dense(&self, _step: &Step) -> bool {
        true
    }

    /// Whether the observer has seen enough: the integration stops after
    /// the step that made this true (settling detection).
    fn done(&self) -> bool {
        false
    }
}

impl<A: StepObserver, B: StepObserver> StepObserver for (A, B) {
    fn step(&mut self, sys: &DrillString, step: &Step) {
        if step.t1 >= self.0.needed_from_s() {
            self.0.step(sys, step);
        }
        if step.t1 >= self.1.needed_from_s() {
            self.1.step(sys, step);
        }
    }

    fn needed_from_s(&self) -> f64 {
        self.0.needed_from_s().min(self.1.needed_from_s())
    }

    fn needs_dense(&self, step: &Step) -> bool {
        (step.t1 >= self.0.needed_from_s() && self.0.needs_dense(step))
            || (step.t1 >= self.1.needed_from_s() && self.1.needs_dense(step))
    }

    fn done(&self) -> bool {
        self.0.done() || self.1.done()
    }
}

/// An observer that may be absent (then it sees nothing and never stops
/// the run).
impl<O: StepObserver> StepObserver for Option<O> {
    fn step(&mut self, sys: &DrillString, step: &Step) {
        if let Some(o) = self {
            o.step(sys, step);
        }
    }

    fn needed_from_s(&self) -> f64 {
        self.as_ref().map_or(f64::INFINITY, O::needed_from_s)
    }

    fn needs_dense(&self, step: &Step) -> bool {
        self.as_ref().is_some_and(|o| o.needs_dense(step))
    }

    fn done(&self) -> bool {
        self.as_ref().is_some_and(O::done)
    }
}

impl<O: StepObserver + ?Sized> StepObserver for &mut O {
    fn step(&mut self, sys: &DrillString, step: &Step) {
        (**self).step(sys, step);
    }

    fn needed_from_s(&self) -> f64 {
        (**self).needed_from_s()
    }

    fn needs_dense(&self, step: &Step) -> bool {
        (**self).needs_dense(step)
    }

    fn done(&self) -> bool {
        (**self).done()
    }
}

/// The inverse of each component's tolerance scale, `1 / (atol + rtol
/// max(|y0|, |y1|, m))` with `m` the running magnitude (zero for
/// [`ErrorScale::Step`]).
#[inline]
fn inv_scale(y0: &State, y1: &State, mag: &State, rtol: f64, atol: &State) -> State {
    State::from_fn(|k, _| 1.0 / (atol[k] + rtol * y0[k].abs().max(y1[k].abs()).max(mag[k])))
}

/// Square of the weighted RMS norm of `err` (`inv_sc`: inverse scales).
/// The driver works with squared norms: the acceptance test and the step
/// proposal need no square root.
#[inline]
fn rms_norm_sq(err: &State, inv_sc: &State) -> f64 {
    let mut s = 0.0;
    for k in 0..4 {
        let e = err[k] * inv_sc[k];
        s += e * e;
    }
    s / 4.0
}

/// A stepper's embedded error estimate, before scaling.
enum ErrorEstimate {
    /// One estimate (RODAS4, Dormand-Prince 5).
    One(State),
    /// DOP853's fifth- and third-order estimates.
    Dop853(State, State),
}

/// Which method takes a step, and so which error exponent proposes the next.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Stepper {
    Rodas4,
    Dopri5,
    Dop853,
}

impl Stepper {
    /// Exponents `(a, b)` of the step-size control (see
    /// [`Stepper::accepted_factor`]).
    fn control_exponents(self) -> (f64, f64) {
        match self {
            Self::Rodas4 => (0.25, 0.0),
            Self::Dopri5 => (0.25, 0.08),
            Self::Dop853 => (0.125, 0.04),
        }
    }

    /// `h |df_w/dw|` above which a step counts as stiff for an explicit
    /// method: its stability limit on the negative real axis (3.3 for
    /// Dormand-Prince 5, 6.1 for DOP853) with a margin.
    fn stiff_limit(self) -> f64 {
        match self {
            Self::Dopri5 => 3.0,
            Self::Dop853 => 5.5,
            Self::Rodas4 => f64::INFINITY,
        }
    }

    /// Factor by which to scale the step after an accepted step of error
    /// norm `err` (given as `ln_err`; the previous accepted one, at least
    /// 1e-4, as `ln_err_prev`): the PI control of
    /// Gustafsson as in Hairer's codes, `0.9 err^-(a - 0.75 b) err_prev^b`
    /// clamped to [0.2, 5] (to 1 right after a rejection). `a` is 1/(q+1)
    /// for an error estimate of order q (DOP853: 7; RODAS4: 3); for
    /// Dormand-Prince 5 (order 4) `a` = 1/4 rather than 1/5, measured to take
    /// fewer evaluations here. `b` is 0.04 for DOP853 and 0.08 for
    /// Dormand-Prince 5 (0 for RODAS4, plain I control): with `b` = 0 a
    /// fifth of the explicit steps were rejected, because the local error of
    /// an oscillation varies with its phase by more than a factor of ten
    /// from one step to the next (measured by `--bin floor`).
    #[inline]
    fn accepted_factor(self, ln_err: f64, ln_err_prev: f64, rejected_last: bool) -> f64 {
        let (a, b) = self.control_exponents();
        // One exponential instead of two powers (ln_err = -inf gives +inf
        // here, 5 after the clamp).
        let fac = 0.9 * (b * ln_err_prev - (a - 0.75 * b) * ln_err).exp();
        let hi = if rejected_last { 1.0 } else { 5.0 };
        fac.clamp(0.2, hi)
    }

    /// Factor by which to shrink the step after a rejection: `0.9 err^-a`,
    /// at least 0.2.
    #[inline]
    fn rejected_factor(self, ln_err: f64) -> f64 {
        let (a, _) = self.control_exponents();
        (0.9 * (-a * ln_err).exp()).clamp(0.2, 1.0)
    }
}

/// Integrates `sys` from `(t0, y0)` to `t_end`, calling `obs` on every
/// accepted step, or until `obs` is [`StepObserver::done`]. `h_max` is the
/// largest step, s. Returns the final time and state.
///
/// One driver serves all methods: each step is taken by Dormand-Prince 5,
/// DOP853 or RODAS4 (as the method says, or for [`Method::Auto`] by the
/// stiffness test on the current step), then accepted or rejected on its own
/// embedded error estimate, and the next step size is proposed from it.
#[allow(clippy::too_many_arguments)]
pub fn integrate(
    sys: &DrillString,
    opts: &SolverOptions,
    h_max: f64,
    t0: f64,
    y0: State,
    t_end: f64,
    obs: &mut impl StepObserver,
    stats: &mut SolverStats,
) -> Result<(f64, State), SolveError> {
    let ctl = Control::new(opts);
    // The stepper of non-stiff steps (all steps but for Rodas4 and Auto).
    let explicit = match opts.method {
        Method::Rodas4 => Stepper::Rodas4,
        Method::Dopri5 => Stepper::Dopri5,
        Method::Dop853 => Stepper::Dop853,
        Method::Auto => Stepper::from(opts.auto_explicit),
    };
    let stiff_limit = explicit.stiff_limit();
    let (mut t, mut y) = (t0, y0);
    let mut f0 = sys.rhs(t, &y);
    stats.rhs_evals += 1;
    let mut h = opts.initial_step_s.min(h_max);
    let mut rejected_last = false;
    let mut ln_err_prev = LN_ERR_FLOOR;
    // DOP853's stages, reused by every step (its dense output reads them).
    let mut stages: dop853::Stages = [State::zeros(); 13];
    let running = opts.error_scale == ErrorScale::RunningMax;
    let mut mag = if running { y.abs() } else { State::zeros() };
    while t < t_end {
        let last = t + h >= t_end;
        if last {
            h = t_end - t;
        }
        ctl.guard(t, h, stats)?;
        let stepper = match opts.method {
            Method::Auto if h * stiffness_ahead(sys, t, &y, &f0, h) > stiff_limit => {
                Stepper::Rodas4
            }
            _ => explicit,
        };
        let t1 = if last { t_end } else { t + h };
        // The observers need this step: dense output, and the call.
        let observed = t1 >= obs.needed_from_s();
        let mut tail = [State::zeros(); 4];
        let (y1, err, f1) = match stepper {
            Stepper::Rodas4 => {
                let (f, jac, ft) = sys.rhs_jac(t, &y);
                stats.jac_evals += 1;
                stats.lu_decomps += 1;
                stats.rhs_evals += rodas4::RHS_PER_STEP;
                let Some((y1, e)) = rodas4::step(sys, t, &y, &f, &jac, &ft, h) else {
                    return Err(SolveError::Singular { t_s: t });
                };
                (y1, ErrorEstimate::One(e), None)
            }
            Stepper::Dopri5 => {
                stats.rhs_evals += dopri5::RHS_PER_STEP;
                let (y1, k7, e, q) = dopri5::step(sys, t, &y, &f0, h, observed);
                tail[0] = q;
                (y1, ErrorEstimate::One(e), Some(k7))
            }
            Stepper::Dop853 => {
                stats.rhs_evals += dop853::RHS_PER_STEP;
                stages[0] = f0;
                let (y1, e5, e3) = dop853::step(sys, t, &y, &mut stages, h);
                (y1, ErrorEstimate::Dop853(e5, e3), Some(stages[12]))
            }
        };
        let inv_sc = inv_scale(&y, &y1, &mag, ctl.rtol, &ctl.atol);
        let err2 = match err {
            ErrorEstimate::One(e) => rms_norm_sq(&e, &inv_sc),
            ErrorEstimate::Dop853(e5, e3) => dop853::error_norm_sq(&e5, &e3, &inv_sc, h),
        };
        if !err2.is_finite() || !finite(&y1) {
            stats.rejected += 1;
            h *= 0.1;
            rejected_last = true;
            if !finite(&y) {
                return Err(SolveError::NonFinite { t_s: t });
            }
            continue;
        }
        // ln of the error norm (the controller's input), from its square.
        let ln_err = 0.5 * err2.ln();
        if err2 <= 1.0 {
            let f1 = match f1 {
                Some(f) => f,
                None => {
                    stats.rhs_evals += 1;
                    sys.rhs(t1, &y1)
                }
            };
            if !finite(&f1) {
                return Err(SolveError::NonFinite { t_s: t1 });
            }
            if observed {
                let mut step = Step {
                    t0: t,
                    t1,
                    y0: y,
                    y1,
                    f0,
                    f1,
                    tail,
                };
                if stepper == Stepper::Dop853 && obs.needs_dense(&step) {
                    stats.rhs_evals += dop853::RHS_PER_DENSE;
                    step.tail = dop853::dense(sys, t, &y, &stages, h);
                }
                obs.step(sys, &step);
            }
            stats.steps += 1;
            if running {
                mag = mag.sup(&y1.abs());
            }
            t = t1;
            y = y1;
            f0 = f1;
            h = (h * stepper.accepted_factor(ln_err, ln_err_prev, rejected_last)).min(h_max);
            ln_err_prev = ln_err.max(LN_ERR_FLOOR);
            rejected_last = false;
            if observed && obs.done() {
                break;
            }
        } else {
            stats.rejected += 1;
            h *= stepper.rejected_factor(ln_err);
            rejected_last = true;
        }
    }
    Ok((t, y))
}

/// The stiffness a step of `h` from `(t, y)` (slope `f`) may meet: the
/// larger of [`DrillString::stiff_rate`] at its start and at the bit speed
/// nearest zero on the Euler predictor's way `w + s h f_w`, `s` in [0, 1]
/// (zero itself where the predictor crosses it). The steep friction of the
/// stick phase lies at `w = 0`: a step that starts slipping at a bit speed
/// where the problem is not stiff, and would reach `w = 0` within it, is
/// stiff, and an explicit method taken across it is unstable there while
/// its error estimate can still pass (measured: at 1800 m, 130 rpm, 10 klbf,
/// rtol 3e-5, one DOP853 step of 15 ms from 0.02 rad/s jumped over a stick
/// to 0.12 rad/s and threw the run off its stick-slip torus after 10,500 s;
/// `docs/census.md`, "100 to 130 rpm").
fn stiffness_ahead(sys: &DrillString, t: f64, y: &State, f: &State, h: f64) -> f64 {
    let here = sys.stiff_rate(t, y);
    let (w0, w1) = (y[3], y[3] + h * f[3]);
    let nearest = if w0 * w1 <= 0.0 {
        0.0
    } else if w1.abs() < w0.abs() {
        w1
    } else {
        return here;
    };
    let mut ahead = *y;
    ahead[3] = nearest;
    here.max(sys.stiff_rate(t, &ahead))
}

/// ln(1e-4): the smallest previous error the PI control remembers (Hairer's
/// `facold`).
const LN_ERR_FLOOR: f64 = -9.210_340_371_976_184;

/// Shared step-size bookkeeping: tolerances and the checks of each step.
struct Control {
    rtol: f64,
    atol: State,
    max_steps: u64,
}

impl Control {
    fn new(opts: &SolverOptions) -> Self {
        Self {
            rtol: opts.rtol,
            atol: opts.atol(),
            max_steps: opts.max_steps,
        }
    }

    fn guard(&self, t: f64, h: f64, stats: &SolverStats) -> Result<(), SolveError> {
        if stats.steps + stats.rejected >= self.max_steps {
            return Err(SolveError::TooManySteps {
                t_s: t,
                steps: stats.steps + stats.rejected,
            });
        }
        if h.abs() <= 8.0 * f64::EPSILON * t.abs().max(1.0) {
            return Err(SolveError::StepSizeTooSmall { t_s: t, h_s: h });
        }
        Ok(())
    }
}

fn finite(y: &State) -> bool {
    y.iter().all(|v| v.is_finite())
}
