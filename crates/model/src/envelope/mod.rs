//! The safe operating envelope at one depth and weight on bit: the
//! rotary-speed axis cut into intervals by the bifurcation points of the
//! two families, each interval classed by which solutions exist and are
//! stable there.
//!
//! - **Steady rotation** of the case as given (with its lobed surface):
//!   stable or not (its Hopf / Neimark-Sacker points bound the intervals),
//!   and off the rock or not (its grazing points).
//! - **The stick-slip cycle family** of the autonomous system (the same
//!   case with `s0 = 0`): where a stable cycle exists (its fold of cycles
//!   bounds the interval). With the lobed surface stick-slip is a thin torus
//!   about that cycle, so the autonomous fold stands for it (on the 170-cell
//!   census grid at 1800 m it bounds the stick-slip cells to within one
//!   cell, docs/continuation.md). With [`StickSlipEdge::Torus`] the edge
//!   comes from the lobed model itself: the fold of its stick-slip tori
//!   ([`crate::bifurcation::tori_from_cycle`]), the flat fold only where
//!   the tori show none.
//!
//! Classes: `smooth_only` (steady rotation stable, on the rock, and no
//! stable cycle), `bistable` (steady rotation stable and a stable cycle: one
//! disturbance away from stick-slip), `stick_slip_only` (steady rotation
//! unstable, a stable cycle), `bit_bounce` (steady rotation stable but off
//! the rock), `stick_slip_and_bit_bounce` (a stable cycle and steady
//! rotation off the rock), and `unsettled` (steady rotation unstable and no
//! stable cycle, or no branch there: neither family says what the motion
//! is).

use serde::{Deserialize, Serialize};

use crate::bifurcation::{
    Branch, ContinuationError, ContinuationSettings, Family, ParamAxis, SpecialKind, SpecialPoint,
    cycle_from_run, cycle_from_state, cycles_from_hopf, steady_rotation, tori_from_cycle,
};

pub mod atlas;
pub mod edges;
pub mod runs;

pub use self::edges::{FamilyEdges, classify, cycle_edges, intervals, lobed_edges, rotation_edges};
pub use self::runs::lobed_end_by_runs;
use crate::params::Params;
use crate::simulate::{Case, InitialState, simulate};

/// A class of the envelope.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EnvelopeClass {
    /// Smooth drilling is the only attractor, on the rock.
    SmoothOnly,
    /// Smooth drilling is stable, and so is a stick-slip cycle.
    Bistable,
    /// Steady rotation is unstable; a stick-slip cycle is stable.
    StickSlipOnly,
    /// Steady rotation is stable but leaves the rock.
    BitBounce,
    /// A stick-slip cycle exists and steady rotation leaves the rock.
    StickSlipAndBitBounce,
    /// Neither family decides.
    Unsettled,
}

impl EnvelopeClass {
    /// The name in the tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::SmoothOnly => "smooth_only",
            Self::Bistable => "bistable",
            Self::StickSlipOnly => "stick_slip_only",
            Self::BitBounce => "bit_bounce",
            Self::StickSlipAndBitBounce => "stick_slip_and_bit_bounce",
            Self::Unsettled => "unsettled",
        }
    }

    /// The regimes a census should find where this class holds (the
    /// check's expectation): `(normal, stick-slip, bounce)`, each `Some`
    /// where it must or must not be found.
    pub fn expects(self) -> (Option<bool>, Option<bool>, Option<bool>) {
        match self {
            Self::SmoothOnly => (Some(true), Some(false), Some(false)),
            Self::Bistable => (Some(true), Some(true), Some(false)),
            Self::StickSlipOnly => (Some(false), Some(true), None),
            Self::BitBounce => (None, Some(false), Some(true)),
            Self::StickSlipAndBitBounce => (None, Some(true), Some(true)),
            Self::Unsettled => (None, None, None),
        }
    }
}

/// What bounds an interval at one end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Bound {
    /// The end of the searched range.
    Range,
    /// A special point of steady rotation (Hopf, Neimark-Sacker, fold,
    /// grazing).
    Rotation(SpecialKind),
    /// The fold of the stick-slip cycles.
    CycleFold,
    /// Where the computed stable cycles end (the branch left the range or
    /// ended).
    CycleEnd,
    /// Where the lobed model's stable stick-slip tori end
    /// ([`StickSlipEdge::Torus`], [`stable_torus_end`]): their fold, or
    /// their loss of normal stability where it comes first (at 1800 m, 10
    /// klbf, 0.006 rpm before it). One bound for both, so that an edge
    /// whose kind flips between neighbouring nodes still interpolates.
    TorusEnd,
    /// Where runs of the lobed model (from rest, and from the flat stable
    /// cycle) stop stick-slipping below the flat fold
    /// ([`StickSlipEdge::Runs`], [`runs::lobed_end_by_runs`]); with
    /// [`StickSlipEdge::Torus`] where the tori show no end.
    RunEnd,
}

/// Where the envelope's stick-slip edge comes from with a lobed surface
/// (`s0 > 0`; with a flat one both are the fold of cycles).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StickSlipEdge {
    /// The fold of the stick-slip cycles of the same case without its
    /// lobes: 3.5 s of one core a sample, and what the tracked envelope
    /// along a log interpolates (the command line's default along a
    /// well's log); at 1800 m, 10 klbf, k_c 1.09e7 it lies 4.0 rpm above
    /// the tori's end (docs/envelope.md).
    #[default]
    FlatCycles,
    /// Where the lobed model's stable stick-slip tori end (their fold, or
    /// their loss of normal stability where it comes first), continued
    /// from a flat cycle below the flat fold ([`torus_family`]; 10 to 35 s a sample at 1800 m, 6 to 16
    /// klbf, 4 minutes at 14 klbf); the flat fold where the tori show
    /// none (they end at a breakdown, or at the most pieces), and the
    /// table's `bound` says which. The command line's default at given
    /// depths. Where the tori show no end, where runs of the lobed model
    /// stop stick-slipping ([`Self::Runs`]) before the flat fold.
    Torus,
    /// Where runs of the lobed model stop stick-slipping below the flat
    /// fold ([`runs::lobed_end_by_runs`]: a scan down from the flat fold,
    /// then a bisection, each speed a run from rest and one from the flat
    /// stable cycle; 0.2 to 0.5 s a pair above the flat cycles' 1.2 to
    /// 3.5 s). A bound from below of the lobed stick-slip's end: at 1800
    /// m, 10 klbf, k_c 1.09e7, 132.19 rpm against the tori's 132.21; on
    /// Volve F-5 at 3,700 m, where the tori cannot be followed, 134.47
    /// rpm against the flat fold's 152.03 (docs/envelope.md).
    Runs,
}

impl StickSlipEdge {
    /// The name in specs and tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::FlatCycles => "flat_cycles",
            Self::Torus => "torus",
            Self::Runs => "runs",
        }
    }
}

impl Bound {
    /// The name in the tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Range => "range",
            Self::Rotation(k) => k.as_str(),
            Self::CycleFold => "fold_of_cycles",
            Self::CycleEnd => "cycle_end",
            Self::TorusEnd => "torus_end",
            Self::RunEnd => "run_end",
        }
    }
}

/// One interval of rotary speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Lower end, rpm.
    pub rpm_from: f64,
    /// Upper end, rpm.
    pub rpm_to: f64,
    /// Its class.
    pub class: EnvelopeClass,
    /// What bounds the lower end.
    pub bound_from: Bound,
    /// What bounds the upper end.
    pub bound_to: Bound,
}

/// The envelope of one case over a range of rotary speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    /// The intervals, in increasing speed, covering the range.
    pub intervals: Vec<Interval>,
    /// Steady rotation of the case as given.
    pub rotation: Branch,
    /// The cycle family of the autonomous system (None: no Hopf point in
    /// the range and no periodic stick-slip from rest at its low end).
    pub cycles: Option<Branch>,
    /// What each family says along the speed axis (the intervals are
    /// assembled from them, [`edges::intervals`]).
    pub edges: FamilyEdges,
    /// With [`StickSlipEdge::Torus`]: the tori (in `s0`, then each piece
    /// along the speed axis); empty otherwise.
    #[serde(default)]
    pub tori: Vec<Branch>,
}

/// The settings' range, low end first.
pub fn range_of(settings: &ContinuationSettings) -> (f64, f64) {
    (
        settings.from.min(settings.to),
        settings.from.max(settings.to),
    )
}

/// Steady rotation of `base` over the settings' range.
pub fn rotation_family(
    base: &Params,
    settings: &ContinuationSettings,
) -> Result<Branch, ContinuationError> {
    let (lo, hi) = range_of(settings);
    let up = ContinuationSettings {
        from: lo,
        to: hi,
        ..settings.clone()
    };
    steady_rotation(base, &ParamAxis::rpm(), &up)
}

/// Tolerances the cycles are continued at again where their stability
/// flickers beside a fold ([`fold_flickers`]), and the tori always: the
/// continuation's own defaults, at which no such flicker has been seen
/// and the tori were validated (at 1800 m, 16 klbf the tori at rtol 1e-8
/// showed no end in 2 min 24 s; at 1e-10 their end, 192.0778 rpm, in 28.6
/// s).
const TIGHT_RTOL: f64 = 1e-10;
const TIGHT_NEWTON_TOL: f64 = 1e-8;

/// `settings` at [`TIGHT_RTOL`] and [`TIGHT_NEWTON_TOL`] where they are
/// looser.
fn tightened(settings: &ContinuationSettings) -> ContinuationSettings {
    ContinuationSettings {
        rtol: settings.rtol.min(TIGHT_RTOL),
        newton_tol: settings.newton_tol.min(TIGHT_NEWTON_TOL),
        ..settings.clone()
    }
}

/// Whether the stability of `b`'s points flips more than once within
/// three points of one of its folds. At a loose tolerance the multipliers
/// beside a fold are ill-conditioned (the trivial one and the one crossing
/// 1 meet): Volve F-5 at 3,440 m, 11.6 klbf read unstable, stable,
/// unstable at rtol 1e-8 beside its fold at 119.94 rpm, so the fold showed
/// no change of stability and the edge was taken 90 rpm lower. A clean
/// fold flips once.
pub fn fold_flickers(b: &Branch) -> bool {
    flickering_fold(b).is_some()
}

/// The first fold of `b` beside which stability flickers
/// ([`fold_flickers`]).
fn flickering_fold(b: &Branch) -> Option<&SpecialPoint> {
    b.specials
        .iter()
        .filter(|s| s.kind == SpecialKind::Fold)
        .find(|s| {
            let lo = s.after_index.saturating_sub(3);
            let hi = (s.after_index + 4).min(b.points.len());
            let w = &b.points[lo.min(hi)..hi];
            w.windows(2).filter(|p| p[0].stable != p[1].stable).count() >= 2
        })
}

/// How far below a flickering fold the cycles are continued again at the
/// tighter tolerance, rpm: the branch below is kept as it was (its
/// stability is read cleanly away from the fold), so only its last
/// stretch is paid for twice.
const TIGHT_FROM_BELOW_RPM: f64 = 1.0;

/// The stable stick-slip cycles of `base` without its lobes (`s0 = 0`)
/// from the settings' low end (None: no cycle to start from). `rotation`
/// is steady rotation of `base` over the range where it is known already
/// (used for its Hopf point when `base` has no lobes). Where their
/// stability flickers beside a fold ([`fold_flickers`]) the cycles are
/// continued again at the tighter [`TIGHT_RTOL`].
pub fn cycle_family(
    base: &Params,
    settings: &ContinuationSettings,
    rotation: Option<&Branch>,
) -> Result<Option<Branch>, ContinuationError> {
    let first = cycle_family_at(base, settings, rotation)?;
    let Some((b, fold)) = first
        .as_ref()
        .filter(|_| settings.rtol > TIGHT_RTOL)
        .and_then(|b| flickering_fold(b).map(|f| (b, f)))
    else {
        return Ok(first);
    };
    let tight = tightened(settings);
    if let Some(spliced) = tight_near_fold(base, &tight, b, fold)? {
        return Ok(Some(spliced));
    }
    cycle_family_at(base, &tight, rotation)
}

/// `b` continued again at the `tight` settings from its last point at
/// least [`TIGHT_FROM_BELOW_RPM`] below its flickering `fold` (and
/// outside the points [`fold_flickers`] looks at), its points and special
/// points up to there kept. None where there is no such point, or the
/// branch from it does not end normally (its first point is corrected at
/// that point's speed).
fn tight_near_fold(
    base: &Params,
    tight: &ContinuationSettings,
    b: &Branch,
    fold: &SpecialPoint,
) -> Result<Option<Branch>, ContinuationError> {
    let below = fold.point.param_value - TIGHT_FROM_BELOW_RPM;
    let last = fold.after_index.saturating_sub(4);
    let Some(k) = (1..=last.min(b.points.len() - 1))
        .rev()
        .find(|&j| b.points[j].param_value <= below)
    else {
        return Ok(None);
    };
    let at = &b.points[k];
    let from_k = ContinuationSettings {
        from: at.param_value,
        ..wide_of(tight)
    };
    let [x, v, theta, _] = at.state;
    let rest = cycle_from_state(
        &without_lobes(base),
        &ParamAxis::rpm(),
        &from_k,
        [x, v, theta],
        at.period_s,
    )?;
    // Near the fold the corrector can fail where the branch from the low
    // end passed (default string at 1600 m, 14 klbf): the whole branch
    // is continued again then.
    if !rest.ended_normally {
        return Ok(None);
    }
    let mut points = b.points[..k].to_vec();
    points.extend(rest.points);
    let mut specials: Vec<SpecialPoint> = b
        .specials
        .iter()
        .filter(|s| s.after_index < k)
        .cloned()
        .collect();
    specials.extend(rest.specials.into_iter().map(|s| SpecialPoint {
        after_index: s.after_index + k,
        ..s
    }));
    Ok(Some(Branch {
        points,
        specials,
        ..rest
    }))
}

/// `base` without its lobes (`s0 = 0`): the autonomous system whose
/// cycles stand for the lobed stick-slip.
fn without_lobes(base: &Params) -> Params {
    let mut flat = base.clone();
    flat.formation.s0_m = 0.0;
    flat
}

/// The settings the stick-slip cycles are followed with: up from the
/// settings' low end to twice their top (so that a fold beyond the range's
/// top still closes the branch), ending at their fold.
fn wide_of(settings: &ContinuationSettings) -> ContinuationSettings {
    let (lo, hi) = range_of(settings);
    ContinuationSettings {
        from: lo,
        to: 2.0 * hi,
        stop_at_fold: true,
        ds_max: CYCLE_DS_MAX_FACTOR * settings.ds_max,
        ..settings.clone()
    }
}

/// The stick-slip cycles' largest step, in units of the settings' own.
/// Their branch is smooth from the low end to just below its fold, where
/// the corrector, not the step limit, sets the steps: on Volve F-5's
/// string at 3,310 m, 1.5-28.5 klbf (rtol 1e-8), twice the step took 17.5
/// s against 25.1 s over eight nodes, 10 to 45 % fewer points, every fold
/// within 3e-4 rpm of the one at the settings' step.
const CYCLE_DS_MAX_FACTOR: f64 = 2.0;

/// [`cycle_family`] at the settings' own tolerance.
fn cycle_family_at(
    base: &Params,
    settings: &ContinuationSettings,
    rotation: Option<&Branch>,
) -> Result<Option<Branch>, ContinuationError> {
    let axis = ParamAxis::rpm();
    let (lo, hi) = range_of(settings);
    let up = ContinuationSettings {
        from: lo,
        to: hi,
        ..settings.clone()
    };
    // The cycles of the autonomous system.
    let flat = without_lobes(base);
    // The stable stick-slip branch: continued up from the attractor a run
    // from rest settles on at the low end (stick-slip is what a start from
    // rest finds at low speed) to its fold; where that run is not periodic
    // stick-slip, the family born at the Hopf point instead. The cycles
    // are followed over a wider range than the envelope's (up to twice its
    // top) so that a fold beyond the top still closes the branch.
    let wide = wide_of(&up);
    let p0 = axis
        .params_at(&flat, lo)
        .map_err(ContinuationError::Param)?;
    let s = simulate(&Case::new(p0, InitialState::Rest), None)
        .map_err(|e| ContinuationError::Param(format!("the run from rest at {lo} rpm: {e}")))?;
    let from_rest = match (s.settling.period_s, s.regime.has_stick()) {
        (Some(t), true) => {
            let y = s.final_state;
            Some(cycle_from_run(
                &flat,
                &axis,
                &wide,
                [y.x_m, y.v_m_s, y.twist_rad, y.phi_dot_rad_s],
                t,
            )?)
        }
        _ => None,
    };
    let cycles = match from_rest.filter(|b| !b.points.is_empty()) {
        Some(b) => Some(b),
        None => {
            // Steady rotation of the autonomous system, for its Hopf point
            // (only where the run from rest gave no cycle).
            let rot0 = match rotation {
                Some(r) if base.formation.s0_m == 0.0 => r.clone(),
                _ => steady_rotation(&flat, &axis, &up)?,
            };
            let hopf = rot0.specials.iter().find(|s| s.kind == SpecialKind::Hopf);
            match hopf {
                Some(h) => Some(cycles_from_hopf(
                    &flat,
                    &axis,
                    &ContinuationSettings {
                        from: 0.5 * lo,
                        ..wide.clone()
                    },
                    h,
                )?),
                None => None,
            }
        }
    };
    Ok(cycles.filter(|b| b.family == Family::Cycle && !b.points.is_empty()))
}

/// The envelope of `base` (its depth, WOB and rock; its rotary speed is
/// the continued parameter) over `settings.from..settings.to` rpm, its
/// stick-slip edge from the flat cycles ([`StickSlipEdge::FlatCycles`]).
pub fn envelope(
    base: &Params,
    settings: &ContinuationSettings,
) -> Result<Envelope, ContinuationError> {
    envelope_with(base, settings, StickSlipEdge::FlatCycles)
}

/// [`envelope`] with its stick-slip edge from `edge`.
pub fn envelope_with(
    base: &Params,
    settings: &ContinuationSettings,
    edge: StickSlipEdge,
) -> Result<Envelope, ContinuationError> {
    let (lo, hi) = range_of(settings);
    let rotation = rotation_family(base, settings)?;
    let cycles = cycle_family(base, settings, Some(&rotation))?;
    let flat = cycle_edges(cycles.as_ref(), lo, hi);
    let fold = cycles.as_ref().and_then(first_fold);
    let lobed = base.formation.s0_m > 0.0;
    let tori = match (edge, &cycles) {
        (StickSlipEdge::Torus, Some(c)) if lobed => torus_family(base, settings, c)?,
        _ => vec![],
    };
    // Where the lobed model's stick-slip ends: the tori's end, else (with
    // the tori, or asked for) where runs stop stick-slipping.
    let end = stable_torus_end(&tori, fold)
        .map(|(at, _)| (at, Bound::TorusEnd))
        .or_else(|| match (edge, &cycles, fold) {
            (StickSlipEdge::Torus | StickSlipEdge::Runs, Some(c), Some(f)) if lobed => {
                lobed_end_by_runs(base, Some(c), f).map(|at| (at, Bound::RunEnd))
            }
            _ => None,
        });
    let edges = FamilyEdges {
        rotation: rotation_edges(&rotation),
        cycles: lobed_edges(flat, end),
    };
    Ok(Envelope {
        intervals: intervals(&edges, lo, hi),
        rotation,
        cycles,
        edges,
        tori,
    })
}

/// How far below the flat cycles' fold the tori are first started, as
/// fractions of its speed ([`torus_family`]): the tori's own end lies 0.7
/// to 3 % below it at 1800 m (6 to 16 klbf, k_c 1.09e7) and 0.04 % at k_c
/// 1.2e8, so 5 % starts below it and 15 % is the next try where the first
/// start lies in a resonance or past the tori's end.
pub const TORUS_LEADS: [f64; 2] = [0.05, 0.15];

/// A loss of the tori's normal stability is taken as where stick-slip ends
/// only within this fraction of the flat fold's speed below it (the
/// farthest of [`TORUS_LEADS`]). Stick-slip ends where the stable torus
/// meets the unstable one, at their fold; the loss seen just before it is
/// that fold (at 1800 m, 10 klbf: 0.006 rpm before). A loss away from any
/// fold is a bifurcation of the torus into another stick-slip motion, or
/// the grouping of its multipliers failing near a resonance, and says
/// nothing of where stick-slip ends: at 1800 m, 18 klbf, k_c 1.09e7 the
/// tori from 20 rpm lost it at 47.43 rpm (a normal modulus from 0.85 to
/// 1.08 within 0.6 rpm), 78 % below the flat fold (211.43 rpm), while a
/// census at 123.7 rpm finds stick-slip (2026-12-24). The measured ends
/// lie 0.04 to 6 % below the flat fold (docs/envelope.md).
pub const TORUS_LOSS_WITHIN: f64 = 0.15;

/// How far below the flat cycles' fold the lobed model's own stick-slip
/// edge may lie, as a fraction of the fold's speed ([`flat_fold_in_play`]).
/// Measured: the tori's end 0.04 to 6 % below it at 1800 m (2 to 16
/// klbf, k_c 1.09e7 and 1.2e8), and the runs' end up to 15.8 % below it
/// along Volve F-5 (2,494 samples at 3,294 to 3,791 m, median 9.2 %;
/// docs/envelope.md). 25 % holds both with room.
pub const LOBED_IN_PLAY: f64 = 0.25;

/// The flat cycles' fold among the ends of `intervals` (an envelope with
/// the flat stick-slip edge, [`StickSlipEdge::FlatCycles`]) near which the
/// lobed model's own edge could change the class at `rpm`: the fold `F`,
/// rpm, with `rpm` in `[F (1 - LOBED_IN_PLAY), F]`. The lobed end lies
/// below the flat fold, within [`LOBED_IN_PLAY`] of it in every case
/// measured, so elsewhere it moves an edge but not the class at `rpm`:
/// above the fold both edges say no stable stick-slip, and further below
/// it both say there is. None where no such fold is near.
pub fn flat_fold_in_play(intervals: &[Interval], rpm: f64) -> Option<f64> {
    intervals
        .iter()
        .flat_map(|i| [(i.rpm_from, i.bound_from), (i.rpm_to, i.bound_to)])
        .filter(|&(f, b)| b == Bound::CycleFold && rpm <= f && rpm >= f * (1.0 - LOBED_IN_PLAY))
        .map(|(f, _)| f)
        .next()
}

/// The lobed model's stick-slip tori of `base`, continued from a stable
/// point of its flat cycles up to twice the range's top (as the cycles),
/// to where the stable tori end (their fold or their loss of normal
/// stability) or to the branch's end. The envelope needs only that end,
/// which lies just below the flat fold, so the start is a stable cycle
/// [`TORUS_LEADS`] below the flat fold (2 to 6 times less than from the
/// range's low end, through fewer resonances); where the tori from there
/// show no end ([`stable_torus_end`]: they do not get under way, or end at
/// a resonance they do not get past), the next lead, and last the first
/// stable cycle at or above the range's low end, the start of the tori's
/// own branch (`continue --start torus`): no edge is lost to the nearer
/// starts, which cost their own time where they fail (1800 m, 14 klbf: 262
/// s, against 20 to 35 s where one holds). The tori returned are the
/// last start's.
pub fn torus_family(
    base: &Params,
    settings: &ContinuationSettings,
    cycles: &Branch,
) -> Result<Vec<Branch>, ContinuationError> {
    let (lo, hi) = range_of(settings);
    let stable = |p: &&crate::bifurcation::BranchPoint| p.stable && p.param_value >= lo;
    let fold = first_fold(cycles);
    let mut starts: Vec<&crate::bifurcation::BranchPoint> = fold
        .into_iter()
        .flat_map(|f| {
            TORUS_LEADS.iter().filter_map(move |lead| {
                cycles
                    .points
                    .iter()
                    .filter(stable)
                    .take_while(|p| p.param_value <= f)
                    .filter(|p| p.param_value <= f * (1.0 - lead))
                    .last()
            })
        })
        .collect();
    starts.extend(cycles.points.iter().find(stable));
    starts.dedup_by(|a, b| a.param_value == b.param_value);
    let mut tori = vec![];
    for start in starts {
        let up = ContinuationSettings {
            from: start.param_value,
            to: 2.0 * hi,
            stop_at_fold: true,
            ..tightened(settings)
        };
        tori = tori_from_cycle(
            base,
            &ParamAxis::rpm(),
            &up,
            [start.state[0], start.state[1], start.state[2]],
            start.period_s,
        )?;
        if stable_torus_end(&tori, fold).is_some() {
            break;
        }
    }
    Ok(tori)
}

/// The speed of the first fold of the flat cycles `cycles`, rpm.
fn first_fold(cycles: &Branch) -> Option<f64> {
    cycles
        .specials
        .iter()
        .find(|s| s.kind == SpecialKind::Fold)
        .map(|s| s.point.param_value)
}

/// Where the stable tori of `tori` ([`torus_family`]) end along the speed
/// axis: the first fold of their last piece, or, where it comes first, the
/// first point where that piece's tori go from stable to unstable (a
/// normal modulus through 1), with which of the two it is. None where the last
/// piece shows neither (it ends at a resonance it does not get past, at a
/// breakdown, or at the most pieces), and where its loss of stability lies
/// more than [`TORUS_LOSS_WITHIN`] below the flat cycles' fold
/// `flat_fold`, rpm (None: no flat fold, no such loss taken).
pub fn stable_torus_end(tori: &[Branch], flat_fold: Option<f64>) -> Option<(f64, SpecialKind)> {
    let near_fold = |rpm: f64| flat_fold.is_some_and(|f| rpm >= f * (1.0 - TORUS_LOSS_WITHIN));
    let last = tori.iter().rev().find(|b| b.param != "s0_m")?;
    last.specials.iter().find_map(|s| {
        let lost = || {
            let i = s.after_index;
            last.points.get(i).is_some_and(|p| p.stable)
                && last.points.get(i + 1).is_some_and(|p| !p.stable)
        };
        match s.kind {
            SpecialKind::Fold => Some((s.point.param_value, s.kind)),
            SpecialKind::NormalStability if lost() && near_fold(s.point.param_value) => {
                Some((s.point.param_value, s.kind))
            }
            _ => None,
        }
    })
}

#[cfg(test)]
mod tests;
