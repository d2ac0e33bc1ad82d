//! Where branches start: steady rotation from the rotating start, the
//! cycle family from a Hopf point (branch switching) or from a state on a
//! settled attractor, both families over a range, and steady rotation at
//! one parameter set (the sweeps' `rotation_stable`).

use std::f64::consts::PI;

use nalgebra::{Complex, DVector, Matrix4};

use super::branch::{
    Branch, BranchPoint, ContinuationError, ContinuationSettings, Family, SpecialKind,
    SpecialPoint, finish, to_point,
};
use super::flow;
use super::palc::{End, PalcSettings, Predictor, continuation, continuation_with_tangent};
use super::problems::{Cycle, Equilibrium, Forced, ParamAxis};
use super::torus::Torus;
use crate::params::Params;
use crate::start::{InitialState, initial_state};
use crate::system::{DrillString, State};

/// A branch of `family` that could not start, with the reason.
fn failed(family: Family, axis: &ParamAxis, why: &str) -> Branch {
    Branch {
        family,
        param: axis.name.clone(),
        points: vec![],
        specials: vec![],
        end: format!("no converged first point: {why}"),
        ended_normally: false,
    }
}

/// Steady rotation continued from `settings.from` towards `settings.to`:
/// the equilibrium where `s0 = 0`, the orbit of the surface period
/// otherwise; started from the rotating start (the bit at the table speed,
/// wound up to the static torque).
pub fn steady_rotation(
    base: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
) -> Result<Branch, ContinuationError> {
    settings.check().map_err(ContinuationError::Settings)?;
    let p0 = axis
        .params_at(base, settings.from)
        .map_err(ContinuationError::Param)?;
    let (y, _) = initial_state(&p0, &InitialState::Rotating);
    let u0 = DVector::from_fn(4, |i, _| y[i]);
    let setup = settings.setup(base, axis, settings.from);
    let dir = (settings.to - settings.from).signum();
    let pal = PalcSettings {
        predictor: Predictor::Hermite,
        ..settings.palc()
    };
    Ok(if p0.formation.s0_m == 0.0 {
        let raw = continuation(&Equilibrium(setup), &u0, settings.from, dir, &pal);
        finish(Family::SteadyRotation, axis, raw, true)
    } else {
        let raw = continuation(&Forced::new(setup), &u0, settings.from, dir, &pal);
        finish(Family::SteadyRotation, axis, raw, false)
    })
}

/// The eigenvector of `j` for the eigenvalue nearest `lambda`, by inverse
/// iteration.
fn eigenvector(j: &Matrix4<f64>, lambda: Complex<f64>) -> Option<nalgebra::Vector4<Complex<f64>>> {
    let a = j.map(|v| Complex::new(v, 0.0))
        - nalgebra::Matrix4::<Complex<f64>>::identity() * (lambda * (1.0 + 1e-9) + 1e-12);
    let lu = a.lu();
    let mut q = nalgebra::Vector4::from_element(Complex::new(1.0, 0.5));
    for _ in 0..3 {
        q = lu.solve(&q)?;
        let n = q.norm();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        q /= Complex::new(n, 0.0);
    }
    Some(q)
}

/// The cycle family born at a Hopf point of steady rotation (`s0 = 0`),
/// continued over the settings' range. The first cycle is the Hopf
/// eigenvector's real part at the phase where the bit speed crosses the
/// table speed upward, at the first step's amplitude; the period starts at
/// `2 pi / omega_H`.
pub fn cycles_from_hopf(
    base: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
    hopf: &SpecialPoint,
) -> Result<Branch, ContinuationError> {
    settings.check().map_err(ContinuationError::Settings)?;
    let p_h = hopf.point.param_value;
    let p = axis
        .params_at(base, p_h)
        .map_err(ContinuationError::Param)?;
    if p.formation.s0_m != 0.0 {
        return Err(ContinuationError::NotAutonomous);
    }
    let sys = DrillString::new(&p, 0.0);
    let s = hopf.point.state;
    let y = State::new(s[0], s[1], s[2], s[3]);
    let (_, j) = sys.rhs_and_jac(0.0, &y);
    let lambda = j
        .complex_eigenvalues()
        .iter()
        .filter(|l| l.im > 0.0)
        .min_by(|a, b| {
            a.re.abs()
                .partial_cmp(&b.re.abs())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .copied();
    let setup = settings.setup(base, axis, p_h);
    let fail = |why: &str| failed(Family::Cycle, axis, why);
    let Some(lambda) = lambda else {
        return Ok(fail("no complex eigenvalue pair at the Hopf point"));
    };
    let Some(q) = eigenvector(&j, lambda) else {
        return Ok(fail("no Hopf eigenvector"));
    };
    // Phase: the w component of Re(q e^{i a}) zero and rising, i.e.
    // q_w e^{i a} = -i |q_w|.
    let qw = q[3];
    if qw.norm() == 0.0 {
        return Ok(fail("the Hopf eigenvector does not move the bit speed"));
    }
    let rot = Complex::new(0.0, -qw.norm()) / qw;
    let q = q.map(|z| z * rot);
    let period = 2.0 * PI / lambda.im;
    let n = settings.segments;
    let cycle = Cycle { setup, segments: n };
    // The equilibrium at every node: a cycle of zero amplitude.
    let mut u0 = cycle.pack_nodes(|_| y);
    u0[4 * n - 1] = period;
    // The Hopf eigenvector's real part at each node's phase.
    let t0 = cycle.pack_nodes(|k| {
        let e = Complex::from_polar(1.0, 2.0 * PI * k as f64 / n as f64);
        q.map(|z| (z * e).re)
    });
    // Wide enough to hold the whole family around the Hopf point.
    let pal = settings.palc_including(p_h);
    let raw = continuation_with_tangent(&cycle, &u0, p_h, &t0, &pal);
    Ok(finish(Family::Cycle, axis, raw, false))
}

/// The checked settings' first parameter set, which must be autonomous
/// (`s0 = 0`) for cycles.
fn autonomous_start(
    base: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
) -> Result<Params, ContinuationError> {
    settings.check().map_err(ContinuationError::Settings)?;
    let p = axis
        .params_at(base, settings.from)
        .map_err(ContinuationError::Param)?;
    if p.formation.s0_m != 0.0 {
        return Err(ContinuationError::NotAutonomous);
    }
    Ok(p)
}

/// The cycle through a state on (or near) the section `w = omega_mr` with
/// a period guess (an attractor a run settled on), continued from
/// `settings.from` towards `settings.to` (`s0 = 0`).
pub fn cycle_from_state(
    base: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
    state: [f64; 3],
    period_s: f64,
) -> Result<Branch, ContinuationError> {
    let p = autonomous_start(base, axis, settings)?;
    let setup = settings.setup(base, axis, settings.from);
    let cycle = Cycle {
        setup,
        segments: settings.segments,
    };
    let sys = DrillString::new(&p, 0.0);
    let y0 = State::new(state[0], state[1], state[2], sys.omega_rad_s);
    let fail = |why: String| failed(Family::Cycle, axis, &why);
    if !(period_s.is_finite() && period_s > 0.0) {
        return Ok(fail(format!("period {period_s} s")));
    }
    let u0 = match cycle.unknowns(&sys, y0, period_s) {
        Ok(u) => u,
        Err(e) => return Ok(fail(e)),
    };
    let dir = (settings.to - settings.from).signum();
    let raw = continuation(&cycle, &u0, settings.from, dir, &settings.palc());
    Ok(finish(Family::Cycle, axis, raw, false))
}

/// Steady rotation over the range and the families born on it: where
/// `s0 = 0` the cycle family from each Hopf point, where `s0 > 0` the
/// doubled orbit from each period doubling; the branches in order (steady
/// rotation first, then in the order of their points).
pub fn continue_families(
    base: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
) -> Result<Vec<Branch>, ContinuationError> {
    let rot = steady_rotation(base, axis, settings)?;
    let born: Vec<SpecialPoint> = rot
        .specials
        .iter()
        .filter(|s| matches!(s.kind, SpecialKind::Hopf | SpecialKind::PeriodDoubling))
        .cloned()
        .collect();
    let mut out = vec![rot];
    for b in &born {
        out.push(match b.kind {
            SpecialKind::Hopf => cycles_from_hopf(base, axis, settings, b)?,
            _ => doubled_from_period_doubling(base, axis, settings, b)?,
        });
    }
    Ok(out)
}

/// The orbit of twice the surface period born at a period doubling of
/// steady rotation (`s0 > 0`), continued over the settings' range
/// (branch switching): at the point the orbit of the surface period is
/// also an orbit of twice it, where the doubled problem `P(P(u)) - u`
/// has a branch point whose new direction is the eigenvector `v` of the
/// multiplier -1 (a pitchfork: the parameter does not move along it); the
/// first step goes from the orbit along `v`, and its corrector, held at
/// the step's distance from the orbit, lands on the doubled orbit (the
/// first step's size, halved until it converges, sets how far).
pub fn doubled_from_period_doubling(
    base: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
    pd: &SpecialPoint,
) -> Result<Branch, ContinuationError> {
    settings.check().map_err(ContinuationError::Settings)?;
    let p_d = pd.point.param_value;
    let fail = |why: &str| failed(Family::Period2, axis, why);
    let setup = settings.setup(base, axis, p_d);
    let u = DVector::from_fn(4, |i, _| pd.point.state[i]);
    let m = match Forced::new(setup.clone()).flow_at(&u, p_d) {
        Ok((f, _)) => f.m,
        Err(e) => return Ok(fail(&e)),
    };
    let Some(v) = eigenvector(&m, Complex::new(-1.0, 0.0)) else {
        return Ok(fail("no eigenvector of the multiplier -1"));
    };
    // A real multiplier has a real eigenvector up to a complex factor:
    // rotate it onto its largest component and keep the real part.
    let k = (0..4)
        .max_by(|&a, &b| v[a].norm().total_cmp(&v[b].norm()))
        .unwrap_or(0);
    let rot = v[k].conj() / v[k].norm();
    let t0 = DVector::from_fn(4, |i, _| (v[i] * rot).re);
    let pal = settings.palc_including(p_d);
    let raw = continuation_with_tangent(&Forced::doubled(setup), &u, p_d, &t0, &pal);
    Ok(finish(Family::Period2, axis, raw, false))
}

/// The cycle through a state anywhere on an attractor (the end of a run
/// that settled on it) with its period: the state is carried to the next
/// upward crossing of the table speed (the section), then continued as in
/// [`cycle_from_state`].
pub fn cycle_from_run(
    base: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
    state: [f64; 4],
    period_s: f64,
) -> Result<Branch, ContinuationError> {
    let p = autonomous_start(base, axis, settings)?;
    let sys = DrillString::new(&p, 0.0);
    let tol = settings.setup(base, axis, settings.from).tol;
    let w = sys.omega_rad_s;
    let h = period_s / 128.0;
    let mut y = State::new(state[0], state[1], state[2], state[3]);
    let fail = |why: String| failed(Family::Cycle, axis, &why);
    if !(h.is_finite() && h > 0.0) {
        return Ok(fail(format!("period {period_s} s")));
    }
    // Two periods at most, in steps of 1/128 of one.
    for _ in 0..256 {
        let next = match flow::flow(&sys, None, 0.0, y, h, &tol) {
            Ok(f) => f.y,
            Err(e) => return Ok(fail(e.to_string())),
        };
        if y[3] < w && next[3] >= w {
            let f = (w - y[3]) / (next[3] - y[3]);
            let on = if f * h > 1e-12 {
                match flow::flow(&sys, None, 0.0, y, f * h, &tol) {
                    Ok(fl) => fl.y,
                    Err(e) => return Ok(fail(e.to_string())),
                }
            } else {
                y
            };
            return cycle_from_state(base, axis, settings, [on[0], on[1], on[2]], period_s);
        }
        y = next;
    }
    Ok(fail(
        "the bit speed did not cross the table speed upward within two periods".to_owned(),
    ))
}

/// Steady rotation of one parameter set and its multipliers, by Newton on
/// the problem the continuation follows (the equilibrium where `s0 = 0`,
/// the orbit of the surface period otherwise) from the rotating start:
/// what [`crate::stability::rotation_stability`] reports for every case.
/// `None` where Newton does not converge.
pub fn steady_rotation_at(p: &Params, rtol: f64, stick_speed_rad_s: f64) -> Option<BranchPoint> {
    // The parameter of this "continuation" changes nothing: one point.
    let axis = ParamAxis::field("none", |_, _| {});
    let settings = ContinuationSettings {
        from: 0.0,
        to: 1.0,
        max_points: 2,
        rtol,
        stick_speed_rad_s,
        ..ContinuationSettings::default()
    };
    let (y, _) = initial_state(p, &InitialState::Rotating);
    let u0 = DVector::from_fn(4, |i, _| y[i]);
    let setup = settings.setup(p, &axis, 0.0);
    let mut pal = settings.palc();
    pal.max_points = 1;
    pal.max_newton = 20;
    let raw = if p.formation.s0_m == 0.0 {
        continuation(&Equilibrium(setup), &u0, 0.0, 1.0, &pal)
    } else {
        continuation(&Forced::new(setup), &u0, 0.0, 1.0, &pal)
    };
    raw.points.first().map(to_point)
}

/// The lobed model's stick-slip as a torus, from the stick-slip cycle of
/// the flat model (`s0 = 0`) through `state` on the section `w =
/// omega_mr` with period `period_s`, at `settings.from` on the axis: the
/// circle of that cycle continued in `s0` from 0 to the base's `s0_m`
/// there (the first branch, parameter `s0_m`), then along the axis from
/// `settings.from` towards `settings.to` (the second); both of family
/// [`Family::Torus`]. Where the first does not reach the base's `s0_m`,
/// the second is a branch that could not start, saying so.
///
/// A branch along the axis that ends at a resonance (its circle's Fourier
/// tail past the tolerance: the mean return nears a whole number of
/// surface periods, or a ratio of small ones, and the motion locks to the
/// lobes) is taken up again past it: the circle collapsed onto its mean
/// (what the torus is, away from resonance, to first order in `s0`) is
/// corrected at 0.25 %, 0.5 %, ... 8 % of the range further on, and the
/// branch goes on from the first that converges; each piece is a branch
/// of its own, so the gap between one's end and the next one's start is
/// the resonance, unresolved. At most [`MAX_TORUS_PIECES`] pieces. With
/// `settings.stop_at_fold` a piece also ends where its tori lose normal
/// stability (the stable tori's end, which can come a step before their
/// fold).
pub fn tori_from_cycle(
    base: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
    state: [f64; 3],
    period_s: f64,
) -> Result<Vec<Branch>, ContinuationError> {
    settings.check().map_err(ContinuationError::Settings)?;
    let target = lobes_m(base)?;
    let at = axis
        .params_at(base, settings.from)
        .map_err(ContinuationError::Param)?;
    let s0_axis = ParamAxis::s0_m();
    let flat = s0_axis
        .params_at(&at, 0.0)
        .map_err(ContinuationError::Param)?;
    // In s0 the branch has nothing to find but its end: larger steps.
    let in_s0 = ContinuationSettings {
        from: 0.0,
        to: target,
        ds: 0.05,
        ds_max: 0.25,
        stop_at_fold: false,
        ..settings.clone()
    };
    let torus = |setup| Torus {
        setup,
        points: settings.torus_points,
        segments: settings.segments,
        tail_tol: settings.torus_tail_tol,
    };
    let first = torus(in_s0.setup(&at, &s0_axis, 0.0));
    let sys = DrillString::new(&flat, 0.0);
    let y0 = State::new(state[0], state[1], state[2], sys.omega_rad_s);
    let not_started = |why: &str| failed(Family::Torus, axis, why);
    if !(period_s.is_finite() && period_s > 0.0) {
        let why = format!("period {period_s} s");
        return Ok(vec![
            failed(Family::Torus, &s0_axis, &why),
            not_started(&why),
        ]);
    }
    let u0 = match first.from_cycle(&sys, y0, period_s) {
        Ok(u) => u,
        Err(e) => return Ok(vec![failed(Family::Torus, &s0_axis, &e), not_started(&e)]),
    };
    // The tori's continuation as it was validated: every Newton iteration
    // at a slow rate, and the tangent's prediction (`Predictor::Tangent`).
    let patient = |mut pal: PalcSettings| {
        pal.give_up_slow_steps = false;
        pal.predictor = Predictor::Tangent;
        pal
    };
    let raw = continuation(&first, &u0, 0.0, 1.0, &patient(in_s0.palc()));
    let reached = raw.end == End::Range
        && raw
            .points
            .last()
            .is_some_and(|pt| (pt.p - target).abs() <= 1e-9 * target);
    let last = raw.points.last().map(|pt| pt.u.clone());
    let in_s0_branch = finish(Family::Torus, &s0_axis, raw, false);
    let (true, Some(u1)) = (reached, last) else {
        let why = format!(
            "the torus did not reach s0_m = {target} from the flat model's cycle ({})",
            in_s0_branch.end
        );
        return Ok(vec![in_s0_branch, not_started(&why)]);
    };
    let second = torus(settings.setup(base, axis, settings.from));
    let dir = (settings.to - settings.from).signum();
    let mut pal = patient(settings.palc());
    // The stable tori end at their fold or where they lose normal
    // stability, which can come a step before it.
    pal.stop_at_stability_loss = settings.stop_at_fold;
    let mut out = vec![in_s0_branch];
    let (mut u, mut p) = (u1, settings.from);
    while out.len() <= MAX_TORUS_PIECES {
        let raw = continuation(&second, &u, p, dir, &pal);
        let at_resonance =
            matches!(&raw.end, End::StepTooSmall(why) if why.contains("Fourier tail"));
        let last = raw.points.last().map(|pt| (pt.u.clone(), pt.p));
        out.push(finish(Family::Torus, axis, raw, false));
        let (true, Some((u_end, p_end))) = (at_resonance, last) else {
            break;
        };
        let mut one = pal.clone();
        one.max_points = 1;
        let past = (0..6).find_map(|k| {
            let q = p_end + dir * 0.0025 * f64::from(1u32 << k) * settings.span();
            if q < pal.p_min || q > pal.p_max {
                return None;
            }
            let guess = second.collapsed(&u_end, q).ok()?;
            let raw = continuation(&second, &guess, q, dir, &one);
            raw.points.first().map(|pt| (pt.u.clone(), pt.p))
        });
        let Some((u_past, p_past)) = past else {
            break;
        };
        (u, p) = (u_past, p_past);
    }
    Ok(out)
}

/// The lobed model's torus born at the Neimark-Sacker point of its steady
/// rotation (the unstable torus that meets the stable stick-slip torus at
/// their fold), from the flat model (`s0 = 0`): its steady rotation over
/// the settings' range, the cycles born at its first Hopf point (where the
/// lobed model's steady rotation has its Neimark-Sacker point, to order
/// `s0`), the first of those cycles at least 0.5 % of the range from the
/// Hopf point, and from it [`tori_from_cycle`] towards `settings.to`.
/// `Param` errors say where there is no Hopf point or no such cycle.
pub fn tori_from_hopf(
    base: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
) -> Result<Vec<Branch>, ContinuationError> {
    settings.check().map_err(ContinuationError::Settings)?;
    lobes_m(base)?;
    let flat = ParamAxis::s0_m()
        .params_at(base, 0.0)
        .map_err(ContinuationError::Param)?;
    let rot = steady_rotation(&flat, axis, settings)?;
    let Some(hopf) = rot.specials.iter().find(|s| s.kind == SpecialKind::Hopf) else {
        return Err(ContinuationError::Param(format!(
            "no Hopf point of the flat model's steady rotation from {} to {} {}: no Neimark-Sacker point to start a torus from",
            settings.from, settings.to, axis.name
        )));
    };
    let cycles = cycles_from_hopf(&flat, axis, settings, hopf)?;
    let p_h = hopf.point.param_value;
    let Some(c) = cycles
        .points
        .iter()
        .find(|c| (c.param_value - p_h).abs() >= 0.005 * settings.span())
    else {
        return Err(ContinuationError::Param(format!(
            "the cycles born at the Hopf point at {p_h} {} reach no cycle 0.5 % of the range from it ({})",
            axis.name, cycles.end
        )));
    };
    let from_there = ContinuationSettings {
        from: c.param_value,
        ..settings.clone()
    };
    tori_from_cycle(
        base,
        axis,
        &from_there,
        [c.state[0], c.state[1], c.state[2]],
        c.period_s,
    )
}

/// The lobes' amplitude `s0_m` of `base`, m, which a torus needs above 0.
fn lobes_m(base: &Params) -> Result<f64, ContinuationError> {
    let s0 = base.formation.s0_m;
    if s0 > 0.0 {
        Ok(s0)
    } else {
        Err(ContinuationError::NotLobed)
    }
}

/// Most pieces of a torus branch along its axis ([`tori_from_cycle`]). At
/// 1800 m, 14 to 20 klbf the resonances come every 2 to 6 rpm, and the
/// stable torus needs 14 to 17 pieces from 40 rpm to its fold or to 200
/// rpm (docs/continuation.md); with 8 it stopped at 80 to 93 rpm.
pub const MAX_TORUS_PIECES: usize = 40;
