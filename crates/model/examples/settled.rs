//! The paper's four points (and the stick-slip reference) from rest and
//! from a rotating start, in the settled mode beside the paper's fixed
//! window: settle time, period, kind, regime, solver time.
//!
//! `cargo run --release -p drillsweep-model --example settled`

use std::time::Instant;

use drillsweep_model::reference::{PAPER_POINTS, stick_slip_reference};
use drillsweep_model::{Case, InitialState, Params, Window, simulate};

fn main() {
    let base = Params::default();
    let mut points: Vec<(String, Params)> = PAPER_POINTS
        .iter()
        .map(|pt| (pt.name.to_owned(), pt.apply(&base)))
        .collect();
    points.push(("stick-slip ref".into(), stick_slip_reference(&base)));
    println!(
        "| point | start | fixed 150-200 s | settled: kind | settle time (s) | period (s) | regime | summary window (s) | ms fixed | ms settled | rotation stable (max |mu|) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, p) in &points {
        for start in [InitialState::Rest, InitialState::Rotating] {
            let mut case = Case::new(p.clone(), start);
            case.window = Window::paper();
            let t = Instant::now();
            let fixed = simulate(&case, None).unwrap();
            let ms_fixed = t.elapsed().as_secs_f64() * 1e3;
            case.window = Window::default();
            let t = Instant::now();
            let s = simulate(&case, None).unwrap();
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let st = &s.settling;
            let opt = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{v:.2}"));
            println!(
                "| {name} | {start:?} | {} | {} | {} | {} | {} | {:.1}-{:.1} | {ms_fixed:.1} | {ms:.1} | {} |",
                fixed.regime.as_str(),
                st.kind.name(),
                opt(st.settle_time_s),
                opt(st.period_s),
                s.regime.as_str(),
                st.window_from_s,
                st.window_to_s,
                s.rotation.map_or("-".to_owned(), |r| format!(
                    "{} ({:.4})",
                    r.stable, r.max_multiplier
                )),
            );
        }
    }
}
