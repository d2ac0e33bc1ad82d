//! The lobed model's stick-slip as a torus (issue 31): the flat model's
//! stick-slip cycle continued in `s0` onto the lobed surface, then in
//! rotary speed; runs of the engine's own integrator (DOP853/RODAS4, not
//! the shooting's Dormand-Prince/SDIRK4) started on the computed circle
//! return to the section on it and turn at its rotation number.

use drillsweep_model::bifurcation::torus::circle_at;
use drillsweep_model::bifurcation::{
    Branch, BranchPoint, ContinuationSettings, Family, ParamAxis, cycle_from_run, tori_from_cycle,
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
    assert!(p.stable && p.stick_fraction > 0.05, "{p:?}");
    ([p.state[0], p.state[1], p.state[2]], p.period_s)
}

fn tori(rpm: f64, to: f64) -> [Branch; 2] {
    let (y, t) = flat_cycle(rpm);
    let settings = ContinuationSettings {
        from: rpm,
        to,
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
    let ts = sys.surface_period_s();
    let c0 = pt.circle[0];
    let t0 = c0[3] * ts / (2.0 * std::f64::consts::PI);
    let y0 = State::new(c0[0], c0[1], c0[2], sys.omega_rad_s);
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
        &sys,
        &opts,
        0.05,
        t0,
        y0,
        t0 + duration,
        &mut obs,
        &mut stats,
    )
    .unwrap();
    let sc = sys.scales().state(sys.omega_rad_s);
    let mut worst: f64 = 0.0;
    for (t, y) in &obs.at {
        let on = circle_at(&pt.circle, 2.0 * std::f64::consts::PI * t / ts).unwrap();
        for i in 0..3 {
            worst = worst.max((y[i] - on[i]).abs() / sc[i]);
        }
    }
    let n = obs.at.len();
    let ratio = (obs.at[n - 1].0 - t0) / n as f64 / ts;
    (worst, ratio, n)
}

#[test]
fn the_flat_models_stick_slip_cycle_becomes_a_stable_torus_of_the_lobed_surface() {
    for rpm in [60.0, 100.0] {
        let [in_s0, _] = tori(rpm, rpm + 1.0);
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
fn runs_started_on_the_circle_return_to_it_and_turn_at_its_rotation_number() {
    // 40 rpm up to where the branch ends (the 5:1 resonance near 66 rpm:
    // the mean return nears five surface periods and the circle's Fourier
    // tail grows past its tolerance).
    let [_, up] = tori(40.0, 200.0);
    assert!(
        !up.ended_normally && up.end.contains("Fourier tail"),
        "{}",
        up.end
    );
    let last = up.points.last().unwrap();
    let r = last.surface_periods_per_return.unwrap();
    assert!(
        (r - 5.0).abs() < 0.05,
        "ends at {r} surface periods per return"
    );
    // Three points: the start, one near the middle, one near the end with
    // a circle ten times larger.
    let picks = [0, up.points.len() / 2, up.points.len() - 8];
    for &k in &picks {
        let pt = &up.points[k];
        let rpm = pt.param_value;
        let (dist, ratio, n) = run_on(&lobed(rpm), pt, 1000.0);
        let want = pt.surface_periods_per_return.unwrap();
        eprintln!(
            "{rpm:.3} rpm: {n} returns, worst {dist:.2e}, ratio {ratio:.9} vs {want:.9} (rel {:.1e}), size {:.2e}",
            (ratio - want).abs() / want,
            pt.circle_size.unwrap()
        );
        assert!(n > 150, "{n} returns");
        assert!(dist < 1e-5, "{rpm} rpm: a return {dist:.2e} off the circle");
        assert!(
            (ratio - want).abs() < 1e-4 * want,
            "{rpm} rpm: mean return {ratio} against the circle's {want} surface periods"
        );
    }
}
