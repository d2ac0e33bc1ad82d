//! The lobed model's stick-slip as a torus (issue 31): the flat model's
//! stick-slip cycle continued in `s0` onto the lobed surface, then in
//! rotary speed; runs of the engine's own integrator (DOP853/RODAS4, not
//! the shooting's Dormand-Prince/SDIRK4) started on the computed circle
//! return to the section on it and turn at its rotation number.

use drillsweep_model::bifurcation::torus::circle_at;
use drillsweep_model::bifurcation::{
    Branch, BranchPoint, ContinuationSettings, Family, ParamAxis, SpecialKind, cycle_from_run,
    tori_from_cycle,
};
use drillsweep_model::integrate::{Step, StepObserver, integrate};
use drillsweep_model::reference::with_operating_point;
use drillsweep_model::system::State;
use drillsweep_model::{
    Case, DrillString, InitialState, Params, SolverOptions, SolverStats, simulate,
};

/// The point, 1800 m, 10 klbf, k_c 1.09e7, lobed (`s0` 1e-5 m).
fn lobed(rpm: f64) -> Params {
    with_operating_point(&Params::default(), 1800.0, rpm, 10.0, 1.09e7, "shale")
}

/// The flat model's stick-slip cycle at `rpm` (the run from rest settles
/// on it), as its section state and period.
fn flat_cycle(rpm: f64) -> ([f64; 3], f64) {
    let mut flat = lobed(rpm);
    flat.formation.s0_m = 0.0;
    let s = simulate(&Case::new(flat.clone(), InitialState::Rest), None).unwrap();
    let period = s.settling.period_s.expect("a periodic attractor");
    let y = s.final_state;
    let settings = ContinuationSettings {
        from: rpm,
        to: rpm + 1.0,
        max_points: 2,
        ..ContinuationSettings::default()
    };
    let c = cycle_from_run(
        &flat,
        &ParamAxis::rpm(),
        &settings,
        [y.x_m, y.v_m_s, y.twist_rad, y.phi_dot_rad_s],
        period,
    )
    .unwrap();
    let p = &c.points[0];
    assert!(p.stable && p.stick_fraction > 0.01, "{p:?}");
    ([p.state[0], p.state[1], p.state[2]], p.period_s)
}

fn tori(rpm: f64, to: f64) -> Vec<Branch> {
    tori_at(rpm, to, ContinuationSettings::default().rtol)
}

fn tori_at(rpm: f64, to: f64, rtol: f64) -> Vec<Branch> {
    let (y, t) = flat_cycle(rpm);
    let settings = ContinuationSettings {
        from: rpm,
        to,
        rtol,
        ..ContinuationSettings::default()
    };
    tori_from_cycle(&lobed(rpm), &ParamAxis::rpm(), &settings, y, t).unwrap()
}

/// The upward crossings of `w = omega_mr` of a run: `(t, x, v, theta)`,
/// located on the dense output by bisection.
struct Crossings {
    w: f64,
    at: Vec<(f64, [f64; 3])>,
}

impl StepObserver for Crossings {
    fn step(&mut self, _sys: &DrillString, st: &Step) {
        if !(st.y0[3] < self.w && st.y1[3] >= self.w) {
            return;
        }
        let (mut a, mut b) = (st.t0, st.t1);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if st.component_at(3, m) < self.w {
                a = m;
            } else {
                b = m;
            }
        }
        let y = st.at(b);
        self.at.push((b, [y[0], y[1], y[2]]));
    }
}

/// A run of `duration` s from the circle's first point, at the time its
/// surface phase says; the largest distance of its section returns from
/// the circle (natural scales) and its mean return time in surface
/// periods.
fn run_on(p: &Params, pt: &BranchPoint, duration: f64) -> (f64, f64, usize) {
    let sys = DrillString::new(p, 0.0);
    let c0 = pt.circle[0];
    let t0 = c0[3] * sys.surface_period_s() / (2.0 * std::f64::consts::PI);
    let y0 = State::new(c0[0], c0[1], c0[2], sys.omega_rad_s);
    run_from(&sys, pt, t0, y0, duration, 0.0)
}

/// A run of `duration` s from rest; its returns after `skip_s` against
/// the circle, as [`run_on`].
fn run_from_rest(p: &Params, pt: &BranchPoint, duration: f64, skip_s: f64) -> (f64, f64, usize) {
    let (y0, phi0) = drillsweep_model::start::initial_state(p, &InitialState::Rest);
    run_from(&DrillString::new(p, phi0), pt, 0.0, y0, duration, skip_s)
}

/// The engine's integrator at rtol 1e-11 from `(t0, y0)` for `duration`
/// s: the returns to the section after `t0 + skip_s` against `pt`'s
/// circle (the surface phase from the table angle at t = 0 on).
fn run_from(
    sys: &DrillString,
    pt: &BranchPoint,
    t0: f64,
    y0: State,
    duration: f64,
    skip_s: f64,
) -> (f64, f64, usize) {
    let ts = sys.surface_period_s();
    let phase0 = 2.0 * std::f64::consts::PI * sys.phi_mr(0.0) / (sys.omega_rad_s * ts);
    let opts = SolverOptions {
        rtol: 1e-11,
        atol_x_m: 1e-15,
        atol_v_m_s: 1e-14,
        atol_twist_rad: 1e-13,
        atol_w_rad_s: 1e-12,
        ..SolverOptions::default()
    };
    let mut obs = Crossings {
        w: sys.omega_rad_s,
        at: vec![],
    };
    let mut stats = SolverStats::default();
    integrate(
        sys,
        &opts,
        0.05,
        t0,
        y0,
        t0 + duration,
        &mut obs,
        &mut stats,
    )
    .unwrap();
    obs.at.retain(|(t, _)| *t >= t0 + skip_s);
    let sc = sys.scales().state(sys.omega_rad_s);
    let mut worst: f64 = 0.0;
    for (t, y) in &obs.at {
        let vartheta = phase0 + 2.0 * std::f64::consts::PI * t / ts;
        let on = circle_at(&pt.circle, vartheta).unwrap();
        for i in 0..3 {
            worst = worst.max((y[i] - on[i]).abs() / sc[i]);
        }
    }
    let n = obs.at.len();
    let ratio = (obs.at[n - 1].0 - obs.at[0].0) / (n - 1) as f64 / ts;
    (worst, ratio, n)
}

#[test]
fn the_flat_models_stick_slip_cycle_becomes_a_stable_torus_of_the_lobed_surface() {
    for rpm in [60.0, 100.0] {
        let in_s0 = tori(rpm, rpm + 1.0).swap_remove(0);
        assert_eq!(in_s0.family, Family::Torus);
        assert!(in_s0.ended_normally, "{rpm} rpm: {}", in_s0.end);
        let (first, last) = (&in_s0.points[0], in_s0.points.last().unwrap());
        assert_eq!(first.param_value, 0.0);
        assert!(
            (last.param_value - 1e-5).abs() < 1e-15,
            "{}",
            last.param_value
        );
        // At s0 = 0 the circle is the cycle's section point and the mean
        // return its period.
        let sys = DrillString::new(&lobed(rpm), 0.0);
        let (_, t_c) = flat_cycle(rpm);
        let ratio = first.surface_periods_per_return.unwrap();
        assert!((ratio - t_c / sys.surface_period_s()).abs() < 1e-9 * ratio);
        assert!(first.circle_size.unwrap() < 1e-12);
        // On the lobed surface: a circle of its own, smooth and stable.
        assert!(last.circle_size.unwrap() > 1e-4, "{last:?}");
        assert!(last.fourier_tail.unwrap() < 1e-5, "{last:?}");
        assert!(last.stable && last.max_multiplier < 0.95, "{last:?}");
    }
}

#[test]
fn the_torus_from_40_rpm_passes_its_resonances_to_its_fold_and_runs_from_its_circles_stay_on_them()
{
    let all = tori(40.0, 200.0);
    let pieces = &all[1..];
    assert!(pieces.len() >= 4, "{} pieces", pieces.len());
    // Every piece but the last ends at a resonance: its mean return within
    // 0.05 of a whole number of surface periods, the circle's Fourier tail
    // past its tolerance; the next starts past it.
    for (a, b) in pieces.iter().zip(&pieces[1..]) {
        assert!(a.end.contains("Fourier tail"), "{}", a.end);
        let r = a.points.last().unwrap().surface_periods_per_return.unwrap();
        assert!(
            (r - r.round()).abs() < 0.05,
            "ends at {r} surface periods per return"
        );
        let r_next = b.points[0].surface_periods_per_return.unwrap();
        assert!(r_next > r.round(), "{r} to {r_next}");
    }
    // The fold of tori: the stable torus meets an unstable one below the
    // flat model's fold of cycles (136.2367 rpm, docs/continuation.md).
    let last = pieces.last().unwrap();
    let fold = last
        .specials
        .iter()
        .find(|s| s.kind == SpecialKind::Fold)
        .expect("a fold");
    let at = fold.point.param_value;
    assert!(at > 120.0 && at < 136.2367, "fold at {at} rpm");
    // Stable up to it, within the 0.01 rpm by which the normal modulus's
    // crossing of 1 is located apart from the fold (the circle's own
    // direction and the normal one nearing 1 are told apart by modulus).
    let upto = &last.points[..=fold.after_index];
    assert!(
        upto.iter()
            .filter(|p| p.param_value < at - 0.01)
            .all(|p| p.stable)
    );
    assert!(
        last.points
            .iter()
            .skip(fold.after_index + 1)
            .any(|p| !p.stable)
    );
    // Runs of 1,000 s from three circles (the start, a middle piece, 1 to
    // 3 rpm below the fold) return to the section on them within 1e-5 of
    // the natural scales and turn at their rotation to 1e-4.
    let mid = &pieces[pieces.len() / 2];
    let near = last
        .points
        .iter()
        .rev()
        .find(|p| p.stable && p.param_value < at - 1.0 && p.param_value > at - 3.0)
        .expect("a point 1 to 3 rpm below the fold");
    for pt in [
        &pieces[0].points[0],
        &mid.points[mid.points.len() / 2],
        near,
    ] {
        let rpm = pt.param_value;
        let (dist, ratio, n) = run_on(&lobed(rpm), pt, 1000.0);
        let want = pt.surface_periods_per_return.unwrap();
        eprintln!(
            "{rpm:.3} rpm: {n} returns, worst {dist:.2e}, mean return {ratio:.9} against {want:.9} surface periods, size {:.2e}",
            pt.circle_size.unwrap()
        );
        assert!(n > 100, "{n} returns");
        assert!(dist < 1e-5, "{rpm} rpm: a return {dist:.2e} off the circle");
        assert!(
            (ratio - want).abs() < 1e-4 * want,
            "{rpm} rpm: mean return {ratio} against the circle's {want} surface periods"
        );
    }
}

/// Issue 31, item 4: at 1800 m, 10 klbf, k_c 1.09e7, is the lobed
/// stick-slip at 100, 110, 120 and 130 rpm an attractor? At 100, 110 and
/// 130 rpm the torus the continuation finds there is normally stable, and
/// 20,000 s from rest (the check) the run ends on its circle. At
/// 120 rpm, next to the 9:1 resonance, the 15-point circle does not reach
/// the default s0 (its conjugacy to a rotation degenerates: the Fourier
/// tail grows), and the run from rest stick-slips to the end turning at
/// 9.002 to 9.006 surface periods per return, off the locked 9: a torus
/// the method cannot follow there (docs/census.md).
#[test]
fn at_100_to_130_rpm_the_run_from_rest_ends_on_a_stable_torus_of_the_continuation() {
    for rpm in [100.0, 110.0, 130.0] {
        let all = tori(rpm, rpm + 0.05);
        assert!(all[0].ended_normally, "{rpm} rpm: {}", all[0].end);
        let pt = &all[1].points[0];
        assert!((pt.param_value - rpm).abs() < 1e-9);
        assert!(pt.stable && pt.max_multiplier < 0.9, "{rpm} rpm: {pt:?}");
        // After 10,000 s, every return on the circle within 1e-5 of the
        // natural scales, and turning at its rotation to 1e-4.
        let (dist, ratio, n) = run_from_rest(&lobed(rpm), pt, 20_000.0, 10_000.0);
        let want = pt.surface_periods_per_return.unwrap();
        eprintln!(
            "{rpm} rpm: {n} returns, worst {dist:.2e}, mean return {ratio:.7} against {want:.7}"
        );
        assert!(n > 1_000, "{rpm} rpm: {n} returns");
        assert!(dist < 1e-5, "{rpm} rpm: a return {dist:.2e} off the circle");
        assert!(
            (ratio - want).abs() < 1e-4 * want,
            "{rpm} rpm: mean return {ratio} against {want}"
        );
    }
    let at_120 = tori(120.0, 120.05);
    assert!(at_120[0].end.contains("Fourier tail"), "{}", at_120[0].end);
    assert!(at_120[1].points.is_empty());
    let last = at_120[0].points.last().unwrap();
    assert!(last.param_value < 1e-5 && last.stable, "{last:?}");
    // The run from rest, against the last circle the continuation held (at
    // a smaller s0: only its returns are compared): stick-slip to the end,
    // near the 9:1 resonance but not locked to it.
    let (_, ratio, n) = run_from_rest(&lobed(120.0), last, 20_000.0, 10_000.0);
    eprintln!("120 rpm: {n} returns, mean return {ratio:.7}");
    assert!(n > 1_000, "120 rpm: {n} returns (stick-slip ended)");
    assert!(
        (ratio - 9.0).abs() < 0.01 && (ratio - 9.0).abs() > 1e-3,
        "{ratio}"
    );
}

/// The torus does not move with the shooting's tolerance: at ten times
/// tighter (rtol 1e-11 against the default 1e-10) its rotation and its
/// fold agree to 1e-4 relative (the bar; measured: 1e-11).
#[test]
fn the_torus_rotation_and_fold_do_not_move_with_the_tolerance() {
    let fold_and_start = |rtol: f64| {
        let all = tori_at(131.0, 134.0, rtol);
        let b = all.last().unwrap();
        let fold = b
            .specials
            .iter()
            .find(|s| s.kind == SpecialKind::Fold)
            .expect("a fold")
            .point
            .clone();
        let r0 = b.points[0].surface_periods_per_return.unwrap();
        (
            fold.param_value,
            fold.surface_periods_per_return.unwrap(),
            r0,
        )
    };
    let (f1, rf1, r1) = fold_and_start(1e-10);
    let (f2, rf2, r2) = fold_and_start(1e-11);
    eprintln!("fold {f1} / {f2} rpm, rotation at it {rf1} / {rf2}, at 131 rpm {r1} / {r2}");
    for (a, b) in [(f1, f2), (rf1, rf2), (r1, r2)] {
        assert!((a - b).abs() < 1e-4 * b.abs(), "{a} against {b}");
    }
    assert!((f1 - 132.2117).abs() < 0.01, "fold at {f1} rpm");
}

#[test]
fn the_envelope_takes_the_stable_tori_s_end_from_a_start_near_the_flat_fold() {
    use drillsweep_model::envelope::{Bound, StickSlipEdge, envelope_with, stable_torus_end};
    // 1800 m, 10 klbf, 100 to 160 rpm: the flat fold of cycles at 136.2367
    // rpm; the stable tori lose their normal stability at 132.206 rpm, a
    // step before their fold at 132.2117 (docs/continuation.md: 132.2117
    // from 40 rpm through the resonances).
    let settings = ContinuationSettings {
        from: 100.0,
        to: 160.0,
        ..ContinuationSettings::default()
    };
    let e = envelope_with(&lobed(100.0), &settings, StickSlipEdge::Torus).unwrap();
    let (end, kind) = stable_torus_end(&e.tori, Some(136.2367)).expect("the tori's end");
    assert_eq!(kind, SpecialKind::NormalStability);
    assert!((end - 132.206).abs() < 0.01, "{end}");
    // The start: the last stable flat cycle at least 5 % below the flat
    // fold (the cycles' points are 2 to 6 rpm apart there), not the
    // range's low end.
    let along: Vec<&Branch> = e.tori.iter().filter(|b| b.param != "s0_m").collect();
    let start = along[0].points[0].param_value;
    assert!(
        (136.2367 * 0.9..=136.2367 * 0.95).contains(&start),
        "{start}"
    );
    // The interval the tori bound: bistable up to their end, smooth past it.
    let k = e
        .intervals
        .iter()
        .position(|i| i.bound_to == Bound::TorusEnd)
        .expect("an interval bounded by the tori");
    assert!((e.intervals[k].rpm_to - end).abs() < 1e-9);
    assert_eq!(e.intervals[k + 1].bound_from, Bound::TorusEnd);
    let flat = envelope_with(&lobed(100.0), &settings, StickSlipEdge::FlatCycles).unwrap();
    let flat_edge = flat
        .intervals
        .iter()
        .find(|i| i.bound_to == Bound::CycleFold)
        .map(|i| i.rpm_to)
        .unwrap();
    assert!((flat_edge - end - 4.03).abs() < 0.05, "{flat_edge} {end}");
}
