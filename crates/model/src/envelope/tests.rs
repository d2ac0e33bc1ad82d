use super::*;
use crate::bifurcation::{BranchPoint, Family, SpecialPoint};

/// A torus point at `rpm`, stable or not.
fn at(rpm: f64, stable: bool) -> BranchPoint {
    BranchPoint {
        param_value: rpm,
        state: [0.0; 4],
        period_s: 1.0,
        x_max_m: 0.0,
        x_min_m: 0.0,
        bit_speed_min_rad_s: 0.0,
        bit_speed_max_rad_s: 1.0,
        gap_min_m: 1e-3,
        stick_fraction: 0.5,
        bounce_fraction: 0.0,
        multipliers: vec![],
        stable,
        max_multiplier: if stable { 0.9 } else { 1.1 },
        unstable_multipliers: u32::from(!stable),
        trivial_multiplier_error: None,
        flagged: false,
        newton_iterations: 2,
        surface_periods_per_return: Some(3.0),
        circle_size: Some(1e-2),
        fourier_tail: Some(1e-8),
        circle: vec![],
    }
}

/// The tori along the speed axis: stable up to 47.42 rpm, unstable at
/// 47.68, the loss located at 47.43 (1800 m, 18 klbf, k_c 1.09e7), and
/// with `fold` a fold at 47.9 after it.
fn tori(fold: bool) -> Vec<Branch> {
    let special = |kind, rpm, after_index| SpecialPoint {
        kind,
        after_index,
        point: at(rpm, false),
        converged: true,
        bracket: 1e-4,
    };
    let mut specials = vec![special(SpecialKind::NormalStability, 47.43, 2)];
    if fold {
        specials.push(special(SpecialKind::Fold, 47.9, 3));
    }
    vec![Branch {
        family: Family::Torus,
        param: "omega_mr_rpm".to_owned(),
        points: vec![
            at(40.0, true),
            at(45.0, true),
            at(47.42, true),
            at(47.68, false),
        ],
        specials,
        end: "its loss of stability".to_owned(),
        ended_normally: true,
    }]
}

#[test]
fn a_loss_of_the_tori_s_stability_far_below_the_flat_fold_is_not_where_stick_slip_ends() {
    // 78 % below the flat fold (211.43 rpm): a bifurcation of the torus or
    // a resonance, not its end; the census finds stick-slip at 123.7 rpm.
    assert_eq!(stable_torus_end(&tori(false), Some(211.43)), None);
    assert_eq!(stable_torus_end(&tori(false), None), None);
    // Within 15 % below it, as at 10 klbf (0.006 rpm before the fold).
    assert_eq!(
        stable_torus_end(&tori(false), Some(50.0)),
        Some((47.43, SpecialKind::NormalStability))
    );
    // A fold is where the stable torus meets the unstable one wherever it
    // lies.
    assert_eq!(
        stable_torus_end(&tori(true), Some(211.43)),
        Some((47.9, SpecialKind::Fold))
    );
}

#[test]
fn the_lobed_edge_is_in_play_only_within_a_quarter_below_the_flat_fold() {
    // 1800 m, 10 klbf, k_c 1.09e7 with the flat edge: bistable up to the
    // flat fold at 136.24 rpm, smooth above it (the tori end at 132.21).
    let iv = |rpm_from, rpm_to, class, bound_from, bound_to| Interval {
        rpm_from,
        rpm_to,
        class,
        bound_from,
        bound_to,
    };
    let ivs = [
        iv(
            20.0,
            33.13,
            EnvelopeClass::StickSlipOnly,
            Bound::Range,
            Bound::Rotation(SpecialKind::NeimarkSacker),
        ),
        iv(
            33.13,
            136.24,
            EnvelopeClass::Bistable,
            Bound::Rotation(SpecialKind::NeimarkSacker),
            Bound::CycleFold,
        ),
        iv(
            136.24,
            200.0,
            EnvelopeClass::SmoothOnly,
            Bound::CycleFold,
            Bound::Range,
        ),
    ];
    // The tori's end (132.21) lies between the rig's speed and the flat
    // fold: in play.
    assert_eq!(flat_fold_in_play(&ivs, 130.0), Some(136.24));
    assert_eq!(flat_fold_in_play(&ivs, 136.24), Some(136.24));
    // 25 % below it, 102.18 rpm, and no further.
    assert_eq!(flat_fold_in_play(&ivs, 102.3), Some(136.24));
    assert_eq!(flat_fold_in_play(&ivs, 102.0), None);
    // Above the fold both edges say smooth; the Neimark-Sacker point is
    // not the tori's.
    assert_eq!(flat_fold_in_play(&ivs, 140.0), None);
    assert_eq!(flat_fold_in_play(&ivs, 33.0), None);
}
