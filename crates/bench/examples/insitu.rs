use drillsweep_model::observe::Recorder;
use drillsweep_model::reference::PAPER_POINTS;
use drillsweep_model::simulate::initial_state;
use drillsweep_model::system::State;
use drillsweep_model::{Case, DrillString, InitialState, Params, simulate};
use std::hint::black_box;
fn main() {
    let base = Params::default();
    for pt in PAPER_POINTS {
        let case = Case::new(pt.apply(&base), InitialState::Rest);
        let mut rec = Recorder::new(0.0, 1e-3);
        simulate(&case, Some(&mut rec)).unwrap();
        let (_, phi0) = initial_state(&case.params, &case.start);
        let sys = DrillString::new(&case.params, phi0);
        let pts: Vec<(f64, State)> = rec
            .samples
            .iter()
            .map(|s| {
                (
                    s.t_s,
                    State::new(s.x_m, s.v_m_s, s.phi_rad - s.phi_mr_rad, s.phi_dot_rad_s),
                )
            })
            .collect();
        let t = std::time::Instant::now();
        let mut acc = 0.0;
        for _ in 0..20 {
            for (tt, y) in &pts {
                acc += sys.rhs(black_box(*tt), black_box(y))[3];
            }
        }
        let ns = t.elapsed().as_secs_f64() * 1e9 / (20 * pts.len()) as f64;
        // fixed state, small t (the old benchmark)
        let (y, _) = initial_state(&case.params, &InitialState::Rotating);
        let t = std::time::Instant::now();
        for i in 0..4_000_000 {
            acc += sys.rhs(black_box(i as f64 * 1e-6), black_box(&y))[3];
        }
        let ns2 = t.elapsed().as_secs_f64() * 1e9 / 4e6;
        // dependent chain: each input depends on the previous output
        let mut yc = y;
        let t = std::time::Instant::now();
        for i in 0..4_000_000 {
            let f = sys.rhs(i as f64 * 5e-5, &yc);
            yc += f * 1e-9;
        }
        let ns3 = t.elapsed().as_secs_f64() * 1e9 / 4e6;
        black_box(yc);
        black_box(acc);
        println!(
            "{}: in situ {ns:.1} ns, fixed state {ns2:.1} ns, chained {ns3:.1} ns",
            pt.name
        );
    }
}
