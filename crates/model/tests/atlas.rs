//! The envelope interpolated between nodes ([`drillsweep_model::envelope::atlas`])
//! against the envelope computed in full, and the physical fact the cycle
//! lattice stands on.

use drillsweep_model::Params;
use drillsweep_model::bifurcation::{ContinuationSettings, SpecialKind};
use drillsweep_model::envelope::atlas::{Atlas, AtlasSettings, NodeFamily, node_edges};
use drillsweep_model::envelope::{
    Bound, cycle_edges, cycle_family, envelope, fold_flickers, rotation_edges, rotation_family,
};
use drillsweep_model::reference::with_operating_point;
use drillsweep_model::units::rpm_to_rad_s;

fn settings() -> ContinuationSettings {
    ContinuationSettings {
        from: 20.0,
        to: 200.0,
        rtol: 1e-8,
        newton_tol: 1e-6,
        ..ContinuationSettings::default()
    }
}

fn at(depth_m: f64, wob_klbf: f64, k_c: f64) -> Params {
    with_operating_point(&Params::default(), depth_m, 20.0, wob_klbf, k_c, "shale")
}

/// The default parameters with Volve F-5's 8 1/2 in bit and 6 3/4 in x
/// 2 13/16 in collars (sweeps/volve-f5-samples.toml).
fn volve_f5() -> Params {
    let mut base = Params::default();
    base.bit.radius_m = 0.10795;
    base.string.bha_outer_diameter_m = 0.17145;
    base.string.bha_inner_diameter_m = 0.0714375;
    base
}

#[test]
fn cycle_edges_do_not_depend_on_k_c() {
    // Without lobes the axial equation does not see the rotation: on the
    // rock the weight on bit is F_b whatever k_c, so the stick-slip cycles
    // and their fold are the same at any k_c (to the shooting's tolerance).
    let fold = |k_c: f64| {
        let c = cycle_family(&at(1800.0, 10.0, k_c), &settings(), None).unwrap();
        let e = cycle_edges(c.as_ref(), 20.0, 200.0);
        let f: Vec<f64> = e
            .cuts
            .iter()
            .filter(|c| c.1 == Bound::CycleFold)
            .map(|c| c.0)
            .collect();
        assert_eq!(f.len(), 1, "{e:?}");
        f[0]
    };
    let (a, b) = (fold(1.09e7), fold(5e7));
    assert!(a > 100.0 && a < 200.0, "fold at {a} rpm");
    assert!(
        (a - b).abs() < 1e-3,
        "fold {a} rpm at k_c 1.09e7, {b} at 5e7"
    );
}

#[test]
fn interpolated_envelopes_match_full_ones_between_nodes() {
    // Samples at 1700 to 1900 m and 8 to 14 klbf, k_c 1.0e7 to 1.3e7: the
    // lattice's nodes at the extremes and every 3 klbf, 100 m and 10 %;
    // two samples between nodes, against their envelopes in full.
    let samples = vec![
        at(1700.0, 8.0, 1.0e7),
        at(1900.0, 14.0, 1.3e7),
        at(1763.0, 9.7, 1.12e7),
        at(1851.0, 12.6, 1.21e7),
    ];
    let lattice = AtlasSettings {
        depth_step_m: 100.0,
        wob_step_klbf: 3.0,
        kc_step_rel: 0.1,
        ..AtlasSettings::default()
    };
    let mut atlas = Atlas::plan(&samples, &lattice, 20.0, 200.0);
    let nodes = atlas.nodes();
    let computed: Vec<_> = nodes
        .iter()
        .map(|n| (n.key, node_edges(n, &settings())))
        .collect();
    atlas.fill(computed);
    for i in [2, 3] {
        let r = atlas.rotation_at(i).unwrap();
        let c = atlas.cycles_at(i).unwrap();
        let tracked = atlas.intervals(r, c);
        let full = envelope(&samples[i], &settings()).unwrap().intervals;
        assert_eq!(tracked.len(), full.len(), "{tracked:?}\n{full:?}");
        for (a, b) in tracked.iter().zip(&full) {
            assert_eq!(
                (a.class, a.bound_from, a.bound_to),
                (b.class, b.bound_from, b.bound_to)
            );
            // The tolerance: every edge within 0.05 rpm.
            assert!((a.rpm_from - b.rpm_from).abs() < 0.05, "{a:?} {b:?}");
            assert!((a.rpm_to - b.rpm_to).abs() < 0.05, "{a:?} {b:?}");
        }
    }
}

#[test]
fn a_fold_whose_neighbours_stability_flickers_is_still_the_edge() {
    // Volve F-5 at 3,440.17 m, 11.6 klbf, k_c 5.46e7 (its 8 1/2 in bit and
    // 6 3/4 in collars): at the envelope's rtol of 1e-8 the cycles'
    // stability flickers on the points beside their fold (unstable, stable,
    // unstable), the fold at 119.94 rpm showed no change of stability, and
    // the edge was taken at the branch's return to the Hopf point (29.63
    // rpm): 90 rpm off. Such a branch is continued again at rtol 1e-10,
    // where `continue` puts the fold at 119.9424 rpm.
    let base = volve_f5();
    let p = with_operating_point(&base, 3440.171, 20.0, 11.600141, 5.4614e7, "shale");
    let s = ContinuationSettings {
        to: 350.0,
        ..settings()
    };
    let c = cycle_family(&p, &s, None).unwrap();
    assert!(!fold_flickers(c.as_ref().unwrap()));
    let e = cycle_edges(c.as_ref(), 20.0, 350.0);
    let folds: Vec<f64> = e
        .cuts
        .iter()
        .filter(|c| c.1 == Bound::CycleFold)
        .map(|c| c.0)
        .collect();
    assert_eq!(folds.len(), 1, "{e:?}");
    assert!(
        (folds[0] - 119.9424).abs() < 0.01,
        "fold at {} rpm",
        folds[0]
    );
}

#[test]
fn refined_cells_interpolate_where_a_bounce_window_opens_between_the_nodes() {
    // 1800 m, k_c 1.09e7: steady rotation has a bit-bounce window near 133
    // rpm at 2 and 4 klbf (grazing, fold, grazing) and none at 8 klbf.
    // Nodes every 3 klbf from 2 to 8: the shapes differ about a sample at
    // 3.1 klbf, so the lattice alone cannot interpolate it; halving the
    // cells gives nodes whose shapes agree about it, and at the fourth
    // level (2.9375 and 3.125 klbf) its edges of steady rotation match
    // those computed at the sample to the 0.05 rpm (0.007 rpm at
    // most; at the second level a fold at 126.04 rpm, which moves fast
    // with WOB there, is still 0.25 rpm off).
    let samples = vec![
        at(1800.0, 2.0, 1.09e7),
        at(1800.0, 8.0, 1.09e7),
        at(1800.0, 3.1, 1.09e7),
    ];
    let lattice = AtlasSettings {
        wob_step_klbf: 3.0,
        ..AtlasSettings::default()
    };
    let mut atlas = Atlas::plan(&samples, &lattice, 20.0, 200.0);
    let compute = |atlas: &mut Atlas, nodes: Vec<drillsweep_model::envelope::atlas::Node>| {
        let computed: Vec<_> = nodes
            .iter()
            .map(|n| (n.key, node_edges(n, &settings())))
            .collect();
        atlas.fill(computed);
    };
    let nodes = atlas.nodes();
    compute(&mut atlas, nodes);
    let e = atlas.rotation_at(2).unwrap_err();
    assert!(e.is_change(), "{e}");
    for _ in 0..4 {
        let finer = atlas.refine();
        assert!(!finer.is_empty());
        compute(&mut atlas, finer);
    }
    let r = atlas
        .rotation_at(2)
        .expect("interpolated in a refined cell");
    let full = envelope(&samples[2], &settings()).unwrap().edges.rotation;
    // The nodes follow steady rotation from 10 rpm, below the
    // Neimark-Sacker point at this WOB, and past the range's top.
    let r = r.within(20.0, 200.0);
    assert_eq!(r.shape(), full.shape());
    assert!(
        r.cuts
            .iter()
            .any(|c| c.1 == Bound::Rotation(SpecialKind::Grazing)),
        "{r:?}"
    );
    for (a, b) in r.cuts.iter().zip(&full.cuts) {
        assert!((a.0 - b.0).abs() < 0.05, "{a:?} {b:?}");
    }
}

#[test]
fn steady_rotation_interpolates_where_a_bounce_window_s_fold_leaves_the_range_between_nodes() {
    // Volve F-5's string at 2,930-2,990 m, 6.3-14.4 klbf, k_c 5.5e7 to
    // 6.8e7, over 20-320 rpm: steady rotation's bit-bounce window opens at
    // a fold of 303 rpm at the lowest k_c and 334 rpm at the highest, so
    // its fold leaves the range between the nodes. Followed only over the
    // range, the nodes' shapes differed (the branch stopped at 320 rpm
    // before the fold) and the sample was computed at its own point;
    // followed past it, every node has the window and the sample's edges
    // interpolate: the window's fold at 329.8 rpm, outside the range as
    // at the sample itself, and the Neimark-Sacker point within 0.01 rpm.
    let base = volve_f5();
    let f5 = |d: f64, w: f64, k: f64| with_operating_point(&base, d, 20.0, w, k, "shale");
    let samples = vec![
        f5(2957.627, 10.251288, 6.5677e7),
        f5(2930.195, 6.339612, 5.5417e7),
        f5(2990.0, 14.4224, 6.7750e7),
    ];
    let s = ContinuationSettings {
        to: 320.0,
        ..settings()
    };
    let mut atlas = Atlas::plan(&samples, &AtlasSettings::default(), 20.0, 320.0);
    let nodes: Vec<_> = atlas
        .nodes()
        .into_iter()
        .filter(|n| n.key.1 == NodeFamily::Rotation)
        .collect();
    let computed: Vec<_> = nodes.iter().map(|n| (n.key, node_edges(n, &s))).collect();
    let first_folds: Vec<f64> = computed
        .iter()
        .filter_map(|(_, e)| {
            let r = e.as_ref().ok()?.rotation()?;
            r.cuts
                .iter()
                .find(|c| c.1 == Bound::Rotation(SpecialKind::Fold))
                .map(|c| c.0)
        })
        .collect();
    assert_eq!(first_folds.len(), nodes.len(), "every node has the window");
    assert!(
        first_folds.iter().any(|&f| f < 320.0) && first_folds.iter().any(|&f| f > 320.0),
        "{first_folds:?}"
    );
    atlas.fill(computed);
    let r = atlas.rotation_at(0).expect("interpolated");
    let full = envelope(&samples[0], &s).unwrap().edges.rotation;
    let fold = r
        .cuts
        .iter()
        .find(|c| c.1 == Bound::Rotation(SpecialKind::Fold))
        .unwrap()
        .0;
    assert!(
        (fold - 329.79).abs() < 0.05,
        "the window's fold at {fold} rpm"
    );
    // Over the range: the Neimark-Sacker point alone, as at the sample.
    let over = r.within(20.0, 320.0);
    assert_eq!(over.shape(), full.shape(), "{over:?}\n{full:?}");
    assert_eq!(over.shape(), "neimark_sacker");
    assert!(
        (over.cuts[0].0 - full.cuts[0].0).abs() < 0.01,
        "{over:?} {full:?}"
    );
    for rpm in [25.0, 100.0, 250.0, 319.0] {
        assert_eq!(r.state_at(rpm), full.state_at(rpm), "{rpm} rpm");
    }
}

#[test]
fn a_sample_whose_nodes_differ_above_a_speed_is_followed_from_there_only() {
    // Volve F-5 at 3,295.0 m, 12.77 klbf, k_c 2.22e7, over 20-350 rpm:
    // some of its steady-rotation nodes have a bit-bounce window (fold,
    // grazing, fold, grazing) inside where they are followed and some
    // past it, so it is computed at the sample (whose window's first fold
    // is at 188.5 rpm); all agree on the Neimark-Sacker point. Below a speed halfway between that point and
    // the nodes' lowest window speed its edges are interpolated, and the
    // sample's own branch is followed from there: joined, they are the
    // branch from the range's low end, the same shape, every cut within
    // 1e-3 rpm (the location tolerance; the slow half of the branch,
    // which costs most, is not followed).
    // The lattice is F-5's: its samples' extremes in depth, WOB and k_c.
    let f5 = |d: f64, w: f64, k: f64| with_operating_point(&volve_f5(), d, 20.0, w, k, "unknown");
    let samples = [
        f5(3295.001, 12.769148, 2.2212e7),
        f5(2829.001, 1.50622, 6e6),
        f5(3791.999, 32.732183, 1.2072e8),
    ];
    let sample = samples[0].clone();
    let s = ContinuationSettings {
        to: 350.0,
        ..settings()
    };
    let mut atlas = Atlas::plan(&samples, &AtlasSettings::default(), 20.0, 350.0);
    let nodes: Vec<_> = atlas
        .nodes()
        .into_iter()
        .filter(|n| n.key.1 == NodeFamily::Rotation)
        .collect();
    // On two threads (each node about 0.1 s).
    let half = nodes.len().div_ceil(2);
    let computed: Vec<_> = std::thread::scope(|sc| {
        let parts: Vec<_> = nodes
            .chunks(half)
            .map(|c| {
                sc.spawn(|| {
                    c.iter()
                        .map(|n| (n.key, node_edges(n, &s)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        parts.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    atlas.fill(computed);
    let e = atlas.rotation_at(0).unwrap_err();
    assert!(e.is_change(), "{e}");
    let (low, split) = atlas
        .rotation_below(0)
        .expect("nodes that agree below a speed");
    assert_eq!(low.shape(), "neimark_sacker");
    assert!(split > 1.5 * low.cuts[0].0 && split < 350.0, "{split}");
    let mut own = atlas.at_sample(0, NodeFamily::Rotation, &sample);
    own.params.operating.omega_mr_rad_s = rpm_to_rad_s(split);
    let upper = node_edges(&own, &s).unwrap();
    let upper = upper.rotation().unwrap();
    assert!(upper.path.unwrap().0 >= split - 1e-9, "{upper:?}");
    let joined = low
        .joined(upper, split)
        .expect("the same state at the split");
    let full = rotation_edges(&rotation_family(&sample, &s).unwrap());
    assert_eq!(
        full.shape(),
        "neimark_sacker,fold,grazing,fold,grazing",
        "{full:?}"
    );
    assert_eq!(joined.shape(), full.shape(), "{joined:?}\n{full:?}");
    assert_eq!(joined.states, full.states);
    for (a, b) in joined.cuts.iter().zip(&full.cuts) {
        assert!((a.0 - b.0).abs() < 1e-3, "{a:?} {b:?}");
    }
    // A branch that does not continue the state below the split, or that
    // reaches below it, is not joined.
    let mut other = upper.clone();
    other.states[0] = Some((false, true));
    assert!(low.joined(&other, split).is_none());
    assert!(low.joined(upper, upper.cuts[0].0 + 1.0).is_none());
}
