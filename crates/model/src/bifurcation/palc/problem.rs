//! What a continuation problem gives and what a branch is made of.

use nalgebra::{DMatrix, DVector};

/// A residual and its Jacobian at one point.
#[derive(Debug, Clone)]
pub struct Eval {
    /// `F(u, p)` (length n).
    pub f: DVector<f64>,
    /// `dF/du` (n x n).
    pub f_u: DMatrix<f64>,
    /// `dF/dp` (n).
    pub f_p: DVector<f64>,
}

/// A problem `F(u, p) = 0` for the core.
pub trait Problem {
    /// What the problem knows of a converged point (multipliers, orbit
    /// statistics): computed once per point.
    type Info: Clone;
    /// What an evaluation saw that the point's [`Problem::Info`] is made
    /// from (a shooting's flows; `()` where nothing).
    type Seen;
    /// Number of unknowns n (and of equations).
    fn dim(&self) -> usize;
    /// Scales of the unknowns (length n) and of the parameter.
    fn scales(&self) -> (DVector<f64>, f64);
    /// Scales of the residual's components (length n).
    fn residual_scales(&self) -> DVector<f64>;
    /// The residual and its Jacobian. A problem gives this or
    /// [`Problem::eval_seen`] (each defaults to the other).
    fn eval(&self, u: &DVector<f64>, p: f64) -> Result<Eval, String> {
        Ok(self.eval_seen(u, p)?.0)
    }
    /// [`Problem::eval`] with what it saw, where the point's info can be
    /// made from it ([`Problem::info_seen`]): the corrector keeps the last
    /// evaluation's, so that a converged point is not integrated again,
    /// and makes the info of the converged point only.
    fn eval_seen(&self, u: &DVector<f64>, p: f64) -> Result<(Eval, Option<Self::Seen>), String> {
        Ok((self.eval(u, p)?, None))
    }
    /// What is known of a converged point.
    fn info(&self, u: &DVector<f64>, p: f64) -> Result<Self::Info, String>;
    /// [`Problem::info`] from what [`Problem::eval_seen`] saw at `(u, p)`,
    /// equal to it.
    fn info_seen(&self, u: &DVector<f64>, p: f64, seen: Self::Seen) -> Result<Self::Info, String> {
        let _ = seen;
        self.info(u, p)
    }
    /// The test functions at a point (always the same number, in order).
    fn tests(&self, info: &Self::Info) -> Vec<f64>;
    /// Whether a point is stable, where the problem knows (for
    /// [`PalcSettings::stop_at_fold`]).
    fn stable(&self, _info: &Self::Info) -> Option<bool> {
        None
    }
}

/// Settings of one continuation run.
#[derive(Debug, Clone, PartialEq)]
pub struct PalcSettings {
    /// First step, in scaled arclength.
    pub ds: f64,
    /// Smallest step before the branch ends.
    pub ds_min: f64,
    /// Largest step.
    pub ds_max: f64,
    /// Most points on the branch.
    pub max_points: usize,
    /// The branch ends when the parameter leaves `[p_min, p_max]`.
    pub p_min: f64,
    /// See `p_min`.
    pub p_max: f64,
    /// Newton tolerance on the scaled residual (max norm).
    pub newton_tol: f64,
    /// Most Newton iterations per correction.
    pub max_newton: usize,
    /// Largest turn of the tangent between two points, rad.
    pub max_turn_rad: f64,
    /// Bracket in the parameter (its units) at which an event is located.
    pub locate_tol: f64,
    /// End the branch at its first fold where stability changes (what an
    /// envelope needs of the stick-slip branch: how far it reaches).
    pub stop_at_fold: bool,
    /// End the branch where its points go from stable to unstable (a
    /// torus's stable end, which can come a step before its fold: a
    /// normal modulus through 1 away from it).
    pub stop_at_stability_loss: bool,
    /// A step's correction gives up where, at the rate of its last
    /// iteration, the iterations left would not reach the tolerance (a
    /// step's correction only, `core::Patience::Step`). Not for the tori: near a resonance their
    /// Newton iteration slows but converges, and giving up there ended a
    /// piece at 4.14 surface periods per return instead of within 0.05 of 4
    /// (`crates/model/tests/torus.rs`).
    pub give_up_slow_steps: bool,
    /// How a step's first guess is made.
    pub predictor: Predictor,
}

/// How a step along the branch is predicted. Measured on F-5's string at
/// 3,300 m (steady rotation at 16 klbf, k_c 5e7: 476 points, 1,056 flows
/// along the tangent; 207 of 471 points needing no Newton step and 711
/// flows with the parabola; 664 with the cubic).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Predictor {
    /// Along the tangent (second-order error): the tori's, as they were
    /// validated. Near a resonance their circles' high modes grow and the
    /// cubic overshot: a piece ended at 4.15 surface periods per return
    /// instead of within 0.05 of 4 (`crates/model/tests/torus.rs`).
    Tangent,
    /// The parabola through the point, with its tangent, and the point
    /// before it (third order): the default.
    Quadratic,
    /// The cubic Hermite extrapolation through the point and the one before
    /// it with their tangents (fourth order): steady rotation's. At the
    /// stick-slip cycles' sharp fold it crept up to the fold without
    /// passing it (1800 m, 10 klbf: no fold found), so not theirs.
    Hermite,
}

/// A converged point.
#[derive(Debug, Clone)]
pub struct RawPoint<I> {
    /// The unknowns.
    pub u: DVector<f64>,
    /// The parameter.
    pub p: f64,
    /// The problem's information.
    pub info: I,
    /// Test function values.
    pub tests: Vec<f64>,
    /// Parameter component of the unit tangent (scaled).
    pub tangent_p: f64,
    /// Newton iterations of its correction.
    pub iterations: usize,
    /// Whether the problem calls the point stable (None: it does not say).
    pub stable_hint: Option<bool>,
}

/// Which watched quantity changed sign.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// The parameter turned back (the tangent's parameter component).
    Fold,
    /// Test function `k` of the problem.
    Test(usize),
    /// The parameter reached an end of the range (the branch's last point
    /// is located there).
    Bound(f64),
}

/// A located event.
#[derive(Debug, Clone)]
pub struct RawEvent<I> {
    /// What changed sign.
    pub event: Event,
    /// Index of the branch point before it.
    pub after: usize,
    /// The point where it was located.
    pub point: RawPoint<I>,
    /// Whether the bracket closed to `locate_tol` (else: the best point
    /// of the bracket after 40 trials).
    pub converged: bool,
    /// Width of the final bracket in the parameter.
    pub bracket: f64,
}

/// Why a branch ended.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    /// The parameter left the range.
    Range,
    /// `max_points` reached.
    MaxPoints,
    /// The first fold where stability changes (`stop_at_fold`).
    Fold,
    /// The first point that is unstable after a stable one
    /// (`stop_at_stability_loss`).
    StabilityLost,
    /// The corrector failed at the smallest step.
    StepTooSmall(String),
    /// The first point did not converge.
    NoStart(String),
}

impl End {
    /// A sentence for the tables.
    pub fn describe(&self) -> String {
        match self {
            Self::Range => "the parameter left the range".to_owned(),
            Self::MaxPoints => "the most points allowed".to_owned(),
            Self::Fold => "its first fold with a change of stability".to_owned(),
            Self::StabilityLost => "its loss of stability".to_owned(),
            Self::StepTooSmall(why) => format!("step below its minimum: {why}"),
            Self::NoStart(why) => format!("no converged first point: {why}"),
        }
    }
}

/// A branch as the core computes it.
#[derive(Debug, Clone)]
pub struct RawBranch<I> {
    /// Its points, in order.
    pub points: Vec<RawPoint<I>>,
    /// Its events, in order.
    pub events: Vec<RawEvent<I>>,
    /// Why it ended.
    pub end: End,
}

impl<I> RawBranch<I> {
    /// A branch that could not start.
    pub(super) fn no_start(why: impl Into<String>) -> Self {
        Self {
            points: vec![],
            events: vec![],
            end: End::NoStart(why.into()),
        }
    }
}
