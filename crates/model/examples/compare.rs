//! Compares the integrators on a stick-slip case: `cargo run --release --example compare`.
use drillsweep_model::*;
use std::time::Instant;
fn main() {
    let p = drillsweep_model::reference::stick_slip_reference(&Params::default());
    for method in [Method::Auto, Method::Rodas4, Method::Dopri5, Method::Dop853] {
        for rtol in [3e-5, 1e-6] {
            let mut case = Case::new(p.clone(), InitialState::Rest);
            case.window = Window::paper();
            case.solver.method = method;
            case.solver.rtol = rtol;
            let t = Instant::now();
            let s = simulate(&case, None).unwrap();
            let ms = t.elapsed().as_secs_f64() * 1e3;
            println!(
                "{method:?} rtol {rtol:e}: {} stick {:.4} ssi {:.4} xmax0 {:.6e} steps {} rej {} rhs {} ms {ms:.1}",
                s.regime.as_str(),
                s.stick_fraction,
                s.ssi,
                s.x_max_m.iter().cloned().fold(0.0, f64::max),
                s.stats.steps,
                s.stats.rejected,
                s.stats.rhs_evals
            );
        }
    }
}
