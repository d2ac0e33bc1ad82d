use drillsweep_model::Params;
use drillsweep_model::bifurcation::ContinuationSettings;
use drillsweep_model::envelope::{rotation_edges, rotation_family};
use drillsweep_model::reference::with_operating_point;

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (depth, wob, kc, from, to) = (a[0], a[1], a[2], a[3], a[4]);
    let scale = a.get(5).copied().unwrap_or(1.0);
    let mut base = Params::default();
    base.bit.radius_m = 0.10795;
    base.string.bha_outer_diameter_m = 0.17145;
    base.string.bha_inner_diameter_m = 0.0714375;
    let p = with_operating_point(&base, depth, from, wob, kc, "shale");
    let d = ContinuationSettings::default();
    let s = ContinuationSettings {
        from,
        to,
        rtol: 1e-8,
        newton_tol: 1e-6,
        ds: d.ds * scale.abs(),
        ds_max: d.ds_max * scale.abs(),
        locate_tol_fraction: d.locate_tol_fraction / scale.abs(),
        ..d
    };
    let t = std::time::Instant::now();
    let s = if scale < 0.0 {
        drillsweep_model::envelope::atlas::rotation_settings(&s)
    } else {
        s
    };
    println!(
        "settings {} {} ds {} max {}",
        s.from, s.to, s.ds, s.max_points
    );
    let b = rotation_family(&p, &s).unwrap();
    let el = t.elapsed().as_secs_f64();
    let e = rotation_edges(&b);
    println!("{el:.3} s, {} points, end {}", b.points.len(), b.end);
    let mut last = 0.0;
    for (k, q) in b.points.iter().enumerate() {
        if k % 10 == 0 || (q.param_value - last).abs() > 20.0 {
            println!(
                "  {k} {:.3} gap {:.3e} stable {}",
                q.param_value, q.gap_min_m, q.stable
            );
        }
        last = q.param_value;
    }
    for c in &e.cuts {
        println!("  cut {:.7} {:?}", c.0, c.1);
    }
    println!("  states {:?}", e.states);
}
