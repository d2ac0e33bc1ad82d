//! The paper's four operating points (Section 3) with the shipped defaults.

use drillsweep_model::reference::PAPER_POINTS;
use drillsweep_model::{Case, InitialState, Params, Regime, simulate};

#[test]
fn the_four_paper_points_give_the_documented_regimes() {
    // FIXME: the paper reports normal, stick-slip, bit-bounce and both at
    // 1500, 1800, 1600 and 1580 m. With the default readings of the blanks
    // (model notes) all four come out normal, from rest and from steady
    // rotation; no set of the blanks inside the plausible bounds of
    // sweeps/calibrate-paper.toml reproduces all four (docs/calibration.md:
    // the best reproduce three, on a knife edge). This test pins what the
    // defaults give, so that a change shows up here.
    for start in [InitialState::Rest, InitialState::Rotating] {
        for pt in PAPER_POINTS {
            let s = simulate(&Case::new(pt.apply(&Params::default()), start), None).unwrap();
            assert_eq!(s.regime, Regime::Normal, "{} from {start:?}", pt.name);
            // The margin: the bit speed stays far from the stick threshold
            // and the gap positive, so the verdict is not marginal.
            assert!(
                s.bit_speed_min_rad_s > 10.0,
                "{}: {}",
                pt.name,
                s.bit_speed_min_rad_s
            );
            assert!(s.min_gap_m > 1e-4, "{}: {}", pt.name, s.min_gap_m);
        }
    }
}
