//! The envelope at 1800 m in shale (k_c 1.09e7) for WOB 2 to 20 klbf over
//! 20-200 rpm: the intervals and their bounds, and the cost.
//!
//! `cargo run --release -p drillsweep-model --example envelope`

use drillsweep_model::Params;
use drillsweep_model::bifurcation::ContinuationSettings;
use drillsweep_model::envelope::envelope;
use drillsweep_model::reference::with_operating_point;

fn main() {
    let t = std::time::Instant::now();
    for wob in [2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0] {
        let p = with_operating_point(&Params::default(), 1800.0, 100.0, wob, 1.09e7, "shale");
        let s = ContinuationSettings {
            from: 20.0,
            to: 200.0,
            ..ContinuationSettings::default()
        };
        let t1 = std::time::Instant::now();
        let e = envelope(&p, &s).expect("envelope");
        eprintln!(
            "  {wob} klbf: {:.2} s, rotation {} points, cycles {} points ({})",
            t1.elapsed().as_secs_f64(),
            e.rotation.points.len(),
            e.cycles.as_ref().map_or(0, |c| c.points.len()),
            e.cycles.as_ref().map_or(String::new(), |c| c.end.clone())
        );
        let parts: Vec<String> = e
            .intervals
            .iter()
            .map(|i| {
                format!(
                    "{:.1}-{:.1} {} ({}..{})",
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
