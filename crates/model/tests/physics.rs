//! Physical and numerical facts of the model, each at a stated tolerance.

use drillsweep_model::integrate::{Step, StepObserver, integrate};
use drillsweep_model::reference::{PAPER_POINTS, stick_slip_reference};
use drillsweep_model::simulate::{initial_state, max_step_s};
use drillsweep_model::system::State;
use drillsweep_model::{
    BitState, Case, DrillString, InitialState, Method, Params, Recorder, SimError, SolverOptions,
    SolverStats, Summary, Window, simulate,
};

const METHODS: [Method; 4] = [Method::Auto, Method::Rodas4, Method::Dopri5, Method::Dop853];

/// A case at low rotary speed and high weight that sticks and slips with
/// the default friction law (one of the tests' reference problems).
fn stick_slip_case() -> Params {
    stick_slip_reference(&Params::default())
}

/// 40 s from rest with `method`, steady window from 20 s, recorded every
/// 0.1 ms over the window.
fn recorded_run(p: &Params, method: Method) -> (Summary, Recorder) {
    let mut case = Case::new(p.clone(), InitialState::Rest);
    case.solver.method = method;
    case.window = Window::fixed(40.0, 20.0);
    let mut rec = Recorder::new(20.0, 1e-4);
    let s = simulate(&case, Some(&mut rec)).unwrap();
    (s, rec)
}

fn run(p: &Params, start: InitialState, method: Method, rtol: f64, dur: f64, tr: f64) -> Summary {
    let mut case = Case::new(p.clone(), start);
    case.solver.method = method;
    case.solver.rtol = rtol;
    case.window = Window::fixed(dur, tr);
    simulate(&case, None).unwrap()
}

/// Damped oscillator `m z'' + c z' + k z = 0` from (z0, v0): z(t).
fn damped(m: f64, c: f64, k: f64, z0: f64, v0: f64, t: f64) -> f64 {
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    assert!(zeta < 1.0);
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let a = z0;
    let b = (v0 + zeta * wn * z0) / wd;
    (-zeta * wn * t).exp() * (a * (wd * t).cos() + b * (wd * t).sin())
}

#[test]
fn without_contact_both_modes_match_their_analytic_solutions() {
    // The bit lifted 0.3 m off bottom: for the first 0.45 s (less than a
    // quarter of the 2 s axial period) it does not reach the rock. Then
    // m x'' + c_a x' + k_a x = F_0 is a damped oscillator about F_0/k_a,
    // and with TOB = 0 the twist obeys I th'' + c_t th' + k_t th = -c_t omega,
    // a damped oscillator about -c_t omega / k_t.
    let p = Params::default();
    let x0 = -0.3;
    let (th0, w0) = (-1.0, 5.0);
    let start = InitialState::Given(BitState {
        x_m: x0,
        v_m_s: 0.0,
        twist_rad: th0,
        phi_dot_rad_s: w0,
        phi_mr_rad: 0.0,
    });
    for method in METHODS {
        let mut case = Case::new(p.clone(), start);
        case.solver.method = method;
        case.solver.rtol = 1e-9;
        case.window = Window::fixed(0.45, 0.0);
        let mut rec = Recorder::new(0.0, 0.01);
        simulate(&case, Some(&mut rec)).unwrap();
        let sys = DrillString::new(&p, 0.0);
        let pr = sys.props;
        let x_eq = sys.f_0_n / pr.k_a_n_per_m;
        let th_eq = -sys.c_t_n_m_s_per_rad * sys.omega_rad_s / pr.k_t_n_m_per_rad;
        assert_eq!(rec.samples.len(), 46);
        for s in &rec.samples {
            assert!(
                s.wob_n == 0.0 && s.tob_n_m == 0.0,
                "contact at t = {}",
                s.t_s
            );
            let x = x_eq
                + damped(
                    pr.m_a_kg,
                    sys.c_a_n_s_per_m,
                    pr.k_a_n_per_m,
                    x0 - x_eq,
                    0.0,
                    s.t_s,
                );
            // x within 1e-8 m (amplitude 0.34 m: a relative 3e-8).
            assert!(
                (s.x_m - x).abs() < 1e-8,
                "{method:?} x at {}: {} vs {x}",
                s.t_s,
                s.x_m
            );
            let th = th_eq
                + damped(
                    pr.i_t_kg_m2,
                    sys.c_t_n_m_s_per_rad,
                    pr.k_t_n_m_per_rad,
                    th0 - th_eq,
                    w0 - sys.omega_rad_s,
                    s.t_s,
                );
            let th_num = s.phi_rad - s.phi_mr_rad;
            assert!(
                (th_num - th).abs() < 1e-7,
                "{method:?} twist at {}: {th_num} vs {th}",
                s.t_s
            );
        }
    }
}

/// Integrates the power balance of the string step by step (Simpson on the
/// Hermite interpolant).
struct PowerBalance {
    work_in_j: f64,
    dissipated_j: f64,
    scale_j: f64,
}

impl StepObserver for PowerBalance {
    fn step(&mut self, sys: &DrillString, s: &Step) {
        let m = 0.5 * (s.t0 + s.t1);
        let pts = [(s.t0, s.y0), (m, s.at(m)), (s.t1, s.y1)];
        let h = s.t1 - s.t0;
        for (wgt, (t, y)) in [1.0, 4.0, 1.0].iter().zip(pts) {
            let f = sys.forces(t, &y);
            let (v, th, w) = (y[1], y[2], y[3]);
            // Work in: the pre-load F_0 on the axial mass, and the rotary table's
            // torque -k_t theta times its speed omega.
            let p_in = sys.f_0_n * v - sys.props.k_t_n_m_per_rad * th * sys.omega_rad_s;
            // Out: viscous losses and the work done on the rock.
            let p_out = sys.c_a_n_s_per_m * v * v
                + sys.c_t_n_m_s_per_rad * w * w
                + f.wob_n * v
                + f.tob_n_m * w;
            self.work_in_j += wgt * h / 6.0 * p_in;
            self.dissipated_j += wgt * h / 6.0 * p_out;
            self.scale_j += wgt * h / 6.0 * (p_in.abs() + p_out.abs());
        }
    }
}

#[test]
fn energy_balance_closes_over_a_smooth_run() {
    // Work in = change of energy + dissipation, to 1e-6 of the power flux.
    for method in METHODS {
        let p = PAPER_POINTS[0].apply(&Params::default());
        let (y0, _) = initial_state(&p, &InitialState::Rest);
        let sys = DrillString::new(&p, 0.0);
        let mut opts = SolverOptions {
            method,
            ..SolverOptions::default()
        };
        opts.rtol = 1e-8;
        let mut bal = PowerBalance {
            work_in_j: 0.0,
            dissipated_j: 0.0,
            scale_j: 0.0,
        };
        let mut stats = SolverStats::default();
        let (_, y1) = integrate(
            &sys,
            &opts,
            max_step_s(&sys, 0.25),
            0.0,
            y0,
            30.0,
            &mut bal,
            &mut stats,
        )
        .unwrap();
        let de = sys.energy_j(&y1) - sys.energy_j(&y0);
        let residual = bal.work_in_j - de - bal.dissipated_j;
        assert!(
            residual.abs() < 1e-6 * bal.scale_j,
            "{method:?}: in {} dE {de} out {} residual {residual} (scale {})",
            bal.work_in_j,
            bal.dissipated_j,
            bal.scale_j
        );
    }
}

fn summary_distance(a: &Summary, b: &Summary) -> [f64; 4] {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    [
        (mean(&a.x_max_m) - mean(&b.x_max_m)).abs(),
        (a.ssi - b.ssi).abs(),
        (a.wob_mean_n - b.wob_mean_n).abs() / b.wob_mean_n,
        (a.tob_mean_n_m - b.tob_mean_n_m).abs() / b.tob_mean_n_m,
    ]
}

#[test]
fn summary_of_the_1500_m_case_converges_and_all_integrators_agree() {
    // Tightening rtol from 1e-6 to 1e-7 moves the mean x maximum by less
    // than 1e-8 m (x_s is 3.3e-3 m), the severity by less than 1e-4, and the
    // mean WOB and TOB by less than 1e-5 relative. The four methods agree to
    // the same bounds, but 1e-7 m on the mean x maximum.
    let p = PAPER_POINTS[0].apply(&Params::default());
    let bounds = [1e-8, 1e-4, 1e-5, 1e-5];
    let base = run(&p, InitialState::Rest, Method::Rodas4, 1e-6, 60.0, 40.0);
    let tight = run(&p, InitialState::Rest, Method::Rodas4, 1e-7, 60.0, 40.0);
    assert_eq!(base.regime, tight.regime);
    assert_eq!(base.x_max_m.len(), tight.x_max_m.len());
    for (d, b) in summary_distance(&base, &tight).iter().zip(bounds) {
        assert!(*d < b, "tolerance: {d} >= {b}");
    }
    let bounds = [1e-7, 1e-4, 1e-5, 1e-5];
    for m in METHODS {
        let other = run(&p, InitialState::Rest, m, 1e-6, 60.0, 40.0);
        assert_eq!(base.regime, other.regime, "{m:?}");
        for (d, b) in summary_distance(&base, &other).iter().zip(bounds) {
            assert!(*d < b, "{m:?} against RODAS4: {d} >= {b}");
        }
    }
}

#[test]
fn stick_slip_reference_agrees_across_integrators() {
    // In stick-slip the steady state is a limit cycle: the integrators agree
    // on the regime, the stick fraction to 0.01 and the severity to 0.01.
    let p = stick_slip_case();
    let a = run(&p, InitialState::Rest, Method::Rodas4, 1e-6, 120.0, 60.0);
    let b = run(&p, InitialState::Rest, Method::Dopri5, 1e-6, 120.0, 60.0);
    assert!(a.stick, "the reference case must stick: {a:?}");
    assert_eq!(a.regime, b.regime);
    assert!((a.stick_fraction - b.stick_fraction).abs() < 0.01);
    assert!((a.ssi - b.ssi).abs() < 0.01);
    // The stiff method needs fewer steps through the stick phases.
    assert!(
        a.stats.steps < b.stats.steps,
        "{:?} vs {:?}",
        a.stats,
        b.stats
    );
}

#[test]
fn friction_and_cutting_torque_resist_rotation() {
    let p = Params::default();
    let sys = DrillString::new(&p, 0.0);
    let x_s = sys.static_x_m();
    for w in [-10.0, -0.1, -1e-5, 1e-5, 0.1, 10.0] {
        for th in [-3.0, 0.0, 2.0] {
            let f = sys.forces(0.3, &State::new(x_s, 0.0, th, w));
            assert!(f.tob_n_m * w > 0.0, "TOB {} at w {w}", f.tob_n_m);
        }
    }
    // At rest the torque on bit vanishes (the cutting term is regularised).
    assert_eq!(
        sys.forces(0.3, &State::new(x_s, 0.0, 0.0, 0.0)).tob_n_m,
        0.0
    );
}

#[test]
fn stuck_bit_never_turns_backwards() {
    // Bound: the bit speed never drops below -1e-4 rad/s (a quarter of the
    // stick threshold) in a stick-slip run, sampled every 1 ms and at every
    // step. With the printed (unregularised) cutting torque it does turn
    // backwards, which shows the check can fail.
    let p = stick_slip_case();
    let mut case = Case::new(p.clone(), InitialState::Rest);
    case.window = Window::fixed(60.0, 10.0);
    let mut rec = Recorder::new(10.0, 1e-3);
    let s = simulate(&case, Some(&mut rec)).unwrap();
    assert!(s.stick && s.stick_events >= 3, "{s:?}");
    let min_w = rec
        .samples
        .iter()
        .map(|s| s.phi_dot_rad_s)
        .fold(f64::INFINITY, f64::min);
    assert!(min_w > -1e-4, "min bit speed {min_w}");
    assert!(s.bit_speed_min_rad_s > -1e-4);

    case.params.laws.cutting = drillsweep_model::params::CuttingTorque::Printed;
    // zeta = 10 makes the cutting torque exceed what static friction holds:
    // from rest, with the string untwisted, the printed form turns the bit
    // backwards at once.
    case.params.bit_rock.zeta = 10.0;
    case.window.transient_s = 0.0;
    let s = simulate(&case, None).unwrap();
    assert!(
        s.bit_speed_min_rad_s < -1e-3,
        "printed cutting torque: {}",
        s.bit_speed_min_rad_s
    );
}

#[test]
fn located_maxima_coincide_with_maxima_of_a_dense_recording() {
    // Every located maximum of x matches the largest recorded x within
    // +-1 ms of it (recorded every 0.1 ms) to 1e-10 m above and 1e-11 m below, and the
    // dense record has no maximum the observer missed.
    let p = stick_slip_case();
    for method in METHODS {
        let (s, rec) = recorded_run(&p, method);
        assert!(s.x_max_m.len() > 5);
        let xs: Vec<f64> = rec.samples.iter().map(|s| s.x_m).collect();
        let dense: Vec<usize> = (1..xs.len() - 1)
            .filter(|&i| xs[i] > xs[i - 1] && xs[i] >= xs[i + 1])
            .collect();
        assert_eq!(dense.len(), s.x_max_m.len(), "{method:?}: count of maxima");
        for (&t, &x) in s.x_max_t_s.iter().zip(&s.x_max_m) {
            let near = rec.samples.iter().filter(|r| (r.t_s - t).abs() <= 1e-3);
            let best = near.map(|r| r.x_m).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                x >= best - 1e-11,
                "{method:?}: located {x} below recorded {best}"
            );
            assert!(
                x - best < 1e-10,
                "{method:?}: located {x} vs recorded {best} at {t}"
            );
        }
    }
}

#[test]
fn severity_and_smallest_gap_match_a_dense_recording() {
    // The bit-speed extremes are located where the interpolant's w' changes
    // sign, so the severity matches the extremes of a record taken every
    // 0.1 ms to 1e-6. The smallest gap is evaluated at the located minima
    // of x (and the step ends): the profile `s0 sin(n_b phi)` shifts the
    // gap's own minimum from there, by at most 2 s0 = 2e-5 m in principle;
    // here it is less than 5e-7 m above the smallest recorded gap, and never
    // below it. On the 1500 m paper point (smooth) and the stick-slip
    // reference.
    for p in [PAPER_POINTS[0].apply(&Params::default()), stick_slip_case()] {
        for method in METHODS {
            let (s, rec) = recorded_run(&p, method);
            let w: Vec<f64> = rec.samples.iter().map(|r| r.phi_dot_rad_s).collect();
            let (lo, hi) = w
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let omega = p.operating.omega_mr_rad_s;
            let recorded = (hi - lo) / (2.0 * omega);
            assert!(
                (s.ssi - recorded).abs() < 1e-6,
                "{method:?}: severity {} vs recorded {recorded}",
                s.ssi
            );
            let sys = DrillString::new(&p, 0.0);
            let gap = rec
                .samples
                .iter()
                .map(|r| r.x_m - sys.s0_m * (sys.n_b * r.phi_rad).sin())
                .fold(f64::INFINITY, f64::min);
            assert!(
                s.min_gap_m >= gap - 1e-12 && s.min_gap_m - gap < 5e-7,
                "{method:?}: smallest gap {} vs recorded {gap}",
                s.min_gap_m
            );
        }
    }
}

#[test]
fn forces_from_the_motion_equal_the_bit_forces() {
    // WOB and TOB recovered from (y, f(y)) through the equations of motion
    // equal the force evaluation to 1e-9 relative, in contact and in stick.
    let p = PAPER_POINTS[0].apply(&Params::default());
    let sys = DrillString::new(&p, 0.4);
    let x_s = sys.static_x_m();
    for (x, v, th, w) in [
        (x_s, 1e-3, -2.0, 17.0),
        (x_s * 1.3, -2e-3, -0.5, 1e-5),
        (x_s * 0.8, 0.0, 1.0, -0.3),
    ] {
        let y = State::new(x, v, th, w);
        for t in [0.0, 3.7, 151.2] {
            let f = sys.forces(t, &y);
            let (wob, tob) = sys.forces_from_motion(&y, &sys.rhs(t, &y));
            assert!((wob - f.wob_n).abs() <= 1e-9 * f.wob_n.abs().max(1.0));
            assert!((tob - f.tob_n_m).abs() <= 1e-9 * f.tob_n_m.abs().max(1.0));
        }
    }
}

#[test]
fn bad_input_is_an_error_naming_the_field() {
    let mut p = Params::default();
    p.damping.c_t_n_m_s_per_rad = f64::NAN;
    let err = simulate(&Case::new(p, InitialState::Rest), None).unwrap_err();
    match err {
        SimError::Param(e) => assert_eq!(e.field, "damping.c_t_n_m_s_per_rad"),
        e => panic!("unexpected {e}"),
    }
    let mut case = Case::new(Params::default(), InitialState::Rest);
    case.window = Window::fixed(200.0, 500.0);
    assert!(matches!(simulate(&case, None), Err(SimError::Window(_))));
    case.window = Window::default();
    case.window.settle.tolerance = f64::NAN;
    assert!(matches!(simulate(&case, None), Err(SimError::Window(_))));
}

#[test]
fn continuation_from_a_final_state_is_seamless() {
    // Running 20 s and then 20 s from the final state gives the state of one
    // 40 s run, to 1e-6 relative (only step boundaries differ).
    let p = PAPER_POINTS[0].apply(&Params::default());
    let one = run(&p, InitialState::Rest, Method::Rodas4, 1e-9, 40.0, 0.0);
    let first = run(&p, InitialState::Rest, Method::Rodas4, 1e-9, 20.0, 0.0);
    let second = run(
        &p,
        InitialState::Given(first.final_state),
        Method::Rodas4,
        1e-9,
        20.0,
        0.0,
    );
    let (a, b) = (one.final_state, second.final_state);
    assert!((a.x_m - b.x_m).abs() < 1e-6 * a.x_m.abs());
    assert!((a.twist_rad - b.twist_rad).abs() < 1e-6 * a.twist_rad.abs());
    assert!((a.phi_dot_rad_s - b.phi_dot_rad_s).abs() < 1e-6 * a.phi_dot_rad_s.abs());
    assert!((a.phi_mr_rad - b.phi_mr_rad).abs() < 1e-9);
}

#[test]
fn bit_bounce_reference_loses_contact_as_a_dense_recording_shows() {
    // The located contact losses and the bounce fraction against a 0.1 ms
    // recording of the same run (the gap sampled, its sign changes
    // counted): the same count, the fraction to 1e-3.
    let p = drillsweep_model::reference::bit_bounce_reference(&Params::default());
    let mut case = Case::new(p, InitialState::Rest);
    case.window = Window::fixed(40.0, 20.0);
    let mut rec = Recorder::new(20.0, 1e-4);
    let s = simulate(&case, Some(&mut rec)).unwrap();
    assert!(s.bounce, "the reference must bounce: {s:?}");
    let sys = DrillString::new(&case.params, 0.0);
    let gaps: Vec<f64> = rec
        .samples
        .iter()
        .map(|x| x.x_m - sys.s0_m * (sys.n_b * x.phi_rad).sin())
        .collect();
    let losses = gaps
        .windows(2)
        .filter(|w| w[0] > 0.0 && w[1] <= 0.0)
        .count() as u64;
    let off = gaps.iter().filter(|g| **g <= 0.0).count() as f64 / gaps.len() as f64;
    assert!(s.contact_losses > 10, "{}", s.contact_losses);
    assert!(
        s.contact_losses.abs_diff(losses) <= 1,
        "located {} against recorded {losses}",
        s.contact_losses
    );
    assert!(
        (s.bounce_fraction - off).abs() < 1e-3,
        "bounce fraction {} against recorded {off}",
        s.bounce_fraction
    );
}

#[test]
fn solver_work_of_the_reference_cases_is_pinned() {
    // Steps, rejected steps, right-hand-side and Jacobian evaluations of the
    // paper's window with the default solver: a change to the integrator
    // shows here. Update the numbers when a change is meant.
    use drillsweep_model::reference::bit_bounce_reference;
    let base = Params::default();
    let mut cases: Vec<(&str, Params)> = PAPER_POINTS
        .iter()
        .map(|pt| (pt.name, pt.apply(&base)))
        .collect();
    cases.push(("stick_slip_reference", stick_slip_case()));
    cases.push(("bit_bounce_reference", bit_bounce_reference(&base)));
    let got: Vec<(&str, [u64; 4])> = cases
        .into_iter()
        .map(|(name, p)| {
            let mut case = Case::new(p, InitialState::Rest);
            case.window = Window::paper();
            let st = simulate(&case, None).unwrap().stats;
            (name, [st.steps, st.rejected, st.rhs_evals, st.jac_evals])
        })
        .collect();
    let want = PINNED_WORK;
    assert_eq!(got, want, "solver work changed");
}

/// See [`solver_work_of_the_reference_cases_is_pinned`]. The stick-slip
/// reference moved on 2026-12-22 (from 4383, 1112, 50045, 2827), when
/// `Auto` began to look ahead for a stick within the step: RODAS4 takes
/// the approaches to a stick, 0.2 % more right-hand sides, 8 % fewer
/// rejected steps.
const PINNED_WORK: [(&str, [u64; 4]); 6] = [
    ("normal_1500m", [1934, 247, 27648, 25]),
    ("stick_slip_1800m", [2255, 496, 34665, 25]),
    ("bit_bounce_1600m", [2602, 424, 38034, 25]),
    ("both_1580m", [6360, 151, 82869, 25]),
    ("stick_slip_reference", [4632, 1030, 50125, 3132]),
    ("bit_bounce_reference", [5218, 3640, 110174, 27]),
];

#[test]
fn a_continued_depth_on_the_previous_torus_is_recognised_at_once() {
    // The stick-slip reference settles from rest on a thin torus (273 s).
    // A neighbouring operating point continued from its end state stays on
    // that torus: recognised within a few returns, the kind carried over,
    // the regime its own.
    let p = stick_slip_case();
    let first = simulate(&Case::new(p.clone(), InitialState::Rest), None).unwrap();
    assert_eq!(
        first.settling.kind,
        drillsweep_model::AttractorKind::QuasiPeriodic
    );
    assert!(!first.section.is_empty());
    let mut q = p.clone();
    q.operating.depth_m += 1.0;
    let case = Case::new(q, InitialState::Given(first.final_state));
    let next = drillsweep_model::simulate_continued(&case, &first).unwrap();
    assert_eq!(next.settling.kind, first.settling.kind);
    assert!(
        next.settling.settle_time_s.unwrap() < 60.0,
        "{:?}",
        next.settling
    );
    assert_eq!(next.settling.lyapunov_per_s, None);
    assert_eq!(next.regime, drillsweep_model::Regime::StickSlip);
    // Against the same case settled on its own: the same regime, and its
    // stick fraction within 0.01.
    let alone = simulate(&case, None).unwrap();
    assert_eq!(alone.regime, next.regime);
    assert!((alone.stick_fraction - next.stick_fraction).abs() < 0.01);
}
