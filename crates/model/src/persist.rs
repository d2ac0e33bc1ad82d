//! How long a regime has lasted: a run that ends without an attractor
//! shown by the cap (`unsettled`) may still have been in one regime the
//! whole time (stick-slip from rest for the whole 2,200 s cap at 1800 m,
//! 120 rpm, 10 klbf: 37 minutes of stick-slip a driller would see). That is
//! no attractor (the motion may still leave it) but it is what the rig
//! lives through, so it is reported as a persistent regime with its
//! duration ([`Persistence`]), beside the attractors.
//!
//! The marks of a regime are sampled at the end of every accepted step: the
//! bit stuck (`phi' <=` the stick speed) and the bit off the rock (the gap
//! at or below the bounce gap), the criteria of the summary. A regime with
//! stick-slip has lasted since the first stick of the last unbroken chain
//! of sticks, a chain broken by a slip longer than [`Marks::gap_s`]; one
//! without stick-slip since the last stick. The same for bit-bounce. The
//! regime's duration is the shorter of the two. The gap is the settled
//! window's shortest summary (`min_summary_s`, 20 s by default): a summary
//! of that length must see a stick to call a motion stick-slip, so a slip
//! longer than it is a break in the regime. A contact loss shorter than a
//! step can be missed between two step ends; in contact the step is a
//! fraction of the axial period, so a bounce episode spans many steps.

use serde::{Deserialize, Serialize};

use crate::integrate::{Step, StepObserver};
use crate::observe::{Criteria, Regime};
use crate::system::DrillString;

/// A regime and how long it had lasted at the end of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Persistence {
    /// The regime of the run's summary window.
    pub regime: Regime,
    /// How long it had lasted without a break up to the end of the run, s.
    pub seen_s: f64,
}

/// The last unbroken chain of one mark.
#[derive(Debug, Clone, Copy, Default)]
struct Chain {
    /// When the chain began, s.
    start: Option<f64>,
    /// The last step end that carried the mark, s.
    last: Option<f64>,
    /// The first mark, s.
    first: Option<f64>,
    /// The end of the first chain: its last mark before a break, s.
    first_break: Option<f64>,
}

impl Chain {
    fn mark(&mut self, t: f64, gap_s: f64) {
        match self.last {
            Some(l) if t - l <= gap_s => {}
            Some(l) => {
                self.first_break.get_or_insert(l);
                self.start = Some(t);
            }
            None => self.start = Some(t),
        }
        self.first.get_or_insert(t);
        self.last = Some(t);
    }

    /// When a regime that needs this mark (`wanted`) or its absence first
    /// broke within `[t0, t_end]` (None: it held throughout).
    fn broke_at(&self, wanted: bool, t0: f64, t_end: f64, gap_s: f64) -> Option<f64> {
        if !wanted {
            return self.first;
        }
        let Some(first) = self.first else {
            return (t_end - t0 > gap_s).then_some(t0 + gap_s);
        };
        if first - t0 > gap_s {
            return Some(t0 + gap_s);
        }
        let end = self.first_break.or(self.last)?;
        (self.first_break.is_some() || t_end - end > gap_s).then_some(end + gap_s)
    }

    /// How long the mark has recurred without a break up to `t_end` (None:
    /// it broke off, or never came).
    fn unbroken_s(&self, t_end: f64, gap_s: f64) -> Option<f64> {
        let (start, last) = (self.start?, self.last?);
        (t_end - last <= gap_s).then_some(t_end - start)
    }

    /// How long the mark has been absent up to `t_end` (since `t0` where it
    /// never came).
    fn absent_s(&self, t0: f64, t_end: f64) -> f64 {
        t_end - self.last.unwrap_or(t0)
    }
}

/// Tracks the marks of stick-slip and bit-bounce over a run from `t0_s`.
#[derive(Debug, Clone)]
pub struct Marks {
    t0_s: f64,
    /// A slip (or contact) longer than this breaks a chain of marks, s.
    pub gap_s: f64,
    stick_w: f64,
    bounce_g: f64,
    stick: Chain,
    bounce: Chain,
}

impl Marks {
    /// From `t0_s`, with the summary's criteria and `gap_s`.
    pub fn new(t0_s: f64, criteria: &Criteria, gap_s: f64) -> Self {
        Self {
            t0_s,
            gap_s,
            stick_w: criteria.stick_speed_rad_s,
            bounce_g: criteria.bounce_gap_m,
            stick: Chain::default(),
            bounce: Chain::default(),
        }
    }

    /// How long the run had been in `regime` when it ended at `t_end` (None
    /// for `unsettled`, or where the regime's own marks broke off before
    /// the end: then the run did not end in it).
    pub fn persistence(&self, regime: Regime, t_end: f64) -> Option<Persistence> {
        if regime == Regime::Unsettled {
            return None;
        }
        let lasted = |chain: &Chain, wanted: bool| {
            if wanted {
                chain.unbroken_s(t_end, self.gap_s)
            } else {
                Some(chain.absent_s(self.t0_s, t_end))
            }
        };
        let s = lasted(&self.stick, regime.has_stick())?;
        let b = lasted(&self.bounce, regime.has_bounce())?;
        Some(Persistence {
            regime,
            seen_s: s.min(b),
        })
    }
}

impl Marks {
    /// When the run first left `regime` after its start `t0_s`, up to
    /// `t_end` (None: it stayed in it throughout, as [`Marks::persistence`]
    /// would then say for the whole run).
    pub fn left_at(&self, regime: Regime, t_end: f64) -> Option<f64> {
        let a = self
            .stick
            .broke_at(regime.has_stick(), self.t0_s, t_end, self.gap_s);
        let b = self
            .bounce
            .broke_at(regime.has_bounce(), self.t0_s, t_end, self.gap_s);
        match (a, b) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

impl StepObserver for Marks {
    fn step(&mut self, sys: &DrillString, s: &Step) {
        if s.y1[3] <= self.stick_w {
            self.stick.mark(s.t1, self.gap_s);
        }
        // |s0 sin(n_b phi)| <= s0: the surface's sine (a step's one
        // transcendental here) only where the bit can be off the rock.
        if s.y1[0] - sys.s0_m <= self.bounce_g && sys.gap(s.t1, &s.y1) <= self.bounce_g {
            self.bounce.mark(s.t1, self.gap_s);
        }
    }

    fn needs_dense(&self, _step: &Step) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn marks(times: &[f64], gap: f64) -> Chain {
        let mut c = Chain::default();
        for &t in times {
            c.mark(t, gap);
        }
        c
    }

    #[test]
    fn a_chain_lasts_from_its_first_mark_after_the_last_break() {
        // Sticks every 5 s from 10 s, a 30 s slip after 100 s, then every
        // 5 s again from 130 s to the end at 300 s.
        let times: Vec<f64> = (0..19)
            .map(|k| 10.0 + 5.0 * k as f64)
            .chain((0..35).map(|k| 130.0 + 5.0 * k as f64))
            .collect();
        let c = marks(&times, 20.0);
        assert_eq!(c.unbroken_s(300.0, 20.0), Some(170.0));
        // Ended 30 s after the last stick: broken off.
        assert_eq!(c.unbroken_s(330.0, 20.0), None);
        assert_eq!(c.absent_s(0.0, 330.0), 30.0);
        assert_eq!(Chain::default().absent_s(0.0, 330.0), 330.0);
    }

    #[test]
    fn a_run_leaves_a_regime_where_its_marks_first_break_or_a_foreign_one_comes() {
        let mut m = Marks::new(100.0, &Criteria::default(), 20.0);
        // Bounces every 5 s from 102 s to 300 s, then none to 500 s.
        m.bounce = marks(
            &(0..40).map(|k| 102.0 + 5.0 * k as f64).collect::<Vec<_>>(),
            20.0,
        );
        assert_eq!(m.left_at(Regime::BitBounce, 300.0), None);
        // The last bounce at 297 s: left 20 s later.
        assert_eq!(m.left_at(Regime::BitBounce, 500.0), Some(317.0));
        // A stick at 400 s ends a bit-bounce without stick-slip too.
        m.stick = marks(&[400.0], 20.0);
        assert_eq!(m.left_at(Regime::BitBounce, 500.0), Some(317.0));
        let mut m = Marks::new(100.0, &Criteria::default(), 20.0);
        m.stick = marks(&[250.0], 20.0);
        assert_eq!(m.left_at(Regime::Normal, 500.0), Some(250.0));
        assert_eq!(
            Marks::new(0.0, &Criteria::default(), 20.0).left_at(Regime::Normal, 500.0),
            None
        );
    }

    #[test]
    fn a_regime_lasts_as_long_as_its_marks_and_the_absence_of_the_others() {
        let mut m = Marks::new(0.0, &Criteria::default(), 20.0);
        m.stick = marks(&[10.0, 15.0, 20.0, 190.0, 195.0, 200.0], 20.0);
        m.bounce = marks(&[50.0], 20.0);
        let p = m.persistence(Regime::StickSlip, 200.0).unwrap();
        // The chain since 190 s (the slip from 20 to 190 s broke it).
        assert_eq!(p.seen_s, 10.0);
        m.stick = marks(&(1..=40).map(|k| 5.0 * k as f64).collect::<Vec<_>>(), 20.0);
        // Sticks from 5 s, but a bounce at 50 s: stick-slip alone since.
        assert_eq!(
            m.persistence(Regime::StickSlip, 200.0).unwrap().seen_s,
            150.0
        );
        // Not normal at the end: its marks did not stay away.
        assert_eq!(m.persistence(Regime::Normal, 200.0).unwrap().seen_s, 0.0);
        assert_eq!(m.persistence(Regime::BitBounce, 200.0), None);
        assert_eq!(m.persistence(Regime::Unsettled, 200.0), None);
    }
}
