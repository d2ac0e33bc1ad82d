//! Settling detection: has the motion reached its attractor, and what is it?
//!
//! # The section
//! The Poincaré section is the bit speed crossing the table speed upward,
//! `w = omega_mr` with `w' > 0`; its points are the gap `g = x - s0 sin(n_b
//! phi)`, its rate `g'` and the twist `theta` there (the gap rather than x:
//! in contact x follows the surface profile, whose phase at the crossing
//! drifts for a cycle that is not locked to it). Why this section:
//! - every motion but an equilibrium crosses it: the twist `theta` is
//!   bounded, and `theta' = w - omega_mr`, so `w - omega_mr` changes sign
//!   on every cycle of every oscillation, smooth or stick-slip;
//! - it is not tied to the forcing: a stick-slip cycle is not locked to the
//!   surface period `2 pi / (n_b omega_mr)` (the stroboscopic map would
//!   draw a cloud of it), but it crosses the section once per cycle;
//! - a forced smooth response, locked to the surface, crosses it once per
//!   forcing period, so its return time is the forcing period.
//!
//! The located x maxima would also serve, but an axial oscillation has
//! several maxima per stick-slip cycle (one per axial period), which makes
//! the period-k search longer and a mis-counted maximum a false transient.
//!
//! # Period-k returns
//! Section points are compared in the norm scaled by the static penetration
//! `x_s` (g), `x_s` times the in-contact axial frequency (g') and the static
//! wind-up (theta). At each return, for k = 1 to
//! [`Settle::max_period_returns`] and for each of the k phases, the
//! subsequence of points k returns apart gives four successive distances
//! `d_0..d_3`; `rho = (d_0/d_3)^(1/3)` (at most 0.99) estimates the
//! contraction per k returns, and `e = d_0 (1 + rho/(1 - rho))` the
//! distance left to the fixed point of the k-th return map (a geometric
//! tail). The motion is settled on a period-k orbit, for the smallest such
//! k, when `e` is below [`Settle::tolerance`] on every phase and every
//! return of the last two torsional periods comes back within the tolerance
//! after k returns (returns that come every surface period can all fall in
//! one slow torsional cycle, where a decaying torsional mode would otherwise
//! go unseen). The period is
//! the time of those k returns; k counts section returns, not forcing
//! periods (a forced response with three bit-speed wiggles per surface
//! period is `period_3` with the surface period).
//!
//! # Without a return
//! Where `|w - omega_mr|` stays below the tolerance times the smaller of
//! `omega_mr` and the torsional frequency times the static wind-up (so that
//! the twist's oscillation is within the tolerance too) for two torsional
//! periods (no return, or returns at round-off level), the motion
//! is an equilibrium (with `s0 = 0`, steady rotation), or, with a surface
//! profile, a forced response too small to resolve, summarised over whole
//! forcing periods.
//!
//! # Settled without a period
//! Where the section points stop drifting without closing, the motion is
//! on a torus or a chaotic attractor: a finite-size Lyapunov exponent
//! (`crate::simulate`) tells **chaotic** (above [`Settle::chaos_rate_per_s`])
//! from **quasi-periodic**, and its run is the summary window. Two tests say
//! the points stopped drifting:
//! - blocks of returns: the last 32 returns and the 32 before them have the
//!   same mean, within the tolerance, and the same extent, within the
//!   tolerance plus 5 %, in every coordinate, and the steps between returns
//!   do not shrink by more than a tenth from one block to the next (as they
//!   do on a slow approach to a periodic orbit). This recognises a torus
//!   whose points spread over its curve within 32 returns;
//! - whole circuits (recurrence): a torus traced slowly (a stick-slip cycle
//!   nearly locked to the surface period, its points advancing a little
//!   along a closed curve at each return) covers different arcs in two
//!   blocks of 32. Each new point is checked against the polyline of the
//!   earlier returns: the most recent segment, ending more than
//!   [`Settle::max_period_returns`] returns back, that it comes within the
//!   tolerance of, once the points in between went twice the tolerance
//!   away, gives its lag. Where the last 8 lags agree within two returns,
//!   that lag is the circuit, and the last two circuits must trace the same
//!   curve: the same mean (within the tolerance) and extent (within the
//!   tolerance plus 10 %) in every coordinate, the same length (summed
//!   steps, within 5 %), an extent of at least five tolerances, a bit speed
//!   that leaves the table speed by more than [`SAME_SPEED`] (about steady
//!   rotation a slowly decaying torsional mode beating with the forced
//!   response draws such curves: left to the other tests), and no period
//!   of 2 to [`Settle::max_period_returns`] returns showing through (an
//!   orbit of period k recurs at every multiple of k).
//!
//! # At the cap
//! Where neither is found by [`Settle::max_duration_s`], the last third of
//! the section points says what the motion is: still drifting (successive
//! distances shrinking or growing by more than 2 % per return on a
//! log-linear fit), **unsettled**: its regime column says `unsettled`, and
//! its fractions describe the [`Settle::min_summary_s`] after the cap;
//! otherwise the Lyapunov test runs: **chaotic** above its threshold, and
//! otherwise, where the bit speed leaves the table speed by more than
//! [`SAME_SPEED`], **unsettled** too (its summary the Lyapunov run): no two
//! blocks or circuits agreed within the cap, so the motion may be a torus
//! whose circuit takes more than half the cap or a slow transient, and
//! neither is an attractor shown. Within [`SAME_SPEED`] it is smooth
//! drilling about steady rotation (a weakly damped torsional mode still
//! decaying), `quasi_periodic` with its regime normal.

use serde::{Deserialize, Serialize};

use crate::integrate::{Step, StepObserver};
use crate::observe::find_root;
use crate::system::DrillString;

mod arrival;
mod circuits;
mod coverage;
mod settings;

pub use arrival::{
    APPROACH_DISTANCE, ARRIVAL_BLOCKS, ARRIVAL_DISTANCE, ARRIVAL_MAX_BLOCK, ARRIVAL_MIN_BLOCK,
    ArrivalObserver,
};
pub use coverage::CoverageObserver;
pub use settings::{ContinuedSummary, Settle, WindowMode};

/// Largest difference of the bit-speed extremes of one attractor, as a
/// fraction of the table speed (the census groups attractors by it, and a
/// motion within it of the table speed all along is steady rotation).
pub const SAME_SPEED: f64 = 0.02;

/// Whether a bit speed ranging from `lo` to `hi` stays within
/// [`SAME_SPEED`] of the table speed `omega` all along (rad/s): the motion
/// is about steady rotation.
pub fn about_table_speed(lo_rad_s: f64, hi_rad_s: f64, omega_rad_s: f64) -> bool {
    let tol = SAME_SPEED * omega_rad_s;
    (lo_rad_s - omega_rad_s).abs() <= tol && (hi_rad_s - omega_rad_s).abs() <= tol
}

/// What kind of attractor a case's motion is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AttractorKind {
    /// Steady rotation without a surface profile (no oscillation left).
    Equilibrium,
    /// A periodic orbit returning after `returns` section crossings
    /// (`periodic` for one, `period_k` for k).
    Periodic {
        /// Section returns per period.
        returns: u32,
    },
    /// Bounded, neither contracting nor diverging: a torus.
    QuasiPeriodic,
    /// Nearby motions diverge (finite-size Lyapunov exponent above the
    /// threshold).
    Chaotic,
    /// Neither periodic nor stationary by the cap: still a transient.
    Unsettled,
    /// Not judged: the fixed window of the paper.
    NotJudged,
}

impl AttractorKind {
    /// The name in tables: `equilibrium`, `periodic`, `period_2`, ...,
    /// `quasi_periodic`, `chaotic`, `unsettled`, `not_judged`.
    pub fn name(self) -> String {
        match self {
            Self::Equilibrium => "equilibrium".into(),
            Self::Periodic { returns: 1 } => "periodic".into(),
            Self::Periodic { returns } => format!("period_{returns}"),
            Self::QuasiPeriodic => "quasi_periodic".into(),
            Self::Chaotic => "chaotic".into(),
            Self::Unsettled => "unsettled".into(),
            Self::NotJudged => "not_judged".into(),
        }
    }

    /// Whether the motion was found on its attractor (anything but
    /// unsettled, or not judged).
    pub fn is_settled(self) -> bool {
        !matches!(self, Self::Unsettled | Self::NotJudged)
    }
}

/// What the settling detection found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settling {
    /// The kind of attractor.
    pub kind: AttractorKind,
    /// Time at which the motion was judged settled, s (None: not settled).
    pub settle_time_s: Option<f64>,
    /// Period, s (None where there is none).
    pub period_s: Option<f64>,
    /// Section returns seen before the summary window.
    pub returns: u64,
    /// Finite-size Lyapunov exponent, 1/s (measured only at the cap).
    pub lyapunov_per_s: Option<f64>,
    /// Start of the summary window, s.
    pub window_from_s: f64,
    /// End of the summary window, s.
    pub window_to_s: f64,
    /// When the run was found sitting on linearly unstable steady
    /// rotation and kicked off it ([`crate::decide::UNSTABLE_ROTATION_KICK`]),
    /// s; the times above count from the start of the whole run.
    #[serde(default)]
    pub kicked_at_s: Option<f64>,
    /// Where the run cannot decide: the slowest decay time of an
    /// oscillation about linearly stable steady rotation (from its largest
    /// Floquet multiplier), s, longer than a third of the cap; the run's
    /// smooth oscillation may be that transient, so it is `unsettled`
    /// (deciding would take about three times this).
    #[serde(default)]
    pub undecided_decay_s: Option<f64>,
    /// The summary window's regime and how long it had lasted without a
    /// break when the run ended ([`crate::persist`]): for a run that ends
    /// `unsettled`, the regime the rig lived through (not an attractor).
    #[serde(default)]
    pub persistent: Option<crate::persist::Persistence>,
    /// Where a chaotic verdict was checked ([`Settle::chaos_confirm_to_s`]):
    /// the time the run went on to, s, and whether its regime lasted.
    #[serde(default)]
    pub chaos_checked: Option<(f64, bool)>,
}

impl Settling {
    /// A run of `kind` summarised over `[window_from_s, window_to_s]`, with
    /// nothing else found yet (no settle time, period, returns, exponent,
    /// kick, decay, persistence or chaos check): the base the passes fill.
    pub fn over(kind: AttractorKind, window_from_s: f64, window_to_s: f64) -> Self {
        Self {
            kind,
            settle_time_s: None,
            period_s: None,
            returns: 0,
            lyapunov_per_s: None,
            window_from_s,
            window_to_s,
            kicked_at_s: None,
            undecided_decay_s: None,
            persistent: None,
            chaos_checked: None,
        }
    }
}

/// The verdict of a [`SectionObserver`] when it stopped the integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// A period-k orbit (k returns of `period_s` in all), judged at `at_s`.
    Periodic {
        /// Section returns per period.
        returns: u32,
        /// Period, s.
        period_s: f64,
        /// When it was judged, s.
        at_s: f64,
    },
    /// No oscillation left to resolve, judged at `at_s`.
    Quiet {
        /// When it was judged, s.
        at_s: f64,
    },
    /// The section points stopped drifting without closing (a torus or a
    /// chaotic attractor), judged at `at_s`.
    Stationary {
        /// When it was judged, s.
        at_s: f64,
        /// The duration of one circuit of a slowly traced torus, where the
        /// circuits decided, s (zero where the blocks of returns did): the
        /// summary covers at least one.
        circuit_s: f64,
    },
    /// The motion came close to an attractor already found (census early
    /// stopping), judged at `at_s`.
    Known {
        /// Index of the attractor in the list given to the observer.
        attractor: usize,
        /// When it was judged, s.
        at_s: f64,
    },
}

/// The section points of an attractor already found, for early stopping.
#[derive(Debug, Clone, PartialEq)]
pub struct KnownAttractor {
    /// Scaled section points on the attractor.
    pub points: Vec<[f64; 3]>,
    /// Distance within which a section point counts as on it: the larger of
    /// [`EARLY_STOP_DISTANCE`] and twice the median spacing of its points.
    pub radius: f64,
}

/// Scaled distance to an attractor's section points within which a start
/// counts as arrived (with [`EARLY_STOP_RETURNS`] returns in a row): fifty
/// times the default settling tolerance, a twentieth of the scale, far
/// below the distance between distinct attractors (the stick-slip and
/// smooth orbits of one case lie O(1) apart). At 1e-2 a 16-start census at
/// 1500 m cost 19 single starts; at 5e-2, 10 (docs/census.md).
pub const EARLY_STOP_DISTANCE: f64 = 5e-2;

/// Consecutive returns within the radius of one attractor that stop a start.
pub const EARLY_STOP_RETURNS: u32 = 3;

impl KnownAttractor {
    /// From the section points on an attractor.
    pub fn new(points: Vec<[f64; 3]>) -> Self {
        let mut gaps: Vec<f64> = points
            .iter()
            .map(|p| {
                points
                    .iter()
                    .filter(|q| *q != p)
                    .map(|q| SectionObserver::distance(p, q))
                    .fold(f64::INFINITY, f64::min)
            })
            .filter(|d| d.is_finite())
            .collect();
        gaps.sort_by(f64::total_cmp);
        let median = gaps.get(gaps.len() / 2).copied().unwrap_or(0.0);
        Self {
            points,
            radius: EARLY_STOP_DISTANCE.max(2.0 * median),
        }
    }

    fn distance_to(&self, p: &[f64; 3]) -> f64 {
        self.points
            .iter()
            .map(|q| SectionObserver::distance(p, q))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Watches the section and stops the integration when the motion has
/// settled.
#[derive(Debug, Clone)]
pub struct SectionObserver {
    omega: f64,
    /// Bit-speed amplitude below which the motion is quiet, rad/s.
    quiet_amplitude: f64,
    inv_scale: [f64; 3],
    tolerance: f64,
    max_k: usize,
    quiet_span_s: f64,
    /// Section points: time and scaled `(g, g', theta)`.
    pub points: Vec<(f64, [f64; 3])>,
    /// Each point's recurrence lag (0: none), see [`Self::circuit`].
    recurrence: Vec<u32>,
    /// Each point's range of `w - omega_mr` since the previous return,
    /// rad/s (at the steps' ends and midpoints).
    speed_ranges: Vec<(f64, f64)>,
    /// The range of `w - omega_mr` since the last return, rad/s (it holds
    /// zero: every return crosses it).
    speed_range: (f64, f64),
    /// Largest `|w - omega_mr|` since `quiet_since_s`.
    amplitude: f64,
    quiet_since_s: f64,
    /// The verdict, once reached.
    pub verdict: Option<Verdict>,
    known: Vec<KnownAttractor>,
    /// The attractor the last returns came close to, and how many in a row.
    near: Option<(usize, u32)>,
}

/// Largest contraction ratio per k returns the geometric tail assumes: a
/// slower contraction (less than 1 % per k returns) is taken as 1 %, so its
/// distance left is underestimated (by 1.7 times at 0.994, the slowest seen
/// on the paper points).
const RHO_MAX: f64 = 0.99;

/// Successive distances of a k-subsequence that estimate its contraction.
const TAIL: usize = 4;

/// Section returns per block of the stationarity test.
pub const STATIONARY_RETURNS: usize = 32;

/// Consecutive recurrent returns, with agreeing lags, that give the circuit
/// of a slowly traced torus (see the module documentation, "Settled without
/// a period").
pub const RECURRENCE_RETURNS: usize = 8;

impl SectionObserver {
    /// An observer for `sys` started at `t0_s`.
    pub fn new(sys: &DrillString, settle: &Settle, t0_s: f64) -> Self {
        let sc = sys.scales();
        let (x_s, w_axial, w_tors, wind) =
            (sc.x_s_m, sc.w_axial_rad_s, sc.w_tors_rad_s, sc.wind_up_rad);
        Self {
            omega: sys.omega_rad_s,
            // The tolerance on the speed, and on the twist through the
            // torsional mode (an amplitude a of w is a / w_t of twist).
            quiet_amplitude: settle.tolerance * sys.omega_rad_s.min(w_tors * wind),
            inv_scale: [1.0 / x_s, 1.0 / (x_s * w_axial), 1.0 / wind],
            tolerance: settle.tolerance,
            max_k: settle.max_period_returns.max(1) as usize,
            quiet_span_s: 2.0 * 2.0 * std::f64::consts::PI / w_tors,
            points: Vec::new(),
            recurrence: Vec::new(),
            speed_ranges: Vec::new(),
            speed_range: (0.0, 0.0),
            amplitude: 0.0,
            quiet_since_s: t0_s,
            verdict: None,
            known: Vec::new(),
            near: None,
        }
    }

    /// Stops early when the motion comes close to one of `known`.
    pub fn with_known(mut self, known: Vec<KnownAttractor>) -> Self {
        self.known = known;
        self
    }

    /// The section points on the attractor: the last `k` of a period-k
    /// orbit, else the last 64 (or all).
    pub fn attractor_points(&self, period_returns: Option<u32>) -> Vec<[f64; 3]> {
        let n = self.points.len();
        let keep = period_returns.map_or(2 * STATIONARY_RETURNS, |k| k as usize);
        self.points[n.saturating_sub(keep)..]
            .iter()
            .map(|p| p.1)
            .collect()
    }

    /// Counts the returns in a row near one known attractor.
    fn near_known(&mut self, p: &[f64; 3]) -> Option<usize> {
        let hit = self
            .known
            .iter()
            .enumerate()
            .map(|(i, k)| (i, k.distance_to(p) / k.radius))
            .filter(|(_, r)| *r < 1.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i);
        self.near = match (hit, self.near) {
            (Some(i), Some((j, n))) if i == j => Some((i, n + 1)),
            (Some(i), _) => Some((i, 1)),
            (None, _) => None,
        };
        match self.near {
            Some((i, n)) if n >= EARLY_STOP_RETURNS => Some(i),
            _ => None,
        }
    }

    /// The distance of two scaled section points.
    pub fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    }

    /// The smallest k whose k-th return map has converged, on every one of
    /// its k phases, with the period.
    fn periodic(&self) -> Option<(u32, f64)> {
        let n = self.points.len();
        for k in 1..=self.max_k {
            // Each phase j < k needs TAIL + 1 points k returns apart.
            if n < (TAIL + 1) * k + k - 1 {
                break;
            }
            let converged = (0..k).all(|j| self.distance_left(n - 1 - j, k) < self.tolerance);
            if converged && self.repeats_over_span(k) {
                return Some((k as u32, self.points[n - 1].0 - self.points[n - 1 - k].0));
            }
        }
        None
    }

    /// Whether every return of the last two torsional periods comes back
    /// within the tolerance after k returns (and the points reach back that
    /// far): returns that come every surface period can all fall inside one
    /// slow torsional cycle, where a still-decaying torsional mode would
    /// pass the tail test unseen.
    fn repeats_over_span(&self, k: usize) -> bool {
        let n = self.points.len();
        let t_last = self.points[n - 1].0;
        let from = t_last - self.quiet_span_s;
        if self.points[0].0 > from {
            return false;
        }
        (k..n)
            .rev()
            .take_while(|&j| self.points[j].0 >= from)
            .all(|j| Self::distance(&self.points[j].1, &self.points[j - k].1) < self.tolerance)
    }

    /// The distance left to the fixed point of the k-th return map, from
    /// the point `last` back: the newest step `d_0` plus its geometric tail
    /// with the contraction `rho = (d_0 / d_TAIL)^(1/TAIL)` (capped at
    /// [`RHO_MAX`]).
    fn distance_left(&self, last: usize, k: usize) -> f64 {
        let q = |i: usize| &self.points[last - i * k].1;
        let d: Vec<f64> = (0..TAIL).map(|i| Self::distance(q(i), q(i + 1))).collect();
        let (d0, dt) = (d[0], d[TAIL - 1]);
        let rho = if dt > 0.0 {
            (d0 / dt).powf(1.0 / (TAIL - 1) as f64)
        } else {
            0.0
        };
        if rho > 1.0 {
            // Growing: leaving an unstable orbit, or noise; not settled.
            return f64::INFINITY;
        }
        let rho = rho.min(RHO_MAX);
        d0 * (1.0 + rho / (1.0 - rho))
    }
}

impl SectionObserver {
    /// Whether the section points of the last third still drift: their
    /// successive distances shrink (a transient approaching an orbit) or
    /// grow (one leaving an unstable orbit) by more than 2 % per return on a
    /// log-linear fit; with fewer than 8 points there, yes.
    pub fn still_drifting(&self) -> bool {
        let n = self.points.len();
        let tail = &self.points[n - n / 3..];
        if tail.len() < 8 {
            return true;
        }
        let ln_d: Vec<f64> = tail
            .windows(2)
            .map(|w| Self::distance(&w[0].1, &w[1].1).max(1e-300).ln())
            .collect();
        let m = ln_d.len() as f64;
        let mean_i = (m - 1.0) / 2.0;
        let mean_y = ln_d.iter().sum::<f64>() / m;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (i, y) in ln_d.iter().enumerate() {
            sxy += (i as f64 - mean_i) * (y - mean_y);
            sxx += (i as f64 - mean_i).powi(2);
        }
        (sxy / sxx).abs() > -(0.98f64).ln()
    }
}

impl StepObserver for SectionObserver {
    fn step(&mut self, sys: &DrillString, s: &Step) {
        if self.verdict.is_some() {
            return;
        }
        let (w0, w1) = (s.y0[3] - self.omega, s.y1[3] - self.omega);
        self.amplitude = self.amplitude.max(w0.abs()).max(w1.abs());
        let m = 0.5 * (s.t0 + s.t1);
        let wm = s.component_at(3, m) - self.omega;
        self.amplitude = self.amplitude.max(wm.abs());
        let (lo, hi) = self.speed_range;
        self.speed_range = (lo.min(w0).min(wm).min(w1), hi.max(w0).max(wm).max(w1));
        for (a, b, fa, fb) in [(s.t0, m, w0, wm), (m, s.t1, wm, w1)] {
            if fa < 0.0 && fb >= 0.0 {
                let t = find_root(a, b, fa, fb, |t| s.component_at(3, t) - self.omega);
                let y = s.at(t);
                let sc = self.inv_scale;
                let (g, dg) = sys.gap_and_rate(t, &y);
                let p = [g * sc[0], dg * sc[1], y[2] * sc[2]];
                self.points.push((t, p));
                if self.tolerance == 0.0 {
                    // Collecting only: no verdict can be reached.
                    continue;
                }
                let lag = self.recurrence_lag();
                self.recurrence.push(lag);
                self.speed_ranges.push(self.speed_range);
                self.speed_range = (0.0, 0.0);
                if let Some(attractor) = self.near_known(&p) {
                    self.verdict = Some(Verdict::Known { attractor, at_s: t });
                    return;
                }
                if let Some((returns, period_s)) = self.periodic() {
                    self.verdict = Some(Verdict::Periodic {
                        returns,
                        period_s,
                        at_s: t,
                    });
                    return;
                }
                if let Some(circuit_s) = self.stationary() {
                    self.verdict = Some(Verdict::Stationary { at_s: t, circuit_s });
                    return;
                }
            }
        }
        if self.amplitude >= self.quiet_amplitude {
            self.amplitude = 0.0;
            self.quiet_since_s = s.t1;
        } else if s.t1 - self.quiet_since_s >= self.quiet_span_s {
            self.verdict = Some(Verdict::Quiet { at_s: s.t1 });
        }
    }

    /// Only near the section: where the bit speed at the step's ends or
    /// the Hermite cubic's midpoint comes within the step's own variation
    /// of the table speed (a crossing is located on the seventh-order
    /// interpolant, as before; elsewhere only the quiet amplitude reads the
    /// Hermite midpoint).
    fn needs_dense(&self, s: &Step) -> bool {
        if self.verdict.is_some() {
            return false;
        }
        let (w0, w1) = (s.y0[3] - self.omega, s.y1[3] - self.omega);
        let wm = s.component_at(3, 0.5 * (s.t0 + s.t1)) - self.omega;
        let lo = w0.min(w1).min(wm);
        let hi = w0.max(w1).max(wm);
        let margin = hi - lo;
        lo - margin < 0.0 && hi + margin > 0.0
    }

    fn done(&self) -> bool {
        self.verdict.is_some()
    }
}
