//! The limit: for each paper case, the fewest right-hand-side evaluations
//! any offered configuration of the solver needs for a stated accuracy of
//! the steady-state summary, times the measured cost of one evaluation,
//! against the default integrator's measured time.
//!
//! Configurations: every method (Auto with either explicit stepper, Rodas4,
//! Dopri5, Dop853), both error scales, largest steps of 1/4 and 1/2 of the
//! shortest period, rtol from 1e-3 to 1e-9.
//!
//! Accuracy (against Rodas4 at rtol 1e-10, step error scale): the same
//! regime, the mean x maximum within 1e-7 m, the severity within 1e-3 and
//! the stick and bounce fractions within 1e-3.
//!
//! Cost of one evaluation: measured twice. "Independent": evaluations whose
//! inputs do not depend on each other (the CPU overlaps them). "Chained":
//! each input depends on the previous output, as the stages of every
//! Runge-Kutta or Rosenbrock method do; this is the cost a method can
//! reach, and the floor uses it.
//!
//! `cargo run --release -p drillsweep-bench --bin floor`

use std::hint::black_box;
use std::time::Instant;

use drillsweep_model::integrate::{ErrorScale, Explicit};
use drillsweep_model::reference::{PAPER_POINTS, bit_bounce_reference, stick_slip_reference};
use drillsweep_model::simulate::initial_state;
use drillsweep_model::{
    Case, DrillString, InitialState, Method, Params, Summary, Window, simulate,
};

/// One solver configuration.
#[derive(Clone, Copy)]
struct Config {
    method: Method,
    explicit: Explicit,
    scale: ErrorScale,
    cap: f64,
    rtol: f64,
}

impl Config {
    fn apply(&self, case: &Case) -> Case {
        let mut c = case.clone();
        c.solver.method = self.method;
        c.solver.auto_explicit = self.explicit;
        c.solver.error_scale = self.scale;
        c.solver.max_step_period_fraction = self.cap;
        c.solver.rtol = self.rtol;
        c
    }

    fn label(&self) -> String {
        let m = match self.method {
            Method::Auto => format!("Auto/{:?}", self.explicit),
            m => format!("{m:?}"),
        };
        let sc = match self.scale {
            ErrorScale::Step => "step",
            ErrorScale::RunningMax => "running max",
        };
        format!("{m}, {sc}, cap {}, rtol {:.0e}", self.cap, self.rtol)
    }
}

/// Best-of-`n` wall time of a case, s, and its summary.
fn timed(case: &Case, n: usize) -> (Summary, f64) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..n {
        let t = Instant::now();
        let s = simulate(case, None).expect("case runs");
        best = best.min(t.elapsed().as_secs_f64());
        out = Some(s);
    }
    (out.expect("ran"), best)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Errors of a summary against the reference: mean x maximum (m), severity,
/// stick and bounce fractions; infinite on a regime mismatch.
fn errors(s: &Summary, r: &Summary) -> [f64; 4] {
    if s.regime != r.regime || s.x_max_m.is_empty() != r.x_max_m.is_empty() {
        return [f64::INFINITY; 4];
    }
    [
        (mean(&s.x_max_m) - mean(&r.x_max_m)).abs(),
        (s.ssi - r.ssi).abs(),
        (s.stick_fraction - r.stick_fraction).abs(),
        (s.bounce_fraction - r.bounce_fraction).abs(),
    ]
}

/// The stated accuracy: same regime, 1e-7 m, 1e-3, 1e-3, 1e-3.
const STATED: [f64; 4] = [1e-7, 1e-3, 1e-3, 1e-3];

fn within(e: &[f64; 4], bound: &[f64; 4]) -> bool {
    e.iter().zip(bound).all(|(a, b)| a <= b)
}

/// Cost of one evaluation for a case, ns: (independent, chained).
fn eval_cost_ns(p: &Params) -> (f64, f64) {
    let (y, _) = initial_state(p, &InitialState::Rotating);
    let sys = DrillString::new(p, 0.0);
    let n = 4_000_000;
    let mut acc = 0.0;
    let t = Instant::now();
    for i in 0..n {
        acc += sys.rhs(black_box(i as f64 * 5e-5), black_box(&y))[3];
    }
    let independent = t.elapsed().as_secs_f64() * 1e9 / n as f64;
    black_box(acc);
    let mut yc = y;
    let t = Instant::now();
    for i in 0..n {
        let f = sys.rhs(i as f64 * 5e-5, &yc);
        yc += f * 1e-12;
    }
    let chained = t.elapsed().as_secs_f64() * 1e9 / n as f64;
    black_box(yc);
    (independent, chained)
}

fn configs() -> Vec<Config> {
    let rtols = [
        1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 1e-8, 1e-9,
    ];
    let methods = [
        (Method::Auto, Explicit::Dop853),
        (Method::Auto, Explicit::Dopri5),
        (Method::Rodas4, Explicit::Dop853),
        (Method::Dopri5, Explicit::Dopri5),
        (Method::Dop853, Explicit::Dop853),
    ];
    let mut out = Vec::new();
    for (method, explicit) in methods {
        for scale in [ErrorScale::Step, ErrorScale::RunningMax] {
            for cap in [0.25, 0.5] {
                for rtol in rtols {
                    out.push(Config {
                        method,
                        explicit,
                        scale,
                        cap,
                        rtol,
                    });
                }
            }
        }
    }
    out
}

struct Run {
    evals: u64,
    time_s: f64,
    accurate: bool,
    errors: [f64; 4],
}

fn main() {
    let base = Params::default();
    let configs = configs();
    println!(
        "{} configurations per case; accuracy: same regime, mean x_max 1e-7 m, severity, stick and bounce fractions 1e-3",
        configs.len()
    );
    // Each case with the accuracy it must meet (the chaotic bit-bounce
    // reference: its regime only).
    let mut cases: Vec<(&str, Case, [f64; 4])> = PAPER_POINTS
        .iter()
        .map(|pt| {
            let mut case = Case::new(pt.apply(&base), InitialState::Rest);
            case.window = Window::paper();
            (pt.name, case, STATED)
        })
        .collect();
    let paper = |p: Params| Case {
        window: Window::paper(),
        ..Case::new(p, InitialState::Rest)
    };
    cases.push((
        "stick_slip_reference",
        paper(stick_slip_reference(&base)),
        STATED,
    ));
    cases.push((
        "bit_bounce_reference",
        paper(bit_bounce_reference(&base)),
        [f64::INFINITY; 4],
    ));
    // runs[case][config]
    let mut runs: Vec<Vec<Run>> = Vec::new();
    let mut costs = Vec::new();
    let mut defaults = Vec::new();
    for (_, case, bound) in &cases {
        costs.push(eval_cost_ns(&case.params));
        let mut rc = case.clone();
        rc.solver.method = Method::Rodas4;
        rc.solver.rtol = 1e-10;
        rc.solver.error_scale = ErrorScale::Step;
        let reference = simulate(&rc, None).expect("reference runs");
        let run = |c: &Case, n: usize| {
            let (s, t) = timed(c, n);
            let e = errors(&s, &reference);
            Run {
                evals: s.stats.rhs_evals,
                time_s: t,
                accurate: within(&e, bound),
                errors: e,
            }
        };
        defaults.push(run(case, 11));
        runs.push(configs.iter().map(|cfg| run(&cfg.apply(case), 3)).collect());
    }
    let paper = PAPER_POINTS.len();
    println!();
    println!(
        "| case | rhs cost independent / chained (ns) | fewest rhs (configuration) | floor (ms) | default: time (ms), rhs, accurate | default / floor |"
    );
    println!("|---|---|---|---|---|---|");
    let mut floors = Vec::new();
    for (i, (name, _, _)) in cases.iter().enumerate().take(paper) {
        let (ns_ind, ns_chain) = costs[i];
        let d = &defaults[i];
        let best = runs[i]
            .iter()
            .zip(&configs)
            .filter(|(r, _)| r.accurate)
            .min_by_key(|(r, _)| r.evals);
        let Some((b, cfg)) = best else {
            println!("| {name} | none accurate | | | | |");
            floors.push(f64::NAN);
            continue;
        };
        let floor_s = b.evals as f64 * ns_chain * 1e-9;
        floors.push(floor_s);
        println!(
            "| {name} | {ns_ind:.1} / {ns_chain:.1} | {} ({}) | {:.2} | {:.2}, {}, {} | {:.2} |",
            b.evals,
            cfg.label(),
            floor_s * 1e3,
            d.time_s * 1e3,
            d.evals,
            d.accurate,
            d.time_s / floor_s
        );
    }
    println!();
    println!(
        "The default's errors against the reference (mean x_max m, severity, stick and bounce fractions):"
    );
    println!();
    for (i, (name, _, _)) in cases.iter().enumerate() {
        let e = defaults[i].errors;
        println!(
            "- {name}: {:.1e}, {:.1e}, {:.1e}, {:.1e} ({:.2} ms, {} rhs)",
            e[0],
            e[1],
            e[2],
            e[3],
            defaults[i].time_s * 1e3,
            defaults[i].evals
        );
    }
    println!();
    println!(
        "At the accuracy the default itself reaches (each summary error at most the default's):"
    );
    println!();
    println!(
        "| case | default's mean x_max error | fewest rhs (configuration) | floor (ms) | default (ms) | default / floor |"
    );
    println!("|---|---|---|---|---|---|");
    for (i, (name, _, _)) in cases.iter().enumerate().take(paper) {
        let d = &defaults[i];
        let own = d.errors.map(|e| e.max(1e-12));
        let best = runs[i]
            .iter()
            .zip(&configs)
            .filter(|(r, _)| within(&r.errors, &own))
            .min_by_key(|(r, _)| r.evals);
        if let Some((b, cfg)) = best {
            let floor_s = b.evals as f64 * costs[i].1 * 1e-9;
            println!(
                "| {name} | {:.1e} m | {} ({}) | {:.2} | {:.2} | {:.2} |",
                own[0],
                b.evals,
                cfg.label(),
                floor_s * 1e3,
                d.time_s * 1e3,
                d.time_s / floor_s
            );
        }
    }
    // The choice of the default: configurations accurate on all six cases,
    // ranked by their worst ratio to the floor over the four paper points.
    let mut ranked: Vec<(f64, usize)> = (0..configs.len())
        .filter(|&j| runs.iter().all(|r| r[j].accurate))
        .map(|j| {
            let worst = (0..paper)
                .map(|i| runs[i][j].time_s / floors[i])
                .fold(0.0, f64::max);
            (worst, j)
        })
        .collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
    println!();
    println!(
        "Configurations accurate on all four points and both references, by their worst time / floor over the four points ({} of {}):",
        ranked.len(),
        configs.len()
    );
    println!();
    println!(
        "| configuration | worst / floor | time per point (ms) | stick-slip reference (ms) | bit-bounce reference (ms) |"
    );
    println!("|---|---|---|---|---|");
    for (worst, j) in ranked.iter().take(16) {
        let times: Vec<String> = (0..paper)
            .map(|i| format!("{:.2}", runs[i][*j].time_s * 1e3))
            .collect();
        println!(
            "| {} | {worst:.2} | {} | {:.2} | {:.2} |",
            configs[*j].label(),
            times.join(", "),
            runs[paper][*j].time_s * 1e3,
            runs[paper + 1][*j].time_s * 1e3
        );
    }
}
