//! Arrival at linearly stable steady rotation, from its Floquet
//! multipliers.
//!
//! Smooth drilling from rest ends in a torsional oscillation about steady
//! rotation that decays at the rate of the largest Floquet multiplier
//! (`rho` per surface period `T`: e-fold times of a minute at the paper's
//! damping), so the section's period test, which waits until successive
//! returns agree within the settling tolerance, takes 500 to 750 s on the
//! 170-case grid. Where the orbit is known (Newton's, with its multipliers,
//! [`crate::stability::rotation_stability`]) and linearly stable, arrival
//! can be seen long before: the trajectory, sampled once per surface period
//! at the orbit's own phase, is within [`ARRIVAL_DISTANCE`] of the orbit
//! (each component over the deviation that reaches a nonlinearity,
//! [`crate::system::Scales::nonlinearity`]) and its distance has fallen
//! over [`ARRIVAL_BLOCKS`] blocks at least at half the linear rate.
//!
//! Why half the linear rate: near a subcritical Hopf point stable steady
//! rotation is surrounded by an unstable cycle, and a start inside it
//! decays more slowly the closer it is (at amplitude `A` the normal form
//! `A' = -r A + c A^3` decays at `r - c A^2`, zero on the cycle). A decay
//! at `r/2` or faster puts the motion within `1/sqrt(2)` of the way out to
//! that cycle, and it keeps decaying: it is in the orbit's basin, and the
//! rest of its approach is linear. A blocks' maximum rather than single
//! samples: the slowest mode is an oscillation (complex multipliers) whose
//! samples rise and fall with the angle of the multiplier; a block spans
//! one turn of it (`2 pi / angle` periods, at least [`ARRIVAL_MIN_BLOCK`]).
//!
//! The summary is then the orbit's own (the run restarts on it at the next
//! sample time), not the remaining transient's. A section that finds the
//! motion stationary while it closes in on the orbit within
//! [`APPROACH_DISTANCE`] ([`ArrivalObserver::approaching`]) has seen a slow
//! approach, not a torus (`crate::simulate` runs on until arrival).

use std::collections::VecDeque;
use std::f64::consts::PI;

use crate::integrate::{Step, StepObserver};
use crate::stability::RotationStability;
use crate::system::{DrillString, State};

/// Scaled distance to the orbit within which the approach is linear: 2 %
/// (the same size as [`super::SAME_SPEED`]) of the way to each of the
/// model's nonlinearities, the largest component counting. Each component
/// is over the deviation that reaches one: the static penetration `x_s`
/// (the bit leaves the rock), its rate at the in-contact axial frequency,
/// the table speed (the bit stops) and the twist whose torsional
/// oscillation stops the bit, `omega / w_tors` (the section's own scale,
/// the static wind-up, measures resolution, not nonlinearity: a twist
/// deviation of a tenth of it is a bit-speed swing of a few per cent).
pub const ARRIVAL_DISTANCE: f64 = 2e-2;

/// Scaled distance within which a motion whose distance to the orbit falls
/// at least at half the linear rate is taken as approaching it (not as a
/// torus, whatever the section's blocks say): a quarter of the way to a
/// nonlinearity, where the linear rate still describes the decay (the
/// normal form's correction `c A^2` is what the rate test bounds).
pub const APPROACH_DISTANCE: f64 = 0.25;

/// Consecutive blocks whose maxima must fall at least at half the linear
/// rate (by the slope of a least-squares line through their logarithms).
pub const ARRIVAL_BLOCKS: usize = 6;

/// Fewest surface periods in a block.
pub const ARRIVAL_MIN_BLOCK: usize = 10;

/// Most surface periods in a block: a slower turn of the slowest mode
/// leaves arrival to the section's own tests.
pub const ARRIVAL_MAX_BLOCK: usize = 1000;

/// Watches a run for arrival at linearly stable steady rotation.
#[derive(Debug, Clone)]
pub struct ArrivalObserver {
    orbit: State,
    inv_scale: State,
    period_s: f64,
    /// The next sample time, s.
    next_s: f64,
    block: usize,
    in_block: usize,
    block_max: f64,
    /// `rho^(block/2)`: the decay per block, at half the linear rate, that
    /// the block maxima must at least show.
    allowed_ratio: f64,
    maxima: VecDeque<f64>,
    /// When arrival was seen, s.
    pub arrived_at_s: Option<f64>,
}

impl ArrivalObserver {
    /// For a run of `sys` (its table angle at t = 0 is `sys.phi_mr(0)`)
    /// from `t0_s`; `None` where steady rotation is not linearly stable or
    /// its slowest mode turns too slowly ([`ARRIVAL_MAX_BLOCK`]).
    pub fn new(sys: &DrillString, rotation: &RotationStability, t0_s: f64) -> Option<Self> {
        let rho = rotation.max_multiplier;
        if !(rotation.stable && rho > 0.0 && rho < 1.0 && rotation.period_s > 0.0) {
            return None;
        }
        let angle = rotation.max_multiplier_angle_rad;
        let block = if angle > 2.0 * PI / ARRIVAL_MAX_BLOCK as f64 {
            ((2.0 * PI / angle).ceil() as usize).max(ARRIVAL_MIN_BLOCK)
        } else if angle == 0.0 {
            ARRIVAL_MIN_BLOCK
        } else {
            return None;
        };
        let period_s = rotation.period_s;
        // The orbit's state is at table angles n_b phi_mr = 2 pi k; this
        // run's table angle is phi_mr(0) + omega t.
        let omega = sys.omega_rad_s;
        let phase_s = (-sys.phi_mr(0.0) / omega).rem_euclid(period_s);
        let k = ((t0_s - phase_s) / period_s).floor() + 1.0;
        let scale = sys.scales().nonlinearity(omega);
        Some(Self {
            orbit: State::from_column_slice(&rotation.state),
            inv_scale: scale.map(|s| 1.0 / s),
            period_s,
            next_s: phase_s + k * period_s,
            block,
            in_block: 0,
            block_max: 0.0,
            allowed_ratio: rho.powf(block as f64 / 2.0),
            maxima: VecDeque::with_capacity(ARRIVAL_BLOCKS),
            arrived_at_s: None,
        })
    }

    /// The first sample time at or after `t_s`, s: where the orbit's state
    /// is [`RotationStability::state`].
    pub fn sample_time_from(&self, t_s: f64) -> f64 {
        let k = ((t_s - self.next_s) / self.period_s).ceil();
        self.next_s + k * self.period_s
    }

    /// The scaled distance of `y` to the orbit's state.
    fn distance(&self, y: &State) -> f64 {
        (y - self.orbit).component_mul(&self.inv_scale).amax()
    }

    fn sample(&mut self, t_s: f64, y: &State) {
        let d = self.distance(y);
        self.block_max = self.block_max.max(d);
        self.in_block += 1;
        if self.in_block < self.block {
            return;
        }
        if self.maxima.len() == ARRIVAL_BLOCKS {
            self.maxima.pop_front();
        }
        self.maxima.push_back(self.block_max);
        self.in_block = 0;
        self.block_max = 0.0;
        if self.closing_in_within(ARRIVAL_DISTANCE) {
            self.arrived_at_s = Some(t_s);
        }
    }

    /// Whether the last [`ARRIVAL_BLOCKS`] block maxima fell at least at
    /// half the linear rate (the least-squares slope of their logarithms,
    /// per block, at most `ln rho^(block/2)`: a second, faster mode beats
    /// the maxima up and down by several per cent from one block to the
    /// next), the last one within `distance`.
    fn closing_in_within(&self, distance: f64) -> bool {
        if self.maxima.len() < ARRIVAL_BLOCKS
            || self.maxima.back().is_none_or(|m| *m > distance)
            || self.maxima.iter().any(|m| *m <= 0.0)
        {
            return false;
        }
        // The slope of ln m_j against j (the mean of ln m drops out: the
        // centred j sum to zero).
        let mean_j = (self.maxima.len() as f64 - 1.0) / 2.0;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (j, m) in self.maxima.iter().enumerate() {
            let dj = j as f64 - mean_j;
            sxy += dj * m.ln();
            sxx += dj * dj;
        }
        sxy / sxx <= self.allowed_ratio.ln()
    }

    /// Whether the run is closing in on the orbit though not yet within
    /// [`ARRIVAL_DISTANCE`]: the arrival test with [`APPROACH_DISTANCE`].
    /// A section that finds such a motion stationary has seen a slow
    /// approach to stable steady rotation, not a torus.
    pub fn approaching(&self) -> bool {
        self.arrived_at_s.is_none() && self.closing_in_within(APPROACH_DISTANCE)
    }
}

impl StepObserver for ArrivalObserver {
    fn step(&mut self, _sys: &DrillString, step: &Step) {
        while self.next_s <= step.t1 && self.arrived_at_s.is_none() {
            let t = self.next_s;
            if t >= step.t0 {
                self.sample(t, &step.at(t));
            }
            self.next_s += self.period_s;
        }
    }

    fn needs_dense(&self, step: &Step) -> bool {
        // The method's own interpolant on the steps that hold a sample near
        // the orbit: the cubic Hermite of a step's ends (the step as asked
        // about) is off by a few per cent of a fast axial oscillation's
        // amplitude at the largest steps, which matters only within a few
        // times the arrival distance.
        self.arrived_at_s.is_none()
            && self.next_s <= step.t1
            && self.distance(&step.at(self.next_s.max(step.t0))) <= 5.0 * ARRIVAL_DISTANCE
    }

    fn done(&self) -> bool {
        self.arrived_at_s.is_some()
    }
}
