//! The continuation itself: the first point, the steps along the branch
//! with their prediction and step control, and the events between points.

use nalgebra::DVector;

use super::core::{Core, Corrected, Patience};
use super::problem::{End, Event, PalcSettings, Predictor, Problem, RawBranch, RawEvent};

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

/// The prediction a step `ds` along the branch from `cur` ([`Predictor`]):
/// along its tangent, or through it and the point `before` it (the
/// chord's length between them for the arclength), whose error is third
/// or fourth order in the step instead of second, so that more
/// predictions meet the corrector's tolerance as they are.
fn predicted<S>(
    predictor: Predictor,
    cur: &Corrected<S>,
    before: Option<&(DVector<f64>, DVector<f64>)>,
    ds: f64,
) -> DVector<f64> {
    let line = &cur.z + ds * &cur.tau;
    let Some((b, tb)) = before.filter(|_| predictor != Predictor::Tangent) else {
        return line;
    };
    let h = (b - &cur.z).norm();
    if h == 0.0 {
        return line;
    }
    if predictor == Predictor::Quadratic {
        // z(s) = z + s tau + s^2 c with z(-h) = b.
        let c = (b - &cur.z + h * &cur.tau) / (h * h);
        return line + (ds * ds) * c;
    }
    let t = 1.0 + ds / h;
    let (t2, t3) = (t * t, t * t * t);
    (2.0 * t3 - 3.0 * t2 + 1.0) * b
        + ((t3 - 2.0 * t2 + t) * h) * tb
        + (-2.0 * t3 + 3.0 * t2) * &cur.z
        + ((t3 - t2) * h) * &cur.tau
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
    let mut before: Option<(DVector<f64>, DVector<f64>)> = None; // the point before `cur`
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
        let z_pred = predicted(s.predictor, &cur, before.as_ref(), ds);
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
        let was = std::mem::replace(&mut cur, c);
        before = Some((was.z, was.tau));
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
