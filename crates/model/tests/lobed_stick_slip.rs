//! Issue 31, item 4 (the part a long run answers): with the lobed surface
//! (default s0 = 0.01 mm) at 1800 m, 10 klbf, k_c 1.09e7, does the stick-slip
//! a start from rest falls into last, or end? Each speed is run from rest
//! for 20,000 s (the check) with the marks of `persist.rs`: where
//! the run leaves stick-slip, and how long it has been in smooth drilling at
//! the end. Until 2026-12-22 the runs at 120 and 130 rpm left stick-slip
//! after 2,300 to 10,700 s: one explicit step taken across a stick
//! (`integrate::stiffness_ahead`); the escape time moved with the
//! tolerance, and no run left at rtol 1e-5 or tighter. The torus side of
//! the answer (a stable torus at each speed) is in `tests/torus.rs`.

use drillsweep_model::integrate::{SolverStats, integrate};
use drillsweep_model::persist::Marks;
use drillsweep_model::reference::with_operating_point;
use drillsweep_model::simulate::max_step_s;
use drillsweep_model::start::initial_state;
use drillsweep_model::{Case, Criteria, DrillString, InitialState, Params, Regime};

/// A 20,000 s run from rest at `rpm` with the default solver at `rtol`:
/// where it leaves stick-slip (None: it stick-slips to the end), and how
/// long it has been in smooth drilling at the end (since its last stick).
fn from_rest(rpm: f64, rtol: f64) -> (Option<f64>, f64) {
    let p = with_operating_point(&Params::default(), 1800.0, rpm, 10.0, 1.09e7, "shale");
    let mut case = Case::new(p, InitialState::Rest);
    case.solver.rtol = rtol;
    let (y0, phi0) = initial_state(&case.params, &case.start);
    let sys = DrillString::new(&case.params, phi0);
    let h_max = max_step_s(&sys, case.solver.max_step_period_fraction);
    let mut marks = Marks::new(0.0, &Criteria::default(), case.window.settle.min_summary_s);
    let mut stats = SolverStats::default();
    let (t, _) = integrate(
        &sys,
        &case.solver,
        h_max,
        0.0,
        y0,
        RUN_S,
        &mut marks,
        &mut stats,
    )
    .unwrap();
    let smooth = marks
        .persistence(Regime::Normal, t)
        .map_or(0.0, |p| p.seen_s);
    (marks.left_at(Regime::StickSlip, t), smooth)
}

const RUN_S: f64 = 20_000.0;

#[test]
fn from_rest_the_lobed_stick_slip_lasts_20000_s_at_100_to_130_rpm_at_every_tolerance() {
    // The default 3e-5, the loose tolerances at which single steps once
    // threw the runs off (2e-5 to 1e-4), and a tight one.
    for rpm in [100.0, 110.0, 120.0, 130.0] {
        for rtol in [3e-5, 2e-5, 4e-5, 1e-4, 1e-9] {
            let (left, smooth) = from_rest(rpm, rtol);
            assert_eq!(left, None, "{rpm} rpm, rtol {rtol}: left stick-slip");
            // The last stick within one slip of the end.
            assert!(
                smooth < 20.0,
                "{rpm} rpm, rtol {rtol}: no stick for {smooth} s at the end"
            );
        }
    }
}
