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
use drillsweep_model::census::{CensusOptions, census};
use drillsweep_model::reference::{PAPER_POINTS, with_operating_point};
use drillsweep_model::simulate::initial_state;
use drillsweep_model::stability::rotation_stability;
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

/// Sample sizes of the case groups: short with DRILLSWEEP_BENCH_SHORT.
fn sized(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    if short() {
        g.sample_size(10)
            .measurement_time(Duration::from_secs(2))
            .warm_up_time(Duration::from_millis(300));
    } else {
        g.sample_size(20);
    }
}

fn cases(c: &mut Criterion) {
    let mut g = c.benchmark_group("paper_case_from_rest");
    sized(&mut g);
    for pt in PAPER_POINTS {
        for method in [Method::Auto, Method::Rodas4, Method::Dopri5, Method::Dop853] {
            let mut case = Case::new(pt.apply(&Params::default()), InitialState::Rest);
            case.solver.method = method;
            case.window = if short() {
                Window::fixed(20.0, 10.0)
            } else {
                Window::paper()
            };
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

/// The code paths of the settled window and the census: settling
/// detection (from rest and from a rotating start), the Newton shooting of
/// steady rotation with its Floquet multipliers, and a small census.
fn settled(c: &mut Criterion) {
    let mut g = c.benchmark_group("settled");
    sized(&mut g);
    let p = PAPER_POINTS[0].apply(&Params::default());
    for start in [InitialState::Rest, InitialState::Rotating] {
        let case = Case::new(p.clone(), start);
        let s = simulate(&case, None).unwrap();
        eprintln!(
            "settled 1500 m from {start:?}: {} at {:?} s, {} steps",
            s.settling.kind.name(),
            s.settling.settle_time_s,
            s.stats.steps
        );
        g.bench_function(format!("normal_1500m/{start:?}"), |b| {
            b.iter(|| simulate(black_box(&case), None).unwrap())
        });
    }
    g.bench_function("rotation_stability/normal_1500m", |b| {
        b.iter(|| rotation_stability(black_box(&p), 4e-4).unwrap())
    });
    let low = with_operating_point(&Params::default(), 1800.0, 25.0, 10.0, 1.09e7, "shale");
    let case = Case::new(low, InitialState::Rest);
    let opts = CensusOptions {
        random_starts: 4,
        seed: 1,
        early_stop: true,
    };
    g.bench_function("census_4/stick_slip_25rpm", |b| {
        b.iter(|| census(black_box(&case), &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, rhs, cases, settled);
criterion_main!(benches);
