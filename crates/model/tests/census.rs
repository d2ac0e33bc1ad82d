//! Attractor censuses of two of the cases.

use drillsweep_model::census::{CensusOptions, StartKind, census};
use drillsweep_model::reference::with_operating_point;
use drillsweep_model::{Case, InitialState, Params, Regime};

fn case(rpm: f64) -> Case {
    let p = with_operating_point(&Params::default(), 1800.0, rpm, 10.0, 1.09e7, "shale");
    Case::new(p, InitialState::Rest)
}

const OPTS: CensusOptions = CensusOptions {
    random_starts: 8,
    seed: 1,
    early_stop: true,
};

#[test]
fn stick_slip_and_smooth_rotation_coexist_at_110_rpm() {
    // 1800 m, 110 rpm, 10 klbf, k_c 1.09e7: from rest the bit sticks and
    // slips; from a rotating start it drills smoothly; both persist. (At
    // 120 rpm the start from rest leaves its stick-slip torus at about
    // 2,300 s and is `unsettled` at the cap.)
    let c = census(&case(110.0), &OPTS).unwrap();
    let regimes: Vec<Regime> = c.attractors.iter().map(|a| a.summary.regime).collect();
    assert_eq!(regimes, [Regime::StickSlip, Regime::Normal], "{c:#?}");
    assert_eq!(c.regime_from(StartKind::Rest), Some(Regime::StickSlip));
    assert_eq!(c.regime_from(StartKind::Rotating), Some(Regime::Normal));
    let smooth = &c.attractors[1].summary;
    let omega = 110.0 * std::f64::consts::PI / 30.0;
    assert!(
        (smooth.bit_speed_min_rad_s - omega).abs() < 0.02 * omega
            && (smooth.bit_speed_max_rad_s - omega).abs() < 0.02 * omega,
        "{smooth:?}"
    );
    assert!(c.attractors[0].summary.stick_fraction > 0.0);
    // Every random start is counted for one of them.
    let total: u32 = c.attractors.iter().map(|a| a.random_hits).sum();
    assert_eq!(total, OPTS.random_starts);
    assert!(c.multistable());
    assert_eq!(c.worst_regime(), Some(Regime::StickSlip));
}

/// At 120 rpm the start from rest stick-slips for the whole cap without
/// settling (it leaves its torus at about 2,300 s): no attractor, but a
/// persistent stick-slip for at least the 2,000 s cap, reported beside the
/// one attractor (smooth drilling), which does not count it.
#[test]
fn a_regime_that_lasts_the_whole_cap_is_reported_as_persistent() {
    let rest = drillsweep_model::simulate(&case(120.0), None).unwrap();
    assert_eq!(rest.regime, Regime::Unsettled);
    let p = rest.settling.persistent.expect("a persistent regime");
    assert_eq!(p.regime, Regime::StickSlip);
    assert!(
        p.seen_s >= 2000.0 && p.seen_s <= rest.settling.window_to_s,
        "{p:?}"
    );
    let c = census(&case(120.0), &OPTS).unwrap();
    let regimes: Vec<Regime> = c.attractors.iter().map(|a| a.summary.regime).collect();
    assert_eq!(regimes, [Regime::Normal], "{c:#?}");
    assert_eq!(c.regime_from(StartKind::Rest), None);
    assert_eq!(c.persistent_from(StartKind::Rest), Some(p));
    let outcomes = c.persistent();
    assert_eq!(outcomes.len(), 1, "{outcomes:?}");
    assert!(outcomes[0].from_rest && outcomes[0].regime == Regime::StickSlip);
    // A settled attractor's own run: in its regime from its first sticks.
    let settled = drillsweep_model::simulate(&case(110.0), None).unwrap();
    assert_eq!(settled.regime, Regime::StickSlip);
    let q = settled.settling.persistent.unwrap();
    assert_eq!(q.regime, Regime::StickSlip);
    assert!(q.seen_s > 0.5 * settled.settling.window_to_s, "{q:?}");
}

#[test]
fn below_the_stability_boundary_no_start_drills_smoothly() {
    // 25 rpm is below the loss of stability of steady rotation (33.1 rpm
    // at this weight, tests/stability.rs): no smooth-rotation attractor,
    // and the rotating start, on the unstable steady rotation, reaches
    // none.
    let c = census(&case(25.0), &OPTS).unwrap();
    assert!(c.rotation.is_some_and(|r| !r.stable), "{:?}", c.rotation);
    assert!(
        c.attractors.iter().all(|a| a.summary.regime.has_stick()),
        "{c:#?}"
    );
    assert_eq!(c.regime_from(StartKind::Rotating), None);
    assert_eq!(c.stick_slip_basin_fraction(), Some(1.0));
}

/// The best "exists" set of the paper's regimes (issue 22): torsional
/// damping at 0.04 % of critical, at the paper's 1500 m point.
fn weakly_damped_1500m() -> Case {
    let p = with_operating_point(
        &drillsweep_model::reference::paper_attractors_set(),
        1500.0,
        163.1,
        4.395,
        6e6,
        "shale",
    );
    Case::new(p, InitialState::Rest)
}

#[test]
fn slow_transients_about_weakly_damped_rotation_are_no_attractors() {
    let case = weakly_damped_1500m();
    let opts = CensusOptions {
        random_starts: 16,
        ..OPTS
    };
    let c = census(&case, &opts).unwrap();
    // Before: eight `normal` quasi-periodic "attractors", one slowly
    // decaying oscillation at eight amplitudes. Now those starts are
    // undecided, and what is left is stick-slip and steady rotation.
    assert!(c.undecided_starts >= 8, "{} undecided", c.undecided_starts);
    let regimes: Vec<Regime> = c.attractors.iter().map(|a| a.summary.regime).collect();
    assert_eq!(regimes, [Regime::StickSlip, Regime::Normal], "{regimes:?}");
    // No attractor that a run ten times longer turns into another regime or
    // amplitude (bit-speed range within the census's 2 % of the table
    // speed).
    let omega = case.params.operating.omega_mr_rad_s;
    for a in &c.attractors {
        let mut long = case.clone();
        long.start = InitialState::Given(a.example_start);
        long.window.settle.max_duration_s *= 10.0;
        let s = drillsweep_model::simulate(&long, None).unwrap();
        let same = |x: f64, y: f64| (x - y).abs() <= 0.02 * omega;
        assert_eq!(s.regime, a.summary.regime, "attractor {}", a.id);
        assert!(
            same(s.bit_speed_max_rad_s, a.summary.bit_speed_max_rad_s),
            "attractor {}: {} against {}",
            a.id,
            s.bit_speed_max_rad_s,
            a.summary.bit_speed_max_rad_s
        );
    }
}
