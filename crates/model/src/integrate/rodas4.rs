//! RODAS4: the stiffly accurate Rosenbrock method of order 4(3) with six
//! stages, coefficients of Hairer and Wanner's `rodas.f` (METH = 1). Each
//! stage solves `(I/(gamma h) - J) k_i = f(Y_i) + h d_i f_t + sum_j c_ij
//! k_j / h`; `y1 = Y_6 + k_6` and `k_6` is the error estimate.

use nalgebra::Matrix4;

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

/// One RODAS4 step from `(t, y)` with `f0 = f(t, y)`, the Jacobian `jac`
/// and `ft = df/dt` there, and step `h`. Returns `(y1, error estimate)`, or
/// `None` if the iteration matrix is singular.
#[inline]
pub(super) fn step(
    sys: &DrillString,
    t: f64,
    y: &State,
    f0: &State,
    jac: &Matrix4<f64>,
    ft: &State,
    h: f64,
) -> Option<(State, State)> {
    let lu = (Matrix4::identity() * (1.0 / (GAMMA * h)) - jac).lu();
    let inv_h = 1.0 / h;
    let k1 = lu.solve(&(f0 + ft * (h * D1)))?;
    let f = sys.rhs(t + C2 * h, &(y + k1 * A21));
    let k2 = lu.solve(&(f + ft * (h * D2) + k1 * (C21 * inv_h)))?;
    let f = sys.rhs(t + C3 * h, &(y + k1 * A31 + k2 * A32));
    let k3 = lu.solve(&(f + ft * (h * D3) + (k1 * C31 + k2 * C32) * inv_h))?;
    let f = sys.rhs(t + C4 * h, &(y + k1 * A41 + k2 * A42 + k3 * A43));
    let k4 = lu.solve(&(f + ft * (h * D4) + (k1 * C41 + k2 * C42 + k3 * C43) * inv_h))?;
    let y5 = y + k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54;
    let f = sys.rhs(t + h, &y5);
    let k5 = lu.solve(&(f + (k1 * C51 + k2 * C52 + k3 * C53 + k4 * C54) * inv_h))?;
    let y6 = y5 + k5;
    let f = sys.rhs(t + h, &y6);
    let k6 = lu.solve(&(f + (k1 * C61 + k2 * C62 + k3 * C63 + k4 * C64 + k5 * C65) * inv_h))?;
    Some((y6 + k6, k6))
}

/// Right-hand-side evaluations per step (stages 2 to 6).
pub(super) const RHS_PER_STEP: u64 = 5;
