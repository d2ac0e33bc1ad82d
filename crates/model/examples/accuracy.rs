//! The accuracy the default solver delivers on a seeded set of random
//! operating points: the relative error of the mean x maximum of the
//! paper's window (150-200 s from rest) against RODAS4 at rtol 1e-10, and
//! whether the regime agrees.
//!
//! `cargo run --release -p drillsweep-model --example accuracy`

use drillsweep_model::census::SplitMix64;
use drillsweep_model::reference::with_operating_point;
use drillsweep_model::{Case, InitialState, Method, Params, Window, simulate};

fn main() {
    let mut rng = SplitMix64(2026);
    let mut errors = Vec::new();
    let mut disagree = 0;
    let n = 40;
    for _ in 0..n {
        let depth = 1500.0 + 300.0 * rng.next_f64();
        let rpm = 40.0 + 160.0 * rng.next_f64();
        let wob = 2.0 + 18.0 * rng.next_f64();
        let kc = 10f64.powf(6.5 + 1.5 * rng.next_f64());
        let p = with_operating_point(&Params::default(), depth, rpm, wob, kc, "x");
        let mut case = Case::new(p, InitialState::Rest);
        case.window = Window::paper();
        let default = simulate(&case, None).unwrap();
        case.solver.method = Method::Rodas4;
        case.solver.rtol = 1e-10;
        let reference = simulate(&case, None).unwrap();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (a, b) = (mean(&default.x_max_m), mean(&reference.x_max_m));
        let rel = ((a - b) / b).abs();
        if default.regime != reference.regime {
            disagree += 1;
        }
        println!(
            "{depth:7.1} m {rpm:6.1} rpm {wob:5.2} klbf k_c {kc:9.3e}: {:<26} rel. error of the mean x maximum {rel:.1e}",
            reference.regime.as_str()
        );
        errors.push(rel);
    }
    errors.sort_by(f64::total_cmp);
    let q = |f: f64| errors[((errors.len() - 1) as f64 * f).round() as usize];
    println!(
        "\n{n} seeded cases: relative error median {:.1e}, 90th percentile {:.1e}, largest {:.1e}; regime differs on {disagree}",
        q(0.5),
        q(0.9),
        q(1.0)
    );
}
