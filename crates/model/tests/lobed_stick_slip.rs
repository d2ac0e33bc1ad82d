//! Issue 31, item 4 (the part a long run answers): with the lobed surface
//! (default s0 = 0.01 mm) at 1800 m, 10 klbf, k_c 1.09e7, does the stick-slip
//! a start from rest falls into last, or end? Each speed is run from rest
//! for 20,000 s (the check) with the marks of `persist.rs`: where
//! the run leaves stick-slip, and what it is in over its last 200 s.

use drillsweep_model::integrate::{SolverStats, integrate};
use drillsweep_model::persist::Marks;
use drillsweep_model::reference::with_operating_point;
use drillsweep_model::simulate::max_step_s;
use drillsweep_model::start::initial_state;
use drillsweep_model::{Case, Criteria, DrillString, InitialState, Params, Regime};

/// A 20,000 s run from rest at `rpm`: where it leaves stick-slip (None: it
/// stick-slips to the end), and how long it has been in smooth drilling at
/// the end (since its last stick).
fn from_rest(rpm: f64) -> (Option<f64>, f64) {
    let p = with_operating_point(&Params::default(), 1800.0, rpm, 10.0, 1.09e7, "shale");
    let case = Case::new(p, InitialState::Rest);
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
fn at_100_and_110_rpm_stick_slip_lasts_20000_s_from_rest() {
    for rpm in [100.0, 110.0] {
        let (left, smooth) = from_rest(rpm);
        assert_eq!(left, None, "{rpm} rpm left stick-slip");
        // The last stick within one slip of the end.
        assert!(
            smooth < 20.0,
            "{rpm} rpm: no stick for {smooth} s at the end"
        );
    }
}

#[test]
fn at_120_and_130_rpm_stick_slip_from_rest_ends_and_smooth_drilling_stays() {
    for rpm in [120.0, 130.0] {
        let (left, smooth) = from_rest(rpm);
        let left = left.unwrap_or_else(|| panic!("{rpm} rpm: stick-slip to the end"));
        // Longer than the settled window's 2,200 s, and smooth from there
        // to the end (no stick after it: at least the 20 s gap less).
        assert!(
            left > 2_200.0 && left < RUN_S,
            "{rpm} rpm: left at {left} s"
        );
        assert!(
            smooth >= RUN_S - left - 20.0,
            "{rpm} rpm: smooth for {smooth} s after {left} s"
        );
    }
}
