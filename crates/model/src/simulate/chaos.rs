//! A settled run's motion without a period: the finite-size Lyapunov test
//! that tells chaos from a torus (or from a motion unsettled at the cap),
//! and the longer run that a chaotic verdict must survive to stand as an
//! attractor ([`crate::settle::Settle::chaos_confirm_to_s`]).

use super::{MaybeRecord, Run, RunResult};
use crate::case::SimError;
use crate::integrate::{SolverStats, StepObserver};
use crate::observe::{Recorder, SummaryObserver};
use crate::persist::{Marks, Persistence};
use crate::settle::{AttractorKind, Settling};
use crate::system::{DrillString, State};

impl Run<'_> {
    /// A motion without a period: the Lyapunov test tells chaotic from
    /// quasi-periodic (from unsettled at the cap), and its run is the
    /// summary, continued to cover
    /// `circuit_s` (one circuit of a slowly traced torus: an arc of it is
    /// not its summary).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn irregular(
        &self,
        t1: f64,
        y1: State,
        settle_time_s: Option<f64>,
        circuit_s: f64,
        returns: u64,
        rec: &mut impl StepObserver,
        stats: &mut SolverStats,
    ) -> Result<RunResult, SimError> {
        let st = self.case.window.settle;
        let (mut obs, lyap, t, y) = self.lyapunov(t1, y1, rec, stats)?;
        let (t, y) = if t - t1 < circuit_s {
            self.integrate(t, y, t1 + circuit_s, &mut (&mut obs, &mut *rec), stats)?
        } else {
            (t, y)
        };
        // At the cap (no verdict of the section), a motion that is not
        // chaotic and leaves the table speed by more than SAME_SPEED is no
        // torus shown: neither two blocks of returns nor two circuits agreed
        // within the cap, so it may be a torus whose circuit takes more
        // than half the cap or a slow transient (on the 170-case grid, one
        // leaves its stick-slip torus at 2,300 s). Closer to the table
        // speed it is smooth drilling about steady rotation whatever its
        // detail (a weakly damped torsional mode still decaying): kept
        // `quasi_periodic`, its regime normal, as before.
        let about_rotation =
            crate::settle::about_table_speed(obs.w_range.0, obs.w_range.1, self.sys.omega_rad_s);
        let kind = if lyap > st.chaos_rate_per_s {
            AttractorKind::Chaotic
        } else if settle_time_s.is_none() && !about_rotation {
            AttractorKind::Unsettled
        } else {
            AttractorKind::QuasiPeriodic
        };
        let settling = Settling {
            settle_time_s: if kind == AttractorKind::Unsettled {
                None
            } else {
                settle_time_s.or(Some(t1))
            },
            returns,
            lyapunov_per_s: Some(lyap),
            ..Settling::over(kind, t1, t)
        };
        Ok((obs, settling, y, t))
    }

    /// A chaotic verdict checked ([`crate::settle::Settle::chaos_confirm_to_s`]):
    /// the run goes on to that time; where its regime lasts, the attractor
    /// stands (the run's end moves there), otherwise the chaos was a
    /// transient: `unsettled`, its regime persistent for as long as it
    /// lasted (since it began by the run's `marks`, until it broke off).
    pub(super) fn confirm_chaos(
        &self,
        (obs, mut settling, y, t): RunResult,
        marks: &Marks,
        rec: &mut MaybeRecord<'_>,
        stats: &mut SolverStats,
    ) -> Result<RunResult, SimError> {
        let st = self.case.window.settle;
        if settling.kind != AttractorKind::Chaotic || t >= st.chaos_confirm_to_s {
            return Ok((obs, settling, y, t));
        }
        let regime = obs.regime_seen();
        // Since when the run has been in the chaotic regime: its unbroken
        // chain of marks, or (already broken off by the summary's end) the
        // summary window that saw it.
        let held = marks.persistence(regime, t);
        let since = held.map_or(settling.window_from_s, |p| t - p.seen_s);
        let mut check = Marks::new(t, &self.case.criteria, st.min_summary_s);
        let (t2, y2) = self.integrate(
            t,
            y,
            st.chaos_confirm_to_s,
            &mut (&mut check, &mut *rec),
            stats,
        )?;
        let left = match held {
            Some(_) => check.left_at(regime, t2),
            None => Some(t),
        };
        settling.chaos_checked = Some((t2, left.is_none()));
        // In the regime since `since`: to the end of the check where it
        // held (the run's own marks stop at `t`), until it left otherwise.
        settling.persistent = Some(Persistence {
            regime,
            seen_s: left.unwrap_or(t2) - since,
        });
        if left.is_some() {
            settling.kind = AttractorKind::Unsettled;
            settling.settle_time_s = None;
        }
        Ok((obs, settling, y2, t2))
    }

    /// A finite-size Lyapunov exponent over [`crate::settle::Settle::chaos_test_s`] from
    /// `(t0, y0)`, with the summary of the reference run: a neighbour
    /// `1e-3` away in the norm scaled by the static penetration, the
    /// in-contact axial frequency, the static wind-up and the table speed
    /// (far above the integrator's error), renormalised every 5 s; the
    /// exponent is the mean log growth per second.
    fn lyapunov(
        &self,
        t0: f64,
        y0: State,
        rec: &mut impl StepObserver,
        stats: &mut SolverStats,
    ) -> Result<(SummaryObserver, f64, f64, State), SimError> {
        const DELTA: f64 = 1e-3;
        const EVERY_S: f64 = 5.0;
        // The wind-up of the rotating start (the table angle at zero).
        let scale = DrillString::new(&self.case.params, 0.0)
            .scales()
            .state(self.sys.omega_rad_s);
        let st = self.case.window.settle;
        let n = (st.chaos_test_s / EVERY_S).ceil().max(1.0) as usize;
        let mut obs = self.observer(t0);
        let (mut t, mut y) = (t0, y0);
        let mut yp = y0 + scale * (DELTA / 2.0);
        let mut sum = 0.0;
        for i in 0..n {
            let t_next = t0 + (i + 1) as f64 * EVERY_S;
            let (_, y1) = self.integrate(t, y, t_next, &mut (&mut obs, &mut *rec), stats)?;
            let (_, p1) = self.integrate(t, yp, t_next, &mut None::<&mut Recorder>, stats)?;
            let d = (p1 - y1).component_div(&scale).norm();
            let d = d.max(f64::MIN_POSITIVE);
            sum += (d / DELTA).ln();
            yp = y1 + (p1 - y1) * (DELTA / d);
            (t, y) = (t_next, y1);
        }
        Ok((obs, sum / (t - t0), t, y))
    }
}
