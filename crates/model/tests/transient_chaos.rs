//! Only proven attractors are attractors: with the shipped
//! `sweeps/params/paper-attractors.toml` (torsional damping at 0.04 % of
//! critical) several starts at the paper's points look chaotic at the cap
//! and leave their regime later. A chaotic verdict stands only where the
//! run keeps its regime to `settle.chaos_confirm_to_s` (20,000 s); this
//! checks every attractor a 16-start census reports at the four points by
//! an independent run: 20,000 s from its own example start in the fixed
//! window, summarised over the last 200 s.

use drillsweep_model::census::{CensusOptions, census};
use drillsweep_model::reference::{PAPER_POINTS, paper_attractors_set};
use drillsweep_model::{Case, InitialState, Regime, Window, simulate};

#[test]
fn every_attractor_of_the_paper_set_keeps_its_regime_for_20000_s() {
    let base = paper_attractors_set();
    let opts = CensusOptions {
        random_starts: 16,
        seed: 1,
        early_stop: true,
    };
    let mut moved = Vec::new();
    for pt in PAPER_POINTS {
        let case = Case::new(pt.apply(&base), InitialState::Rest);
        let c = census(&case, &opts).unwrap();
        assert!(!c.attractors.is_empty(), "{}: no attractor", pt.name);
        for a in &c.attractors {
            // A chaotic attractor has been in its regime through the check.
            if a.summary.settling.kind == drillsweep_model::AttractorKind::Chaotic {
                let p = a.summary.settling.persistent.expect("chaos persisted");
                let to = case.window.settle.chaos_confirm_to_s;
                assert_eq!(p.regime, a.summary.regime, "{}", pt.name);
                assert!(p.seen_s > 0.9 * to, "{}: {p:?}", pt.name);
            }
            let mut long = case.clone();
            long.start = InitialState::Given(a.example_start);
            long.window = Window::fixed(20_000.0, 19_800.0);
            let s = simulate(&long, None).unwrap();
            if s.regime != a.summary.regime {
                moved.push((pt.name, a.id, a.summary.regime, s.regime));
            }
        }
        // Transient chaos is reported, not dropped: a start that left its
        // chaotic regime carries it as persistent.
        for p in c.persistent() {
            assert!(p.seen_s.0 > 0.0 && p.regime != Regime::Unsettled, "{p:?}");
        }
    }
    assert!(
        moved.is_empty(),
        "attractors that changed regime: {moved:?}"
    );
}
