//! Observers: reduce a run to a steady-state summary without storing the
//! trajectory, or record it for the single-case view.
//!
//! Every accepted step is split in two halves; on each half the signs of the
//! event functions are compared, and a sign change is located by root
//! finding (Illinois regula falsi) on the step's interpolant (the method's
//! own dense output, [`Step::at`]):
//! - `v = x' = 0` from above: a local maximum of x;
//! - `w - w_stick = 0`: entering or leaving stick (`phi' <= 4e-4 rad/s`);
//! - `g = x - s0 sin(n_b phi) = 0`: loss or regain of contact (bit-bounce);
//! - `w' = 0` (on the interpolant's derivative): an extreme of the bit speed,
//!   for the severity.
//!
//! Time fractions are measured between located crossings; means of WOB, TOB,
//! bit power and ROP use Simpson's rule on each step, with WOB and TOB
//! recovered from the interpolated motion through the equations of motion
//! ([`DrillString::forces_from_motion`]): no force evaluation. The gap is
//! evaluated at the step ends, at the located minima of x (for the smallest
//! gap), and at the midpoint only where a bound on its rate says contact
//! could change within the step.

use serde::{Deserialize, Serialize};

use crate::integrate::{Step, StepObserver};
use crate::system::{DrillString, State};

/// Classification thresholds (the paper's criteria).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Criteria {
    /// Bit speed at or below which the bit is stuck, rad/s (paper: 4e-4).
    pub stick_speed_rad_s: f64,
    /// Gap at or below which the bit is off the rock, m (paper: 0, i.e.
    /// `x <= s0 sin(n_b phi)`).
    pub bounce_gap_m: f64,
}

impl Default for Criteria {
    fn default() -> Self {
        Self {
            stick_speed_rad_s: 4e-4,
            bounce_gap_m: 0.0,
        }
    }
}

impl Criteria {
    /// Checks the thresholds; the message names the field.
    pub fn check(&self) -> Result<(), &'static str> {
        if !(self.stick_speed_rad_s.is_finite() && self.stick_speed_rad_s >= 0.0) {
            return Err("stick_speed_rad_s must be a finite number >= 0");
        }
        if !self.bounce_gap_m.is_finite() {
            return Err("bounce_gap_m must be a finite number");
        }
        Ok(())
    }
}

/// Regime of a steady state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    /// Neither stick-slip nor bit-bounce.
    Normal,
    /// The bit sticks (phi' at or below the stick speed) at some time.
    StickSlip,
    /// The bit leaves the rock at some time.
    BitBounce,
    /// Both.
    StickSlipAndBitBounce,
    /// Not classified: the motion had not settled by the cap of the settled
    /// window (still a transient; its fractions describe the last window).
    Unsettled,
}

impl Regime {
    /// From the two flags.
    pub fn from_flags(stick: bool, bounce: bool) -> Self {
        match (stick, bounce) {
            (false, false) => Self::Normal,
            (true, false) => Self::StickSlip,
            (false, true) => Self::BitBounce,
            (true, true) => Self::StickSlipAndBitBounce,
        }
    }

    /// The snake_case name used in tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Normal => "normal",
            Self::StickSlip => "stick_slip",
            Self::BitBounce => "bit_bounce",
            Self::StickSlipAndBitBounce => "stick_slip_and_bit_bounce",
            Self::Unsettled => "unsettled",
        }
    }

    /// Parses the snake_case name.
    pub fn parse(s: &str) -> Option<Self> {
        [
            Self::Normal,
            Self::StickSlip,
            Self::BitBounce,
            Self::StickSlipAndBitBounce,
            Self::Unsettled,
        ]
        .into_iter()
        .find(|r| r.as_str() == s)
    }

    /// Parses a regime a rig or a paper can report: any but `unsettled`,
    /// which only the settled window gives.
    pub fn parse_reported(s: &str) -> Option<Self> {
        Self::parse(s).filter(|r| *r != Self::Unsettled)
    }

    /// Whether stick-slip is part of the regime.
    pub fn has_stick(self) -> bool {
        matches!(self, Self::StickSlip | Self::StickSlipAndBitBounce)
    }

    /// Whether bit-bounce is part of the regime.
    pub fn has_bounce(self) -> bool {
        matches!(self, Self::BitBounce | Self::StickSlipAndBitBounce)
    }
}

/// Accumulates the steady-state summary over `[t_from, t_to]`.
#[derive(Debug, Clone)]
pub struct SummaryObserver {
    t_from: f64,
    stick_w: f64,
    bounce_g: f64,
    /// Times (s) and values (m) of the located maxima of x.
    pub x_max: Vec<(f64, f64)>,
    /// Time with w <= stick speed, s.
    pub stick_time_s: f64,
    /// Time with g <= bounce gap, s.
    pub bounce_time_s: f64,
    /// Number of entries into stick.
    pub stick_entries: u64,
    /// Number of losses of contact.
    pub contact_losses: u64,
    /// Window time covered, s.
    pub covered_s: f64,
    /// Smallest and largest bit speed seen, rad/s.
    pub w_range: (f64, f64),
    /// Smallest gap seen, m.
    pub min_gap_m: f64,
    /// Integrals over the window of WOB (N s), TOB (N m s), bit power TOB w
    /// (J) and instantaneous eq. 8 ROP (m).
    pub integrals: [f64; 4],
    /// Integral of w (rad): the bit's turning in the window.
    pub turned_rad: f64,
    rop_c1: f64,
    rop_c2: f64,
    /// Time and gap (less the bounce threshold) at the end of the last step
    /// (the next step's start).
    last_end: Option<(f64, f64)>,
}

impl SummaryObserver {
    /// The regime its window saw: stick-slip where the bit stuck at all,
    /// bit-bounce where it left the rock at all.
    pub fn regime_seen(&self) -> Regime {
        Regime::from_flags(self.stick_time_s > 0.0, self.bounce_time_s > 0.0)
    }

    /// A fresh observer for the window starting at `t_from_s`.
    pub fn new(t_from_s: f64, criteria: &Criteria, rop_c1: f64, rop_c2_m_per_s: f64) -> Self {
        Self {
            t_from: t_from_s,
            stick_w: criteria.stick_speed_rad_s,
            bounce_g: criteria.bounce_gap_m,
            x_max: Vec::new(),
            stick_time_s: 0.0,
            bounce_time_s: 0.0,
            stick_entries: 0,
            contact_losses: 0,
            covered_s: 0.0,
            w_range: (f64::INFINITY, f64::NEG_INFINITY),
            min_gap_m: f64::INFINITY,
            integrals: [0.0; 4],
            turned_rad: 0.0,
            rop_c1,
            rop_c2: rop_c2_m_per_s,
            last_end: None,
        }
    }

    fn include_w(&mut self, w: f64) {
        self.w_range.0 = self.w_range.0.min(w);
        self.w_range.1 = self.w_range.1.max(w);
    }

    /// WOB, TOB, bit power and eq. 8 ROP at (y, y'), from the equations
    /// of motion (no force evaluation).
    fn point(&self, sys: &DrillString, y: &State, f: &State) -> [f64; 4] {
        let (wob, tob) = sys.forces_from_motion(y, f);
        let w = y[3];
        let rop = (self.rop_c1 * wob * w.max(0.0).sqrt() + self.rop_c2).max(0.0);
        [wob, tob, tob * w, rop]
    }
}

/// Root of `f` on `[a, b]` where `fa`, `fb` differ in sign (Illinois).
pub fn find_root(mut a: f64, mut b: f64, mut fa: f64, mut fb: f64, f: impl Fn(f64) -> f64) -> f64 {
    let tol = 1e-13 * (b.abs().max(1.0));
    let mut side = 0i8;
    for _ in 0..60 {
        if (b - a).abs() <= tol {
            break;
        }
        let c = (a * fb - b * fa) / (fb - fa);
        let c = if c.is_finite() && c > a.min(b) && c < a.max(b) {
            c
        } else {
            0.5 * (a + b)
        };
        let fc = f(c);
        if fc == 0.0 {
            return c;
        }
        if (fc > 0.0) == (fb > 0.0) {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    if fa.abs() < fb.abs() { a } else { b }
}

/// Time spent with `h(t) <= 0` on `[a, b]`, given the end values, with a
/// located crossing if the sign changes. Returns (time below, crossing into
/// below happened).
fn time_below(a: f64, b: f64, ha: f64, hb: f64, h: impl Fn(f64) -> f64) -> (f64, bool) {
    match (ha <= 0.0, hb <= 0.0) {
        (true, true) => (b - a, false),
        (false, false) => (0.0, false),
        (true, false) => (find_root(a, b, ha, hb, h) - a, false),
        (false, true) => (b - find_root(a, b, ha, hb, h), true),
    }
}

impl StepObserver for SummaryObserver {
    fn needed_from_s(&self) -> f64 {
        self.t_from
    }

    fn step(&mut self, sys: &DrillString, s: &Step) {
        if s.t1 <= self.t_from {
            return;
        }
        let a = s.t0.max(self.t_from);
        let rate = |t: f64| State::from_fn(|k, _| s.component_rate_at(k, t));
        let (ya, fa) = if a == s.t0 {
            (s.y0, s.f0)
        } else {
            (s.at(a), rate(a))
        };
        let m = 0.5 * (a + s.t1);
        let (ym, fm) = (s.at(m), rate(m));
        let pts = [(a, ya, fa), (m, ym, fm), (s.t1, s.y1, s.f1)];
        let bounce_g = self.bounce_g;
        let gap = |t: f64, y: &State| sys.gap(t, y) - bounce_g;
        let g_start = match self.last_end {
            Some((t, g)) if t == a => g,
            _ => gap(a, &ya),
        };
        let g_end = gap(s.t1, &s.y1);
        self.last_end = Some((s.t1, g_end));
        // The gap at the midpoint only where contact could change within the
        // step: |g'| <= |x'| + s0 n_b |w|, bounded with twice the largest of
        // the three samples, over half the step.
        let rate_bound = 2.0
            * pts
                .iter()
                .map(|(_, y, _)| y[1].abs() + sys.s0_m * sys.n_b * y[3].abs())
                .fold(0.0, f64::max);
        let reach = rate_bound * 0.5 * (s.t1 - a);
        let g_mid = if g_start.min(g_end) > reach {
            None
        } else {
            Some(gap(m, &ym))
        };
        for k in 0..2 {
            let (t0, y0, f0) = pts[k];
            let (t1, y1, f1) = pts[k + 1];
            // Maxima of x: v goes from positive to non-positive; minima the
            // other way (where the gap is smallest, up to the profile).
            if (y0[1] > 0.0) != (y1[1] > 0.0) {
                let tr = find_root(t0, t1, y0[1], y1[1], |t| s.component_at(1, t));
                if y0[1] > 0.0 {
                    self.x_max.push((tr, s.component_at(0, tr)));
                } else {
                    self.min_gap_m = self.min_gap_m.min(sys.gap(tr, &s.at(tr)));
                }
            }
            let (dt, entered) =
                time_below(t0, t1, y0[3] - self.stick_w, y1[3] - self.stick_w, |t| {
                    s.component_at(3, t) - self.stick_w
                });
            self.stick_time_s += dt;
            self.stick_entries += u64::from(entered);
            let (ga, gb) = match (k, g_mid) {
                (0, Some(g)) => (g_start, g),
                (_, Some(g)) => (g, g_end),
                // Both ends beyond reach: no crossing in either half.
                (_, None) => (g_start, g_end),
            };
            let (dt, lost) = time_below(t0, t1, ga, gb, |t| gap(t, &s.at(t)));
            self.bounce_time_s += dt;
            self.contact_losses += u64::from(lost);
            // Extremes of the bit speed: the half's start, and where the
            // interpolant's w' changes sign inside it.
            self.include_w(y0[3]);
            let (d0, d1) = (f0[3], f1[3]);
            if (d0 > 0.0) != (d1 > 0.0) {
                let tr = find_root(t0, t1, d0, d1, |t| s.component_rate_at(3, t));
                self.include_w(s.component_at(3, tr));
            }
        }
        self.include_w(s.y1[3]);
        for g in [Some(g_start), g_mid, Some(g_end)].into_iter().flatten() {
            self.min_gap_m = self.min_gap_m.min(g + self.bounce_g);
        }
        let q = pts.map(|(_, y, f)| self.point(sys, &y, &f));
        let len = s.t1 - a;
        for (i, acc) in self.integrals.iter_mut().enumerate() {
            *acc += len / 6.0 * (q[0][i] + 4.0 * q[1][i] + q[2][i]);
        }
        self.turned_rad += len / 6.0 * (ya[3] + 4.0 * ym[3] + s.y1[3]);
        self.covered_s += len;
    }
}

/// One recorded sample of the time history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// Axial displacement x, m.
    pub x_m: f64,
    /// Axial velocity x', m/s.
    pub v_m_s: f64,
    /// Bit angle phi, rad.
    pub phi_rad: f64,
    /// Bit speed phi', rad/s.
    pub phi_dot_rad_s: f64,
    /// Rotary-table angle phi_mr, rad.
    pub phi_mr_rad: f64,
    /// Weight on bit, N.
    pub wob_n: f64,
    /// Torque on bit, N m.
    pub tob_n_m: f64,
}

/// Records the trajectory at a uniform interval (from the interpolant), on
/// request only: the single-case view.
#[derive(Debug, Clone)]
pub struct Recorder {
    dt: f64,
    t_from: f64,
    next_index: u64,
    /// The samples, in time order.
    pub samples: Vec<Sample>,
}

impl Recorder {
    /// Records every `dt_s` seconds from `t_from_s` on.
    pub fn new(t_from_s: f64, dt_s: f64) -> Self {
        Self {
            dt: dt_s,
            t_from: t_from_s,
            next_index: 0,
            samples: Vec::new(),
        }
    }

    /// A recorder for a run that continues this one from `t0_s` (its own
    /// times from 0): the same interval, from where this one would go on.
    pub fn continued(&self, t0_s: f64) -> Self {
        Self::new((self.t_from - t0_s).max(0.0), self.dt)
    }

    /// Appends the samples of `next`, a run continued at `t0_s`, with its
    /// times (and the table and bit angles) carried on from this run's.
    pub fn append_continued(&mut self, next: Recorder, t0_s: f64) {
        // The continued run starts its table angle from the angle modulo
        // 2 pi: add back the whole turns.
        let dphi = self.samples.last().map_or(0.0, |l| {
            let turns = (l.phi_mr_rad / std::f64::consts::TAU).floor();
            turns * std::f64::consts::TAU
        });
        self.samples.extend(next.samples.into_iter().map(|mut s| {
            s.t_s += t0_s;
            s.phi_rad += dphi;
            s.phi_mr_rad += dphi;
            s
        }));
    }

    fn push(&mut self, sys: &DrillString, t: f64, y: &State) {
        let f = sys.forces(t, y);
        self.samples.push(Sample {
            t_s: t,
            x_m: y[0],
            v_m_s: y[1],
            phi_rad: sys.phi(t, y),
            phi_dot_rad_s: y[3],
            phi_mr_rad: sys.phi_mr(t),
            wob_n: f.wob_n,
            tob_n_m: f.tob_n_m,
        });
    }
}

impl StepObserver for Recorder {
    fn needed_from_s(&self) -> f64 {
        self.t_from
    }

    fn step(&mut self, sys: &DrillString, s: &Step) {
        loop {
            // Sample times are built from an integer index, never by adding dt.
            let t = self.t_from + self.next_index as f64 * self.dt;
            if t > s.t1 {
                break;
            }
            if t >= s.t0 {
                let y = if t == s.t1 { s.y1 } else { s.at(t) };
                self.push(sys, t, &y);
            }
            self.next_index += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illinois_finds_roots() {
        let r = find_root(0.0, 2.0, -1.0, 3.0, |t| t * t - 1.0);
        assert!((r - 1.0).abs() < 1e-12);
        let r = find_root(0.0, 3.0, 1.0, (3.0f64).cos(), f64::cos);
        assert!((r - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn regime_names_round_trip() {
        for r in [
            Regime::Normal,
            Regime::StickSlip,
            Regime::BitBounce,
            Regime::StickSlipAndBitBounce,
        ] {
            assert_eq!(Regime::parse(r.as_str()), Some(r));
            assert_eq!(Regime::from_flags(r.has_stick(), r.has_bounce()), r);
        }
        assert_eq!(Regime::parse("unsettled"), Some(Regime::Unsettled));
        assert_eq!(Regime::parse_reported("unsettled"), None);
        assert_eq!(Regime::parse_reported("normal"), Some(Regime::Normal));
    }
}
