//! The lobed model's stick-slip edge located by runs of the lobed model
//! (`StickSlipEdge::Runs`, `lobed_end_by_runs`): where the tori can be
//! followed to their end it agrees with them, and on a deep string over
//! stiff rock, where they cannot, it still finds the end, far below the
//! flat cycles' fold.

use drillsweep_model::Params;
use drillsweep_model::bifurcation::{ContinuationSettings, ParamAxis, tori_from_cycle};
use drillsweep_model::envelope::{Bound, Envelope, StickSlipEdge, envelope_with};
use drillsweep_model::reference::with_operating_point;

/// The end of the interval bounded by `bound`, rpm.
fn edge(e: &Envelope, bound: Bound) -> Option<f64> {
    e.intervals
        .iter()
        .find(|i| i.bound_to == bound)
        .map(|i| i.rpm_to)
}

/// Volve F-5's string (8 1/2 in bit, 6 3/4 in collars) at 3,700 m, 15.7
/// klbf and its estimated k_c, 4.6e7 N/m (`sweeps/volve-f5-samples.toml`,
/// the sample at 3,700.001 m).
fn volve_f5(rpm: f64) -> Params {
    let mut p = with_operating_point(
        &Params::default(),
        3700.001,
        rpm,
        15.714145,
        4.6004e7,
        "shale",
    );
    p.bit.radius_m = 0.10795;
    p.string.bha_outer_diameter_m = 0.17145;
    p.string.bha_inner_diameter_m = 0.0714375;
    p
}

fn settings(from: f64, to: f64) -> ContinuationSettings {
    ContinuationSettings {
        from,
        to,
        rtol: 1e-8,
        newton_tol: 1e-6,
        ..ContinuationSettings::default()
    }
}

#[test]
fn where_the_tori_end_the_runs_end_there_too() {
    // 1800 m, 10 klbf, k_c 1.09e7: the stable tori end at 132.2061 rpm
    // (their loss of normal stability, a step before their fold at
    // 132.2117; `the_envelope_takes_the_stable_tori_s_end_from_a_start_near_
    // the_flat_fold` in tests/torus.rs), the flat cycles fold at 136.2367.
    let p = with_operating_point(&Params::default(), 1800.0, 20.0, 10.0, 1.09e7, "shale");
    let e = envelope_with(&p, &settings(20.0, 200.0), StickSlipEdge::Runs).unwrap();
    let runs = edge(&e, Bound::RunEnd).expect("an interval bounded by the runs");
    // A bound from below: a thin basin near the end holds neither start.
    assert!((132.2061 - 0.1..=132.2061 + 0.01).contains(&runs), "{runs}");
    assert!(e.tori.is_empty());
    let k = e
        .intervals
        .iter()
        .position(|i| i.bound_to == Bound::RunEnd)
        .unwrap();
    assert_eq!(
        e.intervals[k].class,
        drillsweep_model::envelope::EnvelopeClass::Bistable
    );
    assert_eq!(
        e.intervals[k + 1].class,
        drillsweep_model::envelope::EnvelopeClass::SmoothOnly
    );
    // With a flat surface there are no lobes to end the stick-slip
    // earlier: the flat fold.
    let mut flat = p.clone();
    flat.formation.s0_m = 0.0;
    let e = envelope_with(&flat, &settings(20.0, 200.0), StickSlipEdge::Runs).unwrap();
    assert_eq!(edge(&e, Bound::RunEnd), None);
    let fold = edge(&e, Bound::CycleFold).expect("the flat fold");
    assert!((fold - 136.2367).abs() < 0.01, "{fold}");
}

#[test]
fn on_a_deep_stiff_string_the_runs_end_the_lobed_stick_slip_far_below_the_flat_fold() {
    use drillsweep_model::simulate::{Case, InitialState, simulate};
    // Volve F-5 at 3,700 m: the flat cycles fold at 152.03 rpm. The
    // lobed model's stick-slip is seen up to 134.5 rpm (a census there
    // finds it with a basin of 1/8), and not at 131 or 132 rpm.
    let e = envelope_with(
        &volve_f5(100.0),
        &settings(100.0, 200.0),
        StickSlipEdge::Runs,
    )
    .unwrap();
    let fold = e
        .cycles
        .as_ref()
        .and_then(|c| {
            c.specials
                .iter()
                .find(|s| s.kind == drillsweep_model::bifurcation::SpecialKind::Fold)
        })
        .map(|s| s.point.param_value)
        .expect("the flat fold");
    assert!((fold - 152.03).abs() < 0.05, "{fold}");
    let runs = edge(&e, Bound::RunEnd).expect("an interval bounded by the runs");
    assert!(
        runs < 0.9 * fold && runs > 0.8 * fold,
        "{runs} against {fold}"
    );
    // Between the edge and the flat fold, where the flat stand-in says
    // bistable, a run from rest drills smoothly.
    let regime = |rpm: f64| {
        let s = simulate(&Case::new(volve_f5(rpm), InitialState::Rest), None).unwrap();
        s.regime
    };
    for rpm in [runs + 5.0, 0.5 * (runs + fold), fold - 1.0] {
        assert!(!regime(rpm).has_stick(), "{rpm}");
    }
    // And the tori cannot be followed there: from the stable flat cycle
    // at about 126 rpm the circle's Fourier tail passes its tolerance
    // before s0 reaches the case's 1e-5 m (at 4.7e-6 m with 15 points).
    let c = e.cycles.as_ref().unwrap();
    let start = c
        .points
        .iter()
        .rfind(|q| q.stable && q.param_value <= 126.0)
        .unwrap();
    let t = ContinuationSettings {
        from: start.param_value,
        to: start.param_value + 0.5,
        ..ContinuationSettings::default()
    };
    let tori = tori_from_cycle(
        &volve_f5(100.0),
        &ParamAxis::rpm(),
        &t,
        [start.state[0], start.state[1], start.state[2]],
        start.period_s,
    )
    .unwrap();
    let reached = tori[0].points.last().map(|q| q.param_value).unwrap();
    assert!(reached < 0.9e-5, "{reached}");
    assert!(tori[0].end.contains("Fourier tail"), "{}", tori[0].end);
    assert!(tori[1].points.is_empty());
}
