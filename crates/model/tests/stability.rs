//! Stability of smooth drilling: the Floquet multipliers of the
//! steady-rotation solution against the analytic criterion.

mod common;

use common::{bisect, case, effective_damping};
use drillsweep_model::DrillString;
use drillsweep_model::simulate::{InitialState, initial_state};
use drillsweep_model::stability::rotation_stability;
use drillsweep_model::units::rad_s_to_rpm;

#[test]
fn floquet_boundary_of_smooth_rotation_matches_the_analytic_criterion() {
    let analytic = bisect(5.0, 200.0, |rpm| effective_damping(rpm) < 0.0);
    let floquet = bisect(5.0, 200.0, |rpm| {
        let r = rotation_stability(&case(rpm), 4e-4).expect("steady rotation found");
        !r.stable
    });
    // The figure for this point: near 33 rpm.
    assert!(
        (20.0..50.0).contains(&analytic),
        "analytic boundary {analytic} rpm"
    );
    let rel = (floquet - analytic).abs() / analytic;
    eprintln!("boundary: analytic {analytic:.4} rpm, Floquet {floquet:.4} rpm");
    assert!(
        rel < 0.01,
        "Floquet {floquet:.3} rpm against analytic {analytic:.3} rpm ({:.2} %)",
        100.0 * rel
    );
}

#[test]
fn multipliers_are_the_exponentials_of_the_eigenvalues_at_an_equilibrium() {
    // Well above the boundary, with s0 = 0, the largest multiplier is
    // exp(Re(lambda) T) of the least damped eigenvalue of the Jacobian at
    // the equilibrium, over one surface period T.
    let p = case(120.0);
    let sys = DrillString::new(&p, 0.0);
    let (y, _) = initial_state(&p, &InitialState::Rotating);
    let (_, j) = sys.rhs_and_jac(0.0, &y);
    let re_max = j
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let period = 2.0 * std::f64::consts::PI / (sys.n_b * sys.omega_rad_s);
    let want = (re_max * period).exp();
    let r = rotation_stability(&p, 4e-4).unwrap();
    assert!(r.stable, "{r:?}");
    assert!(
        (r.max_multiplier - want).abs() < 1e-6,
        "{} against {want} (rpm {})",
        r.max_multiplier,
        rad_s_to_rpm(sys.omega_rad_s)
    );
}
