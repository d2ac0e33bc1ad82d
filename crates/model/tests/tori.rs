//! Tori traced slowly on the section: recognised by their circuits, not
//! at the cap, and summarised over a whole circuit; decaying oscillations
//! that draw closed curves on the section are not taken for tori.

use drillsweep_model::reference::stick_slip_reference;
use drillsweep_model::settle::{EARLY_STOP_DISTANCE, SectionObserver};
use drillsweep_model::units::{klbf_to_n, rpm_to_rad_s};
use drillsweep_model::{
    AttractorKind, Case, ContinuedSummary, InitialState, Params, Regime, Settle, Summary, simulate,
    simulate_continued,
};

fn reference() -> Params {
    stick_slip_reference(&Params::default())
}

/// The 170-case grid's operating point at 1800 m, k_c 1.09e7 N/m, from rest.
fn grid_case(rpm: f64, wob_klbf: f64) -> Case {
    let mut p = Params::default();
    p.operating.depth_m = 1800.0;
    p.operating.omega_mr_rad_s = rpm_to_rad_s(rpm);
    p.operating.f_b_n = klbf_to_n(wob_klbf);
    p.formation.k_c_n_per_m = 1.09e7;
    Case::new(p, InitialState::Rest)
}

#[test]
fn a_slowly_traced_torus_is_recognised_by_its_circuits() {
    // 160 rpm, 16 klbf: stick-slip whose section points advance about 1 %
    // of their closed curve per return (a circuit of about 90 returns,
    // 400 s), so two blocks of 32 returns cover different arcs; it used to
    // wait for the 2,000 s cap.
    let case = grid_case(160.0, 16.0);
    let s = simulate(&case, None).unwrap();
    let st = &s.settling;
    assert_eq!(st.kind, AttractorKind::QuasiPeriodic, "{st:?}");
    assert_eq!(s.regime, Regime::StickSlip);
    let cap = Settle::default().max_duration_s;
    let at = st.settle_time_s.unwrap();
    assert!(at < cap / 2.0, "judged at {at} s");
    // Not chaotic, and the summary covers at least one circuit (> 300 s,
    // beyond the 200 s Lyapunov run).
    assert!(st.lyapunov_per_s.unwrap() < Settle::default().chaos_rate_per_s);
    assert!(st.window_to_s - st.window_from_s > 300.0, "{st:?}");
    // Its stick fraction against a run summarised over 1,500 s after the
    // cap's verdict would take: the same within 0.005 (an arc of the
    // circuit differs by up to 0.015 on this grid).
    let mut long = case.clone();
    long.window.settle.chaos_test_s = 1500.0;
    long.window.settle.tolerance = 1e-9; // never settled: judged at the cap
    let l = simulate(&long, None).unwrap();
    assert!(
        (l.stick_fraction - s.stick_fraction).abs() < 0.005,
        "{} against {}",
        s.stick_fraction,
        l.stick_fraction
    );
}

#[test]
fn a_decaying_torsional_beat_about_steady_rotation_is_no_torus() {
    // 170 rpm, 8 klbf and 140 rpm, 4 klbf: smooth drilling whose forced
    // response beats with a slowly decaying torsional mode; its section
    // points trace a closed curve for hundreds of seconds. Settled on the
    // forced periodic orbit.
    // 190 rpm, 2 klbf: the same beat, whose two blocks of 32 returns
    // agreed at 716 s (called quasi-periodic before the blocks, too, had
    // to leave the table speed by more than 2 %); periodic at 749 s.
    for (rpm, wob) in [(170.0, 8.0), (140.0, 4.0), (190.0, 2.0)] {
        let s = simulate(&grid_case(rpm, wob), None).unwrap();
        assert_eq!(
            s.settling.kind,
            AttractorKind::Periodic { returns: 1 },
            "{rpm} rpm, {wob} klbf: {:?}",
            s.settling
        );
        assert_eq!(s.regime, Regime::Normal);
    }
}

#[test]
fn a_converging_period_k_orbit_is_not_taken_for_a_torus() {
    // 110 rpm, 14 klbf and 130 rpm, 18 klbf: stick-slip locked to the
    // surface on 7 and 5 returns; they recur at every multiple of k before
    // the period test has converged.
    for (rpm, wob, k) in [(110.0, 14.0, 7), (130.0, 18.0, 5)] {
        let s = simulate(&grid_case(rpm, wob), None).unwrap();
        assert_eq!(
            s.settling.kind,
            AttractorKind::Periodic { returns: k },
            "{rpm} rpm, {wob} klbf: {:?}",
            s.settling
        );
    }
}

/// `simulate_continued` from `first` (on `p`, from rest) continued from its
/// end state one metre deeper, with the continued summary `how`.
fn continued_by(p: &Params, first: &Summary, how: ContinuedSummary) -> Summary {
    let mut p = p.clone();
    p.operating.depth_m += 1.0;
    let mut case = Case::new(p, InitialState::Given(first.final_state));
    case.window.settle.continued_summary = how;
    simulate_continued(&case, first).unwrap()
}

#[test]
fn a_continued_torus_is_summarised_once_it_has_covered_the_previous_one() {
    // Two tori from rest: the stick-slip reference's thin one, whose
    // points spread over it within a few returns, and the grid's slowly
    // traced one at 160 rpm, 16 klbf (a circuit of about 400 s). One metre
    // deeper, continued from their end states: summarised until the new
    // section points have come within the early-stop distance of every
    // point of the first, against the full 200 s.
    for (name, p) in [
        ("stick-slip reference", reference()),
        ("160 rpm, 16 klbf", grid_case(160.0, 16.0).params),
    ] {
        let first = simulate(&Case::new(p.clone(), InitialState::Rest), None).unwrap();
        assert_eq!(first.settling.kind, AttractorKind::QuasiPeriodic, "{name}");
        let covered = continued_by(&p, &first, ContinuedSummary::Covered);
        let full = continued_by(&p, &first, ContinuedSummary::Full);
        for s in [&covered, &full] {
            assert_eq!(s.settling.kind, AttractorKind::QuasiPeriodic, "{name}");
            assert_eq!(s.settling.lyapunov_per_s, None, "{name}: not continued");
            assert_eq!(s.regime, Regime::StickSlip, "{name}");
        }
        let window = |s: &Summary| s.settling.window_to_s - s.settling.window_from_s;
        let st = Settle::default();
        assert!((window(&full) - st.chaos_test_s).abs() < 1e-9, "{name}");
        // Covered within the full window (21 s and 108 s measured), and
        // no shorter than the shortest summary.
        assert!(
            window(&covered) < 0.6 * st.chaos_test_s,
            "{name}: {}",
            window(&covered)
        );
        assert!(window(&covered) >= st.min_summary_s, "{name}");
        // Every point of the first torus has a point of the continued
        // summary within the early-stop distance.
        for q in &first.section {
            let d = covered
                .section
                .iter()
                .map(|p| SectionObserver::distance(p, q))
                .fold(f64::INFINITY, f64::min);
            assert!(d < EARLY_STOP_DISTANCE, "{name}: {d}");
        }
        // The summary against the full one: the stick fraction within 0.005
        // (0.0024 and 0.0037 measured; an arc of the slow torus differs by
        // up to 0.015), the largest x maximum within 0.1 %.
        assert!(
            (covered.stick_fraction - full.stick_fraction).abs() < 0.005,
            "{name}: {} against {}",
            covered.stick_fraction,
            full.stick_fraction
        );
        let x_max = |s: &Summary| s.x_max_m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let rel = (x_max(&covered) / x_max(&full) - 1.0).abs();
        assert!(rel < 1e-3, "{name}: x_max {rel}");
    }
}
