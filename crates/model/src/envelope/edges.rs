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
                let ends = self.ends(start, end);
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
        self.same_pieces((0, self.cuts.len()), other, (0, other.cuts.len()))
    }

    /// Along a branch from `start` to `end` rpm: where each piece begins
    /// and ends (piece `k` from `ends[k]` to `ends[k + 1]`).
    fn ends(&self, start: f64, end: f64) -> Vec<f64> {
        let mut ends = Vec::with_capacity(self.cuts.len() + 2);
        ends.push(start);
        ends.extend(self.cuts.iter().map(|c| c.0));
        ends.push(end);
        ends
    }

    /// Along a branch: the pieces that decide the state at every speed
    /// from `l` to `h` rpm, as the first and last piece's index. The
    /// state at a speed is that of the first piece spanning it, so the
    /// pieces before the branch first reaches `l` hold speeds below `l`
    /// only, and those after it first passes `h` none that an earlier
    /// piece does not hold (every fold is a cut, so each piece is
    /// monotone in speed). Without a path, every piece.
    fn spanning(&self, l: f64, h: f64) -> (usize, usize) {
        let n = self.states.len();
        let Some((start, end)) = self.path else {
            return (0, n - 1);
        };
        let ends = self.ends(start, end);
        let top = |k: usize| ends[k].max(ends[k + 1]);
        let first = (0..n).find(|&k| top(k) >= l).unwrap_or(0);
        let last = (first..n).find(|&k| top(k) > h).unwrap_or(n - 1);
        (first, last)
    }

    /// Whether `self`'s pieces from `a.0` to `a.1` and `other`'s from
    /// `b.0` to `b.1` ([`Self::spanning`]) have the same cuts and states.
    fn same_pieces(&self, a: (usize, usize), other: &Self, b: (usize, usize)) -> bool {
        self.states[a.0..=a.1] == other.states[b.0..=b.1]
            && a.1 - a.0 == b.1 - b.0
            && self.cuts[a.0..a.1]
                .iter()
                .zip(&other.cuts[b.0..b.1])
                .all(|(x, y)| x.1 == y.1)
    }

    /// Along a branch, only the pieces that decide the state from `l` to
    /// `h` rpm ([`Self::spanning`]): the same state at every speed of
    /// `l..=h`, the branch cut short at `l` and `h` where pieces were
    /// dropped.
    pub fn within(&self, l: f64, h: f64) -> Self {
        let (a, b) = self.spanning(l, h);
        let path = self.path.map(|(start, end)| {
            (
                if a > 0 { l } else { start },
                if b + 1 < self.states.len() { h } else { end },
            )
        });
        Self {
            cuts: self.cuts[a..b].to_vec(),
            states: self.states[a..=b].to_vec(),
            path,
        }
    }

    /// These edges, along a branch up to `split` rpm, followed by
    /// `upper`'s, a branch from `split` on: None where the states at the
    /// junction differ, or `upper` reaches below `split` (its cuts would
    /// belong below it).
    pub fn joined(&self, upper: &Self, split: f64) -> Option<Self> {
        if self.states.last() != upper.states.first()
            || upper.cuts.iter().any(|c| c.0 < split)
            || upper
                .path
                .is_some_and(|p| p.0.min(p.1) < split - 1e-9 * split)
        {
            return None;
        }
        let mut out = self.clone();
        out.cuts.extend_from_slice(&upper.cuts);
        out.states.extend_from_slice(&upper.states[1..]);
        out.path = match (self.path, upper.path) {
            (Some(a), Some(b)) => Some((a.0, b.1)),
            _ => None,
        };
        Some(out)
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

/// Branches' edges that are the same shape from `lo` to `hi` rpm once
/// each is cut to the pieces that decide it there ([`Edges::within`]):
/// the speeds `(l, h)` to cut them at, `l` at or below `lo` and `h` at or
/// above `hi`, as far out as they agree (`None` where no cut agrees, or
/// the edges are not along a branch). Steady rotation is followed past
/// the envelope's range (`super::atlas`), so that an edge crossing the
/// range's end between two nodes is in both; one crossing the end of
/// where it was followed (a bit-bounce window's fold moving out, as k_c
/// grows) is then cut off where it does not matter.
pub fn common_span<S: Copy + PartialEq>(
    edges: &[&Edges<S>],
    lo: f64,
    hi: f64,
) -> Option<(f64, f64)> {
    if edges.is_empty() || edges.iter().any(|e| e.path.is_none()) {
        return None;
    }
    // Each one's pieces change only where `l` or `h` passes a cut: one
    // candidate between each two neighbouring cut speeds.
    let candidates = |from: f64, to: f64| -> Vec<f64> {
        let (a, b) = (from.min(to), from.max(to));
        let mut x: Vec<f64> = edges
            .iter()
            .flat_map(|e| e.cuts.iter().map(|c| c.0))
            .filter(|&x| x > a && x < b)
            .chain([a, b])
            .collect();
        x.sort_by(f64::total_cmp);
        x.dedup();
        let mut out = vec![from];
        out.extend(x.windows(2).map(|w| 0.5 * (w[0] + w[1])));
        out.push(to);
        if from > to {
            out[1..].sort_by(|p, q| q.total_cmp(p));
        }
        out
    };
    let start = edges
        .iter()
        .map(|e| e.path.map_or(lo, |p| p.0.min(p.1)))
        .fold(lo, f64::min);
    let end = edges
        .iter()
        .map(|e| e.path.map_or(hi, |p| p.0.max(p.1)))
        .fold(hi, f64::max);
    for l in candidates(start, lo) {
        for &h in &candidates(end, hi) {
            let first = edges[0].spanning(l, h);
            if edges[1..]
                .iter()
                .all(|e| e.same_pieces(e.spanning(l, h), edges[0], first))
            {
                return Some((l, h));
            }
        }
    }
    None
}

/// Cuts of steady rotation closer than this along its branch are taken as
/// one point. With the lobes, a bit-bounce window of steady rotation opens
/// at a non-smooth fold: the branch turns where the orbit grazes the rock,
/// and the computed fold and grazing point lie 4e-8 to 9e-5 rpm apart in
/// either order (Volve F-5's string, 2,900-3,700 m, k_c 3e7 to 6.5e7),
/// which is numerical noise. At low WOB the orbit grazes just before the
/// fold (2e-3 rpm at 4.3 klbf, 3,310 m, k_c 6.3e7), a sliver of bouncing
/// steady rotation no envelope can use. Taken as they come, the order
/// flips between neighbouring operating points: the shapes of the nodes
/// about 7,000 of F-5's samples differed on the noise alone (at 1e-3 rpm),
/// and, on the sliver, stencils fell back to linear in WOB (a Neimark-
/// Sacker point 0.09 rpm off at 25 rpm, against 0.008 rpm cubic). Merged,
/// the cuts sit at their mean, in a fixed order, with the state after them
/// on the pieces between: an edge moves by at most half this, and a piece
/// narrower than this is dropped, both five times below the envelope's
/// 0.05 rpm.
pub const COINCIDENT_RPM: f64 = 1e-2;

/// Runs of neighbouring cuts within [`COINCIDENT_RPM`] of each other as one
/// point ([`COINCIDENT_RPM`]): at their mean, ordered by kind, the pieces
/// between them in the state after the run.
fn merge_coincident<S: Copy>(cuts: &mut [(f64, Bound)], states: &mut [S]) {
    let mut a = 0;
    while a < cuts.len() {
        let mut b = a;
        while b + 1 < cuts.len() && (cuts[b + 1].0 - cuts[b].0).abs() <= COINCIDENT_RPM {
            b += 1;
        }
        if b > a {
            let run = &mut cuts[a..=b];
            let mean = run.iter().map(|c| c.0).sum::<f64>() / run.len() as f64;
            run.sort_by_key(|c| c.1.as_str());
            for c in run.iter_mut() {
                c.0 = mean;
            }
            let after = states[b + 1];
            for s in &mut states[a + 1..=b] {
                *s = after;
            }
        }
        a = b + 1;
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
    let mut cuts: Vec<(f64, Bound)> = sp
        .iter()
        .map(|s| (s.point.param_value, Bound::Rotation(s.kind)))
        .collect();
    let mut states: Vec<RotationState> = states;
    merge_coincident(&mut cuts, &mut states);
    Edges {
        cuts,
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
        // The stable cycles may end at a fold of the branch that reads
        // stable on both sides (Volve F-5's string at 2,990 m, 6.3 klbf:
        // the fold at 76.0545 rpm, between two stick onsets), or at a
        // branch point where the steps collapse just before the fold (at
        // 2,987 m, 12.7 klbf: 127.7034 rpm, 0.003 rpm below the fold the
        // nodes about it have), while at the next node the same fold
        // changes stability: it is the same edge, where a multiplier
        // leaves the unit circle at 1.
        let at_a_fold = |x: f64| {
            b.specials.iter().any(|s| {
                matches!(s.kind, SpecialKind::Fold | SpecialKind::BranchPoint)
                    && (s.point.param_value - x).abs() <= COINCIDENT_RPM
            })
        };
        for (end, is_fold_end) in [(min, false), (max, true)] {
            if !(is_fold_end && has_fold) {
                let kind = if is_fold_end && at_a_fold(end) {
                    Bound::CycleFold
                } else {
                    Bound::CycleEnd
                };
                cuts.push((end, kind));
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

/// The stable stick-slip edges of the lobed model: `flat` (the flat
/// cycles' [`cycle_edges`]) with its fold of cycles nearest `end` moved
/// there, with `end`'s bound: where the stable tori end
/// ([`super::stable_torus_end`], [`Bound::TorusEnd`]: the first fold of
/// the last piece along the speed axis, where the stable tori meet the
/// unstable ones, or their loss of normal stability where it comes
/// first), or where runs of the lobed model stop stick-slipping
/// ([`super::runs::lobed_end_by_runs`], [`Bound::RunEnd`]). Between the
/// tori's pieces (the resonances, where the motion locks to the lobes)
/// stick-slip is taken to go on, as the flat cycles say (at 1800 m, 120
/// rpm, 10 klbf, in the 9:1 gap, a 20,000 s run stays on a stable
/// stick-slip torus: docs/census.md). Where there is no `end`, or the flat
/// cycles no fold to move, or the end would pass another of their edges,
/// `flat` as it is.
pub fn lobed_edges(flat: Edges<bool>, end: Option<(f64, Bound)>) -> Edges<bool> {
    let Some((fold, bound)) = end else {
        return flat;
    };
    // The flat fold the lobed end stands for: the nearest one.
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
        // The lobed end passes another edge of the cycles: the shape is
        // not the flat one's, and the flat fold stays.
        return out;
    }
    out.cuts[k] = (fold, bound);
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

#[cfg(test)]
mod tests {
    use super::*;

    const NS: Bound = Bound::Rotation(SpecialKind::NeimarkSacker);
    const FOLD: Bound = Bound::Rotation(SpecialKind::Fold);
    const GRAZING: Bound = Bound::Rotation(SpecialKind::Grazing);
    /// (stable, off the rock) on one piece.
    const fn on(stable: bool, off: bool) -> RotationState {
        Some((stable, off))
    }

    /// A branch's edges from 10 rpm up to `end`.
    fn branch(cuts: &[(f64, Bound)], states: &[RotationState], end: f64) -> Edges<RotationState> {
        Edges {
            cuts: cuts.to_vec(),
            states: states.to_vec(),
            path: Some((10.0, end)),
        }
    }

    #[test]
    fn a_fold_and_a_grazing_point_closer_than_the_tolerance_are_one_point_in_either_order() {
        // A bit-bounce window opening at a non-smooth fold: the computed
        // fold and grazing point 9e-5 rpm apart, in either order, with the
        // empty piece between them in whatever state the points gave.
        let mut a = vec![(21.7, NS), (302.95660, GRAZING), (302.95669, FOLD)];
        let mut sa = vec![
            on(false, false),
            on(true, false),
            on(false, false),
            on(false, true),
        ];
        let mut b = vec![(21.7, NS), (302.95660, FOLD), (302.95669, GRAZING)];
        let mut sb = vec![
            on(false, false),
            on(true, false),
            on(true, true),
            on(false, true),
        ];
        merge_coincident(&mut a, &mut sa);
        merge_coincident(&mut b, &mut sb);
        assert_eq!((&a, &sa), (&b, &sb));
        assert!(
            (a[1].0 - 302.956645).abs() < 1e-9 && a[1].0 == a[2].0,
            "{a:?}"
        );
        // At low WOB the orbit grazes 2e-3 rpm before the fold (4.3 klbf,
        // 3,310 m, k_c 6.3e7): a sliver of bouncing rotation, merged too.
        let mut d = vec![(310.3040, GRAZING), (310.3060, FOLD)];
        let mut sd = vec![on(true, false), on(true, true), on(false, true)];
        merge_coincident(&mut d, &mut sd);
        assert_eq!((d[0].1, d[1].1), (FOLD, GRAZING));
        assert!((d[0].0 - 310.305).abs() < 1e-9 && d[0].0 == d[1].0);
        assert_eq!(sd[1], on(false, true));
        // Cuts further apart than the tolerance keep their order.
        let mut c = vec![(302.9, GRAZING), (302.95, FOLD)];
        let mut sc = vec![on(true, false), on(true, true), on(false, true)];
        merge_coincident(&mut c, &mut sc);
        assert_eq!(c, vec![(302.9, GRAZING), (302.95, FOLD)]);
        assert_eq!(sc[1], on(true, true));
    }

    #[test]
    fn branches_that_differ_only_past_the_range_agree_where_they_decide_it() {
        // Over 20-320 rpm, steady rotation followed from 10 to 395. In
        // both, a bit-bounce window's fold lies above 320, so the range
        // sees only the Neimark-Sacker point; in the second the window's
        // upper grazing point lies past 395, so its branch ends before it.
        let states = [
            on(false, false),
            on(true, false),
            on(false, true),
            on(false, true),
            on(true, true),
            on(true, false),
        ];
        let a = branch(
            &[
                (30.0, NS),
                (350.0, FOLD),
                (350.0, GRAZING),
                (240.0, FOLD),
                (354.0, GRAZING),
            ],
            &states,
            395.0,
        );
        let b = branch(
            &[(31.0, NS), (392.0, FOLD), (392.0, GRAZING), (290.0, FOLD)],
            &states[..5],
            395.0,
        );
        assert!(!a.same_shape(&b));
        let (l, h) = common_span(&[&a, &b], 20.0, 320.0).expect("they agree over the range");
        assert!(l <= 20.0 && (320.0..350.0).contains(&h), "{l} {h}");
        let (ca, cb) = (a.within(l, h), b.within(l, h));
        assert!(ca.same_shape(&cb), "{ca:?} {cb:?}");
        assert_eq!(ca.cuts, vec![(30.0, NS)]);
        for rpm in [20.0, 29.0, 31.0, 200.0, 319.0] {
            assert_eq!(ca.state_at(rpm), a.state_at(rpm), "{rpm}");
            assert_eq!(cb.state_at(rpm), b.state_at(rpm), "{rpm}");
        }
        // A window whose fold is inside the range in one branch and not in
        // the other changes the range: no cut agrees.
        let c = branch(
            &[
                (30.0, NS),
                (302.0, FOLD),
                (302.0, GRAZING),
                (190.0, FOLD),
                (309.0, GRAZING),
            ],
            &states,
            395.0,
        );
        assert_eq!(common_span(&[&c, &b], 20.0, 320.0), None);
    }
}
