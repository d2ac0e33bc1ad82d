//! One case, start to summary.

use std::f64::consts::PI;

use crate::bitrock::rop_eq8_m_per_s;
pub use crate::case::{Case, MAX_SIMULATED_S, SimError, Summary, Window};
use crate::decide::decide;
pub use crate::decide::{
    UNSTABLE_ROTATION_KICK, on_steady_rotation, undecidable_decay_s, undecided,
};
use crate::integrate::{SolverStats, StepObserver, integrate};
use crate::observe::{Recorder, Regime, SummaryObserver};
use crate::params::Params;
use crate::persist::Marks;
use crate::settle::{
    ArrivalObserver, AttractorKind, ContinuedSummary, CoverageObserver, KnownAttractor,
    SectionObserver, Settling, Verdict, WindowMode,
};
use crate::stability::{RotationStability, rotation_stability};
pub use crate::start::{BitState, InitialState, initial_state};
use crate::system::{DrillString, State};
use crate::units::m_per_s_to_m_per_h;

mod chaos;

/// The largest step for a case: a fraction of its shortest period.
pub fn max_step_s(sys: &DrillString, fraction: f64) -> f64 {
    let sc = sys.scales();
    let w_surface = sys.n_b * sys.omega_rad_s;
    let w_max = sc.w_axial_rad_s.max(sc.w_tors_rad_s).max(w_surface);
    fraction * 2.0 * PI / w_max
}

fn check_case(case: &Case) -> Result<(), SimError> {
    case.params.validate()?;
    case.window.check().map_err(SimError::Window)?;
    case.solver.check().map_err(SimError::Solver)?;
    case.criteria.check().map_err(SimError::Criteria)?;
    Ok(())
}

/// Runs one case and reduces it to its steady-state summary: in the
/// settled mode on a window of whole periods after the motion settled (see
/// [`crate::settle`]), in the fixed mode on `[transient_s, duration_s]`.
/// With a recorder, also records the time history (the recorder chooses its
/// own interval and start).
pub fn simulate(case: &Case, recorder: Option<&mut Recorder>) -> Result<Summary, SimError> {
    let rotation = steady_rotation_of(case)?;
    simulate_with_rotation(case, recorder, rotation)
}

/// The case's steady rotation and its stability
/// ([`rotation_stability`] of its parameters, after checking the case):
/// what [`simulate`] computes before the run.
pub fn steady_rotation_of(case: &Case) -> Result<Option<RotationStability>, SimError> {
    check_case(case)?;
    Ok(rotation_stability(
        &case.params,
        case.criteria.stick_speed_rad_s,
    ))
}

/// [`simulate`] with the case's steady rotation already computed
/// ([`steady_rotation_of`]): for a caller that times the run apart from the
/// Floquet analysis (`drillsweep simulate --json` reports both) or has it
/// already.
pub fn simulate_with_rotation(
    case: &Case,
    recorder: Option<&mut Recorder>,
    rotation: Option<RotationStability>,
) -> Result<Summary, SimError> {
    let mut recorder = recorder;
    let first = simulate_once(case, recorder.as_deref_mut(), rotation)?;
    decided(case, first, recorder)
}

/// A settled summary as the run can decide it: kicked off linearly
/// unstable steady rotation where it sat on it (and settled again from
/// there; `unsettled` if it comes back), and a smooth oscillation about
/// weakly damped stable rotation `unsettled` ([`undecided`]).
fn decided(
    case: &Case,
    first: Summary,
    recorder: Option<&mut Recorder>,
) -> Result<Summary, SimError> {
    let omega = case.params.operating.omega_mr_rad_s;
    let on_unstable_rotation = case.window.mode == WindowMode::Settled
        && first.settling.kind.is_settled()
        && first.rotation.is_some_and(|r| !r.stable)
        && on_steady_rotation(&first, omega);
    if !on_unstable_rotation {
        return Ok(decide(case, first));
    }
    // Sitting on linearly unstable steady rotation (a rotating start is
    // that orbit to Newton's accuracy): not an attractor. Kick the bit speed
    // and settle again from there.
    let t0 = first.settling.window_to_s;
    let mut kicked = first.final_state;
    kicked.phi_dot_rad_s += UNSTABLE_ROTATION_KICK * omega;
    let mut c = case.clone();
    c.start = InitialState::Given(kicked);
    let mut rec2 = recorder.as_ref().map(|r| r.continued(t0));
    let mut s = simulate_once(&c, rec2.as_mut(), first.rotation)?;
    if let (Some(r), Some(r2)) = (recorder, rec2) {
        r.append_continued(r2, t0);
    }
    let st = &mut s.settling;
    st.settle_time_s = st.settle_time_s.map(|t| t + t0);
    st.window_from_s += t0;
    st.window_to_s += t0;
    st.kicked_at_s = Some(t0);
    s.x_max_t_s.iter_mut().for_each(|t| *t += t0);
    s.stats.steps += first.stats.steps;
    s.stats.rejected += first.stats.rejected;
    s.stats.rhs_evals += first.stats.rhs_evals;
    s.stats.jac_evals += first.stats.jac_evals;
    s.stats.lu_decomps += first.stats.lu_decomps;
    if on_steady_rotation(&s, omega) && s.settling.kind.is_settled() {
        // Back on it after the kick: the departure is too slow to see.
        s.settling.kind = AttractorKind::Unsettled;
        s.regime = Regime::Unsettled;
    }
    Ok(decide(case, s))
}

/// [`simulate`] without the check for unstable steady rotation.
fn simulate_once(
    case: &Case,
    recorder: Option<&mut Recorder>,
    rotation: Option<RotationStability>,
) -> Result<Summary, SimError> {
    let (sys, y0) = compile(case)?;
    let p = &case.params;
    let run = Run::new(&sys, case);
    let mut stats = SolverStats::default();
    let mut rec: MaybeRecord<'_> = recorder;
    let (obs, settling, y_end, t_end) = match case.window.mode {
        WindowMode::Fixed => run.fixed(y0, &mut rec, &mut stats)?,
        WindowMode::Settled => {
            match run.settled(y0, &mut rec, &mut stats, Vec::new(), rotation.as_ref())? {
                Settled::Done(r, points) => {
                    return Ok(finish_settled(&sys, p, *r, points, stats, rotation));
                }
                Settled::Known { .. } => unreachable!("no known attractors were given"),
            }
        }
    };
    Ok(finish(
        &sys, p, &obs, stats, y_end, t_end, settling, rotation,
    ))
}

/// [`simulate`] for a depth continued from the previous one (its start is
/// the previous final state) that ended on an attractor without a period
/// (a torus or a chaotic attractor, whose recognition takes long): where
/// this depth's section points come within the radius of the previous
/// depth's attractor ([`crate::settle::KnownAttractor`]) for three returns
/// in a row, the motion is taken as continued on that attractor: its kind
/// is the previous one's, its summary the whole returns that follow until
/// they have covered the previous depth's section points
/// ([`crate::settle::Settle::continued_summary`]; without the Lyapunov test's second
/// trajectory: `lyapunov_per_s` is left out), and its own section points
/// are kept for the next depth. Otherwise, or after any other previous attractor, as
/// [`simulate`].
pub fn simulate_continued(case: &Case, previous: &Summary) -> Result<Summary, SimError> {
    let prev_kind = previous.settling.kind;
    let continuable = matches!(
        prev_kind,
        AttractorKind::QuasiPeriodic | AttractorKind::Chaotic
    ) && !previous.section.is_empty();
    if case.window.mode != WindowMode::Settled || !continuable {
        return simulate(case, None);
    }
    let (sys, y0) = compile(case)?;
    let p = &case.params;
    let run = Run::new(&sys, case);
    let mut stats = SolverStats::default();
    let mut rec: MaybeRecord<'_> = None;
    let known = KnownAttractor::new(previous.section.clone());
    let rotation = rotation_stability(p, case.criteria.stick_speed_rad_s);
    match run.settled(y0, &mut rec, &mut stats, vec![known], rotation.as_ref())? {
        Settled::Done(r, points) => {
            let s = finish_settled(&sys, p, *r, points, stats, rotation);
            // A depth continued onto steady rotation that is unstable here
            // (the chain crossed the stability boundary) is kicked off it.
            decided(case, s, None)
        }
        Settled::Known {
            at_s,
            t,
            y,
            returns,
            ..
        } => {
            let st = case.window.settle;
            let mut obs = run.observer(t);
            // This depth's points on the attractor, collected until they
            // cover the previous depth's (Full: never before the test's
            // length).
            let min_until_s = match st.continued_summary {
                ContinuedSummary::Covered => t + st.min_summary_s,
                ContinuedSummary::Full => f64::INFINITY,
            };
            let mut cover =
                CoverageObserver::new(&sys, &st, t, previous.section.clone(), min_until_s);
            let (t_end, y_end) = run.integrate(
                t,
                y,
                t + st.chaos_test_s,
                &mut (&mut obs, &mut cover),
                &mut stats,
            )?;
            let settling = Settling {
                settle_time_s: Some(at_s),
                returns,
                ..Settling::over(prev_kind, t, t_end)
            };
            Ok(finish_settled(
                &sys,
                p,
                (obs, settling, y_end, t_end),
                cover.into_points(),
                stats,
                rotation,
            ))
        }
    }
}

/// How a start of a census ended.
#[derive(Debug, Clone)]
pub enum StartOutcome {
    /// Settled (or judged at the cap) and summarised; its section points
    /// on the attractor are in [`Summary::section`].
    Summarised(Box<Summary>),
    /// Stopped early near the attractor `attractor` of those given.
    Known {
        /// Index among the known attractors given.
        attractor: usize,
        /// When it came close, s.
        at_s: f64,
    },
}

/// One start of a census: [`simulate`] in the settled mode, stopped early
/// when the motion comes close to one of `known` (see
/// [`crate::settle::EARLY_STOP_DISTANCE`]), or arriving at linearly stable
/// steady rotation where `rotation` gives it (the census computes it once
/// per case; the summary's own is left out).
pub fn simulate_start(
    case: &Case,
    known: Vec<KnownAttractor>,
    rotation: Option<&RotationStability>,
) -> Result<StartOutcome, SimError> {
    let (sys, y0) = compile(case)?;
    let p = &case.params;
    let run = Run::new(&sys, case);
    let mut stats = SolverStats::default();
    let mut rec: MaybeRecord<'_> = None;
    Ok(
        match run.settled(y0, &mut rec, &mut stats, known, rotation)? {
            Settled::Known {
                attractor, at_s, ..
            } => StartOutcome::Known { attractor, at_s },
            Settled::Done(r, points) => {
                StartOutcome::Summarised(Box::new(finish_settled(&sys, p, *r, points, stats, None)))
            }
        },
    )
}

/// How the settled pass ended.
enum Settled {
    /// Summarised, with the section points on the attractor.
    Done(Box<RunResult>, Vec<[f64; 3]>),
    /// Near a known attractor, at `(t, y)` after `returns` section returns.
    Known {
        attractor: usize,
        at_s: f64,
        t: f64,
        y: State,
        returns: u64,
    },
}

/// A checked case's system (with its start's table angle) and initial
/// state.
fn compile(case: &Case) -> Result<(DrillString, State), SimError> {
    check_case(case)?;
    let (y0, phi_mr0) = initial_state(&case.params, &case.start);
    Ok((DrillString::new(&case.params, phi_mr0), y0))
}

/// One case being run: the compiled system, the case and its step cap.
struct Run<'a> {
    sys: &'a DrillString,
    case: &'a Case,
    h_max: f64,
}

/// A run's summary observer, what settled, and the final state and time.
type RunResult = (SummaryObserver, Settling, State, f64);

impl<'a> Run<'a> {
    fn new(sys: &'a DrillString, case: &'a Case) -> Self {
        Self {
            sys,
            case,
            h_max: max_step_s(sys, case.solver.max_step_period_fraction),
        }
    }

    fn observer(&self, from_s: f64) -> SummaryObserver {
        let p = &self.case.params;
        SummaryObserver::new(from_s, &self.case.criteria, p.rop.c1, p.rop.c2_m_per_s)
    }

    /// Integrates from `(t0, y0)` to `t1` (or until `obs` is done).
    fn integrate(
        &self,
        t0: f64,
        y0: State,
        t1: f64,
        obs: &mut impl StepObserver,
        stats: &mut SolverStats,
    ) -> Result<(f64, State), SimError> {
        Ok(integrate(
            self.sys,
            &self.case.solver,
            self.h_max,
            t0,
            y0,
            t1,
            obs,
            stats,
        )?)
    }

    /// The paper's way: one run, the summary over its end.
    fn fixed(
        &self,
        y0: State,
        rec: &mut MaybeRecord<'_>,
        stats: &mut SolverStats,
    ) -> Result<RunResult, SimError> {
        let w = self.case.window;
        let mut obs = self.observer(w.transient_s);
        let (t, y) = self.integrate(0.0, y0, w.duration_s, &mut (&mut obs, &mut *rec), stats)?;
        let settling = Settling::over(AttractorKind::NotJudged, w.transient_s, t);
        Ok((obs, settling, y, t))
    }

    /// Until settled (or the cap), then the summary over whole periods (or,
    /// at the cap, over the Lyapunov test's run).
    fn settled(
        &self,
        y0: State,
        rec: &mut MaybeRecord<'_>,
        stats: &mut SolverStats,
        known: Vec<KnownAttractor>,
        rotation: Option<&RotationStability>,
    ) -> Result<Settled, SimError> {
        let st = self.case.window.settle;
        let mut section = SectionObserver::new(self.sys, &st, 0.0).with_known(known);
        let mut arrival = rotation.and_then(|r| ArrivalObserver::new(self.sys, r, 0.0));
        // The marks of the regimes over the whole run, for how long the
        // summary's regime has lasted (persist.rs).
        let mut marks = Marks::new(0.0, &self.case.criteria, st.min_summary_s);
        let mut watch = (&mut marks, &mut *rec);
        let (mut t1, mut y1) = self.integrate(
            0.0,
            y0,
            st.max_duration_s,
            &mut (&mut section, (&mut arrival, &mut watch)),
            stats,
        )?;
        let returns = section.points.len() as u64;
        let forcing_s = self.sys.surface_period_s();
        // A stationary section whose motion closes in on stable steady
        // rotation at its linear rate is a slow approach, not a torus: on
        // until arrival; at the cap without it, the stationary verdict
        // stands (summarised from there).
        if matches!(section.verdict, Some(Verdict::Stationary { .. }))
            && arrival.as_ref().is_some_and(ArrivalObserver::approaching)
        {
            let stationary = section.verdict.take();
            (t1, y1) = self.integrate(
                t1,
                y1,
                st.max_duration_s,
                &mut (&mut arrival, &mut watch),
                stats,
            )?;
            if arrival.as_ref().is_none_or(|a| a.arrived_at_s.is_none()) {
                section.verdict = stationary;
            }
        }
        // Arrival at linearly stable steady rotation is decided as a quiet
        // motion is (the forced response of the surface period, or the
        // equilibrium where s0 = 0), its summary starting on the orbit
        // itself at the next whole surface period.
        let mut verdict = section.verdict;
        if let (None, Some(a), Some(r)) = (verdict, arrival.as_ref(), rotation) {
            if let Some(at_s) = a.arrived_at_s {
                (t1, y1) = (a.sample_time_from(t1), State::from_column_slice(&r.state));
                verdict = Some(Verdict::Quiet { at_s });
            }
        }
        let (kind, settle_time_s, period_s) = match verdict {
            Some(Verdict::Periodic {
                returns,
                period_s,
                at_s,
            }) => (
                AttractorKind::Periodic { returns },
                Some(at_s),
                Some(period_s),
            ),
            Some(Verdict::Quiet { at_s }) if self.sys.s0_m == 0.0 => {
                (AttractorKind::Equilibrium, Some(at_s), None)
            }
            Some(Verdict::Quiet { at_s }) => (
                AttractorKind::Periodic { returns: 1 },
                Some(at_s),
                Some(forcing_s),
            ),
            Some(Verdict::Known { attractor, at_s }) => {
                return Ok(Settled::Known {
                    attractor,
                    at_s,
                    t: t1,
                    y: y1,
                    returns,
                });
            }
            Some(Verdict::Stationary { at_s, circuit_s }) => {
                let r =
                    self.irregular(t1, y1, Some(at_s), circuit_s, returns, &mut watch, stats)?;
                let r = self.confirm_chaos(r, &marks, rec, stats)?;
                return Ok(Settled::Done(
                    Box::new(with_persistence(r, &marks)),
                    section.attractor_points(None),
                ));
            }
            None if !section.still_drifting() => {
                let r = self.irregular(t1, y1, None, 0.0, returns, &mut watch, stats)?;
                let r = self.confirm_chaos(r, &marks, rec, stats)?;
                return Ok(Settled::Done(
                    Box::new(with_persistence(r, &marks)),
                    section.attractor_points(None),
                ));
            }
            None => (AttractorKind::Unsettled, None, None),
        };
        // The fewest whole periods (or forcing periods) that reach the
        // shortest summary window.
        let unit = period_s.unwrap_or(forcing_s);
        let t_end = t1 + (st.min_summary_s / unit).ceil().max(1.0) * unit;
        let mut obs = self.observer(t1);
        let (t, y) = self.integrate(t1, y1, t_end, &mut (&mut obs, &mut watch), stats)?;
        let settling = Settling {
            settle_time_s,
            period_s,
            returns,
            ..Settling::over(kind, t1, t)
        };
        // A periodic orbit's own k points; none for a quiet motion (nothing
        // on the section) or an unsettled one (a transient is no target).
        let points = match (kind, verdict) {
            (AttractorKind::Periodic { returns }, Some(Verdict::Periodic { .. })) => {
                section.attractor_points(Some(returns))
            }
            // A forced response below resolution, or arrived at steady
            // rotation: its last crossings.
            (_, Some(Verdict::Quiet { .. })) => section.attractor_points(Some(3)),
            _ => Vec::new(),
        };
        Ok(Settled::Done(
            Box::new(with_persistence((obs, settling, y, t), &marks)),
            points,
        ))
    }
}

/// A settled pass's result with how long its summary's regime had lasted
/// at its end ([`Marks::persistence`]).
fn with_persistence((obs, mut settling, y, t): RunResult, marks: &Marks) -> RunResult {
    if settling.persistent.is_none() {
        let regime = obs.regime_seen();
        settling.persistent = marks.persistence(regime, t);
    }
    (obs, settling, y, t)
}

/// A recorder when one was asked for (an absent observer sees nothing).
type MaybeRecord<'a> = Option<&'a mut Recorder>;

/// [`finish`] for a settled pass: the summary with the section points on
/// the attractor (kept for a continued depth or a census).
fn finish_settled(
    sys: &DrillString,
    p: &Params,
    (obs, settling, y_end, t_end): RunResult,
    section: Vec<[f64; 3]>,
    stats: SolverStats,
    rotation: Option<RotationStability>,
) -> Summary {
    let mut s = finish(sys, p, &obs, stats, y_end, t_end, settling, rotation);
    s.section = section;
    s
}

/// The summary of a run: the observer's integrals and events over the
/// window, what settled (an unsettled motion's regime says so) and the
/// steady rotation's stability.
#[allow(clippy::too_many_arguments)]
fn finish(
    sys: &DrillString,
    p: &Params,
    obs: &SummaryObserver,
    stats: SolverStats,
    y_end: State,
    t_end: f64,
    settling: Settling,
    rotation: Option<RotationStability>,
) -> Summary {
    let span = obs.covered_s.max(f64::MIN_POSITIVE);
    let stick = obs.stick_time_s > 0.0;
    let bounce = obs.bounce_time_s > 0.0;
    let [wob, tob, power, rop_len] = obs.integrals.map(|v| v / span);
    let area = PI * p.bit.radius_m.powi(2);
    let rop = rop_len; // m/s
    let mse = (rop > 0.0).then(|| wob / area + power / (area * rop));
    let omega = p.operating.omega_mr_rad_s;
    let regime = if settling.kind == AttractorKind::Unsettled {
        Regime::Unsettled
    } else {
        obs.regime_seen()
    };
    Summary {
        regime,
        stick,
        bounce,
        stick_fraction: obs.stick_time_s / span,
        bounce_fraction: obs.bounce_time_s / span,
        ssi: (obs.w_range.1 - obs.w_range.0) / (2.0 * omega),
        stick_events: obs.stick_entries,
        contact_losses: obs.contact_losses,
        x_max_m: obs.x_max.iter().map(|m| m.1).collect(),
        x_max_t_s: obs.x_max.iter().map(|m| m.0).collect(),
        bit_speed_min_rad_s: obs.w_range.0,
        bit_speed_max_rad_s: obs.w_range.1,
        bit_speed_mean_rad_s: obs.turned_rad / span,
        min_gap_m: obs.min_gap_m,
        wob_mean_n: wob,
        tob_mean_n_m: tob,
        bit_power_mean_w: power,
        rop_m_per_h: m_per_s_to_m_per_h(rop),
        rop_nominal_m_per_h: m_per_s_to_m_per_h(rop_eq8_m_per_s(&p.rop, p.operating.f_b_n, omega)),
        mse_pa: mse,
        stats,
        final_state: BitState {
            x_m: y_end[0],
            v_m_s: y_end[1],
            twist_rad: y_end[2],
            phi_dot_rad_s: y_end[3],
            phi_mr_rad: sys.phi_mr(t_end).rem_euclid(2.0 * PI),
        },
        settling,
        rotation,
        section: Vec::new(),
    }
}
