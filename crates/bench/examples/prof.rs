use drillsweep_model::integrate::ErrorScale;
use drillsweep_model::reference::PAPER_POINTS;
use drillsweep_model::{Case, InitialState, Params, simulate};
fn main() {
    let base = Params::default();
    let which: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0);
    let rtol: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(1e-6);
    let cap: f64 = std::env::args()
        .nth(3)
        .map(|s| s.parse().unwrap())
        .unwrap_or(0.25);
    let step = std::env::args().nth(4).is_some();
    let trs: Vec<f64> = if std::env::var_os("DS_ALLWIN").is_some() {
        vec![0.0]
    } else {
        vec![150.0, 199.999]
    };
    for tr in trs {
        let mut case = Case::new(PAPER_POINTS[which].apply(&base), InitialState::Rest);
        case.solver.rtol = rtol;
        case.solver.max_step_period_fraction = cap;
        case.window.transient_s = tr;
        if step {
            case.solver.error_scale = ErrorScale::Step;
        }
        let t = std::time::Instant::now();
        let mut n = 0;
        let mut st = 0;
        let mut rj = 0;
        for _ in 0..300 {
            let s = simulate(&case, None).unwrap().stats;
            n += s.rhs_evals;
            st += s.steps;
            rj += s.rejected;
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / 300.0;
        println!(
            "transient {tr}: {ms:.3} ms per case, {} rhs, {} steps {} rejected, {:.1} ns/rhs",
            n / 300,
            st / 300,
            rj / 300,
            ms * 1e6 / (n as f64 / 300.0)
        );
    }
}
