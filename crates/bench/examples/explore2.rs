use drillsweep_model::reference::PAPER_POINTS;
use drillsweep_model::{Case, InitialState, Method, Params, Window, simulate};
fn main() {
    let base = Params::default();
    for pt in PAPER_POINTS {
        let mut case = Case::new(pt.apply(&base), InitialState::Rest);
        case.window = Window {
            duration_s: 1000.0,
            transient_s: 0.0,
        };
        case.solver.method = Method::Rodas4;
        case.solver.rtol = 1e-9;
        let r = simulate(&case, None).unwrap();
        print!("{}:", pt.name);
        let n = r.x_max_m.len();
        for i in (0..n).step_by(n / 40) {
            print!(" {:.0}:{:.5e}", r.x_max_t_s[i], r.x_max_m[i]);
        }
        println!();
    }
}
