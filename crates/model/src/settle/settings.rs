//! The settings of the summary window: [`WindowMode`], and the settled
//! mode's [`Settle`] with [`ContinuedSummary`].

use serde::{Deserialize, Serialize};

/// How each case is summarised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WindowMode {
    /// Integrate until the motion has settled on its attractor (or up to
    /// the cap), then summarise a window of whole periods. **Default.**
    #[default]
    Settled,
    /// The paper's way: a fixed duration, the summary over its end (the
    /// paper's preset: 150 to 200 s from rest).
    Fixed,
}

/// Settings of the settled mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settle {
    /// Longest simulated time before the motion is judged by what it is
    /// (unsettled, quasi-periodic or chaotic), s. Default 2,000 s: the
    /// slowest transient of the paper points (1600 m from rest) settles
    /// near 400 s, the stick-slip of the 170-case grid within 600 s
    /// (docs/steady-states.md).
    pub max_duration_s: f64,
    /// Scaled distance to the fixed point of the k-th return map below
    /// which the motion is settled (dimensionless, relative to the static
    /// penetration and wind-up). Default 1e-3: the summaries it gives agree
    /// with those of 2,000 s runs (docs/steady-states.md).
    pub tolerance: f64,
    /// Largest k of the period-k search. Default 8.
    pub max_period_returns: u32,
    /// Shortest summary window, s: the window is the fewest whole periods
    /// that reach it. Default 20 s.
    pub min_summary_s: f64,
    /// Length of the run after the cap that measures the finite-size
    /// Lyapunov exponent and summarises an unsettled motion, s. Default 200 s.
    pub chaos_test_s: f64,
    /// Finite-size Lyapunov exponent above which a motion without a period
    /// is chaotic, 1/s. Default 0.02 1/s: about the torsional damping rate
    /// at 1 % of critical, and five times the resolution 1/200 s of the test.
    pub chaos_rate_per_s: f64,
    /// The summary of a depth continued onto the previous depth's torus or
    /// chaotic attractor (`crate::simulate::simulate_continued`). Default
    /// [`ContinuedSummary::Covered`].
    pub continued_summary: ContinuedSummary,
    /// A chaotic verdict is an attractor only if the run goes on in the
    /// same regime until this time from its start, s (0: no check).
    /// Otherwise it was transient chaos: the run is `unsettled`, its
    /// chaotic regime persistent for as long as it lasted
    /// ([`Settling::persistent`](super::Settling::persistent)). Default 40,000 s: with
    /// `sweeps/params/paper-attractors.toml` at the paper's points, chaotic
    /// bit-bounce judged at the 2,200 s of the cap and the Lyapunov test
    /// leaves for stick-slip or smooth drilling within 20,000 s from its
    /// start, and with a check to 20,000 s one attractor that passed it
    /// still left in an independent 20,000 s run from its own start; with
    /// 40,000 s every attractor left keeps its regime through that run
    /// (`tests/transient_chaos.rs`). A chaotic start costs up to 18 times
    /// the cap's run; a census there 5.5 to 19 s against 0.6 to 1.0 s
    /// (docs/census.md). Runs that settle on a period, a torus or smooth
    /// rotation pay nothing.
    pub chaos_confirm_to_s: f64,
}

/// How long a depth continued onto the previous depth's torus or chaotic
/// attractor is summarised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContinuedSummary {
    /// Whole returns until this depth's section points have come within
    /// [`EARLY_STOP_DISTANCE`](super::EARLY_STOP_DISTANCE) of every one of the previous depth's (the
    /// motion has traced the whole attractor that was known), at least
    /// [`Settle::min_summary_s`], at most [`Settle::chaos_test_s`]
    /// ([`CoverageObserver`](super::CoverageObserver)). **Default**: on Volve F-5 the median such
    /// summary is 24 s against 200 s, with the stick fraction within 0.02
    /// and the x maxima within 3.4 % of the 200 s summary's
    /// (docs/steady-states.md).
    #[default]
    Covered,
    /// [`Settle::chaos_test_s`], as the Lyapunov run of a torus recognised
    /// from rest.
    Full,
}

impl Default for Settle {
    fn default() -> Self {
        Self {
            max_duration_s: 2000.0,
            tolerance: 1e-3,
            max_period_returns: 8,
            min_summary_s: 20.0,
            chaos_test_s: 200.0,
            chaos_rate_per_s: 0.02,
            continued_summary: ContinuedSummary::Covered,
            chaos_confirm_to_s: 40_000.0,
        }
    }
}

impl Settle {
    /// Checks the settings; the message names the field.
    pub fn check(&self) -> Result<(), &'static str> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.max_duration_s) {
            return Err("settle.max_duration_s must be a finite number > 0");
        }
        if !(pos(self.tolerance) && self.tolerance < 1.0) {
            return Err("settle.tolerance must be in (0, 1)");
        }
        if !(1..=64).contains(&self.max_period_returns) {
            return Err("settle.max_period_returns must be 1 to 64");
        }
        if !pos(self.min_summary_s) {
            return Err("settle.min_summary_s must be a finite number > 0");
        }
        if !pos(self.chaos_test_s) {
            return Err("settle.chaos_test_s must be a finite number > 0");
        }
        if !(self.chaos_rate_per_s.is_finite() && self.chaos_rate_per_s >= 0.0) {
            return Err("settle.chaos_rate_per_s must be a finite number >= 0");
        }
        if !(self.chaos_confirm_to_s.is_finite() && self.chaos_confirm_to_s >= 0.0) {
            return Err("settle.chaos_confirm_to_s must be a finite number >= 0");
        }
        Ok(())
    }
}
