//! Arrival at linearly stable steady rotation (settle/arrival.rs): where it
//! is declared the motion does go there, its summary is the orbit's, and a
//! start that leaves for stick-slip while steady rotation is stable is not
//! taken for it.

use drillsweep_model::reference::with_operating_point;
use drillsweep_model::settle::AttractorKind;
use drillsweep_model::simulate::{InitialState, simulate};
use drillsweep_model::system::State;
use drillsweep_model::{Case, DrillString, Params, Window};

/// 1800 m shale, k_c 1.09e7, the default surface profile (s0 = 0.01 mm).
fn shale(rpm: f64, klbf: f64) -> Params {
    with_operating_point(&Params::default(), 1800.0, rpm, klbf, 1.09e7, "shale")
}

#[test]
fn arrival_is_where_the_long_run_goes_and_the_summary_is_the_orbits() {
    let p = shale(150.0, 6.0);
    let s = simulate(&Case::new(p.clone(), InitialState::Rest), None).unwrap();
    let r = s.rotation.expect("steady rotation found");
    assert!(r.stable, "{r:?}");
    assert_eq!(s.settling.kind, AttractorKind::Periodic { returns: 1 });
    assert_eq!(s.settling.period_s, Some(r.period_s));
    let at = s.settling.settle_time_s.unwrap();
    // The period test alone settled this case at 480 s (the tail within
    // 1e-3 of the wind-up); arrival sees it within the linear region, and
    // after the decay of the starting transient (a stick phase, then a
    // torsional oscillation of the full table speed).
    assert!((150.0..400.0).contains(&at), "arrived at {at} s");
    // The summary runs on the orbit: the bit speed's range is the orbit's
    // (its minimum from the shooting), the forced response of a profile of
    // 0.01 mm, within 1e-6 rad/s.
    assert!(
        (s.bit_speed_min_rad_s - r.bit_speed_min_rad_s).abs() < 1e-6,
        "{} against {}",
        s.bit_speed_min_rad_s,
        r.bit_speed_min_rad_s
    );
    assert!(s.ssi < 1e-3, "ssi {}", s.ssi);
    // A fixed window from rest to 1,500 s, ending on a whole number of
    // surface periods (the orbit's phase): the state there is the orbit's
    // within 1e-5 of each component's scale (the arrival test's own: the
    // penetration, its rate, the twist that stops the bit, the table
    // speed), where arrival was within 2e-2 and decaying.
    let periods = (1500.0 / r.period_s).ceil();
    let t_end = periods * r.period_s;
    let mut long = Case::new(p.clone(), InitialState::Rest);
    long.window = Window::fixed(t_end, t_end - 10.0);
    let l = simulate(&long, None).unwrap();
    let f = l.final_state;
    let y = State::new(f.x_m, f.v_m_s, f.twist_rad, f.phi_dot_rad_s);
    let sys = DrillString::new(&p, 0.0);
    let scale = sys.scales().nonlinearity(sys.omega_rad_s);
    let d = (y - State::from_column_slice(&r.state))
        .component_div(&scale)
        .amax();
    assert!(d < 1e-5, "the long run ends {d:e} (scaled) from the orbit");
}

#[test]
fn a_start_that_leaves_for_stick_slip_is_not_taken_for_stable_rotation() {
    // 110 rpm, 10 klbf: steady rotation is linearly stable (largest
    // multiplier 0.992) and a stick-slip torus coexists; from rest the bit
    // passes close to steady rotation's neighbourhood only on its way to
    // stick-slip. From the rotating start (steady rotation to the static
    // estimate's accuracy) it arrives.
    let p = shale(110.0, 10.0);
    let rest = simulate(&Case::new(p.clone(), InitialState::Rest), None).unwrap();
    let r = rest.rotation.expect("steady rotation found");
    assert!(r.stable && r.max_multiplier > 0.99, "{r:?}");
    assert!(rest.stick, "from rest: {:?}", rest.settling);
    assert_ne!(rest.settling.kind, AttractorKind::Periodic { returns: 1 });
    let rot = simulate(&Case::new(p, InitialState::Rotating), None).unwrap();
    assert!(
        !rot.stick && !rot.bounce,
        "rotating start: {:?}",
        rot.settling
    );
    assert_eq!(rot.settling.kind, AttractorKind::Periodic { returns: 1 });
    let at = rot.settling.settle_time_s.unwrap();
    assert!(at < 150.0, "rotating start arrived at {at} s");
}

#[test]
fn a_slow_approach_to_a_stable_bouncing_orbit_is_no_torus() {
    // s0 = 1 mm: steady rotation is linearly stable (at 6 klbf it bounces,
    // off the rock for part of each period; at 20 klbf it stays on it), but
    // its slowest mode decays at only 1 % a second. From rest the section's blocks of returns agreed (at
    // 517 s at 6 klbf, 419 s at 20 klbf) and the runs were called
    // quasi-periodic; run on to 3,000 s they end on the orbit. Now both
    // arrive (at 20 klbf the stationary verdict is set aside while the
    // distance to the orbit falls at its linear rate), `periodic`, with
    // the orbit's bit-speed range: the 3,000 s run's within 1e-3 rad/s.
    for klbf in [6.0, 20.0] {
        let mut p = shale(150.0, klbf);
        p.formation.s0_m = 1e-3;
        let s = simulate(&Case::new(p.clone(), InitialState::Rest), None).unwrap();
        let r = s.rotation.expect("steady rotation found");
        assert!(r.stable, "{klbf} klbf: {r:?}");
        assert_eq!(s.bounce, klbf < 10.0, "{klbf} klbf: {:?}", s.regime);
        assert_eq!(
            s.settling.kind,
            AttractorKind::Periodic { returns: 1 },
            "{klbf} klbf"
        );
        let t_end = (3000.0 / r.period_s).ceil() * r.period_s;
        let mut long = Case::new(p, InitialState::Rest);
        long.window = Window::fixed(t_end, t_end - 50.0);
        let l = simulate(&long, None).unwrap();
        for (got, want) in [
            (s.bit_speed_min_rad_s, l.bit_speed_min_rad_s),
            (s.bit_speed_max_rad_s, l.bit_speed_max_rad_s),
        ] {
            assert!(
                (got - want).abs() < 1e-3,
                "{klbf} klbf: bit speed {got} against {want} at 3,000 s"
            );
        }
    }
}
