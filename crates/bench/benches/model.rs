//! Criterion benchmarks: the right-hand side alone (independent evaluations
//! and a chain of dependent ones), and one case at each of the paper's four
//! operating points with each integrator (its steps, rejected steps, and
//! function and Jacobian evaluations printed to stderr before its time).
//!
//! `cargo bench -p drillsweep-bench` (full), or with
//! `DRILLSWEEP_BENCH_SHORT=1` a short variant (20 s of simulated time, fewer
//! samples) that fits CI.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use drillsweep_model::reference::PAPER_POINTS;
use drillsweep_model::simulate::initial_state;
use drillsweep_model::{Case, DrillString, InitialState, Method, Params, Window, simulate};

fn short() -> bool {
    std::env::var_os("DRILLSWEEP_BENCH_SHORT").is_some()
}

fn rhs(c: &mut Criterion) {
    let p = PAPER_POINTS[0].apply(&Params::default());
    let (y, _) = initial_state(&p, &InitialState::Rotating);
    let sys = DrillString::new(&p, 0.0);
    c.bench_function("rhs", |b| b.iter(|| sys.rhs(black_box(1.3), black_box(&y))));
    c.bench_function("rhs_jac", |b| {
        b.iter(|| sys.rhs_jac(black_box(1.3), black_box(&y)))
    });
    // 1,000 evaluations, each on a state that depends on the previous
    // result, as the stages of an integrator are: the latency, which is what
    // `--bin floor` charges per evaluation (divide the time by 1,000).
    c.bench_function("rhs_chained_x1000", |b| {
        b.iter(|| {
            let mut yc = y;
            for i in 0..1000 {
                let f = sys.rhs(black_box(100.0 + f64::from(i) * 0.05), &yc);
                yc += f * 1e-12;
            }
            yc
        })
    });
}

fn cases(c: &mut Criterion) {
    let mut g = c.benchmark_group("paper_case_from_rest");
    if short() {
        g.sample_size(10)
            .measurement_time(Duration::from_secs(2))
            .warm_up_time(Duration::from_millis(300));
    } else {
        g.sample_size(20);
    }
    for pt in PAPER_POINTS {
        for method in [Method::Auto, Method::Rodas4, Method::Dopri5, Method::Dop853] {
            let mut case = Case::new(pt.apply(&Params::default()), InitialState::Rest);
            case.solver.method = method;
            if short() {
                case.window = Window::fixed(20.0, 10.0);
            }
            // The work behind the time, printed once per benchmark.
            let st = simulate(&case, None).unwrap().stats;
            eprintln!(
                "{}/{method:?}: {} steps, {} rejected, {} rhs, {} Jacobian evaluations",
                pt.name, st.steps, st.rejected, st.rhs_evals, st.jac_evals
            );
            g.bench_function(format!("{}/{method:?}", pt.name), |b| {
                b.iter(|| simulate(black_box(&case), None).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, rhs, cases);
criterion_main!(benches);
