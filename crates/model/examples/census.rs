//! Attractor censuses of the cases, with the cost of N starts
//! against one start, with and without early stopping.
//!
//! `cargo run --release -p drillsweep-model --example census`

use std::time::Instant;

use drillsweep_model::census::{CensusOptions, census};
use drillsweep_model::reference::with_operating_point;
use drillsweep_model::{Case, InitialState, Params, simulate};

fn main() {
    let base = Params::default();
    for (depth, rpm, wob, kc) in [
        (1800.0, 120.0, 10.0, 1.09e7),
        (1500.0, 163.1, 4.395, 6e6),
        (1800.0, 25.0, 10.0, 1.09e7),
    ] {
        let p = with_operating_point(&base, depth, rpm, wob, kc, "shale");
        let case = Case::new(p, InitialState::Rest);
        let t = Instant::now();
        let one = simulate(&case, None).unwrap();
        let one_ms = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "\n{depth} m, {rpm} rpm, {wob} klbf, k_c {kc:e}: one start from rest {one_ms:.1} ms ({}, {})",
            one.regime.as_str(),
            one.settling.kind.name()
        );
        for n in [8, 16] {
            for early in [false, true] {
                let opts = CensusOptions {
                    random_starts: n,
                    seed: 1,
                    early_stop: early,
                };
                let t = Instant::now();
                let c = census(&case, &opts).unwrap();
                let ms = t.elapsed().as_secs_f64() * 1e3;
                let stopped = c.starts.iter().filter(|s| s.early).count();
                println!(
                    "  N = {n:2}, early stop {early:5}: {ms:7.1} ms = {:4.1} x one start; {} attractors; {stopped} starts stopped early",
                    ms / one_ms,
                    c.attractors.len()
                );
                if n == 16 && early {
                    for (i, a) in c.attractors.iter().enumerate() {
                        let s = &a.summary;
                        println!(
                            "    #{}: {} {} basin {:.3} rest {} rotating {} pick-up {} bit speed {:.3}-{:.3} rad/s stick {:.4}",
                            a.id,
                            s.regime.as_str(),
                            s.settling.kind.name(),
                            c.basin_fraction(i).unwrap_or(f64::NAN),
                            a.from_rest,
                            a.from_rotating,
                            a.from_pick_up,
                            s.bit_speed_min_rad_s,
                            s.bit_speed_max_rad_s,
                            s.stick_fraction
                        );
                    }
                }
            }
        }
    }
}
