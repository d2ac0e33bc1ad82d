//! The shooting flow's step where the explicit one is held by stiffness:
//! Hairer and Wanner's SDIRK4, a stiffly accurate, L-stable singly
//! diagonally implicit Runge-Kutta method of fourth order (TR-BDF2, of
//! second order, was measured too: docs/continuation.md).
//!
//! Why such a method: it is L-stable (the stick phase's fast mode, decaying
//! at `|df_w/dw|` near 1e4 1/s, is damped at any step, not held below a
//! stability limit) and stiffly accurate (the step's end is its last stage),
//! and an implicit Runge-Kutta step whose stage equations are solved to
//! convergence has an exact derivative that needs only the Jacobian at the
//! stages: differentiating `Y_i = y0 + h sum_j a_ij f(Y_j)` in `y0` gives
//! `(I - h a_ii J(Y_i)) V_i = V0 + h sum_{j<i} a_ij J(Y_j) V_j`, the same
//! method applied to the variational equations. So, as with the explicit
//! steps, the shooting's Newton iteration sees the Jacobian of the discrete
//! map it solves, without the second derivatives a Rosenbrock method would
//! need. On a stick the motion lies on its slow manifold (the twist
//! winds up at the table speed, the axial state follows), which varies
//! slowly: a fourth-order method takes long steps there at the
//! shooting's tolerances (1e-8 for the envelope, 1e-10 by default).

use nalgebra::{Matrix4, SMatrix};

use crate::system::{DrillString, SpeedRates, State};

/// The augmented state of a shooting flow (`super::flow`): column 0 the
/// state, columns 1..5 the fundamental matrix, column 5 the derivative of
/// the state in the parameter (zero when none is asked for).
pub(super) type Aug = SMatrix<f64, 4, 6>;

/// Where the forcing of the derivative column in the parameter comes from
/// (built from a `super::flow::ParamShift`).
#[derive(Debug, Clone, Copy)]
pub(super) enum ParamRate<'a> {
    /// No derivative in the parameter.
    None,
    /// A parameter that moves the rotary speed only: the derivative of the
    /// right-hand side is analytic ([`DrillString::rhs_jac_dp`]), and needs
    /// no second evaluation of it.
    Speed(SpeedRates),
    /// Any other: the difference of the right-hand sides at `p + dp` (the
    /// system given) and at `p`, over `dp`.
    Shift(&'a DrillString, f64),
}

impl ParamRate<'_> {
    /// The right-hand side, its Jacobian and the parameter's forcing (where
    /// one is asked for) at `(t, y)`.
    #[inline(always)]
    pub(super) fn field(
        &self,
        sys: &DrillString,
        t: f64,
        y: &State,
    ) -> (State, Matrix4<f64>, Option<State>) {
        match self {
            Self::None => {
                let (f, j) = sys.rhs_and_jac(t, y);
                (f, j, None)
            }
            Self::Speed(rates) => {
                let (f, j, fp) = sys.rhs_jac_dp(t, y, rates);
                (f, j, Some(fp))
            }
            Self::Shift(sys_p, dp) => {
                let (f, j) = sys.rhs_and_jac(t, y);
                (f, j, Some((sys_p.rhs(t, y) - f) / *dp))
            }
        }
    }
}

/// Hairer and Wanner's SDIRK4 (`gamma = 1/4`, five stages; Solving ODEs II,
/// IV.6, table 6.5): fourth order, L-stable, stiffly accurate (its weights
/// are the last row), an embedded third-order solution. `A[i][i] = GAMMA`.
const A: [[f64; 5]; 5] = [
    [0.25, 0.0, 0.0, 0.0, 0.0],
    [0.5, 0.25, 0.0, 0.0, 0.0],
    [17.0 / 50.0, -1.0 / 25.0, 0.25, 0.0, 0.0],
    [371.0 / 1360.0, -137.0 / 2720.0, 15.0 / 544.0, 0.25, 0.0],
    [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0, 0.25],
];
const GAMMA: f64 = 0.25;
/// The solution's weights less the embedded solution's
/// `(59/48, -17/96, 225/32, -85/12, 0)`.
const E: [f64; 5] = [
    25.0 / 24.0 - 59.0 / 48.0,
    -49.0 / 48.0 + 17.0 / 96.0,
    125.0 / 16.0 - 225.0 / 32.0,
    0.0,
    0.25,
];

/// Newton iterations per stage before the step is refused.
const MAX_NEWTON: usize = 12;

/// The state part `f`, its Jacobian and the derivative columns' forcing
/// (the parameter's, where a shift is given) at `(t, y)`.
fn field(
    sys: &DrillString,
    rate: ParamRate<'_>,
    t: f64,
    y: &State,
) -> (State, Matrix4<f64>, SMatrix<f64, 4, 5>) {
    let (f, j, fp) = rate.field(sys, t, y);
    let mut g = SMatrix::<f64, 4, 5>::zeros();
    if let Some(fp) = fp {
        g.set_column(4, &fp);
    }
    (f, j, g)
}

/// Solves the stage `Y = r + h d f(t, Y)` from the guess `y` by Newton's
/// method (each iteration with the Jacobian at the iterate), to a step
/// below a thousandth of the tolerance in every component. `None` where it
/// does not converge.
fn stage(
    sys: &DrillString,
    t: f64,
    r: &State,
    mut y: State,
    hd: f64,
    (rtol, atol): (f64, &State),
) -> Option<State> {
    for _ in 0..MAX_NEWTON {
        let (f, j) = sys.rhs_and_jac(t, &y);
        let m = Matrix4::identity() - hd * j;
        let res = y - r - hd * f;
        let dy = m.lu().solve(&res)?;
        y -= dy;
        if !y.iter().all(|v| v.is_finite()) {
            return None;
        }
        let small = (0..4).all(|i| dy[i].abs() <= 1e-3 * (atol[i] + rtol * y[i].abs()));
        if small {
            return Some(y);
        }
    }
    None
}

/// One SDIRK4 step from the augmented state `z` over `h`: the new
/// augmented state, its vector field (the next step's first stage: the
/// last stage's) and the error estimate, fourth order in `h` (filtered
/// through `(I - h gamma J)^-1` at the start: for stiff problems the
/// embedded difference alone overstates the error of the damped fast
/// mode). `None` where a stage's Newton iteration fails. The derivative
/// columns of each stage solve the stage's equation linearised about its
/// converged value.
pub(super) fn sdirk4(
    sys: &DrillString,
    rate: ParamRate<'_>,
    t: f64,
    z: &Aug,
    h: f64,
    rtol: f64,
    atol: &State,
) -> Option<(Aug, Aug, Aug)> {
    let y0: State = z.column(0).into_owned();
    let v0 = z.fixed_view::<4, 5>(0, 1).into_owned();
    let hd = h * GAMMA;
    // Each stage's field [f | J V + g].
    let mut k = [Aug::zeros(); 5];
    let mut yi = y0;
    let mut vi = v0;
    for i in 0..5 {
        let ti = t + A[i].iter().sum::<f64>() * h;
        let mut r = y0;
        let mut rv = v0;
        for j in 0..i {
            r += (h * A[i][j]) * k[j].column(0);
            rv += (h * A[i][j]) * k[j].fixed_view::<4, 5>(0, 1);
        }
        // From the previous stage's value.
        yi = stage(sys, ti, &r, yi, hd, (rtol, atol))?;
        let (fi, ji, gi) = field(sys, rate, ti, &yi);
        let mi = Matrix4::identity() - hd * ji;
        vi = mi.lu().solve(&(rv + hd * gi))?;
        k[i] = aug(&fi, &(ji * vi + gi));
    }
    let mut z1 = Aug::zeros();
    z1.set_column(0, &yi);
    z1.fixed_view_mut::<4, 5>(0, 1).copy_from(&vi);
    let mut e = Aug::zeros();
    for (kj, ej) in k.iter().zip(E) {
        e += (h * ej) * kj;
    }
    let (_, j0) = sys.rhs_and_jac(t, &y0);
    let e = (Matrix4::identity() - hd * j0).lu().solve(&e)?;
    Some((z1, k[4], e))
}

/// `[f | kv]` as an augmented matrix.
fn aug(f: &State, kv: &SMatrix<f64, 4, 5>) -> Aug {
    let mut a = Aug::zeros();
    a.set_column(0, f);
    a.fixed_view_mut::<4, 5>(0, 1).copy_from(kv);
    a
}
