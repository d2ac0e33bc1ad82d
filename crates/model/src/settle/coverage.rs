//! The summary of a motion continued on a known attractor: whole returns
//! until its section points have covered the known attractor's.
//!
//! A depth continued from the previous one that comes back to the previous
//! depth's torus (or chaotic attractor) for [`super::EARLY_STOP_RETURNS`]
//! returns is on that attractor, moved a little with the depth; what is
//! left to measure is its summary, which must describe the whole attractor,
//! not the arc the motion happens to be on. The previous depth's section
//! points say where the attractor's curve is: once every one of them has a
//! new point within [`EARLY_STOP_DISTANCE`] (a fixed distance, not the
//! known radius, which grows where the known points are sparse: the
//! points of the next depth would then thin out from depth to depth), the
//! motion has traced the whole curve that was known, and a summary over
//! those returns is one over the attractor (an ergodic average over one
//! traversal, as the census's and the blocks' summaries are). A torus
//! whose points spread over its curve within a few returns (a stick-slip
//! cycle that is not nearly locked to the surface period) is covered in a
//! few cycles; one traced slowly, or a chaotic cloud, takes longer, up to
//! [`super::Settle::chaos_test_s`] as before.

use super::{EARLY_STOP_DISTANCE, SectionObserver, Settle};
use crate::integrate::{Step, StepObserver};
use crate::system::DrillString;

/// Collects the section points of a motion on a known attractor and stops
/// at the first return after `min_until_s` by which they cover it (never,
/// where `min_until_s` is infinite).
#[derive(Debug, Clone)]
pub struct CoverageObserver {
    /// A collecting section observer (tolerance zero: it reaches no
    /// verdict and never stops).
    section: SectionObserver,
    /// The known attractor's points no return has come within
    /// [`EARLY_STOP_DISTANCE`] of yet.
    uncovered: Vec<[f64; 3]>,
    /// Section points already checked.
    seen: usize,
    min_until_s: f64,
    /// Whether the last return covered the attractor after `min_until_s`.
    done: bool,
}

impl CoverageObserver {
    /// Covers the known attractor's scaled section points `known` with the
    /// returns of `sys` from `t0_s` (on `settle`'s section), stopping no
    /// earlier than `min_until_s`.
    pub fn new(
        sys: &DrillString,
        settle: &Settle,
        t0_s: f64,
        known: Vec<[f64; 3]>,
        min_until_s: f64,
    ) -> Self {
        let collecting = Settle {
            tolerance: 0.0,
            ..*settle
        };
        Self {
            section: SectionObserver::new(sys, &collecting, t0_s),
            uncovered: known,
            seen: 0,
            min_until_s,
            done: false,
        }
    }

    /// The section points collected, all on the attractor (for the next
    /// depth's known attractor).
    pub fn into_points(self) -> Vec<[f64; 3]> {
        self.section.attractor_points(None)
    }

    fn check_new_points(&mut self) {
        while let Some(&(t, p)) = self.section.points.get(self.seen) {
            self.seen += 1;
            self.uncovered
                .retain(|q| SectionObserver::distance(&p, q) >= EARLY_STOP_DISTANCE);
            if self.uncovered.is_empty() && t >= self.min_until_s {
                self.done = true;
            }
        }
    }
}

impl StepObserver for CoverageObserver {
    fn step(&mut self, sys: &DrillString, step: &Step) {
        if self.done {
            return;
        }
        self.section.step(sys, step);
        self.check_new_points();
    }

    fn needs_dense(&self, step: &Step) -> bool {
        !self.done && self.section.needs_dense(step)
    }

    fn done(&self) -> bool {
        self.done
    }
}
