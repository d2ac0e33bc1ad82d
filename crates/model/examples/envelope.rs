//! The envelope at 1800 m in shale (k_c 1.09e7) for WOB 2 to 20 klbf over
//! 20-200 rpm: the intervals and their bounds, and the cost. With
//! arguments, one WOB and range, and the stick-slip edge from the flat
//! cycles, the tori or runs of the lobed model:
//!
//! `cargo run --release -p drillsweep-model --example envelope [-- WOB_KLBF FROM TO flat|torus|runs]`

use drillsweep_model::Params;
use drillsweep_model::bifurcation::ContinuationSettings;
use drillsweep_model::envelope::{StickSlipEdge, envelope_with};
use drillsweep_model::reference::with_operating_point;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let num = |k: usize| args.get(k).map(|a| a.parse::<f64>().expect("a number"));
    let wobs = match num(0) {
        Some(w) => vec![w],
        None => vec![2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0],
    };
    let (from, to) = (num(1).unwrap_or(20.0), num(2).unwrap_or(200.0));
    let edge = match args.get(3).map(String::as_str) {
        Some("torus") => StickSlipEdge::Torus,
        Some("runs") => StickSlipEdge::Runs,
        _ => StickSlipEdge::FlatCycles,
    };
    let t = std::time::Instant::now();
    for wob in wobs {
        let p = with_operating_point(&Params::default(), 1800.0, from, wob, 1.09e7, "shale");
        let s = ContinuationSettings {
            from,
            to,
            ..ContinuationSettings::default()
        };
        let t1 = std::time::Instant::now();
        let e = envelope_with(&p, &s, edge).expect("envelope");
        eprintln!(
            "  {wob} klbf: {:.2} s, rotation {} points ({}), cycles {} points ({}), {} tori",
            t1.elapsed().as_secs_f64(),
            e.rotation.points.len(),
            e.rotation.end,
            e.cycles.as_ref().map_or(0, |c| c.points.len()),
            e.cycles.as_ref().map_or(String::new(), |c| c.end.clone()),
            e.tori.len()
        );
        for b in &e.tori {
            eprintln!(
                "    torus in {}: {} points, {} special, end: {}",
                b.param,
                b.points.len(),
                b.specials.len(),
                b.end
            );
        }
        let parts: Vec<String> = e
            .intervals
            .iter()
            .map(|i| {
                format!(
                    "{:.4}-{:.4} {} ({}..{})",
                    i.rpm_from,
                    i.rpm_to,
                    i.class.as_str(),
                    i.bound_from.as_str(),
                    i.bound_to.as_str()
                )
            })
            .collect();
        println!("{wob:>4} klbf: {}", parts.join(" | "));
    }
    println!("wall {:.2} s", t.elapsed().as_secs_f64());
}
