//! The continuation core on problems whose branches are known in closed form.

use nalgebra::{DMatrix, DVector};

use super::*;

/// A scalar problem `f(u, p) = 0` given by `f`, `df/du` and `df/dp` at
/// `(u, p)`, with test functions of `u`.
struct Scalar {
    f: fn(f64, f64) -> [f64; 3],
    tests: fn(f64) -> Vec<f64>,
}

impl Problem for Scalar {
    type Info = f64;
    type Seen = ();
    fn dim(&self) -> usize {
        1
    }
    fn scales(&self) -> (DVector<f64>, f64) {
        (DVector::from_element(1, 1.0), 1.0)
    }
    fn residual_scales(&self) -> DVector<f64> {
        DVector::from_element(1, 1.0)
    }
    fn eval(&self, u: &DVector<f64>, p: f64) -> Result<Eval, String> {
        let [f, f_u, f_p] = (self.f)(u[0], p);
        Ok(Eval {
            f: DVector::from_element(1, f),
            f_u: DMatrix::from_element(1, 1, f_u),
            f_p: DVector::from_element(1, f_p),
        })
    }
    fn info(&self, u: &DVector<f64>, _p: f64) -> Result<f64, String> {
        Ok(u[0])
    }
    fn tests(&self, info: &f64) -> Vec<f64> {
        (self.tests)(*info)
    }
}

/// The fold u^2 + p = 0 (a parabola turning at p = 0) and a test
/// function u - 0.5 (zero at p = -0.25).
const PARABOLA: Scalar = Scalar {
    f: |u, p| [u * u + p, 2.0 * u, 1.0],
    tests: |u| vec![u - 0.5],
};

/// A kink of width 1e-9: `u = sqrt(p^2 + 1e-18) / 2`, a turn of 2
/// atan(1/2) = 0.93 rad at p = 0 that no step above 1e-9 resolves.
const KINK: Scalar = Scalar {
    f: |u, p| {
        let r = (p * p + 1e-18).sqrt();
        [u - 0.5 * r, 1.0, -0.5 * p / r]
    },
    tests: |_| vec![],
};

#[test]
fn a_fold_and_a_test_zero_are_located_to_the_tolerance() {
    let s = PalcSettings {
        ds: 0.05,
        ds_min: 1e-6,
        ds_max: 0.1,
        max_points: 500,
        p_min: -1.0,
        p_max: 0.5,
        newton_tol: 1e-12,
        max_newton: 8,
        max_turn_rad: 0.5,
        locate_tol: 1e-9,
        stop_at_fold: false,
        stop_at_stability_loss: false,
        give_up_slow_steps: true,
        predictor: Predictor::Quadratic,
    };
    // From x = -1 at p = -1, increasing p: through the fold at p = 0
    // to the upper half, then x = 0.5 at p = -0.25, until p < -1.
    let b = continuation(&PARABOLA, &DVector::from_element(1, -1.0), -1.0, 1.0, &s);
    assert_eq!(b.end, End::Range);
    let fold: Vec<_> = b.events.iter().filter(|e| e.event == Event::Fold).collect();
    assert_eq!(fold.len(), 1);
    assert!(fold[0].converged);
    assert!(fold[0].point.p.abs() < 1e-8, "fold at {}", fold[0].point.p);
    let t: Vec<_> = b
        .events
        .iter()
        .filter(|e| e.event == Event::Test(0))
        .collect();
    assert_eq!(t.len(), 1);
    assert!((t[0].point.p + 0.25).abs() < 1e-8, "{}", t[0].point.p);
    assert!((t[0].point.u[0] - 0.5).abs() < 1e-8);
    // Every point on the parabola.
    for pt in &b.points {
        assert!((pt.u[0] * pt.u[0] + pt.p).abs() < 1e-12);
    }
}

#[test]
fn a_corner_whose_turn_the_halved_step_does_not_shrink_is_passed_at_once() {
    // From p = -1 to 1 through the kink: the tangent turns by 0.93 rad there
    // at any step above 1e-9. Halving the step once shows the turn is not
    // curvature, and the branch goes on at that step, where halving down
    // to 64 ds_min (6.4e-8) and growing back took 71 points.
    let s = PalcSettings {
        ds: 0.05,
        ds_min: 1e-9,
        ds_max: 0.1,
        max_points: 500,
        p_min: -1.0,
        p_max: 1.0,
        newton_tol: 1e-12,
        max_newton: 8,
        max_turn_rad: 0.6,
        locate_tol: 1e-9,
        stop_at_fold: false,
        stop_at_stability_loss: false,
        give_up_slow_steps: true,
        predictor: Predictor::Quadratic,
    };
    let b = continuation(&KINK, &DVector::from_element(1, 0.5), -1.0, 1.0, &s);
    assert_eq!(b.end, End::Range);
    assert!(b.points.len() < 40, "{} points", b.points.len());
    // Past the kink, and every point on the branch.
    let ps: Vec<f64> = b.points.iter().map(|q| q.p).collect();
    assert!(ps.iter().any(|&p| p > 0.5), "{ps:?}");
    for q in &b.points {
        assert!(
            (q.u[0] - 0.5 * (q.p * q.p + 1e-18).sqrt()).abs() < 1e-10,
            "{}",
            q.p
        );
    }
    // No fold: p goes on the same way through the corner.
    assert!(!b.events.iter().any(|e| e.event == Event::Fold));
}
