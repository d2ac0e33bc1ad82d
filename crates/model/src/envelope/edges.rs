//! What each family says along the speed axis, on its own: where it
//! changes (its cuts: the special points that bound an envelope's
//! intervals) and what holds between them (its state on each piece).
//!
//! The envelope's intervals are assembled from the two families' edges
//! ([`intervals`]), so an envelope whose edges were interpolated between
//! computed ones (the atlas along a log, [`super::atlas`]) has exactly the
//! meaning of one computed in full: the same cuts, the same classes of the
//! same states.

use serde::{Deserialize, Serialize};

use super::{Bound, EnvelopeClass, Interval};
use crate::bifurcation::{Branch, BranchPoint, SpecialKind};

/// Steady rotation on one piece: `None` where its branch does not reach,
/// else `(stable, off the rock)`.
pub type RotationState = Option<(bool, bool)>;

/// One family's cuts and its state on each of the `cuts.len() + 1` pieces
/// between them.
///
/// Two readings: without `path`, the cuts are in increasing speed and the
/// pieces lie between them (the first from the range's low end, the last
/// beyond the last cut). With `path = Some((start, end))` the cuts are the
/// special points in their order along the branch (by arclength), which
/// runs from `start` rpm through them to `end` rpm, turning back at its
/// folds; the state at a speed is that of the first piece along the branch
/// that spans it (as the envelope reads a branch). Two edges of a branch
/// that cross in speed as the operating point moves (a grazing point
/// passing a fold of a bit-bounce window) keep their order along the
/// branch, so the shape does not change where the speeds swap.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Edges<S> {
    /// Speed (rpm) and kind of each cut.
    pub cuts: Vec<(f64, Bound)>,
    /// The state on each piece.
    pub states: Vec<S>,
    /// Along a branch: its first and last speed, rpm.
    pub path: Option<(f64, f64)>,
}

impl<S: Copy + PartialEq> Edges<S> {
    /// The state at `rpm` (on the piece holding it; along a branch, the
    /// first such piece, and `None` where no piece spans it).
    pub fn state_at(&self, rpm: f64) -> Option<S> {
        match self.path {
            None => Some(self.states[self.cuts.partition_point(|c| c.0 < rpm)]),
            Some((start, end)) => {
                let mut ends = vec![start];
                ends.extend(self.cuts.iter().map(|c| c.0));
                ends.push(end);
                ends.windows(2)
                    .position(|w| w[0].min(w[1]) <= rpm && rpm <= w[0].max(w[1]))
                    .map(|k| self.states[k])
            }
        }
    }

    /// Whether two edges have the same cuts (kinds, in order) and states:
    /// then each cut of one is the same bifurcation as the other's, and
    /// their speeds can be interpolated.
    pub fn same_shape(&self, other: &Self) -> bool {
        self.states == other.states
            && self.cuts.len() == other.cuts.len()
            && self.cuts.iter().zip(&other.cuts).all(|(a, b)| a.1 == b.1)
    }

    /// A name of the shape, for the reason a sample was computed in full:
    /// `hopf,fold_of_cycles`.
    pub fn shape(&self) -> String {
        if self.cuts.is_empty() {
            return "no edge".to_owned();
        }
        let names: Vec<&str> = self.cuts.iter().map(|c| c.1.as_str()).collect();
        names.join(",")
    }
}

/// The two families' edges of one case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FamilyEdges {
    /// Steady rotation of the case as given, over the envelope's range.
    pub rotation: Edges<RotationState>,
    /// The stable stick-slip cycles of the autonomous system (true: a
    /// stable cycle), over the range the cycles were followed.
    pub cycles: Edges<bool>,
}

/// The value of `f` at `rpm` along a branch: the first pair of consecutive
/// points about `rpm` (in arclength order), for which `keep` holds at both.
fn along<T>(
    b: &Branch,
    rpm: f64,
    keep: impl Fn(&BranchPoint) -> bool,
    f: impl Fn(&BranchPoint, &BranchPoint, f64) -> T,
) -> Option<T> {
    b.points.windows(2).find_map(|w| {
        let (a, c) = (&w[0], &w[1]);
        let (x0, x1) = (a.param_value, c.param_value);
        let inside = (x0 - rpm) * (x1 - rpm) <= 0.0 && x0 != x1;
        (inside && keep(a) && keep(c)).then(|| f(a, c, (rpm - x0) / (x1 - x0)))
    })
}

/// The middle of each piece between `lo`, the cuts and `hi` (beyond a
/// last cut at or above `hi`: a little past it).
fn middles(cuts: &[(f64, Bound)], lo: f64, hi: f64) -> Vec<f64> {
    let mut ends = vec![lo];
    ends.extend(cuts.iter().map(|c| c.0));
    let last = *ends.last().unwrap_or(&lo);
    ends.push(if last < hi {
        hi
    } else {
        last + 1e-3 * (hi - lo)
    });
    ends.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
}

/// Steady rotation's edges along its branch: its Hopf / Neimark-Sacker,
/// fold and grazing points in branch order, and on each piece between
/// them whether it is stable and on the rock (at a branch point inside the
/// piece, or the first after it where the piece holds none).
pub fn rotation_edges(rot: &Branch) -> Edges<RotationState> {
    let mut sp: Vec<&crate::bifurcation::SpecialPoint> = rot
        .specials
        .iter()
        .filter(|s| {
            matches!(
                s.kind,
                SpecialKind::Hopf
                    | SpecialKind::NeimarkSacker
                    | SpecialKind::Fold
                    | SpecialKind::Grazing
            )
        })
        .collect();
    // Branch order: by the point before each, then along that step.
    sp.sort_by(|a, b| {
        a.after_index.cmp(&b.after_index).then_with(|| {
            let x0 = rot.points.get(a.after_index).map_or(0.0, |p| p.param_value);
            (a.point.param_value - x0)
                .abs()
                .total_cmp(&(b.point.param_value - x0).abs())
        })
    });
    let n = rot.points.len();
    let (Some(first), Some(last)) = (rot.points.first(), rot.points.last()) else {
        return Edges {
            cuts: vec![],
            states: vec![None],
            path: None,
        };
    };
    let state = |p: &BranchPoint| Some((p.stable, p.gap_min_m <= 0.0));
    // Piece k runs from special k-1 to special k: its points are those
    // after the first's step up to the second's.
    let mut bounds: Vec<usize> = vec![0];
    bounds.extend(sp.iter().map(|s| s.after_index + 1));
    bounds.push(n);
    let states = bounds
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1].max(w[0] + 1).min(n));
            let mid = (a + b - 1) / 2;
            rot.points.get(mid.min(n - 1)).and_then(state)
        })
        .collect();
    Edges {
        cuts: sp
            .iter()
            .map(|s| (s.point.param_value, Bound::Rotation(s.kind)))
            .collect(),
        states,
        path: Some((first.param_value, last.param_value)),
    }
}

/// The stable cycles' edges above `lo` rpm: the folds where the cycles
/// change stability and where the computed stable cycles end, and between
/// them whether a stable cycle exists. `hi` is the envelope's top (the
/// cycles are followed beyond it, so cuts above it are kept: a fold that
/// moves across the top does not change the shape).
pub fn cycle_edges(cycles: Option<&Branch>, lo: f64, hi: f64) -> Edges<bool> {
    let Some(b) = cycles else {
        return Edges {
            cuts: vec![],
            states: vec![false],
            path: None,
        };
    };
    // Folds where the cycles change stability (the fold near a Hopf point,
    // where the amplitude passes through zero, is none).
    let changes = |i: usize| {
        b.points
            .get(i + 1)
            .is_some_and(|n| n.stable != b.points[i].stable)
    };
    let is_fold = |s: &&crate::bifurcation::SpecialPoint| {
        s.kind == SpecialKind::Fold && changes(s.after_index)
    };
    let mut cuts: Vec<(f64, Bound)> = b
        .specials
        .iter()
        .filter(is_fold)
        .map(|s| (s.point.param_value, Bound::CycleFold))
        .collect();
    let stable: Vec<f64> = b
        .points
        .iter()
        .filter(|p| p.stable)
        .map(|p| p.param_value)
        .collect();
    if let (Some(min), Some(max)) = (
        stable.iter().copied().reduce(f64::min),
        stable.iter().copied().reduce(f64::max),
    ) {
        let has_fold = b.specials.iter().any(|s| is_fold(&s));
        for (end, is_fold_end) in [(min, false), (max, true)] {
            if !(is_fold_end && has_fold) {
                cuts.push((end, Bound::CycleEnd));
            }
        }
    }
    cuts.retain(|(x, _)| *x > lo);
    cuts.sort_by(|a, c| a.0.total_cmp(&c.0));
    let states = middles(&cuts, lo, hi)
        .into_iter()
        .map(|rpm| along(b, rpm, |p| p.stable, |_, _, _| ()).is_some())
        .collect();
    Edges {
        cuts,
        states,
        path: None,
    }
}

/// The stable stick-slip edges with the lobed model's tori: `flat` (the
/// flat cycles' [`cycle_edges`]) with its fold of cycles moved to where
/// the stable tori end ([`super::stable_torus_end`]: the first fold of the
/// last piece along the speed axis, where the stable tori meet the
/// unstable ones, or their loss of normal stability where it comes
/// first), of kind [`Bound::TorusEnd`]. Between the tori's pieces (the resonances, where
/// the motion locks to the lobes) stick-slip is taken to go on, as the
/// flat cycles say (at 1800 m, 120 rpm, 10 klbf, in the 9:1 gap, a
/// 20,000 s run stays on a stable stick-slip torus: docs/census.md). Where
/// the tori show no end, or the flat cycles no fold to move, `flat` as it
/// is.
pub fn torus_edges(flat: Edges<bool>, tori: &[Branch]) -> Edges<bool> {
    let Some((fold, _)) = super::stable_torus_end(tori) else {
        return flat;
    };
    // The flat fold the tori's stands for: the nearest one.
    let Some(k) = flat
        .cuts
        .iter()
        .enumerate()
        .filter(|(_, c)| c.1 == Bound::CycleFold)
        .min_by(|a, b| (a.1.0 - fold).abs().total_cmp(&(b.1.0 - fold).abs()))
        .map(|(k, _)| k)
    else {
        return flat;
    };
    let mut out = flat;
    let neighbours_ok =
        (k == 0 || out.cuts[k - 1].0 < fold) && out.cuts.get(k + 1).is_none_or(|c| fold < c.0);
    if !neighbours_ok {
        // The tori's fold passes another edge of the cycles: the shape is
        // not the flat one's, and the flat fold stays.
        return out;
    }
    out.cuts[k] = (fold, Bound::TorusEnd);
    out
}

/// The class where steady rotation is in `rotation` and a stable cycle
/// exists or not.
pub fn classify(rotation: RotationState, cycle: bool) -> EnvelopeClass {
    match (rotation, cycle) {
        (Some((true, false)), false) => EnvelopeClass::SmoothOnly,
        (Some((true, false)), true) => EnvelopeClass::Bistable,
        (Some((false, false)), true) => EnvelopeClass::StickSlipOnly,
        (Some((_, true)), true) => EnvelopeClass::StickSlipAndBitBounce,
        (Some((true, true)), false) => EnvelopeClass::BitBounce,
        (None, true) => EnvelopeClass::StickSlipOnly,
        _ => EnvelopeClass::Unsettled,
    }
}

/// The intervals over `lo..hi` rpm: cut at both families' cuts inside the
/// range, each piece classed by both families' states there, neighbours of
/// one class merged.
pub fn intervals(edges: &FamilyEdges, lo: f64, hi: f64) -> Vec<Interval> {
    let mut cuts: Vec<(f64, Bound)> = edges
        .rotation
        .cuts
        .iter()
        .chain(&edges.cycles.cuts)
        .copied()
        .filter(|(x, _)| *x > lo && *x < hi)
        .collect();
    cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut ends = vec![(lo, Bound::Range)];
    ends.extend(cuts);
    ends.push((hi, Bound::Range));
    let mut out: Vec<Interval> = Vec::new();
    for w in ends.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b.0 - a.0 <= 1e-9 * (hi - lo) {
            continue;
        }
        let mid = 0.5 * (a.0 + b.0);
        let class = classify(
            edges.rotation.state_at(mid).flatten(),
            edges.cycles.state_at(mid).unwrap_or(false),
        );
        match out.last_mut() {
            Some(last) if last.class == class => {
                last.rpm_to = b.0;
                last.bound_to = b.1;
            }
            _ => out.push(Interval {
                rpm_from: a.0,
                rpm_to: b.0,
                class,
                bound_from: a.1,
                bound_to: b.1,
            }),
        }
    }
    out
}
