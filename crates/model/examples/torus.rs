//! The lobed model's stick-slip torus at 1800 m, 10 klbf, k_c 1.09e7:
//! the flat model's stick-slip cycle at a speed (a run from rest), its
//! circle continued in s0 to the default 1e-5 m, then in rpm; each point's
//! rotation, normal moduli, size and Fourier tail, and the cost.
//!
//! `cargo run --release -p drillsweep-model --example torus -- RPM TO_RPM [POINTS]`

use drillsweep_model::bifurcation::{ContinuationSettings, ParamAxis, tori_from_cycle};
use drillsweep_model::reference::with_operating_point;
use drillsweep_model::{Case, InitialState, Params, simulate};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("a number"))
        .collect();
    let (rpm, to) = (
        args.first().copied().unwrap_or(60.0),
        args.get(1).copied().unwrap_or(200.0),
    );
    let lobed = with_operating_point(&Params::default(), 1800.0, rpm, 10.0, 1.09e7, "shale");
    let mut flat = lobed.clone();
    flat.formation.s0_m = 0.0;
    let t = std::time::Instant::now();
    let s = simulate(&Case::new(flat.clone(), InitialState::Rest), None).expect("runs");
    let period = s.settling.period_s.expect("a periodic attractor");
    let y = s.final_state;
    let axis = ParamAxis::rpm();
    let settings = ContinuationSettings {
        from: rpm,
        to,
        torus_points: args.get(2).map_or(15, |&n| n as usize),
        ..ContinuationSettings::default()
    };
    let cyc = drillsweep_model::bifurcation::cycle_from_run(
        &flat,
        &axis,
        &ContinuationSettings {
            from: rpm,
            to: rpm + 1.0,
            max_points: 2,
            ..settings.clone()
        },
        [y.x_m, y.v_m_s, y.twist_rad, y.phi_dot_rad_s],
        period,
    )
    .expect("starts");
    let c = &cyc.points[0];
    println!(
        "cycle at {rpm} rpm: period {:.6} s, stick {:.3}, stable {} ({:.1} s)",
        c.period_s,
        c.stick_fraction,
        c.stable,
        t.elapsed().as_secs_f64()
    );
    let t = std::time::Instant::now();
    let all = tori_from_cycle(
        &lobed,
        &axis,
        &settings,
        [c.state[0], c.state[1], c.state[2]],
        c.period_s,
    )
    .expect("starts");
    for br in &all {
        println!(
            "{} in {}: {} points, end: {} ({:.1} s)",
            br.family.as_str(),
            br.param,
            br.points.len(),
            br.end,
            t.elapsed().as_secs_f64()
        );
        for p in &br.points {
            println!(
                "  {:>12.6e} rho/2pi {:.8} size {:.3e} tail {:.1e} mods {:?} stable {} stick {:.3} it {}",
                p.param_value,
                p.surface_periods_per_return.unwrap_or(f64::NAN),
                p.circle_size.unwrap_or(f64::NAN),
                p.fourier_tail.unwrap_or(f64::NAN),
                p.multipliers
                    .iter()
                    .map(|m| (m.0 * 1e4).round() / 1e4)
                    .collect::<Vec<_>>(),
                p.stable,
                p.stick_fraction,
                p.newton_iterations
            );
        }
        for s in &br.specials {
            println!(
                "  special {} at {:.6}",
                s.kind.as_str(),
                s.point.param_value
            );
        }
    }
}
