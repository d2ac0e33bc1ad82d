//! The continuation core: pseudo-arclength continuation of any `F(u, p) =
//! 0` with its Jacobian, step-size control, and the location of the zeros
//! of test functions along the branch. It knows nothing of drill strings:
//! the families of [`super::problems`] are [`Problem`]s handed to it (as
//! BifurcationKit keeps `continuation` apart from its periodic-orbit
//! problems).
//!
//! - **Scaled unknowns.** The problem gives a scale for each unknown and
//!   for the parameter; the core works in `z~ = (u / s_u sqrt(theta / n),
//!   p / s_p sqrt(1 - theta))` so that the plain Euclidean norm is
//!   BifurcationKit's weighted arclength `theta |du|^2 / n + (1 - theta)
//!   dp^2` (theta = 0.5).
//! - **Predictor**: the secant-free tangent predictor `z + ds tau`, with
//!   `tau` the unit null vector of `[F_u F_p]` oriented along the previous
//!   one.
//! - **Corrector**: Newton on `F(z) = 0` with the pseudo-arclength equation
//!   `tau . (z - z_pred) = 0` (the hyperplane through the prediction,
//!   normal to the tangent), converged when the residual, scaled by the
//!   problem's residual scales, is below `newton_tol` (max norm), after at
//!   least one step. Damped: a step that does not lower the residual is
//!   halved (down to 1/32).
//! - **Step control** (BifurcationKit's rule): after a step converged in
//!   `it` of `max_newton` iterations, `ds <- ds (1 + 0.5 ((max_newton -
//!   it) / max_newton)^2)`, at most `ds_max`; a failed corrector, or a
//!   tangent turning by more than `max_turn_rad`, halves `ds` and retries,
//!   and the branch ends below `ds_min` with that reason. A turn that
//!   half the step does not shrink (`UNRESOLVED_TURN`), or that persists
//!   down to `64 ds_min`, is a corner of the branch (the regularised
//!   friction bends the cycles sharply where they stick). Simple, with no
//!   tuning per problem, and it has carried the branches of this model
//!   through their folds (docs/continuation.md).
//! - **Events**: each test function of the problem, and the parameter
//!   component of the tangent (a fold), is watched for a sign change
//!   between consecutive points; a change is located by the Illinois
//!   (regula falsi) method on the arclength from the previous point, each
//!   trial corrected onto the branch, until the bracket in the parameter is
//!   below `locate_tol` (in the parameter's units) or 40 trials.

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
    /// iteration, the iterations left would not reach the tolerance
    /// ([`Patience::Step`]). Not for the tori: near a resonance their
    /// Newton iteration slows but converges, and giving up there ended a
    /// piece at 4.14 surface periods per return instead of within 0.05 of 4
    /// (`crates/model/tests/torus.rs`).
    pub give_up_slow_steps: bool,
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
    fn no_start(why: impl Into<String>) -> Self {
        Self {
            points: vec![],
            events: vec![],
            end: End::NoStart(why.into()),
        }
    }
}

/// Scaled coordinates.
struct Scaling {
    w: DVector<f64>,
    r: DVector<f64>,
    n: usize,
}

impl Scaling {
    fn new<P: Problem>(prob: &P) -> Self {
        let n = prob.dim();
        let (su, sp) = prob.scales();
        let theta: f64 = 0.5;
        let mut w = DVector::zeros(n + 1);
        for i in 0..n {
            w[i] = su[i] / (theta / n as f64).sqrt();
        }
        w[n] = sp / (1.0 - theta).sqrt();
        Self {
            w,
            r: prob.residual_scales(),
            n,
        }
    }

    fn scale(&self, u: &DVector<f64>, p: f64) -> DVector<f64> {
        let mut z = DVector::zeros(self.n + 1);
        for i in 0..self.n {
            z[i] = u[i] / self.w[i];
        }
        z[self.n] = p / self.w[self.n];
        z
    }

    fn unscale(&self, z: &DVector<f64>) -> (DVector<f64>, f64) {
        let u = DVector::from_fn(self.n, |i, _| z[i] * self.w[i]);
        (u, z[self.n] * self.w[self.n])
    }

    /// `[F_u F_p]` in scaled coordinates (rows scaled by the residual
    /// scales).
    fn jac(&self, e: &Eval) -> DMatrix<f64> {
        let n = self.n;
        DMatrix::from_fn(n, n + 1, |r, c| {
            let d = if c < n { e.f_u[(r, c)] } else { e.f_p[r] };
            d * self.w[c] / self.r[r]
        })
    }

    fn residual(&self, e: &Eval) -> DVector<f64> {
        DVector::from_fn(self.n, |r, _| e.f[r] / self.r[r])
    }
}

/// The unit tangent at a point of Jacobian `a` (scaled, n x (n+1)),
/// oriented along `prev`.
fn tangent(a: &DMatrix<f64>, prev: &DVector<f64>) -> Option<DVector<f64>> {
    let n = a.nrows();
    let mut m = DMatrix::zeros(n + 1, n + 1);
    m.view_mut((0, 0), (n, n + 1)).copy_from(a);
    m.row_mut(n).copy_from(&prev.transpose());
    let mut rhs = DVector::zeros(n + 1);
    rhs[n] = 1.0;
    let t = m.lu().solve(&rhs)?;
    let norm = t.norm();
    if !norm.is_finite() || norm == 0.0 {
        return None;
    }
    let t = t / norm;
    Some(if t.dot(prev) < 0.0 { -t } else { t })
}

/// How long the corrector persists with a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Patience {
    /// A step along the branch: a correction that is not converging gives
    /// up at once (a damped step that does not lower the residual, or,
    /// with [`PalcSettings::give_up_slow_steps`], a rate at which the
    /// iterations left would not reach the tolerance), since a shorter
    /// step is cheaper than the iterations left. Near the
    /// stick-slip cycles' fold the corrector failed at its last iteration
    /// again and again: on F-5's string at 3,300 m, 4-28 klbf, 60-90 % of a
    /// branch's flows were in corrections that failed.
    Step,
    /// The first point, a step off a bifurcation, a point located between
    /// two: every iteration is tried (the damped step accepted at its
    /// smallest), since there is no shorter step to take instead.
    Anchored,
}

/// The iteration from which a step's correction is judged by its rate:
/// the first two may converge linearly before Newton's quadratic rate
/// sets in.
const SLOW_FROM: usize = 2;

/// The core, holding a problem and its scaling.
struct Core<'a, P: Problem> {
    prob: &'a P,
    sc: Scaling,
    s: &'a PalcSettings,
}

/// A corrected point in scaled coordinates with its tangent (and what its
/// last evaluation saw, until its info is made from it).
struct Corrected<S> {
    z: DVector<f64>,
    tau: DVector<f64>,
    seen: Option<S>,
    iterations: usize,
}

impl<'a, P: Problem> Core<'a, P> {
    fn new(prob: &'a P, s: &'a PalcSettings) -> Self {
        Self {
            prob,
            sc: Scaling::new(prob),
            s,
        }
    }

    /// Newton from `z_pred` on `F = 0`, `tau . (z - z_pred) = 0`; the new
    /// tangent oriented along `tau`, and then along the secant from the
    /// point the step left (`from`), which decides past a corner sharper
    /// than a right angle.
    fn correct(
        &self,
        z_pred: &DVector<f64>,
        tau: &DVector<f64>,
        from: Option<&DVector<f64>>,
        patience: Patience,
    ) -> Result<Corrected<P::Seen>, String> {
        let quick = patience == Patience::Step;
        let n = self.sc.n;
        type Evaluated<I> = (DVector<f64>, DMatrix<f64>, f64, Option<I>);
        let eval = |z: &DVector<f64>| -> Result<Evaluated<P::Seen>, String> {
            let (u, p) = self.sc.unscale(z);
            let (e, seen) = self.prob.eval_seen(&u, p)?;
            let r = self.sc.residual(&e);
            let res = r.amax();
            if !res.is_finite() {
                return Err("non-finite residual".to_owned());
            }
            Ok((r, self.sc.jac(&e), res, seen))
        };
        let mut z = z_pred.clone();
        let (mut r, mut a, mut res, seen) = eval(&z)?;
        if res < self.s.newton_tol {
            // The prediction is on the branch already, by the corrector's
            // own measure.
            return self.converged(z, &a, tau, from, seen, 0);
        }
        for it in 1..=self.s.max_newton {
            let mut m = DMatrix::zeros(n + 1, n + 1);
            m.view_mut((0, 0), (n, n + 1)).copy_from(&a);
            m.row_mut(n).copy_from(&tau.transpose());
            let mut rhs = DVector::zeros(n + 1);
            rhs.rows_mut(0, n).copy_from(&(-&r));
            rhs[n] = -tau.dot(&(&z - z_pred));
            let dz = m.lu().solve(&rhs).ok_or("singular Newton matrix")?;
            // Damped: halve the step (at most 5 times) until the residual
            // falls; the steep friction makes the full step overshoot near
            // the onset of sticking, where plain Newton cycles.
            let mut lambda = 1.0;
            let trial = loop {
                let zt = &z + lambda * &dz;
                match eval(&zt) {
                    Ok(t) if t.2 < res || (lambda < 0.05 && !quick) => break Some((zt, t)),
                    Ok(_) | Err(_) if lambda >= 0.05 => lambda *= 0.5,
                    _ => break None,
                }
            };
            let Some((zt, (rt, at, rest, seen))) = trial else {
                return Err("Newton step failed".to_owned());
            };
            z = zt;
            let rate = rest / res;
            (r, a, res) = (rt, at, rest);
            if res < self.s.newton_tol {
                return self.converged(z, &a, tau, from, seen, it);
            }
            // At the rate of its last iteration the residual would not
            // reach the tolerance in the iterations left.
            let left = self.s.max_newton.saturating_sub(it) as f64;
            if quick
                && self.s.give_up_slow_steps
                && it >= SLOW_FROM
                && (self.s.newton_tol / res).ln() / rate.ln() > left
            {
                return Err(format!(
                    "Newton converging too slowly (residual {res:.1e}, rate {rate:.2})"
                ));
            }
        }
        Err(format!(
            "Newton did not converge in {} iterations",
            self.s.max_newton
        ))
    }

    /// The corrected point `z` (scaled Jacobian `a`) with its tangent:
    /// oriented along `tau`, then along the secant from the point the step
    /// left (`from`; past a corner sharper than a right angle the previous
    /// tangent would point back along the branch).
    fn converged(
        &self,
        z: DVector<f64>,
        a: &DMatrix<f64>,
        tau: &DVector<f64>,
        from: Option<&DVector<f64>>,
        seen: Option<P::Seen>,
        iterations: usize,
    ) -> Result<Corrected<P::Seen>, String> {
        let t = tangent(a, tau).ok_or("singular tangent system")?;
        let t = if from.is_some_and(|f| t.dot(&(&z - f)) < 0.0) {
            -t
        } else {
            t
        };
        Ok(Corrected {
            z,
            tau: t,
            seen,
            iterations,
        })
    }

    fn point(&self, c: &mut Corrected<P::Seen>) -> Result<RawPoint<P::Info>, String> {
        let (u, p) = self.sc.unscale(&c.z);
        let info = match c.seen.take() {
            Some(seen) => self.prob.info_seen(&u, p, seen)?,
            None => self.prob.info(&u, p)?,
        };
        let tests = self.prob.tests(&info);
        let stable_hint = self.prob.stable(&info);
        Ok(RawPoint {
            stable_hint,
            u,
            p,
            info,
            tests,
            tangent_p: c.tau[self.sc.n],
            iterations: c.iterations,
        })
    }

    /// Locates the zero of `event` between `prev` (at `z0`, tangent
    /// `tau0`) and the point a step `ds` along.
    fn locate(
        &self,
        z0: &DVector<f64>,
        tau0: &DVector<f64>,
        ds: f64,
        g0: f64,
        g1: f64,
        event: Event,
    ) -> Option<(RawPoint<P::Info>, bool, f64)> {
        let value = |pt: &RawPoint<P::Info>| match event {
            Event::Fold => pt.tangent_p,
            Event::Test(k) => pt.tests[k],
            Event::Bound(b) => pt.p - b,
        };
        let (mut a, mut b) = (0.0, ds);
        let (mut ga, mut gb) = (g0, g1);
        let (mut pa, mut pb) = (self.sc.unscale(z0).1, self.sc.unscale(&(z0 + ds * tau0)).1);
        let mut best: Option<(RawPoint<P::Info>, f64)> = None;
        let mut side = 0i8;
        for _ in 0..40 {
            if (pb - pa).abs() < self.s.locate_tol && best.is_some() {
                let (pt, _) = best?;
                return Some((pt, true, (pb - pa).abs()));
            }
            // Illinois: regula falsi with the stale end's value halved.
            let mut s = b - gb * (b - a) / (gb - ga);
            if !s.is_finite() || s <= a.min(b) || s >= a.max(b) {
                s = 0.5 * (a + b);
            }
            let mut c = self
                .correct(&(z0 + s * tau0), tau0, Some(z0), Patience::Anchored)
                .ok()?;
            let pt = self.point(&mut c).ok()?;
            let g = value(&pt);
            let p = pt.p;
            if best.as_ref().is_none_or(|(_, gbst)| g.abs() < gbst.abs()) {
                best = Some((pt, g));
            }
            if g == 0.0 {
                let (pt, _) = best?;
                return Some((pt, true, 0.0));
            }
            if g * gb < 0.0 {
                a = b;
                ga = gb;
                pa = pb;
                side = 0;
            } else {
                if side == 1 {
                    ga *= 0.5;
                }
                side = 1;
            }
            b = s;
            gb = g;
            pb = p;
        }
        let (pt, _) = best?;
        Some((pt, false, (pb - pa).abs()))
    }
}

/// Continues the branch through `(u0, p0)` (corrected first at fixed p0),
/// first in the direction of increasing parameter if `direction > 0`.
pub fn continuation<P: Problem>(
    prob: &P,
    u0: &DVector<f64>,
    p0: f64,
    direction: f64,
    s: &PalcSettings,
) -> RawBranch<P::Info> {
    let core = Core::new(prob, s);
    let n = core.sc.n;
    // The first point: Newton at fixed p (the arclength row fixes p).
    let mut e_p = DVector::zeros(n + 1);
    e_p[n] = direction.signum();
    let z0 = core.sc.scale(u0, p0);
    let first = match core.correct(&z0, &e_p, None, Patience::Anchored) {
        Ok(c) => c,
        Err(why) => return RawBranch::no_start(why),
    };
    continue_from(&core, first, s.ds)
}

/// Continues from a first point `z0` (scaled) with a given first tangent
/// `tau0` (branch switching: the tangent of the new branch), without
/// correcting the first point at fixed parameter. The first point is not
/// on the new branch itself (it is the bifurcation point); the branch
/// starts with the first corrected step.
pub fn continuation_with_tangent<P: Problem>(
    prob: &P,
    u0: &DVector<f64>,
    p0: f64,
    tangent_u: &DVector<f64>,
    s: &PalcSettings,
) -> RawBranch<P::Info> {
    let core = Core::new(prob, s);
    let n = core.sc.n;
    let z0 = core.sc.scale(u0, p0);
    let mut tau = DVector::zeros(n + 1);
    for i in 0..n {
        tau[i] = tangent_u[i] / core.sc.w[i];
    }
    let norm = tau.norm();
    if norm == 0.0 || !norm.is_finite() {
        return RawBranch::no_start("zero tangent");
    }
    tau /= norm;
    let mut ds = s.ds;
    while ds >= s.ds_min {
        if let Ok(c) = core.correct(&(&z0 + ds * &tau), &tau, Some(&z0), Patience::Anchored) {
            return continue_from(&core, c, ds);
        }
        ds *= 0.5;
    }
    RawBranch::no_start("the first step off the bifurcation did not converge")
}

/// The prediction a step `ds` along the branch from `cur`: the parabola
/// through it with its tangent that passes through the point `before` it
/// (at the chord's length back), or the tangent alone from the first point.
/// Its error is third order in the step instead of second, so that more of
/// the predictions meet the corrector's tolerance as they are.
fn predicted<S>(cur: &Corrected<S>, before: Option<&DVector<f64>>, ds: f64) -> DVector<f64> {
    let line = &cur.z + ds * &cur.tau;
    let Some(b) = before else {
        return line;
    };
    let back = (b - &cur.z).norm();
    if back == 0.0 {
        return line;
    }
    // z(s) = z + s tau + s^2 c with z(-back) = b.
    let c = (b - &cur.z + back * &cur.tau) / (back * back);
    line + (ds * ds) * c
}

/// A turn refused at one step and found again at half the step, to more
/// than this fraction of it, is not the branch's curvature (which halves
/// with the step) but a corner: on Volve F-5's string at 3,310 m, 10 klbf
/// the cycles turned by 1.0-1.15 rad at every step from 0.01 to 3e-5.
const UNRESOLVED_TURN: f64 = 0.75;

fn continue_from<P: Problem>(
    core: &Core<'_, P>,
    first: Corrected<P::Seen>,
    ds0: f64,
) -> RawBranch<P::Info> {
    let s = core.s;
    let mut points = Vec::new();
    let mut events = Vec::new();
    let mut cur = first;
    match core.point(&mut cur) {
        Ok(pt) => points.push(pt),
        Err(why) => return RawBranch::no_start(why),
    }
    let mut ds = ds0.min(s.ds_max);
    let mut rejected_turn: Option<f64> = None; // the last refused turn here
    let mut before: Option<DVector<f64>> = None; // the point before `cur`
    let end = loop {
        if points.len() >= s.max_points {
            break End::MaxPoints;
        }
        let prev = points.last().expect("one point at least");
        // A point on an end of the range is in it: the first point's
        // parameter, scaled and back, can come out an ulp outside (from
        // 100 to 160 rpm it did, and the branch ended at its first point).
        let slack = 1e-12 * (s.p_max - s.p_min).abs();
        if prev.p < s.p_min - slack || prev.p > s.p_max + slack {
            break End::Range;
        }
        let z_pred = predicted(&cur, before.as_ref(), ds);
        let mut turned = None;
        let step = core
            .correct(&z_pred, &cur.tau, Some(&cur.z), Patience::Step)
            .and_then(|mut c| {
                let turn = c.tau.dot(&cur.tau).clamp(-1.0, 1.0).acos();
                // A corner, not a jump: a turn that persists at a step this
                // small, or that half the step did not shrink with the
                // parameter going on the same way (not a fold within the step).
                let same_way = c.tau[core.sc.n] * cur.tau[core.sc.n] > 0.0;
                let corner = ds <= 64.0 * s.ds_min
                    || (same_way && rejected_turn.is_some_and(|t: f64| turn > UNRESOLVED_TURN * t));
                if turn > s.max_turn_rad && (!corner || turn > 2.0) {
                    turned = Some(turn);
                    return Err(format!("tangent turned by {turn:.3} rad"));
                }
                let pt = core.point(&mut c)?;
                Ok((c, pt))
            });
        rejected_turn = turned;
        let (c, pt) = match step {
            Ok(x) => x,
            Err(why) => {
                ds *= 0.5;
                if ds < s.ds_min {
                    break End::StepTooSmall(why);
                }
                continue;
            }
        };
        // Events between prev and pt.
        let after = points.len() - 1;
        let mut found: Vec<(Event, f64, f64)> = Vec::new();
        if prev.tangent_p * pt.tangent_p < 0.0 {
            found.push((Event::Fold, prev.tangent_p, pt.tangent_p));
        }
        for k in 0..pt.tests.len() {
            let (a, b) = (prev.tests[k], pt.tests[k]);
            if a.is_finite() && b.is_finite() && a * b < 0.0 {
                found.push((Event::Test(k), a, b));
            }
        }
        for (event, g0, g1) in found {
            if let Some((point, converged, bracket)) =
                core.locate(&cur.z, &cur.tau, ds, g0, g1, event)
            {
                events.push(RawEvent {
                    event,
                    after,
                    point,
                    converged,
                    bracket,
                });
            }
        }
        // Past an end of the range: the branch ends on it, the last point
        // located there (to the location tolerance).
        if pt.p < s.p_min || pt.p > s.p_max {
            let b = if pt.p > s.p_max { s.p_max } else { s.p_min };
            let last = core
                .locate(&cur.z, &cur.tau, ds, prev.p - b, pt.p - b, Event::Bound(b))
                .map_or(pt, |(located, _, _)| located);
            points.push(last);
            break End::Range;
        }
        let it = c.iterations;
        let folded = s.stop_at_fold
            && events
                .iter()
                .any(|e| e.after == after && e.event == Event::Fold)
            && prev.stable_hint != pt.stable_hint;
        let lost = s.stop_at_stability_loss
            && prev.stable_hint == Some(true)
            && pt.stable_hint == Some(false);
        before = Some(std::mem::replace(&mut cur, c).z);
        points.push(pt);
        if folded {
            break End::Fold;
        }
        if lost {
            break End::StabilityLost;
        }
        let q = (s.max_newton.saturating_sub(it)) as f64 / s.max_newton as f64;
        ds = (ds * (1.0 + 0.5 * q * q)).min(s.ds_max);
    };
    RawBranch {
        points,
        events,
        end,
    }
}

#[cfg(test)]
mod tests;
