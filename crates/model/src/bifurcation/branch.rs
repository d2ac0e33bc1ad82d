//! Branches as the engine reports them: [`Family`], [`SpecialKind`],
//! [`BranchPoint`], [`SpecialPoint`], [`Branch`], the
//! [`ContinuationSettings`] of a run, and the turning of the core's raw
//! branches into them (special points named and checked).

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use super::flow::FlowTol;
use super::palc::{End, Event, PalcSettings, Predictor, RawBranch, RawPoint};
use super::problems::{EQUILIBRIUM_TESTS, ORBIT_TESTS, OrbitInfo, ParamAxis, Setup};
use super::torus::TORUS_TESTS;
use crate::params::Params;
use crate::system::State;

/// A solution family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Smooth drilling: the equilibrium (`s0 = 0`) or the orbit of the
    /// surface period (`s0 > 0`).
    SteadyRotation,
    /// A limit cycle of the autonomous system (`s0 = 0`): the torsional
    /// oscillation born at a Hopf point, stick-slip once it sticks.
    Cycle,
    /// The orbit of twice the surface period born at a period doubling of
    /// steady rotation (`s0 > 0`).
    Period2,
    /// The lobed model's stick-slip (`s0 > 0`): an invariant torus,
    /// continued as an invariant circle of the return map to `w =
    /// omega_mr` ([`super::torus::Torus`]).
    Torus,
}

impl Family {
    /// The name in the tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::SteadyRotation => "steady_rotation",
            Self::Cycle => "cycle",
            Self::Period2 => "period_2",
            Self::Torus => "torus",
        }
    }
}

/// The kind of a special point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpecialKind {
    /// A complex pair of eigenvalues of steady rotation (s0 = 0) crosses
    /// the imaginary axis.
    Hopf,
    /// A complex pair of multipliers crosses the unit circle.
    NeimarkSacker,
    /// The parameter turns back along the branch.
    Fold,
    /// A multiplier crosses -1.
    PeriodDoubling,
    /// A real multiplier crosses +1 (an eigenvalue 0) without a fold.
    BranchPoint,
    /// The smallest gap reaches zero: onset of bit-bounce.
    Grazing,
    /// The smallest bit speed reaches the stick speed: onset of sticking.
    StickOnset,
    /// A torus's largest normal modulus crosses 1 away from a fold.
    NormalStability,
}

impl SpecialKind {
    /// The name in the tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Hopf => "hopf",
            Self::NeimarkSacker => "neimark_sacker",
            Self::Fold => "fold",
            Self::PeriodDoubling => "period_doubling",
            Self::BranchPoint => "branch_point",
            Self::Grazing => "grazing",
            Self::StickOnset => "stick_onset",
            Self::NormalStability => "normal_stability",
        }
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchPoint {
    /// The parameter, in the axis's units.
    pub param_value: f64,
    /// The state at t = 0 (on the section `w = omega_mr` for a cycle).
    pub state: [f64; 4],
    /// Period, s (the surface period for steady rotation).
    pub period_s: f64,
    /// Largest x over the orbit, m.
    pub x_max_m: f64,
    /// Smallest x, m.
    pub x_min_m: f64,
    /// Smallest bit speed, rad/s.
    pub bit_speed_min_rad_s: f64,
    /// Largest bit speed, rad/s.
    pub bit_speed_max_rad_s: f64,
    /// Smallest gap, m.
    pub gap_min_m: f64,
    /// Fraction of the period stuck.
    pub stick_fraction: f64,
    /// Fraction of the period off the rock.
    pub bounce_fraction: f64,
    /// Floquet multipliers `(re, im)` (steady rotation with s0 = 0:
    /// `exp(lambda T)` over the surface period).
    pub multipliers: Vec<(f64, f64)>,
    /// Every non-trivial multiplier inside the unit circle.
    pub stable: bool,
    /// Largest modulus of the non-trivial multipliers.
    pub max_multiplier: f64,
    /// Number of non-trivial multipliers outside the unit circle.
    pub unstable_multipliers: u32,
    /// `|mu_trivial - 1|` of a cycle.
    pub trivial_multiplier_error: Option<f64>,
    /// Whether the trivial multiplier is off by more than 1e-6 (the point's
    /// multipliers are not to be trusted).
    pub flagged: bool,
    /// Newton iterations of its correction.
    pub newton_iterations: u32,
    /// A torus: the mean return time to the section `w = omega_mr` in
    /// surface periods `2 pi / (n_b omega_mr)`; the rotation number is its
    /// fractional part (`None` for the other families).
    #[serde(default)]
    pub surface_periods_per_return: Option<f64>,
    /// A torus: the RMS size of its invariant circle, natural scales.
    #[serde(default)]
    pub circle_size: Option<f64>,
    /// A torus: its circle's Fourier tail, natural scales.
    #[serde(default)]
    pub fourier_tail: Option<f64>,
    /// A torus: its invariant circle on the section `w = omega_mr`,
    /// points `(x [m], v [m/s], theta [rad], vartheta [rad])`, `vartheta =
    /// 2 pi t / T_s` the surface's phase (a state on the torus at time `t =
    /// vartheta T_s / 2 pi`); [`super::torus::circle_at`] interpolates it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub circle: Vec<[f64; 4]>,
}

/// A special point of a branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecialPoint {
    /// Its kind.
    pub kind: SpecialKind,
    /// Index of the branch point before it.
    pub after_index: usize,
    /// The located point.
    pub point: BranchPoint,
    /// Whether the bracket closed to the tolerance.
    pub converged: bool,
    /// Width of the final bracket in the parameter.
    pub bracket: f64,
}

/// A continued branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// Its family.
    pub family: Family,
    /// The continued parameter's name.
    pub param: String,
    /// Its points, in order of arclength.
    pub points: Vec<BranchPoint>,
    /// Its special points.
    pub specials: Vec<SpecialPoint>,
    /// Why it ended.
    pub end: String,
    /// Whether it ended normally (the range or the point budget), not by
    /// a failure of the corrector.
    pub ended_normally: bool,
}

/// Settings of a continuation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContinuationSettings {
    /// First value of the parameter (its axis's units).
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Most points per branch.
    pub max_points: usize,
    /// Relative tolerance of the shooting flows.
    pub rtol: f64,
    /// Newton tolerance on the scaled residual.
    pub newton_tol: f64,
    /// Most Newton iterations per correction.
    pub max_newton: usize,
    /// First step, scaled arclength (a step of 0.01 moves the parameter by
    /// at most 1.4 % of `|to - from|`).
    pub ds: f64,
    /// Largest step, scaled arclength.
    pub ds_max: f64,
    /// Bracket of a located special point, as a fraction of `|to - from|`.
    pub locate_tol_fraction: f64,
    /// Bit speed at or below which the bit is stuck, rad/s.
    pub stick_speed_rad_s: f64,
    /// Shooting segments of a cycle (multiple shooting; see
    /// [`super::problems::Cycle`]).
    pub segments: usize,
    /// End a branch at its first fold where stability changes (what the
    /// envelope needs of the stick-slip branch).
    pub stop_at_fold: bool,
    /// Whether the shooting flows take the L-stable SDIRK4 step where the
    /// explicit Dormand-Prince step would be held by its stability limit
    /// (the stick phase; [`super::flow::FlowTol::implicit_stiff_steps`]).
    /// Default yes: an envelope pair costs 2.5 to 3 times less, its edges
    /// move by less than 1e-7 rpm (docs/continuation.md).
    pub implicit_stiff_steps: bool,
    /// Points on a torus's invariant circle (odd: a trigonometric
    /// polynomial of degree `(n - 1) / 2` in the surface's phase). The
    /// lobes force the first harmonic; 15 holds the circles of the
    /// default parameters with a Fourier tail below 1e-6
    /// (docs/continuation.md, "Tori").
    pub torus_points: usize,
    /// Largest Fourier tail of a torus's circle (its modes above two
    /// thirds of the degree, summed, in the case's natural scales): past
    /// it the branch ends (resonance, breakdown, loss of smoothness).
    pub torus_tail_tol: f64,
}

impl Default for ContinuationSettings {
    fn default() -> Self {
        Self {
            from: 20.0,
            to: 200.0,
            max_points: 400,
            rtol: 1e-10,
            newton_tol: 1e-8,
            max_newton: 8,
            ds: 0.01,
            ds_max: 0.04,
            locate_tol_fraction: 1e-7,
            stick_speed_rad_s: 4e-4,
            segments: 4,
            stop_at_fold: false,
            implicit_stiff_steps: true,
            torus_points: 15,
            torus_tail_tol: 1e-3,
        }
    }
}

impl ContinuationSettings {
    /// Checks the settings; the message names the field.
    pub fn check(&self) -> Result<(), String> {
        if !(self.from.is_finite() && self.to.is_finite() && self.from != self.to) {
            return Err(format!(
                "from {} and to {}: expected two different finite values",
                self.from, self.to
            ));
        }
        if self.max_points < 2 || self.max_points > 100_000 {
            return Err(format!(
                "max_points {}: expected 2 to 100000",
                self.max_points
            ));
        }
        if !(self.rtol > 1e-14 && self.rtol <= 1e-4) {
            return Err(format!(
                "rtol {}: expected a number in (1e-14, 1e-4]",
                self.rtol
            ));
        }
        if !(self.newton_tol > 0.0 && self.newton_tol < 1e-2) {
            return Err(format!(
                "newton_tol {}: expected a number in (0, 0.01)",
                self.newton_tol
            ));
        }
        if !(1..=64).contains(&self.segments) {
            return Err(format!("segments {}: expected 1 to 64", self.segments));
        }
        if !(self.torus_points % 2 == 1 && (3..=101).contains(&self.torus_points)) {
            return Err(format!(
                "torus_points {}: expected an odd number from 3 to 101",
                self.torus_points
            ));
        }
        if !(self.torus_tail_tol > 0.0 && self.torus_tail_tol < 1.0) {
            return Err(format!(
                "torus_tail_tol {}: expected a number in (0, 1)",
                self.torus_tail_tol
            ));
        }
        if !(2..=100).contains(&self.max_newton) {
            return Err(format!("max_newton {}: expected 2 to 100", self.max_newton));
        }
        if !(self.ds > 0.0 && self.ds <= self.ds_max && self.ds_max <= 1.0) {
            return Err(format!(
                "ds {} and ds_max {}: expected 0 < ds <= ds_max <= 1",
                self.ds, self.ds_max
            ));
        }
        if !(self.locate_tol_fraction > 0.0 && self.locate_tol_fraction < 0.1) {
            return Err(format!(
                "locate_tol_fraction {}: expected a number in (0, 0.1)",
                self.locate_tol_fraction
            ));
        }
        if !(self.stick_speed_rad_s.is_finite() && self.stick_speed_rad_s >= 0.0) {
            return Err(format!(
                "stick_speed_rad_s {}: expected a finite number >= 0",
                self.stick_speed_rad_s
            ));
        }
        Ok(())
    }

    pub(crate) fn span(&self) -> f64 {
        (self.to - self.from).abs()
    }

    pub(crate) fn palc(&self) -> PalcSettings {
        let (lo, hi) = (self.from.min(self.to), self.from.max(self.to));
        PalcSettings {
            ds: self.ds,
            ds_min: self.ds * 1e-5,
            ds_max: self.ds_max,
            max_points: self.max_points,
            p_min: lo,
            p_max: hi,
            newton_tol: self.newton_tol,
            max_newton: self.max_newton,
            max_turn_rad: 0.6,
            locate_tol: self.locate_tol_fraction * self.span(),
            stop_at_fold: self.stop_at_fold,
            stop_at_stability_loss: false,
            give_up_slow_steps: true,
            predictor: Predictor::Quadratic,
        }
    }

    /// [`Self::palc`] with its range widened to hold `p` (a family switched
    /// onto at a bifurcation point `p` extends from there).
    pub(crate) fn palc_including(&self, p: f64) -> PalcSettings {
        let mut pal = self.palc();
        pal.p_min = pal.p_min.min(p);
        pal.p_max = pal.p_max.max(p);
        pal
    }

    pub(crate) fn setup(&self, base: &Params, axis: &ParamAxis, p_start: f64) -> Setup {
        Setup {
            base: base.clone(),
            axis: axis.clone(),
            p_start,
            p_scale: self.span(),
            tol: FlowTol {
                rtol: self.rtol,
                atol: State::new(1e-14, 1e-13, 1e-12, 1e-11),
                max_steps: 20_000_000,
                stick_speed_rad_s: self.stick_speed_rad_s,
                implicit_stiff_steps: self.implicit_stiff_steps,
            },
        }
    }
}

/// Why a continuation could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContinuationError {
    /// Bad settings.
    #[error("continuation: {0}")]
    Settings(String),
    /// The parameter set at a value is invalid.
    #[error("{0}")]
    Param(String),
    /// A torus needs the lobed surface.
    #[error(
        "a torus is continued for s0_m > 0 only (with a flat surface stick-slip is a cycle): set formation.s0_m, e.g. 1e-5"
    )]
    NotLobed,
    /// Cycles need the autonomous system.
    #[error(
        "cycles are continued for s0_m = 0 only (with the lobed surface the stick-slip motion is a torus, not a cycle): set formation.s0_m = 0"
    )]
    NotAutonomous,
}

pub(crate) fn to_point(pt: &RawPoint<OrbitInfo>) -> BranchPoint {
    let info = &pt.info;
    let nt = info.nontrivial();
    let max_multiplier = nt.iter().map(|m| m.norm()).fold(0.0, f64::max);
    let unstable = nt.iter().filter(|m| m.norm() > 1.0).count() as u32;
    let trivial_err = info.trivial.map(|k| (info.multipliers[k] - 1.0).norm());
    let t = info.period_s;
    BranchPoint {
        param_value: pt.p,
        state: [info.state[0], info.state[1], info.state[2], info.state[3]],
        period_s: t,
        x_max_m: info.stats.x_max_m,
        x_min_m: info.stats.x_min_m,
        bit_speed_min_rad_s: info.stats.w_min_rad_s,
        bit_speed_max_rad_s: info.stats.w_max_rad_s,
        gap_min_m: info.stats.gap_min_m,
        stick_fraction: (info.stats.stick_time_s / t).clamp(0.0, 1.0),
        bounce_fraction: (info.stats.bounce_time_s / t).clamp(0.0, 1.0),
        multipliers: info.multipliers.iter().map(|m| (m.re, m.im)).collect(),
        stable: unstable == 0,
        max_multiplier,
        unstable_multipliers: unstable,
        trivial_multiplier_error: trivial_err,
        flagged: trivial_err.is_some_and(|e| e > 1e-6),
        newton_iterations: pt.iterations as u32,
        surface_periods_per_return: info.torus.as_ref().map(|t| t.surface_periods_per_return),
        circle_size: info.torus.as_ref().map(|t| t.size),
        fourier_tail: info.torus.as_ref().map(|t| t.fourier_tail),
        circle: info
            .torus
            .as_ref()
            .map_or_else(Vec::new, |t| t.circle.clone()),
    }
}

/// Whether the pair nearest the crossing is complex: for eigenvalues, the
/// one of smallest `|Re|`; for multipliers, of `||mu| - 1|`.
fn crossing_pair_is_complex(values: &[Complex<f64>], eigen: bool) -> bool {
    let dist = |z: &Complex<f64>| {
        if eigen {
            z.re.abs()
        } else {
            (z.norm() - 1.0).abs()
        }
    };
    values
        .iter()
        .min_by(|a, b| {
            dist(a)
                .partial_cmp(&dist(b))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .is_some_and(|z| z.im.abs() > 1e-9 * z.norm().max(1e-12))
}

pub(crate) fn finish(
    family: Family,
    axis: &ParamAxis,
    raw: RawBranch<OrbitInfo>,
    equilibrium: bool,
) -> Branch {
    let folds: Vec<usize> = raw
        .events
        .iter()
        .filter(|e| e.event == Event::Fold)
        .map(|e| e.after)
        .collect();
    let mut specials = Vec::new();
    for e in &raw.events {
        let info = &e.point.info;
        let kind = match e.event {
            Event::Fold => Some(SpecialKind::Fold),
            Event::Bound(_) => None,
            Event::Test(k) => {
                let name = if equilibrium {
                    EQUILIBRIUM_TESTS[k]
                } else if family == Family::Torus {
                    TORUS_TESTS[k]
                } else {
                    ORBIT_TESTS[k]
                };
                match name {
                    "hopf" => crossing_pair_is_complex(&info.eigenvalues, true)
                        .then_some(SpecialKind::Hopf),
                    "neimark_sacker" => crossing_pair_is_complex(&info.nontrivial(), false)
                        .then_some(SpecialKind::NeimarkSacker),
                    "period_doubling" => Some(SpecialKind::PeriodDoubling),
                    // A real multiplier through +1 at a fold is the fold.
                    "branch_point" => {
                        (!folds.contains(&e.after)).then_some(SpecialKind::BranchPoint)
                    }
                    "grazing" => Some(SpecialKind::Grazing),
                    "stick_onset" => Some(SpecialKind::StickOnset),
                    "normal_stability" => {
                        (!folds.contains(&e.after)).then_some(SpecialKind::NormalStability)
                    }
                    _ => None,
                }
            }
        };
        if let Some(kind) = kind {
            specials.push(SpecialPoint {
                kind,
                after_index: e.after,
                point: to_point(&e.point),
                converged: e.converged,
                bracket: e.bracket,
            });
        }
    }
    specials.sort_by_key(|s| s.after_index);
    Branch {
        family,
        param: axis.name.clone(),
        points: raw.points.iter().map(to_point).collect(),
        specials,
        ended_normally: matches!(
            raw.end,
            End::Range | End::MaxPoints | End::Fold | End::StabilityLost
        ),
        end: raw.end.describe(),
    }
}
