//! The bifurcation engine at the point (1800 m shale, 10 klbf,
//! k_c 1.09e7, s0 = 0), checked against what does not depend on it: the
//! analytic stability criterion, runs of the simulator from the
//! continuation's own states, and the continuation at a tighter tolerance.

mod common;

use common::{bisect, case, effective_damping};
use drillsweep_model::bifurcation::{
    Branch, BranchPoint, ContinuationSettings, Family, ParamAxis, SpecialKind, continue_families,
    cycle_from_state,
};
use drillsweep_model::simulate::BitState;
use drillsweep_model::{Case, InitialState, Regime, Summary, simulate};

fn settings() -> ContinuationSettings {
    ContinuationSettings::default()
}

fn families(s: &ContinuationSettings) -> (Branch, Branch) {
    let b = continue_families(&case(120.0), &ParamAxis::rpm(), s).expect("starts");
    assert_eq!(b.len(), 2, "steady rotation and one cycle family");
    assert_eq!(b[0].family, Family::SteadyRotation);
    assert_eq!(b[1].family, Family::Cycle);
    (b[0].clone(), b[1].clone())
}

fn special(b: &Branch, kind: SpecialKind) -> BranchPoint {
    let v: Vec<_> = b.specials.iter().filter(|s| s.kind == kind).collect();
    assert_eq!(v.len(), 1, "one {kind:?} on the {:?} branch", b.family);
    assert!(v[0].converged, "{kind:?} located");
    v[0].point.clone()
}

/// The cycle at exactly `rpm` on the stable (or unstable) part of the
/// branch: the two points about it, interpolated, corrected there.
fn cycle_at(cycles: &Branch, rpm: f64, stable: bool) -> BranchPoint {
    let pair = cycles
        .points
        .windows(2)
        .find(|w| {
            w[0].stable == stable
                && w[1].stable == stable
                && (w[0].param_value - rpm) * (w[1].param_value - rpm) <= 0.0
        })
        .expect("two points about the speed");
    let f = (rpm - pair[0].param_value) / (pair[1].param_value - pair[0].param_value);
    let lerp = |a: f64, b: f64| a + f * (b - a);
    let st: [f64; 3] = std::array::from_fn(|i| lerp(pair[0].state[i], pair[1].state[i]));
    let s = ContinuationSettings {
        from: rpm,
        to: rpm + 1.0,
        max_points: 2,
        ..settings()
    };
    let b = cycle_from_state(
        &case(rpm),
        &ParamAxis::rpm(),
        &s,
        st,
        lerp(pair[0].period_s, pair[1].period_s),
    )
    .unwrap();
    let p = b.points[0].clone();
    assert!((p.param_value - rpm).abs() < 1e-9);
    assert_eq!(p.stable, stable, "the corrected cycle at {rpm} rpm");
    p
}

fn run_from(rpm: f64, y: [f64; 4]) -> Summary {
    let start = InitialState::Given(BitState {
        x_m: y[0],
        v_m_s: y[1],
        twist_rad: y[2],
        phi_dot_rad_s: y[3],
        phi_mr_rad: 0.0,
    });
    simulate(&Case::new(case(rpm), start), None).expect("runs")
}

#[test]
fn hopf_point_matches_the_analytic_criterion() {
    let (rot, _) = families(&settings());
    let hopf = special(&rot, SpecialKind::Hopf);
    let analytic = bisect(5.0, 200.0, |rpm| effective_damping(rpm) < 0.0);
    let rel = (hopf.param_value - analytic).abs() / analytic;
    eprintln!(
        "Hopf {:.6} rpm, analytic {analytic:.6} rpm",
        hopf.param_value
    );
    assert!(rel < 1e-4, "relative difference {rel:e}");
    // Unstable below, stable above.
    let below = rot
        .points
        .iter()
        .find(|p| p.param_value < analytic - 1.0)
        .unwrap();
    let above = rot
        .points
        .iter()
        .find(|p| p.param_value > analytic + 1.0)
        .unwrap();
    assert!(!below.stable && above.stable);
}

#[test]
fn the_unstable_cycle_from_hopf_folds_into_the_stable_stick_slip_cycle() {
    let (rot, cycles) = families(&settings());
    let hopf = special(&rot, SpecialKind::Hopf);
    let fold = special(&cycles, SpecialKind::Fold);
    assert!(cycles.ended_normally, "{}", cycles.end);
    // Born unstable at the Hopf point (subcritical), stable after the fold.
    let first = &cycles.points[0];
    assert!((first.param_value - hopf.param_value).abs() < 0.5);
    assert!(!first.stable);
    let last = cycles.points.last().unwrap();
    assert!(last.stable && last.stick_fraction > 0.1, "{last:?}");
    // Every cycle point's trivial multiplier within 1e-6 of 1.
    for p in &cycles.points {
        assert!(!p.flagged, "trivial multiplier off at {p:?}");
    }
    // The brute-force bracket: stick-slip from rest at 135 rpm,
    // none from 136 rpm up.
    assert!(
        (130.0..140.0).contains(&fold.param_value),
        "{}",
        fold.param_value
    );
    eprintln!("fold of cycles at {:.4} rpm", fold.param_value);

    // Brute force from the cycle's own state: 0.4 rpm below the fold the
    // cycle persists (the bit nearly stops once a period: between the
    // stick onset and the fold it creeps just above the stick speed), 0.4
    // rpm above it decays to smooth drilling.
    let rpm = fold.param_value - 0.4;
    let below = cycle_at(&cycles, rpm, true);
    let s = run_from(rpm, below.state);
    let period = s.settling.period_s.expect("periodic below the fold");
    assert!((period - below.period_s).abs() < 1e-3 * below.period_s);
    assert!(
        s.ssi > 0.95,
        "the cycle persists below the fold: ssi {}",
        s.ssi
    );
    let s = run_from(fold.param_value + 0.4, fold.state);
    assert_eq!(s.regime, Regime::Normal, "above the fold: {:?}", s.settling);
    assert!(s.ssi < 0.05, "smooth above the fold: ssi {}", s.ssi);
}

#[test]
fn the_unstable_cycle_is_the_separatrix_between_smooth_drilling_and_stick_slip() {
    let (_, cycles) = families(&settings());
    for rpm in [60.0, 90.0, 120.0] {
        let c = cycle_at(&cycles, rpm, false);
        assert_eq!(c.unstable_multipliers, 1, "a saddle cycle at {rpm} rpm");
        let eq = common::rotating_state(rpm);
        for (scale, want) in [(0.98, Regime::Normal), (1.02, Regime::StickSlip)] {
            let y: [f64; 4] = std::array::from_fn(|i| eq[i] + scale * (c.state[i] - eq[i]));
            let s = run_from(rpm, y);
            assert_eq!(
                s.regime, want,
                "{rpm} rpm, start scaled by {scale}: {:?}",
                s.settling
            );
        }
    }
}

#[test]
fn the_stable_cycle_agrees_with_the_settled_attractor() {
    let (_, cycles) = families(&settings());
    for rpm in [60.0, 100.0] {
        let c = cycle_at(&cycles, rpm, true);
        let s = run_from(rpm, c.state);
        assert_eq!(s.regime, Regime::StickSlip);
        let period = s.settling.period_s.expect("periodic");
        let x_max = s.x_max_m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (dp, dx) = (
            (period - c.period_s).abs() / c.period_s,
            (x_max - c.x_max_m).abs() / c.x_max_m,
        );
        eprintln!(
            "{rpm} rpm: period {period} vs {}, x max {x_max} vs {}",
            c.period_s, c.x_max_m
        );
        assert!(dp < 1e-4, "period: relative difference {dp:e}");
        assert!(dx < 1e-4, "x maximum: relative difference {dx:e}");
        // Another integrator: RODAS4 on every step (the shooting's flow is
        // Dormand-Prince 5 with its variational equations).
        let y = c.state;
        let mut r = Case::new(
            case(rpm),
            InitialState::Given(BitState {
                x_m: y[0],
                v_m_s: y[1],
                twist_rad: y[2],
                phi_dot_rad_s: y[3],
                phi_mr_rad: 0.0,
            }),
        );
        r.solver.method = drillsweep_model::Method::Rodas4;
        r.solver.rtol = 1e-7;
        let s = simulate(&r, None).expect("runs");
        let period = s.settling.period_s.expect("periodic with RODAS4");
        let dp = (period - c.period_s).abs() / c.period_s;
        eprintln!("{rpm} rpm, RODAS4: period {period} vs {}", c.period_s);
        assert!(dp < 1e-4, "RODAS4 period: relative difference {dp:e}");
    }
}

#[test]
fn special_points_do_not_move_with_the_tolerance() {
    let (rot, cycles) = families(&settings());
    let tight = ContinuationSettings {
        rtol: 1e-11,
        ..settings()
    };
    let (rot_t, cycles_t) = families(&tight);
    for (a, b, kind) in [
        (&rot, &rot_t, SpecialKind::Hopf),
        (&cycles, &cycles_t, SpecialKind::Fold),
        (&cycles, &cycles_t, SpecialKind::StickOnset),
    ] {
        let (x, y) = (special(a, kind).param_value, special(b, kind).param_value);
        assert!(
            (x - y).abs() / x < 1e-4,
            "{kind:?}: {x} at rtol 1e-10, {y} at 1e-11"
        );
    }
}

#[test]
fn a_branch_that_leaves_the_valid_parameters_ends_with_its_reason() {
    // WOB from 4 klbf down through zero: the parameters stop validating.
    let s = ContinuationSettings {
        from: 4.0,
        to: -2.0,
        ..settings()
    };
    let b =
        drillsweep_model::bifurcation::steady_rotation(&case(120.0), &ParamAxis::wob_klbf(), &s)
            .unwrap();
    assert!(!b.ended_normally);
    assert!(b.end.contains("f_b"), "{}", b.end);
    assert!(b.points.iter().all(|p| p.param_value > 0.0));
}

#[test]
fn a_rotating_start_on_unstable_steady_rotation_is_not_reported_as_smooth() {
    // 25 rpm is below the Hopf point (33.13 rpm): steady rotation is
    // linearly unstable, and the rotating start sits on it. With the lobed
    // surface (the default s0) and without.
    for s0 in [1e-5, 0.0] {
        let mut p = case(25.0);
        p.formation.s0_m = s0;
        let s = simulate(&Case::new(p, InitialState::Rotating), None).unwrap();
        assert!(s.rotation.is_some_and(|r| !r.stable));
        assert!(s.settling.kicked_at_s.is_some(), "{:?}", s.settling);
        assert_eq!(s.regime, Regime::StickSlip, "s0 {s0}: {:?}", s.settling);
    }
    // Above the Hopf point the same start is smooth drilling, untouched.
    let s = simulate(&Case::new(case(60.0), InitialState::Rotating), None).unwrap();
    assert_eq!(s.regime, Regime::Normal);
    assert!(s.settling.kicked_at_s.is_none());
}

#[test]
fn a_branch_started_on_an_end_of_its_range_runs_across_it() {
    // From 100 to 160 rpm the first point's speed, scaled and back, came
    // out an ulp below 100 and the branch ended at its first point ("the
    // parameter left the range"): the envelope there was `unsettled`.
    use drillsweep_model::bifurcation::steady_rotation;
    for (from, to) in [(100.0, 160.0), (160.0, 100.0), (101.0, 160.0)] {
        let s = ContinuationSettings {
            from,
            to,
            ..settings()
        };
        let b = steady_rotation(&case(from), &ParamAxis::rpm(), &s).unwrap();
        let last = b.points.last().unwrap().param_value;
        assert!(
            b.points.len() > 10,
            "{from} to {to}: {} points",
            b.points.len()
        );
        assert!((last - to).abs() < 1e-6, "{from} to {to}: ends at {last}");
    }
}
