//! Adaptive integrators for the drill-string equations, with dense output
//! for event location.
//!
//! Two methods are offered (see the crate docs for the measurements that
//! chose the default):
//! - [`Method::Rodas4`]: the 6-stage, order-4(3), L-stable, stiffly accurate
//!   Rosenbrock method of Hairer and Wanner (`rodas.f`, METH = 1), with the
//!   analytic 4x4 Jacobian of [`DrillString::rhs_jac`] and an LU on
//!   nalgebra's stack matrices. It steps through the stiff stick phase
//!   (eigenvalue near -1e4 1/s) at the accuracy-limited step.
//! - [`Method::Dopri5`]: the explicit Dormand-Prince 5(4) pair. Cheap per
//!   step, but stability-limited during stick.
//!
//! Both hand every accepted step to a [`StepObserver`] as a [`Step`]: the two
//! end points with their derivatives, which define a cubic Hermite
//! interpolant (fourth-order accurate, continuous with its derivative).
//! Observers locate events on it by root finding. No step allocates.

mod dopri5;
mod rodas4;

use serde::{Deserialize, Serialize};

use crate::system::{DrillString, State};

/// Integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Per step: Dormand-Prince where it is stable at the step the error
    /// control asks for, RODAS4 where the stick phase makes the problem stiff
    /// (`h |df_w/dw| > 3`, the explicit method's stability limit on the
    /// negative real axis). **Default** (see the crate docs for the
    /// measurements).
    Auto,
    /// Rosenbrock RODAS4 with analytic Jacobian (stiff) on every step.
    Rodas4,
    /// Dormand-Prince 5(4) (explicit) on every step.
    Dopri5,
}

/// Tolerances and limits of the step-size control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverOptions {
    /// Method.
    pub method: Method,
    /// Relative tolerance (dimensionless).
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
    /// cap keeps events from hiding inside one step.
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
            rtol: 1e-6,
            atol_x_m: 1e-10,
            atol_v_m_s: 1e-9,
            atol_twist_rad: 1e-8,
            atol_w_rad_s: 1e-7,
            max_step_period_fraction: 0.25,
            initial_step_s: 1e-5,
            max_steps: 20_000_000,
        }
    }
}

impl SolverOptions {
    fn atol(&self) -> State {
        State::new(
            self.atol_x_m,
            self.atol_v_m_s,
            self.atol_twist_rad,
            self.atol_w_rad_s,
        )
    }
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

/// One accepted step: its end points, their derivatives and the method's
/// dense-output term.
///
/// The interpolant is Hairer's form
/// `y(s) = y0 + s (D + (1-s) (h f0 - D + s (2D - h f0 - h f1 + (1-s) q)))`,
/// `D = y1 - y0`, `s = (t - t0)/h`: the cubic Hermite through both end points
/// and slopes plus `s^2 (1-s)^2 q`. Dormand-Prince sets `q` from its stages
/// (its fourth-order continuous extension); Rodas4 uses `q = 0`, the Hermite
/// cubic, which is fourth-order accurate as well.
#[derive(Debug, Clone, Copy)]
pub struct Step {
    /// Start time, s.
    pub t0: f64,
    /// End time, s.
    pub t1: f64,
    /// State at t0.
    pub y0: State,
    /// State at t1.
    pub y1: State,
    /// Derivative at t0.
    pub f0: State,
    /// Derivative at t1.
    pub f1: State,
    /// Dense-output correction (zero for the plain Hermite cubic).
    pub q: State,
}

impl Step {
    /// The interpolant at time t in [t0, t1].
    #[inline]
    pub fn at(&self, t: f64) -> State {
        State::from_fn(|k, _| self.component_at(k, t))
    }

    /// One component of the interpolant, cheaper than [`Step::at`].
    #[inline]
    pub fn component_at(&self, k: usize, t: f64) -> f64 {
        let h = self.t1 - self.t0;
        if h == 0.0 {
            return self.y1[k];
        }
        let s = (t - self.t0) / h;
        let d = self.y1[k] - self.y0[k];
        let r3 = h * self.f0[k] - d;
        let r4 = d - h * self.f1[k] - r3;
        self.y0[k] + s * (d + (1.0 - s) * (r3 + s * (r4 + (1.0 - s) * self.q[k])))
    }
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
}

impl<O: StepObserver + ?Sized> StepObserver for &mut O {
    fn step(&mut self, sys: &DrillString, step: &Step) {
        (**self).step(sys, step);
    }

    fn needed_from_s(&self) -> f64 {
        (**self).needed_from_s()
    }
}

/// Weighted RMS norm of `err` against `atol + rtol max(|y0|, |y1|)`.
#[inline]
fn error_norm(err: &State, y0: &State, y1: &State, rtol: f64, atol: &State) -> f64 {
    let mut s = 0.0;
    for k in 0..4 {
        let sc = atol[k] + rtol * y0[k].abs().max(y1[k].abs());
        let e = err[k] / sc;
        s += e * e;
    }
    (s / 4.0).sqrt()
}

/// Integrates `sys` from `(t0, y0)` to `t_end`, calling `obs` on every
/// accepted step. `h_max` is the largest step, s. Returns the final state.
///
/// One driver serves all methods: each step is taken by Dormand-Prince or
/// RODAS4 (as the method says, or for [`Method::Auto`] by the stiffness test
/// on the current step), then accepted or rejected on its own embedded error
/// estimate, and the next step size is proposed from it.
pub fn integrate(
    sys: &DrillString,
    opts: &SolverOptions,
    h_max: f64,
    t0: f64,
    y0: State,
    t_end: f64,
    obs: &mut impl StepObserver,
    stats: &mut SolverStats,
) -> Result<State, SolveError> {
    let ctl = Control::new(opts);
    let (mut t, mut y) = (t0, y0);
    let mut f0 = sys.rhs(t, &y);
    stats.rhs_evals += 1;
    let mut h = opts.initial_step_s.min(h_max);
    let mut rejected_last = false;
    while t < t_end {
        let last = t + h >= t_end;
        if last {
            h = t_end - t;
        }
        ctl.guard(t, h, stats)?;
        let stiff = match opts.method {
            Method::Rodas4 => true,
            Method::Dopri5 => false,
            Method::Auto => h * sys.stiff_rate(t, &y) > 3.0,
        };
        let (y1, err_vec, q, f1) = if stiff {
            let (f, jac, ft) = sys.rhs_jac(t, &y);
            stats.jac_evals += 1;
            stats.lu_decomps += 1;
            stats.rhs_evals += rodas4::RHS_PER_STEP;
            let Some((y1, e)) = rodas4::step(sys, t, &y, &f, &jac, &ft, h) else {
                return Err(SolveError::Singular { t_s: t });
            };
            (y1, e, State::zeros(), None)
        } else {
            stats.rhs_evals += dopri5::RHS_PER_STEP;
            let dense = t + h >= obs.needed_from_s();
            let (y1, k7, e, q) = dopri5::step(sys, t, &y, &f0, h, dense);
            (y1, e, q, Some(k7))
        };
        let err = error_norm(&err_vec, &y, &y1, ctl.rtol, &ctl.atol);
        if !err.is_finite() || !finite(&y1) {
            stats.rejected += 1;
            h *= 0.1;
            rejected_last = true;
            if !finite(&y) {
                return Err(SolveError::NonFinite { t_s: t });
            }
            continue;
        }
        if err <= 1.0 {
            let t1 = if last { t_end } else { t + h };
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
            if t1 >= obs.needed_from_s() {
                obs.step(
                    sys,
                    &Step {
                        t0: t,
                        t1,
                        y0: y,
                        y1,
                        f0,
                        f1,
                        q,
                    },
                );
            }
            stats.steps += 1;
            t = t1;
            y = y1;
            f0 = f1;
            h = (h * ctl.factor(err, rejected_last)).min(h_max);
            rejected_last = false;
        } else {
            stats.rejected += 1;
            h *= ctl.factor(err, true);
            rejected_last = true;
        }
    }
    Ok(y)
}

/// Shared step-size bookkeeping: checks and the proposal of the next step.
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

    /// Factor by which to scale the step after an error of norm `err`:
    /// `0.9 err^(-1/4)`, clamped. The exponent is 1/(q+1) for RODAS4's
    /// third-order estimate; for Dormand-Prince (1/5 by the same rule) 1/4 was
    /// measured to take 2 to 11 % fewer evaluations on the paper's points
    /// (`--bin floor`), and the 1/4 power costs two square roots, not a `pow`.
    #[inline]
    fn factor(&self, err: f64, rejected_last: bool) -> f64 {
        let fac = if err == 0.0 {
            5.0
        } else {
            0.9 / err.sqrt().sqrt()
        };
        let hi = if rejected_last { 1.0 } else { 5.0 };
        fac.clamp(0.2, hi)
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
