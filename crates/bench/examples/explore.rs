use drillsweep_model::integrate::{ErrorScale, Explicit};
use drillsweep_model::reference::PAPER_POINTS;
use drillsweep_model::{Case, InitialState, Method, Params, Summary, simulate};
fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}
fn main() {
    let mut p = PAPER_POINTS[2].apply(&Params::default());
    p.formation.s0_m = 2e-4;
    let case = Case::new(p, InitialState::Rest);
    let mut c = case.clone();
    c.solver.method = Method::Rodas4;
    c.solver.rtol = 1e-10;
    c.solver.error_scale = ErrorScale::Step;
    let r: Summary = simulate(&c, None).unwrap();
    println!(
        "ref: mean xmax {:.6e} n {} bf {:.5} losses {} ssi {:.5}",
        mean(&r.x_max_m),
        r.x_max_m.len(),
        r.bounce_fraction,
        r.contact_losses,
        r.ssi
    );
    for (m, ex) in [
        (Method::Rodas4, Explicit::Dop853),
        (Method::Auto, Explicit::Dop853),
        (Method::Auto, Explicit::Dopri5),
    ] {
        for rtol in [1e-5, 1e-6, 1e-7, 1e-8, 1e-9] {
            let mut c = case.clone();
            c.solver.method = m;
            c.solver.rtol = rtol;
            c.solver.auto_explicit = ex;
            let s = simulate(&c, None).unwrap();
            println!(
                "  {m:?}/{ex:?} {rtol:.0e}: {}k rhs r{}  dx {:.1e} dbf {:.1e} dssi {:.1e} losses {}",
                s.stats.rhs_evals / 1000,
                s.stats.rejected,
                (mean(&s.x_max_m) - mean(&r.x_max_m)).abs(),
                (s.bounce_fraction - r.bounce_fraction).abs(),
                (s.ssi - r.ssi).abs(),
                s.contact_losses
            );
        }
    }
}
