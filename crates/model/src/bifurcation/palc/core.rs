//! The corrector (Newton on the pseudo-arclength system, damped) and the
//! locator of events, in the problem's scaled coordinates.

use nalgebra::{DMatrix, DVector};

use super::problem::{Eval, Event, PalcSettings, Problem, RawPoint};
/// Scaled coordinates.
pub(super) struct Scaling {
    pub(super) w: DVector<f64>,
    pub(super) r: DVector<f64>,
    pub(super) n: usize,
}

impl Scaling {
    pub(super) fn new<P: Problem>(prob: &P) -> Self {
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

    pub(super) fn scale(&self, u: &DVector<f64>, p: f64) -> DVector<f64> {
        let mut z = DVector::zeros(self.n + 1);
        for i in 0..self.n {
            z[i] = u[i] / self.w[i];
        }
        z[self.n] = p / self.w[self.n];
        z
    }

    pub(super) fn unscale(&self, z: &DVector<f64>) -> (DVector<f64>, f64) {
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
pub(super) enum Patience {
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
pub(super) struct Core<'a, P: Problem> {
    pub(super) prob: &'a P,
    pub(super) sc: Scaling,
    pub(super) s: &'a PalcSettings,
}

/// A corrected point in scaled coordinates with its tangent (and what its
/// last evaluation saw, until its info is made from it).
pub(super) struct Corrected<S> {
    pub(super) z: DVector<f64>,
    pub(super) tau: DVector<f64>,
    pub(super) seen: Option<S>,
    pub(super) iterations: usize,
}

impl<'a, P: Problem> Core<'a, P> {
    pub(super) fn new(prob: &'a P, s: &'a PalcSettings) -> Self {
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
    pub(super) fn correct(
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

    pub(super) fn point(&self, c: &mut Corrected<P::Seen>) -> Result<RawPoint<P::Info>, String> {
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
    pub(super) fn locate(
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
