//! The flow of the drill string over a given time together with its
//! monodromy (the variational equations), and what the orbit did on the way.
//!
//! The augmented state `Z = [y | Phi]` (the state and the 4x4 fundamental
//! matrix, `Phi' = J(t, y) Phi`) is integrated by the explicit
//! Dormand-Prince 5(4) pair with error control on both: the state in the
//! case's units with `atol + rtol |y|`, and `Phi` in the case's natural
//! scales ([`crate::system::Scales::state`]: `S^-1 Phi S` is
//! dimensionless) with `rtol (1 + |S^-1 Phi S|)`. A Runge-Kutta method
//! applied to the augmented system gives exactly the derivative of its own
//! discrete map of `y` (it commutes with linearisation), so the Newton
//! iteration of the shooting sees the Jacobian of the residual it solves,
//! and the trivial multiplier of an autonomous cycle is 1 to the accuracy of
//! the flow. The stick phase is stiff (`|df_w/dw|` near 1e4 1/s): there
//! the explicit step would be held below the method's stability limit on
//! the negative real axis (3.3, with a margin: 3.0 / `stiff_rate`), which
//! is where a shooting spent most of its steps; where the proposed step
//! exceeds [`IMPLICIT_FROM`] times that limit, the L-stable SDIRK4 step of
//! `stiff_step` is taken instead, whose derivative is exact too without
//! the second derivatives of the friction law a Rosenbrock method would
//! need (measured in `docs/continuation.md`).
//!
//! Extrema of the orbit (x, the gap, the bit speed) are located on each
//! step by the cubic Hermite interpolant through both ends and slopes
//! (fourth order); the times stuck (`w <= stick speed`) and off the rock
//! (`gap <= 0`) by linear interpolation of the crossing within a step.

use nalgebra::{Matrix4, Vector4};

use crate::system::{DrillString, State};

use super::stiff_step::{Aug, ParamRate};

/// The system at a nearby parameter value, for the derivative of the flow
/// in the parameter: `d psi/dt = J psi + df/dp`, with `df/dp` analytic
/// where the two systems differ in the rotary speed only
/// ([`DrillString::speed_rates`]), else `(f(sys_p) - f(sys)) / dp`.
#[derive(Debug, Clone, Copy)]
pub struct ParamShift<'a> {
    /// The system at `p + dp`.
    pub sys: &'a DrillString,
    /// The shift dp, in the parameter's units.
    pub dp: f64,
}

/// Tolerances of a shooting flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowTol {
    /// Relative tolerance (state and monodromy).
    pub rtol: f64,
    /// Absolute tolerances of `(x, v, theta, w)` in their units.
    pub atol: State,
    /// Most steps before giving up.
    pub max_steps: u64,
    /// Bit speed at or below which the bit is stuck, rad/s.
    pub stick_speed_rad_s: f64,
    /// Whether steps the explicit method's stability would hold below
    /// [`IMPLICIT_FROM`] times its limit are taken by the L-stable SDIRK4
    /// (`super::stiff_step`) instead: the stick phase.
    pub implicit_stiff_steps: bool,
}

/// How far (a factor) the proposed step must exceed the explicit method's
/// stability limit before the implicit step is taken. At the limit the
/// explicit controller proposes 1 to 2 times it (its error estimate is
/// not small there), so a factor of 3 left most stick phases explicit; 1.2,
/// 1.5 and 2 cost the same within noise on one envelope pair
/// (docs/continuation.md).
pub const IMPLICIT_FROM: f64 = 1.5;

/// What an orbit segment did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitStats {
    /// Largest and smallest x, m.
    pub x_max_m: f64,
    /// Smallest x, m.
    pub x_min_m: f64,
    /// Smallest and largest bit speed, rad/s.
    pub w_min_rad_s: f64,
    /// Largest bit speed, rad/s.
    pub w_max_rad_s: f64,
    /// Smallest gap `x - s0 sin(n_b phi)`, m.
    pub gap_min_m: f64,
    /// Time with `w <= stick speed`, s.
    pub stick_time_s: f64,
    /// Time with `gap <= 0`, s.
    pub bounce_time_s: f64,
}

/// The end of a flow: the state, the monodromy, the vector field there and
/// the orbit's statistics.
#[derive(Debug, Clone, Copy)]
pub struct Flow {
    /// State at the end.
    pub y: State,
    /// Monodromy `d y(t0 + T) / d y(t0)`.
    pub m: Matrix4<f64>,
    /// The vector field at the end.
    pub f_end: State,
    /// What the orbit did.
    pub stats: OrbitStats,
    /// Derivative of the end state in the parameter (with a
    /// [`ParamShift`]).
    pub dp: Option<State>,
    /// Accepted steps, and those of them taken by the implicit method.
    pub steps: (u64, u64),
}

/// Why a flow failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlowError {
    /// The state or monodromy stopped being finite.
    #[error("non-finite state at t = {0} s of the shooting")]
    NonFinite(f64),
    /// The step fell below the round-off of t.
    #[error("step size underflow at t = {0} s of the shooting")]
    StepTooSmall(f64),
    /// More steps than allowed.
    #[error("more than {0} steps in one shooting flow")]
    TooManySteps(u64),
}

// The Dormand-Prince 5(4) coefficients of the integrator's own stepper.
use crate::integrate::dopri5::{
    A21, A31, A32, A41, A42, A43, A51, A52, A53, A54, A61, A62, A63, A64, A65, A71, A73, A74, A75,
    A76, C2, C3, C4, C5, E1, E3, E4, E5, E6, E7,
};

/// How the flow of `sys` forces its derivative column for `shift`: the
/// analytic derivative where the shift moves the rotary speed only
/// ([`DrillString::speed_rates`]), else the difference of the two
/// right-hand sides.
fn param_rate<'a>(sys: &DrillString, shift: Option<ParamShift<'a>>) -> ParamRate<'a> {
    match shift {
        None => ParamRate::None,
        Some(s) => match sys.speed_rates(s.sys, s.dp) {
            Some(rates) => ParamRate::Speed(rates),
            None => ParamRate::Shift(s.sys, s.dp),
        },
    }
}

/// The augmented vector field `[f(t, y) | J(t, y) Phi | J psi + f_p]`.
#[inline]
fn aug_rhs(sys: &DrillString, rate: ParamRate<'_>, t: f64, z: &Aug) -> Aug {
    let y: State = z.column(0).into_owned();
    let (f, j, fp) = rate.field(sys, t, &y);
    let phi = z.fixed_view::<4, 5>(0, 1);
    let jp = j * phi;
    let mut out = Aug::zeros();
    out.set_column(0, &f);
    out.fixed_view_mut::<4, 5>(0, 1).copy_from(&jp);
    if let Some(fp) = fp {
        let mut c = out.column_mut(5);
        c += fp;
    }
    out
}

/// The extremum of the cubic Hermite through `(q0, dq0)` at 0 and `(q1,
/// dq1)` at `h`, if the slope changes sign inside: its value.
fn hermite_extremum(q0: f64, q1: f64, dq0: f64, dq1: f64, h: f64) -> Option<f64> {
    if dq0 * dq1 >= 0.0 {
        return None;
    }
    // q(s) = h00 q0 + h10 h dq0 + h01 q1 + h11 h dq1, s in [0, 1]; its
    // derivative is a quadratic a s^2 + b s + c.
    let (m0, m1) = (h * dq0, h * dq1);
    let a = 6.0 * q0 + 3.0 * m0 - 6.0 * q1 + 3.0 * m1;
    let b = -6.0 * q0 - 4.0 * m0 + 6.0 * q1 - 2.0 * m1;
    let c = m0;
    // The root in (0, 1): the derivative changes sign there, so exactly one
    // root of the quadratic lies inside; bisect it (robust at a ~ 0).
    let d = |s: f64| (a * s + b) * s + c;
    let (mut lo, mut hi) = (0.0, 1.0);
    let dlo = d(lo);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if d(mid) * dlo > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let s = 0.5 * (lo + hi);
    let (s2, s3) = (s * s, s * s * s);
    Some(
        (2.0 * s3 - 3.0 * s2 + 1.0) * q0
            + (s3 - 2.0 * s2 + s) * m0
            + (-2.0 * s3 + 3.0 * s2) * q1
            + (s3 - s2) * m1,
    )
}

/// Time within a step of length `h` spent at or below `level` by a
/// quantity going linearly from `a` to `b`.
fn time_below(a: f64, b: f64, level: f64, h: f64) -> f64 {
    let (a, b) = (a - level, b - level);
    match (a <= 0.0, b <= 0.0) {
        (true, true) => h,
        (false, false) => 0.0,
        (true, false) => h * a / (a - b),
        (false, true) => h * b / (b - a),
    }
}

impl OrbitStats {
    /// The statistics of two consecutive segments.
    pub fn merge(&self, o: &Self) -> Self {
        Self {
            x_max_m: self.x_max_m.max(o.x_max_m),
            x_min_m: self.x_min_m.min(o.x_min_m),
            w_min_rad_s: self.w_min_rad_s.min(o.w_min_rad_s),
            w_max_rad_s: self.w_max_rad_s.max(o.w_max_rad_s),
            gap_min_m: self.gap_min_m.min(o.gap_min_m),
            stick_time_s: self.stick_time_s + o.stick_time_s,
            bounce_time_s: self.bounce_time_s + o.bounce_time_s,
        }
    }

    fn start(y: &State, g: f64) -> Self {
        Self {
            x_max_m: y[0],
            x_min_m: y[0],
            w_min_rad_s: y[3],
            w_max_rad_s: y[3],
            gap_min_m: g,
            stick_time_s: 0.0,
            bounce_time_s: 0.0,
        }
    }

    /// Adds one step of length `h` from `(y0, f0)` with gap and gap rate
    /// `g0` to `(y1, f1)` with `g1` (the gap at a step's end is computed
    /// once, and serves the next step's start).
    fn add(
        &mut self,
        h: f64,
        (y0, f0, (g0, dg0)): (&State, &State, (f64, f64)),
        (y1, f1, (g1, dg1)): (&State, &State, (f64, f64)),
        stick: f64,
    ) {
        self.x_max_m = self.x_max_m.max(y1[0]);
        self.x_min_m = self.x_min_m.min(y1[0]);
        self.w_max_rad_s = self.w_max_rad_s.max(y1[3]);
        self.w_min_rad_s = self.w_min_rad_s.min(y1[3]);
        if let Some(e) = hermite_extremum(y0[0], y1[0], f0[0], f1[0], h) {
            self.x_max_m = self.x_max_m.max(e);
            self.x_min_m = self.x_min_m.min(e);
        }
        if let Some(e) = hermite_extremum(y0[3], y1[3], f0[3], f1[3], h) {
            self.w_max_rad_s = self.w_max_rad_s.max(e);
            self.w_min_rad_s = self.w_min_rad_s.min(e);
        }
        self.gap_min_m = self.gap_min_m.min(g1);
        if let Some(e) = hermite_extremum(g0, g1, dg0, dg1, h) {
            self.gap_min_m = self.gap_min_m.min(e);
        }
        self.stick_time_s += time_below(y0[3], y1[3], stick, h);
        self.bounce_time_s += time_below(g0, g1, 0.0, h);
    }
}

/// Integrates `sys` from `(t0, y0)` over `duration` (> 0) with the
/// variational equations (and the derivative in a parameter, given its
/// `shift`).
pub fn flow(
    sys: &DrillString,
    shift: Option<ParamShift<'_>>,
    t0: f64,
    y0: State,
    duration: f64,
    tol: &FlowTol,
) -> Result<Flow, FlowError> {
    let sc = sys.scales().state(sys.omega_rad_s.abs().max(1e-3));
    let inv_sc = sc.map(|v| 1.0 / v);
    let t_end = t0 + duration;
    let mut z = Aug::zeros();
    z.set_column(0, &y0);
    z.fixed_view_mut::<4, 4>(0, 1)
        .copy_from(&Matrix4::identity());
    let mut t = t0;
    let rate = param_rate(sys, shift);
    let mut k1 = aug_rhs(sys, rate, t, &z);
    let mut gap0 = sys.gap_and_rate(t, &y0);
    let mut stats = OrbitStats::start(&y0, gap0.0);
    // A first step from the fastest scale of the case.
    let sc_all = sys.scales();
    let w_fast = sc_all
        .w_axial_rad_s
        .max(sc_all.w_tors_rad_s)
        .max(sys.n_b * sys.omega_rad_s.abs());
    let h_cap = 0.25 / w_fast.max(1e-6);
    let mut h = (0.01 / w_fast.max(1e-6)).min(duration);
    let mut tries = 0u64;
    let mut err_prev = 1e-4_f64;
    let mut rejected_last = false;
    let mut steps = (0u64, 0u64);
    while t < t_end {
        tries += 1;
        if tries > tol.max_steps {
            return Err(FlowError::TooManySteps(tol.max_steps));
        }
        let y: State = z.column(0).into_owned();
        let stiff = sys.stiff_rate(t, &y);
        h = h.min(h_cap);
        // Where the explicit step would be held well below the proposed
        // one by its stability limit, the L-stable implicit step instead.
        let limit = 3.0 / stiff.max(1e-12);
        let implicit = tol.implicit_stiff_steps && h > IMPLICIT_FROM * limit;
        if !implicit {
            h = h.min(limit);
        }
        let last = t + h >= t_end;
        if last {
            h = t_end - t;
        }
        if h <= 8.0 * f64::EPSILON * t.abs().max(1.0) {
            return Err(FlowError::StepTooSmall(t));
        }
        let t1 = if last { t_end } else { t + h };
        // The error estimate's order: 4 (SDIRK4's embedded third-order
        // solution), 5 (Dormand-Prince's fourth-order one).
        let exponent = if implicit { 0.25 } else { 0.2 };
        let (z1, k7, e) = if implicit {
            match super::stiff_step::sdirk4(sys, rate, t, &z, h, tol.rtol, &tol.atol) {
                Some(stepped) => stepped,
                None => {
                    h *= 0.25;
                    rejected_last = true;
                    continue;
                }
            }
        } else {
            dopri5_step(sys, rate, t, z, k1, h, t1)
        };
        let err = error_norm(&e, &z, &z1, tol, &sc, &inv_sc);
        if !err.is_finite() || z1.iter().any(|v| !v.is_finite()) {
            if z.iter().any(|v| !v.is_finite()) {
                return Err(FlowError::NonFinite(t));
            }
            h *= 0.1;
            rejected_last = true;
            continue;
        }
        if err <= 1.0 {
            let y0s: State = z.column(0).into_owned();
            let y1s: State = z1.column(0).into_owned();
            let f0: State = k1.column(0).into_owned();
            let f1: State = k7.column(0).into_owned();
            let gap1 = sys.gap_and_rate(t1, &y1s);
            stats.add(
                t1 - t,
                (&y0s, &f0, gap0),
                (&y1s, &f1, gap1),
                tol.stick_speed_rad_s,
            );
            gap0 = gap1;
            steps.0 += 1;
            steps.1 += u64::from(implicit);
            t = t1;
            z = z1;
            k1 = k7;
            let fac = if implicit {
                0.9 * err.max(1e-10).powf(-exponent)
            } else {
                // PI control (Hairer's DOPRI5 exponents).
                0.9 * err.max(1e-10).powf(-0.17) * err_prev.powf(0.04)
            };
            let fac = fac.clamp(0.2, if rejected_last { 1.0 } else { 5.0 });
            h *= fac;
            err_prev = err.max(1e-4);
            rejected_last = false;
        } else {
            h *= (0.9 * err.powf(-exponent)).clamp(0.2, 1.0);
            rejected_last = true;
        }
    }
    let y: State = z.column(0).into_owned();
    Ok(Flow {
        y,
        m: z.fixed_view::<4, 4>(0, 1).into_owned(),
        f_end: Vector4::from(k1.column(0)),
        dp: shift.map(|_| z.column(5).into_owned()),
        stats,
        steps,
    })
}

/// One Dormand-Prince 5(4) step of the augmented state: the new state, its
/// vector field (FSAL) and the embedded error.
fn dopri5_step(
    sys: &DrillString,
    rate: ParamRate<'_>,
    t: f64,
    z: Aug,
    k1: Aug,
    h: f64,
    t1: f64,
) -> (Aug, Aug, Aug) {
    let k2 = aug_rhs(sys, rate, t + C2 * h, &(z + h * A21 * k1));
    let k3 = aug_rhs(sys, rate, t + C3 * h, &(z + h * (A31 * k1 + A32 * k2)));
    let k4 = aug_rhs(
        sys,
        rate,
        t + C4 * h,
        &(z + h * (A41 * k1 + A42 * k2 + A43 * k3)),
    );
    let k5 = aug_rhs(
        sys,
        rate,
        t + C5 * h,
        &(z + h * (A51 * k1 + A52 * k2 + A53 * k3 + A54 * k4)),
    );
    let k6 = aug_rhs(
        sys,
        rate,
        t + h,
        &(z + h * (A61 * k1 + A62 * k2 + A63 * k3 + A64 * k4 + A65 * k5)),
    );
    let z1 = z + h * (A71 * k1 + A73 * k3 + A74 * k4 + A75 * k5 + A76 * k6);
    let k7 = aug_rhs(sys, rate, t1, &z1);
    let e = h * (E1 * k1 + E3 * k3 + E4 * k4 + E5 * k5 + E6 * k6 + E7 * k7);
    (z1, k7, e)
}

/// The error norm of an augmented step from `z` to `z1` with error `e`:
/// the state in its units (`atol + rtol |y|`), the monodromy in the case's
/// scales `sc` (`rtol (1 + |S^-1 Phi S|)`), the root mean square of the 20.
fn error_norm(e: &Aug, z: &Aug, z1: &Aug, tol: &FlowTol, sc: &State, inv_sc: &State) -> f64 {
    let mut s = 0.0;
    for r in 0..4 {
        let scale = tol.atol[r] + tol.rtol * z[(r, 0)].abs().max(z1[(r, 0)].abs());
        let q = e[(r, 0)] / scale;
        s += q * q;
        for c in 0..4 {
            // (S^-1 Phi S)_{rc} = Phi_rc sc_c / sc_r.
            let f = sc[c] * inv_sc[r];
            let phi = z1[(r, c + 1)] * f;
            let q = e[(r, c + 1)] * f / (tol.rtol * (1.0 + phi.abs()));
            s += q * q;
        }
    }
    (s / 20.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn tol() -> FlowTol {
        FlowTol {
            rtol: 1e-10,
            atol: State::new(1e-13, 1e-12, 1e-11, 1e-10),
            max_steps: 10_000_000,
            stick_speed_rad_s: 4e-4,
            implicit_stiff_steps: true,
        }
    }

    #[test]
    fn monodromy_matches_finite_differences_of_the_flow() {
        // A stick-slip transient from rest with the lobed surface: stiff
        // steps, contact band and all.
        let p = Params::default();
        let sys = DrillString::new(&p, 0.0);
        let y0 = State::new(sys.static_x_m(), 0.0, -0.5, 0.3);
        let fl = flow(&sys, None, 0.0, y0, 6.0, &tol()).unwrap();
        let sc = sys.scales().state(sys.omega_rad_s);
        for k in 0..4 {
            let h = 1e-6 * sc[k];
            let mut yp = y0;
            yp[k] += h;
            let mut ym = y0;
            ym[k] -= h;
            let fp = flow(&sys, None, 0.0, yp, 6.0, &tol()).unwrap().y;
            let fm = flow(&sys, None, 0.0, ym, 6.0, &tol()).unwrap().y;
            for r in 0..4 {
                let fd = (fp[r] - fm[r]) / (2.0 * h) * sc[k] / sc[r];
                let an = fl.m[(r, k)] * sc[k] / sc[r];
                assert!(
                    (fd - an).abs() < 1e-4 * (1.0 + an.abs()),
                    "M[{r},{k}] scaled: variational {an}, finite differences {fd}"
                );
            }
        }
    }

    #[test]
    fn implicit_stick_steps_give_the_explicit_flow_in_fewer_steps() {
        // The same stick-slip transient with and without the implicit step
        // on its sticks: end state and monodromy the same to 1e-7 in the
        // case's scales (rtol 1e-10; the global error of either), and the
        // implicit steps cut the steps by more than 5 times (9,399 against
        // 98,101 measured, 4,026 of them implicit over 4.7 s stuck).
        // The tests' stick-slip reference (1500 m, 40 rpm, 15 klbf) from
        // rest: stuck, then slipping, 15 s.
        let p = crate::reference::stick_slip_reference(&Params::default());
        let sys = DrillString::new(&p, 0.0);
        let y0 = State::new(sys.static_x_m(), 0.0, 0.0, 0.0);
        let imp = flow(&sys, None, 0.0, y0, 15.0, &tol()).unwrap();
        let exp = flow(
            &sys,
            None,
            0.0,
            y0,
            15.0,
            &FlowTol {
                implicit_stiff_steps: false,
                ..tol()
            },
        )
        .unwrap();
        assert!(imp.stats.stick_time_s > 1.0, "{:?}", imp.stats);
        assert!(imp.stats.w_max_rad_s > sys.omega_rad_s, "{:?}", imp.stats);
        assert_eq!(exp.steps.1, 0);
        assert!(imp.steps.1 > 0);
        assert!(
            5 * imp.steps.0 < exp.steps.0,
            "{:?} against {:?}",
            imp.steps,
            exp.steps
        );
        let sc = sys.scales().state(sys.omega_rad_s);
        for r in 0..4 {
            let d = (imp.y[r] - exp.y[r]) / sc[r];
            assert!(d.abs() < 1e-7, "y[{r}]: {d}");
            for c in 0..4 {
                let (a, b) = (imp.m[(r, c)] * sc[c] / sc[r], exp.m[(r, c)] * sc[c] / sc[r]);
                assert!(
                    (a - b).abs() < 1e-7 * (1.0 + b.abs()),
                    "M[{r},{c}]: {a} against {b}"
                );
            }
        }
    }

    #[test]
    fn the_derivative_in_the_rotary_speed_is_that_of_the_flow() {
        // The lobed stick-slip transient of the test above, 6 s: the
        // analytic derivative in the speed (the depth of cut moves with it
        // under Eq. 8) against central differences of the flow over
        // +-1e-5 rad/s, within 1e-5 in the case's scales; a shift in WOB
        // moves F_0 too, so it takes the difference of right-hand sides.
        let p = Params::default();
        let at = |w: f64| {
            let mut q = p.clone();
            q.operating.omega_mr_rad_s = w;
            DrillString::new(&q, 0.0)
        };
        let w = p.operating.omega_mr_rad_s;
        let (sys, dp) = (at(w), 1e-7 * w);
        let sys_p = at(w + dp);
        assert!(sys.speed_rates(&sys_p, dp).is_some());
        let mut heavier = p.clone();
        heavier.operating.f_b_n *= 1.0 + 1e-7;
        assert!(
            sys.speed_rates(&DrillString::new(&heavier, 0.0), 1.0)
                .is_none()
        );
        let y0 = State::new(sys.static_x_m(), 0.0, -0.5, 0.3);
        let shift = ParamShift { sys: &sys_p, dp };
        let fl = flow(&sys, Some(shift), 0.0, y0, 6.0, &tol()).unwrap();
        let an = fl.dp.unwrap();
        let h = 1e-5;
        let end = |w| flow(&at(w), None, 0.0, y0, 6.0, &tol()).unwrap().y;
        let fd = (end(w + h) - end(w - h)) / (2.0 * h);
        let sc = sys.scales().state(w);
        for r in 0..4 {
            let (a, b) = (an[r] / sc[r], fd[r] / sc[r]);
            assert!(
                (a - b).abs() < 1e-5 * (1.0 + b.abs()),
                "d y[{r}] / d omega scaled: analytic {a}, finite differences {b}"
            );
        }
    }

    #[test]
    fn hermite_extremum_of_a_parabola_is_exact() {
        // q = 1 - (t - 0.3)^2 on [0, 1]: slopes 0.6 and -1.4, maximum 1.
        let e = hermite_extremum(1.0 - 0.09, 1.0 - 0.49, 0.6, -1.4, 1.0).unwrap();
        assert!((e - 1.0).abs() < 1e-12, "{e}");
        assert!(hermite_extremum(0.0, 1.0, 1.0, 1.0, 1.0).is_none());
    }
}
