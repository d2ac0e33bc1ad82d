//! One accepted step and its dense interpolant.

use crate::system::State;

/// One accepted step: its end points, their derivatives and the method's
/// dense-output terms.
///
/// The interpolant is Hairer's form, with `s = (t - t0)/h`, `D = y1 - y0`:
/// `y(s) = y0 + s (D + (1-s) (h f0 - D + s (2D - h f0 - h f1 + (1-s) (T0 +
/// s (T1 + (1-s) (T2 + s T3))))))`: the cubic Hermite through both end
/// points and slopes plus `s^2 (1-s)^2 (...)`. Dormand-Prince 5 sets `T0`
/// (its fourth-order continuous extension), DOP853 all four (seventh order),
/// Rodas4 none (the Hermite cubic, fourth order).
#[derive(Debug, Clone, Copy)]
pub struct Step {
    /// Start time, s.
    pub t0: f64,
    /// End time, s.
    pub t1: f64,
    /// State at t0.
    pub y0: State,
    /// State at t1.
    pub y1: State,
    /// Derivative at t0.
    pub f0: State,
    /// Derivative at t1.
    pub f1: State,
    /// Dense-output terms `T0..T3` (zero for the plain Hermite cubic).
    pub tail: [State; 4],
}

impl Step {
    /// The interpolant at time t in [t0, t1].
    #[inline]
    pub fn at(&self, t: f64) -> State {
        State::from_fn(|k, _| self.component_at(k, t))
    }

    /// One component of the interpolant, cheaper than [`Step::at`].
    #[inline]
    pub fn component_at(&self, k: usize, t: f64) -> f64 {
        let Some(c) = self.coefficients(k, t) else {
            return self.y1[k];
        };
        let tail = c.tail0 + c.s * (c.tail1 + c.u * (c.tail2 + c.s * c.tail3));
        self.y0[k] + c.s * (c.d + c.u * (c.r3 + c.s * (c.r4 + c.u * tail)))
    }

    /// The time derivative of one component of the interpolant (one order
    /// less accurate than the interpolant).
    #[inline]
    pub fn component_rate_at(&self, k: usize, t: f64) -> f64 {
        let Some(c) = self.coefficients(k, t) else {
            return self.f1[k];
        };
        let (s, u) = (c.s, c.u);
        // Nested products and their derivatives in s, innermost first.
        let v = c.tail2 + s * c.tail3;
        let dv = c.tail3;
        let uu = c.tail1 + u * v;
        let duu = -v + u * dv;
        let tt = c.tail0 + s * uu;
        let dtt = uu + s * duu;
        let r = c.r4 + u * tt;
        let dr = -tt + u * dtt;
        let q = c.r3 + s * r;
        let dq = r + s * dr;
        let p = c.d + u * q;
        let dp = -q + u * dq;
        (p + s * dp) / c.h
    }

    /// The interpolant's coefficients of component `k` and the position
    /// `s = (t - t0)/h`, `u = 1 - s`; `None` for a step of zero length.
    #[inline]
    fn coefficients(&self, k: usize, t: f64) -> Option<Coefficients> {
        let h = self.t1 - self.t0;
        if h == 0.0 {
            return None;
        }
        let s = (t - self.t0) / h;
        let d = self.y1[k] - self.y0[k];
        let r3 = h * self.f0[k] - d;
        let [tail0, tail1, tail2, tail3] = self.tail.map(|v| v[k]);
        Some(Coefficients {
            h,
            s,
            u: 1.0 - s,
            d,
            r3,
            r4: d - h * self.f1[k] - r3,
            tail0,
            tail1,
            tail2,
            tail3,
        })
    }
}

/// See [`Step::coefficients`]: the step `h` (s), the position `s` and
/// `u = 1 - s`, the Hermite terms `d, r3, r4` and the method's dense-output
/// terms `tail0..tail3` of one component (not times).
struct Coefficients {
    h: f64,
    s: f64,
    u: f64,
    d: f64,
    r3: f64,
    r4: f64,
    tail0: f64,
    tail1: f64,
    tail2: f64,
    tail3: f64,
}
