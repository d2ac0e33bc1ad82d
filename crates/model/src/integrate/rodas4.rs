//! RODAS4: the stiffly accurate Rosenbrock method of order 4(3) with six
//! stages, coefficients of Hairer and Wanner's `rodas.f` (METH = 1). Each
//! stage solves `(I/(gamma h) - J) k_i = f(Y_i) + h d_i f_t + sum_j c_ij
//! k_j / h`; `y1 = Y_6 + k_6` and `k_6` is the error estimate.

use nalgebra::Matrix4;

use super::{
    Control, SolveError, SolverOptions, SolverStats, Step, StepObserver, error_norm, finite,
};
use crate::system::{DrillString, State};

const GAMMA: f64 = 0.25;
const C2: f64 = 0.386;
const C3: f64 = 0.21;
const C4: f64 = 0.63;
const D1: f64 = 0.25;
const D2: f64 = -0.1043;
const D3: f64 = 0.1035;
const D4: f64 = -0.362_000_000_000_002_3e-1;
const A21: f64 = 0.1544e1;
const A31: f64 = 0.946_678_528_081_582_6;
const A32: f64 = 0.255_701_169_898_328_4;
const A41: f64 = 0.331_482_518_706_852_1e1;
const A42: f64 = 0.289_612_401_597_220_1e1;
const A43: f64 = 0.998_641_913_997_781_7;
const A51: f64 = 0.122_122_450_922_664_1e1;
const A52: f64 = 0.601_913_448_128_862_9e1;
const A53: f64 = 0.125_370_833_293_208_7e2;
const A54: f64 = -0.687_886_036_105_895;
const C21: f64 = -0.56688e1;
const C31: f64 = -0.243_009_335_683_387_5e1;
const C32: f64 = -0.206_359_915_709_191_5;
const C41: f64 = -0.107_352_905_815_137_5;
const C42: f64 = -0.959_456_225_102_335_5e1;
const C43: f64 = -0.204_702_861_480_961_6e2;
const C51: f64 = 0.749_644_331_396_764_7e1;
const C52: f64 = -0.102_468_043_146_435_2e2;
const C53: f64 = -0.339_999_035_281_990_5e2;
const C54: f64 = 0.117_089_089_320_616e2;
const C61: f64 = 0.808_324_679_592_152_2e1;
const C62: f64 = -0.798_113_298_806_489_3e1;
const C63: f64 = -0.315_215_943_287_437_1e2;
const C64: f64 = 0.163_193_054_312_313_6e2;
const C65: f64 = -0.605_881_823_883_405_4e1;

pub(super) fn integrate(
    sys: &DrillString,
    opts: &SolverOptions,
    h_max: f64,
    t0: f64,
    y0: State,
    t_end: f64,
    obs: &mut impl StepObserver,
    stats: &mut SolverStats,
) -> Result<State, SolveError> {
    let ctl = Control::new(opts, 3);
    let (mut t, mut y) = (t0, y0);
    let (mut f0, mut jac, mut ft) = sys.rhs_jac(t, &y);
    stats.rhs_evals += 1;
    stats.jac_evals += 1;
    let mut h = opts.initial_step_s.min(h_max);
    let mut rejected_last = false;
    while t < t_end {
        let last = t + h >= t_end;
        if last {
            h = t_end - t;
        }
        ctl.guard(t, h, stats)?;
        let w = Matrix4::identity() * (1.0 / (GAMMA * h)) - jac;
        stats.lu_decomps += 1;
        let lu = w.lu();
        let solve = |b: State| lu.solve(&b);
        let inv_h = 1.0 / h;
        let Some(k1) = solve(f0 + ft * (h * D1)) else {
            return Err(SolveError::Singular { t_s: t });
        };
        let f = sys.rhs(t + C2 * h, &(y + k1 * A21));
        let k2 =
            solve(f + ft * (h * D2) + k1 * (C21 * inv_h)).ok_or(SolveError::Singular { t_s: t })?;
        let f = sys.rhs(t + C3 * h, &(y + k1 * A31 + k2 * A32));
        let k3 = solve(f + ft * (h * D3) + (k1 * C31 + k2 * C32) * inv_h)
            .ok_or(SolveError::Singular { t_s: t })?;
        let f = sys.rhs(t + C4 * h, &(y + k1 * A41 + k2 * A42 + k3 * A43));
        let k4 = solve(f + ft * (h * D4) + (k1 * C41 + k2 * C42 + k3 * C43) * inv_h)
            .ok_or(SolveError::Singular { t_s: t })?;
        let y5 = y + k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54;
        let f = sys.rhs(t + h, &y5);
        let k5 = solve(f + (k1 * C51 + k2 * C52 + k3 * C53 + k4 * C54) * inv_h)
            .ok_or(SolveError::Singular { t_s: t })?;
        let y6 = y5 + k5;
        let f = sys.rhs(t + h, &y6);
        let k6 = solve(f + (k1 * C61 + k2 * C62 + k3 * C63 + k4 * C64 + k5 * C65) * inv_h)
            .ok_or(SolveError::Singular { t_s: t })?;
        stats.rhs_evals += 5;
        let y1 = y6 + k6;
        let err = error_norm(&k6, &y, &y1, ctl.rtol, &ctl.atol);
        if !err.is_finite() || !finite(&y1) {
            stats.rejected += 1;
            h *= 0.1;
            rejected_last = true;
            continue;
        }
        if err <= 1.0 {
            let t1 = if last { t_end } else { t + h };
            let (f1, j1, ft1) = sys.rhs_jac(t1, &y1);
            stats.rhs_evals += 1;
            stats.jac_evals += 1;
            if !finite(&f1) {
                return Err(SolveError::NonFinite { t_s: t1 });
            }
            obs.step(
                sys,
                &Step {
                    t0: t,
                    t1,
                    y0: y,
                    y1,
                    f0,
                    f1,
                    q: State::zeros(),
                },
            );
            stats.steps += 1;
            t = t1;
            y = y1;
            f0 = f1;
            jac = j1;
            ft = ft1;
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
