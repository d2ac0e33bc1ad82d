//! The limit: for each paper case, the fewest right-hand-side evaluations
//! any of the offered methods needs for a stated accuracy of the
//! steady-state summary, times the measured cost of one evaluation, against
//! the default integrator's measured time.
//!
//! Accuracy (against Rodas4 at rtol 1e-10): the same regime, the mean x
//! maximum within 1e-7 m, the severity within 1e-3 and the stick and bounce
//! fractions within 1e-3.
//!
//! `cargo run --release -p drillsweep-bench --bin floor`

use std::hint::black_box;
use std::time::Instant;

use drillsweep_model::reference::PAPER_POINTS;
use drillsweep_model::simulate::initial_state;
use drillsweep_model::{Case, DrillString, InitialState, Method, Params, Summary, simulate};

fn run(case: &Case, method: Method, rtol: f64) -> (Summary, f64) {
    let mut c = case.clone();
    c.solver.method = method;
    c.solver.rtol = rtol;
    // Best of three for the time.
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..3 {
        let t = Instant::now();
        let s = simulate(&c, None).expect("case runs");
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

fn accurate(s: &Summary, r: &Summary) -> bool {
    within(&errors(s, r), &STATED)
}

fn main() {
    let base = Params::default();
    // Cost of one right-hand-side evaluation, ns.
    let p0 = PAPER_POINTS[0].apply(&base);
    let (y, _) = initial_state(&p0, &InitialState::Rotating);
    let sys = DrillString::new(&p0, 0.0);
    let n = 5_000_000;
    let t = Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        acc += sys.rhs(black_box(i as f64 * 1e-6), black_box(&y))[3];
    }
    let ns_rhs = t.elapsed().as_secs_f64() * 1e9 / n as f64;
    black_box(acc);
    println!("one right-hand-side evaluation: {ns_rhs:.1} ns");
    println!();
    println!(
        "| case | fewest rhs (method, rtol) | floor (ms) | default Auto 1e-6 (ms, rhs) | default / floor | default accurate |"
    );
    println!("|---|---|---|---|---|---|");
    let mut own_rows = Vec::new();
    let rtols = [
        1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 1e-8, 1e-9,
    ];
    for pt in PAPER_POINTS {
        let case = Case::new(pt.apply(&base), InitialState::Rest);
        let (reference, _) = run(&case, Method::Rodas4, 1e-10);
        let (d, t_default) = run(&case, Method::Auto, 1e-6);
        // The accuracy the default itself reaches (never tighter than 1e-12).
        let own = errors(&d, &reference).map(|e| e.max(1e-12));
        let mut best: Option<(u64, Method, f64)> = None;
        let mut best_own: Option<(u64, Method, f64)> = None;
        for method in [Method::Auto, Method::Rodas4, Method::Dopri5] {
            for &rtol in &rtols {
                let (s, _) = run(&case, method, rtol);
                let e = errors(&s, &reference);
                if within(&e, &STATED) && best.is_none_or(|b| s.stats.rhs_evals < b.0) {
                    best = Some((s.stats.rhs_evals, method, rtol));
                }
                if within(&e, &own) && best_own.is_none_or(|b| s.stats.rhs_evals < b.0) {
                    best_own = Some((s.stats.rhs_evals, method, rtol));
                }
            }
        }
        for r in [1e-4, 1e-5] {
            let (s, t) = run(&case, Method::Auto, r);
            eprintln!(
                "  {} Auto rtol {r:e}: {:.2} ms, {} rhs, accurate {}",
                pt.name,
                t * 1e3,
                s.stats.rhs_evals,
                accurate(&s, &reference)
            );
        }
        if let Some((evals, m, r)) = best_own {
            let floor_ms = evals as f64 * ns_rhs * 1e-6;
            own_rows.push(format!(
                "| {} | {:.1e} m | {evals} ({m:?}, {r:e}) | {floor_ms:.2} | {:.2} | {:.1} |",
                pt.name,
                own[0],
                t_default * 1e3,
                t_default * 1e3 / floor_ms
            ));
        }
        match best {
            Some((evals, m, r)) => {
                let floor_ms = evals as f64 * ns_rhs * 1e-6;
                println!(
                    "| {} | {evals} ({m:?}, {r:e}) | {floor_ms:.2} | {:.2} ({}) | {:.1} | {} |",
                    pt.name,
                    t_default * 1e3,
                    d.stats.rhs_evals,
                    t_default * 1e3 / floor_ms,
                    accurate(&d, &reference)
                );
            }
            None => println!(
                "| {} | none accurate | - | {:.2} | - | - |",
                pt.name,
                t_default * 1e3
            ),
        }
    }
    println!();
    println!(
        "At the accuracy the default itself reaches (each summary error at most the default's):"
    );
    println!();
    println!(
        "| case | default's mean x_max error | fewest rhs (method, rtol) | floor (ms) | default (ms) | default / floor |"
    );
    println!("|---|---|---|---|---|---|");
    for r in own_rows {
        println!("{r}");
    }
}
