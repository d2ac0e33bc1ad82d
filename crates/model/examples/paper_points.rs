//! Prints the summary of the paper's four operating points from each start
//! and with each integrator: `cargo run --release --example paper_points`.

use std::time::Instant;

use drillsweep_model::reference::PAPER_POINTS;
use drillsweep_model::{Case, InitialState, Method, Params, Window, simulate};

fn main() {
    let base = Params::default();
    println!(
        "{:<18} {:<8} {:<7} {:<26} {:>6} {:>6} {:>6} {:>8} {:>8} {:>7} {:>9}",
        "point",
        "start",
        "method",
        "regime",
        "stick",
        "bounce",
        "ssi",
        "steps",
        "rhs",
        "ms",
        "published"
    );
    for pt in PAPER_POINTS {
        for (sname, start) in [
            ("rest", InitialState::Rest),
            ("rotating", InitialState::Rotating),
        ] {
            for method in [Method::Auto, Method::Rodas4, Method::Dopri5, Method::Dop853] {
                let mut case = Case::new(pt.apply(&base), start);
                case.window = Window::paper();
                case.solver.method = method;
                let t = Instant::now();
                let r = simulate(&case, None);
                let ms = t.elapsed().as_secs_f64() * 1e3;
                match r {
                    Ok(s) => println!(
                        "{:<18} {:<8} {:<7} {:<26} {:>6.3} {:>6.3} {:>6.3} {:>8} {:>8} {:>7.1} {:>9}",
                        pt.name,
                        sname,
                        format!("{method:?}"),
                        s.regime.as_str(),
                        s.stick_fraction,
                        s.bounce_fraction,
                        s.ssi,
                        s.stats.steps,
                        s.stats.rhs_evals,
                        ms,
                        pt.published.as_str()
                    ),
                    Err(e) => println!("{:<18} {:<8} {:?} error: {e}", pt.name, sname, method),
                }
            }
        }
    }
}
