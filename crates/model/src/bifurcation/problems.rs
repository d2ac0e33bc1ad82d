//! The two solution families of the model as problems for the core.
//!
//! - [`Equilibrium`]: steady rotation with `s0 = 0` (autonomous): `f(u) =
//!   0`, `u = (x, v, theta, w)`, Jacobian the analytic one. Its
//!   "multipliers" are `exp(lambda T)` over one surface period `T = 2 pi /
//!   (n_b omega_mr)`, as [`crate::stability`] reports them, so that one
//!   column means one thing on every family.
//! - [`Forced`]: steady rotation with the lobed surface (`s0 > 0`): the
//!   orbit of the surface period, a fixed point of the stroboscopic map,
//!   `P(u) - u = 0` with `u = y(0)`; with `periods = 2`, the orbit of twice
//!   the surface period born at its period doubling (`P(P(u)) - u = 0`).
//! - [`Cycle`]: a limit cycle of the autonomous system (`s0 = 0`), stick-slip
//!   among them: `u = (x, v, theta, T)` on the section `w = omega_mr` (the
//!   phase condition: a hyperplane every cycle about steady rotation
//!   crosses, the one the settling test uses), `F = phi_T(u) - u` in its
//!   four components.
//!
//! The parameter enters through a [`ParamAxis`]: a function that sets it
//! in a copy of the base parameters. Derivatives in the parameter come from
//! the flow's extra variational column with the right-hand side's forward
//! difference (`dp = 1e-7` of the parameter's scale); the period of the
//! forced orbit moves with the rotary speed, and that dependence is
//! differentiated the same way.

use std::f64::consts::PI;
use std::sync::Arc;

use nalgebra::{Complex, DMatrix, DVector, Matrix4};

use super::flow::{Flow, FlowTol, OrbitStats, ParamShift, flow};
use super::palc::{Eval, Problem};
use crate::params::Params;
use crate::system::{DrillString, State};

/// Sets a parameter in a parameter set.
type Setter = Arc<dyn Fn(&mut Params, f64) -> Result<(), String> + Send + Sync>;

/// How a scalar parameter enters the model: its name and units and a
/// function that sets it in a copy of the base parameters.
#[derive(Clone)]
pub struct ParamAxis {
    /// Name, with its unit (`omega_mr_rpm`, `f_b_klbf`, `depth_m`, ...).
    pub name: String,
    set: Setter,
}

impl std::fmt::Debug for ParamAxis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParamAxis")
            .field("name", &self.name)
            .finish()
    }
}

impl ParamAxis {
    /// An axis of a given name set by `set` (which may refuse a value).
    pub fn new(
        name: impl Into<String>,
        set: impl Fn(&mut Params, f64) -> Result<(), String> + Send + Sync + 'static,
    ) -> Self {
        Self {
            name: name.into(),
            set: Arc::new(set),
        }
    }

    /// An axis that sets one field.
    pub fn field(name: impl Into<String>, set: fn(&mut Params, f64)) -> Self {
        Self::new(name, move |p, v| {
            set(p, v);
            Ok(())
        })
    }

    /// Rotary speed, rpm.
    pub fn rpm() -> Self {
        Self::field("omega_mr_rpm", |p, v| {
            p.operating.omega_mr_rad_s = crate::units::rpm_to_rad_s(v);
        })
    }

    /// Nominal weight on bit, klbf.
    pub fn wob_klbf() -> Self {
        Self::field("f_b_klbf", |p, v| {
            p.operating.f_b_n = crate::units::klbf_to_n(v)
        })
    }

    /// Bit depth, m.
    pub fn depth_m() -> Self {
        Self::field("depth_m", |p, v| p.operating.depth_m = v)
    }

    /// Rock stiffness, N/m.
    pub fn k_c_n_per_m() -> Self {
        Self::field("k_c_n_per_m", |p, v| p.formation.k_c_n_per_m = v)
    }

    /// Amplitude of the rock surface's lobes, m (`s0_m`; the first branch
    /// of a torus, from the flat model's cycle at 0).
    pub fn s0_m() -> Self {
        Self::field("s0_m", |p, v| p.formation.s0_m = v)
    }

    /// The base parameters with this one set to `v`, validated.
    pub fn params_at(&self, base: &Params, v: f64) -> Result<Params, String> {
        let mut p = base.clone();
        (self.set)(&mut p, v).map_err(|e| format!("{} = {v}: {e}", self.name))?;
        p.validate()
            .map_err(|e| format!("{} = {v}: {e}", self.name))?;
        Ok(p)
    }
}

/// What the families share: the base parameters, the axis, tolerances.
#[derive(Debug, Clone)]
pub struct Setup {
    /// Base parameters.
    pub base: Params,
    /// The continued parameter.
    pub axis: ParamAxis,
    /// The value of the parameter where the run starts (the scales of the
    /// unknowns are taken there).
    pub p_start: f64,
    /// Scale of the parameter (the span of the run), its units.
    pub p_scale: f64,
    /// Tolerances of the shooting flows.
    pub tol: FlowTol,
}

impl Setup {
    pub(super) fn sys(&self, p: f64) -> Result<DrillString, String> {
        Ok(DrillString::new(&self.axis.params_at(&self.base, p)?, 0.0))
    }

    pub(super) fn dp(&self) -> f64 {
        1e-7 * self.p_scale
    }

    /// The state scale at the run's start (the unknowns' scales) and the
    /// case's natural scales.
    pub(super) fn state_scale(&self) -> (State, crate::system::Scales) {
        let sys = self.sys(self.p_start).expect("the start is validated");
        let sc = sys.scales();
        (sc.state(sys.omega_rad_s.abs().max(1e-3)), sc)
    }

    fn state_scales(&self) -> (DVector<f64>, f64) {
        let (s, _) = self.state_scale();
        (DVector::from_fn(4, |i, _| s[i]), self.p_scale)
    }
}

/// A point's information: multipliers and what the orbit did.
#[derive(Debug, Clone)]
pub struct OrbitInfo {
    /// Floquet multipliers (for an equilibrium, `exp(lambda T)` over the
    /// surface period).
    pub multipliers: Vec<Complex<f64>>,
    /// Index of the trivial multiplier of an autonomous cycle.
    pub trivial: Option<usize>,
    /// Period, s.
    pub period_s: f64,
    /// The orbit's statistics.
    pub stats: OrbitStats,
    /// The state at t = 0 (on the section for a cycle).
    pub state: State,
    /// Eigenvalues of the Jacobian (equilibria only), 1/s.
    pub eigenvalues: Vec<Complex<f64>>,
    /// What only a torus has (`None` for the other families).
    pub torus: Option<TorusInfo>,
}

/// What a point of a torus branch has beside its normal "multipliers"
/// ([`super::torus::Torus`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TorusInfo {
    /// `rho / 2 pi`: the mean return time to the section in surface
    /// periods (the rotation number is its fractional part).
    pub surface_periods_per_return: f64,
    /// RMS distance of the circle's points from their mean, natural
    /// scales (`P` in rad).
    pub size: f64,
    /// Summed moduli of the circle's upper third of Fourier modes,
    /// natural scales (the largest over its components).
    pub fourier_tail: f64,
    /// The circle's points `(x, v, theta, vartheta)` on the section `w =
    /// omega_mr`, `vartheta` the surface's phase `2 pi t / T_s` (rad,
    /// lifted: `s_j + P_j`); [`super::torus::circle_at`] interpolates it.
    pub circle: Vec<[f64; 4]>,
}

impl OrbitInfo {
    /// Every non-trivial multiplier inside the unit circle.
    pub fn stable(&self) -> bool {
        self.nontrivial().iter().all(|m| m.norm() <= 1.0)
    }

    /// The multipliers without the trivial one.
    pub fn nontrivial(&self) -> Vec<Complex<f64>> {
        self.multipliers
            .iter()
            .enumerate()
            .filter(|(i, _)| Some(*i) != self.trivial)
            .map(|(_, m)| *m)
            .collect()
    }
}

/// Real part of `prod_{i<j} (a_i a_j - 1)` (multipliers: zero when a
/// pair's product is 1, on the unit circle for a complex pair) or, with
/// `sum`, of `prod_{i<j} (a_i + a_j)` (eigenvalues: zero when a pair sums
/// to 0, on the imaginary axis for a complex pair).
pub(crate) fn bialternate(a: &[Complex<f64>], sum: bool) -> f64 {
    let mut p = Complex::new(1.0, 0.0);
    for i in 0..a.len() {
        for j in i + 1..a.len() {
            p *= if sum { a[i] + a[j] } else { a[i] * a[j] - 1.0 };
        }
    }
    p.re
}

/// `Re prod (a_i - c)`.
pub(crate) fn shifted_det(a: &[Complex<f64>], c: f64) -> f64 {
    a.iter()
        .fold(Complex::new(1.0, 0.0), |acc, m| acc * (m - c))
        .re
}

/// Test functions of the forced orbit and the cycle, in this order.
pub const ORBIT_TESTS: [&str; 5] = [
    "neimark_sacker",
    "period_doubling",
    "branch_point",
    "grazing",
    "stick_onset",
];

fn orbit_tests(info: &OrbitInfo, stick: f64) -> Vec<f64> {
    let m = info.nontrivial();
    vec![
        bialternate(&m, false),
        shifted_det(&m, -1.0),
        shifted_det(&m, 1.0),
        info.stats.gap_min_m,
        info.stats.w_min_rad_s - stick,
    ]
}

fn to_state(u: &DVector<f64>) -> State {
    State::new(u[0], u[1], u[2], u[3])
}

/// Steady rotation with `s0 = 0`: an equilibrium.
#[derive(Debug, Clone)]
pub struct Equilibrium(pub Setup);

/// Test functions of the equilibrium, in this order.
pub const EQUILIBRIUM_TESTS: [&str; 3] = ["hopf", "branch_point", "grazing"];

impl Problem for Equilibrium {
    type Info = OrbitInfo;
    type Seen = ();

    fn dim(&self) -> usize {
        4
    }

    fn scales(&self) -> (DVector<f64>, f64) {
        self.0.state_scales()
    }

    fn residual_scales(&self) -> DVector<f64> {
        let (s, sc) = self.0.state_scale();
        // f has the units of u per second: scale by the fastest rate.
        let w = sc.w_axial_rad_s.max(sc.w_tors_rad_s);
        DVector::from_fn(4, |i, _| s[i] * w)
    }

    fn eval(&self, u: &DVector<f64>, p: f64) -> Result<Eval, String> {
        let sys = self.0.sys(p)?;
        let y = to_state(u);
        let (f, j) = sys.rhs_and_jac(0.0, &y);
        let dp = self.0.dp();
        let fp = (self.0.sys(p + dp)?.rhs(0.0, &y) - self.0.sys(p - dp)?.rhs(0.0, &y)) / (2.0 * dp);
        Ok(Eval {
            f: DVector::from_fn(4, |i, _| f[i]),
            f_u: DMatrix::from_fn(4, 4, |r, c| j[(r, c)]),
            f_p: DVector::from_fn(4, |i, _| fp[i]),
        })
    }

    fn info(&self, u: &DVector<f64>, p: f64) -> Result<OrbitInfo, String> {
        let sys = self.0.sys(p)?;
        let y = to_state(u);
        let (_, j) = sys.rhs_and_jac(0.0, &y);
        let eig: Vec<Complex<f64>> = j.complex_eigenvalues().iter().copied().collect();
        let t = sys.surface_period_s();
        let g = sys.gap(0.0, &y);
        Ok(OrbitInfo {
            multipliers: eig.iter().map(|l| (l * t).exp()).collect(),
            trivial: None,
            period_s: t,
            stats: OrbitStats {
                x_max_m: y[0],
                x_min_m: y[0],
                w_min_rad_s: y[3],
                w_max_rad_s: y[3],
                gap_min_m: g,
                stick_time_s: if y[3] <= self.0.tol.stick_speed_rad_s {
                    t
                } else {
                    0.0
                },
                bounce_time_s: if g <= 0.0 { t } else { 0.0 },
            },
            state: y,
            eigenvalues: eig,
            torus: None,
        })
    }

    fn tests(&self, info: &OrbitInfo) -> Vec<f64> {
        let l = &info.eigenvalues;
        vec![
            bialternate(l, true),
            l.iter().fold(Complex::new(1.0, 0.0), |a, x| a * x).re,
            info.stats.gap_min_m,
        ]
    }
}

/// Steady rotation with the lobed surface: the orbit of the surface
/// period, or (`periods = 2`) the orbit of twice it born at a period
/// doubling of the first.
#[derive(Debug, Clone)]
pub struct Forced {
    /// The problem's setup.
    pub setup: Setup,
    /// Surface periods per orbit: 1 for steady rotation, 2 for the doubled
    /// orbit.
    pub periods: u32,
}

impl Forced {
    /// The orbit of the surface period.
    pub fn new(setup: Setup) -> Self {
        Self { setup, periods: 1 }
    }

    /// The orbit of twice the surface period.
    pub fn doubled(setup: Setup) -> Self {
        Self { setup, periods: 2 }
    }

    fn period(&self, sys: &DrillString) -> f64 {
        f64::from(self.periods) * sys.surface_period_s()
    }

    /// The flow over one orbit from `u` at `p`, with its monodromy (no
    /// derivative in the parameter), and the orbit's period, s.
    pub fn flow_at(&self, u: &DVector<f64>, p: f64) -> Result<(Flow, f64), String> {
        let sys = self.setup.sys(p)?;
        let t = self.period(&sys);
        let fl =
            flow(&sys, None, 0.0, to_state(u), t, &self.setup.tol).map_err(|e| e.to_string())?;
        Ok((fl, t))
    }
}

impl Problem for Forced {
    type Info = OrbitInfo;
    /// The flow over the period, and the period, s.
    type Seen = (Flow, f64);

    fn dim(&self) -> usize {
        4
    }

    fn scales(&self) -> (DVector<f64>, f64) {
        self.setup.state_scales()
    }

    fn residual_scales(&self) -> DVector<f64> {
        self.scales().0
    }

    /// The flow of the residual is the flow [`Forced::flow_at`] gives (the
    /// parameter's derivative column does not enter the steps' control).
    fn eval_seen(&self, u: &DVector<f64>, p: f64) -> Result<(Eval, Option<(Flow, f64)>), String> {
        let sys = self.setup.sys(p)?;
        let dp = self.setup.dp();
        let sys_p = self.setup.sys(p + dp)?;
        let y0 = to_state(u);
        let t = self.period(&sys);
        let fl = flow(
            &sys,
            Some(ParamShift { sys: &sys_p, dp }),
            0.0,
            y0,
            t,
            &self.setup.tol,
        )
        .map_err(|e| e.to_string())?;
        // The period moves with the parameter (the rotary speed): dF/dp
        // gains f(y(T)) dT/dp.
        let dt_dp = (self.period(&sys_p) - t) / dp;
        let fp = fl.dp.expect("asked for") + fl.f_end * dt_dp;
        let r = fl.y - y0;
        let e = Eval {
            f: DVector::from_fn(4, |i, _| r[i]),
            f_u: DMatrix::from_fn(4, 4, |r, c| fl.m[(r, c)] - if r == c { 1.0 } else { 0.0 }),
            f_p: DVector::from_fn(4, |i, _| fp[i]),
        };
        Ok((e, Some((fl, t))))
    }

    fn info(&self, u: &DVector<f64>, p: f64) -> Result<OrbitInfo, String> {
        let seen = self.flow_at(u, p)?;
        self.info_seen(u, p, seen)
    }

    fn info_seen(
        &self,
        u: &DVector<f64>,
        _p: f64,
        (fl, t): (Flow, f64),
    ) -> Result<OrbitInfo, String> {
        Ok(OrbitInfo {
            multipliers: fl.m.complex_eigenvalues().iter().copied().collect(),
            trivial: None,
            period_s: t,
            stats: fl.stats,
            state: to_state(u),
            eigenvalues: vec![],
            torus: None,
        })
    }

    fn tests(&self, info: &OrbitInfo) -> Vec<f64> {
        orbit_tests(info, self.setup.tol.stick_speed_rad_s)
    }
}

/// The index of the multiplier closest to 1.
fn trivial_index(m: &Matrix4<f64>) -> (Vec<Complex<f64>>, usize) {
    let mu: Vec<Complex<f64>> = m.complex_eigenvalues().iter().copied().collect();
    let k = (0..mu.len())
        .min_by(|&a, &b| {
            (mu[a] - 1.0)
                .norm()
                .partial_cmp(&(mu[b] - 1.0).norm())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(0);
    (mu, k)
}

/// A limit cycle of the autonomous system (`s0 = 0`) by multiple
/// shooting over `n` segments of equal duration `T / n`: the unknowns are
/// `(x, v, theta)` of the first node, on the section `w = omega_mr` (the
/// phase condition), the full state of every other node, and `T`.
///
/// Why more than one segment: near the onset of sticking the cycle's state
/// on the section barely moves while its creep phase changes a lot, so in
/// single shooting the branch turns through its fold within 1e-6 of scaled
/// arclength, below the flow's noise floor (measured in
/// docs/continuation.md); a node inside the creep phase gives the fold its
/// real extent. The multipliers are those of the product of the segment
/// monodromies.
#[derive(Debug, Clone)]
pub struct Cycle {
    /// What the families share.
    pub setup: Setup,
    /// Number of shooting segments (>= 1).
    pub segments: usize,
}

impl Cycle {
    /// The node states of `u` (the first on the section).
    fn nodes(&self, sys: &DrillString, u: &DVector<f64>) -> Vec<State> {
        let mut out = vec![State::new(u[0], u[1], u[2], sys.omega_rad_s)];
        for k in 1..self.segments {
            let b = 3 + 4 * (k - 1);
            out.push(State::new(u[b], u[b + 1], u[b + 2], u[b + 3]));
        }
        out
    }

    fn period(&self, u: &DVector<f64>) -> f64 {
        u[4 * self.segments - 1]
    }

    /// The unknowns of a cycle through `y0` on the section with period
    /// `t`: the other nodes from one run along it.
    pub fn unknowns(&self, sys: &DrillString, y0: State, t: f64) -> Result<DVector<f64>, String> {
        let n = self.segments;
        let mut u = DVector::zeros(4 * n);
        u[0] = y0[0];
        u[1] = y0[1];
        u[2] = y0[2];
        let mut y = y0;
        for k in 1..n {
            y = flow(sys, None, 0.0, y, t / n as f64, &self.setup.tol)
                .map_err(|e| e.to_string())?
                .y;
            for i in 0..4 {
                u[3 + 4 * (k - 1) + i] = y[i];
            }
        }
        u[4 * n - 1] = t;
        Ok(u)
    }

    /// A vector of the unknowns' layout from one state per node (`d(k)`
    /// at node k; the first node's w is left out, its period zero): a
    /// tangent from the orbit's tangent at the node times, or the nodes of
    /// a guess.
    pub fn pack_nodes(&self, d: impl Fn(usize) -> State) -> DVector<f64> {
        let n = self.segments;
        let mut t = DVector::zeros(4 * n);
        let d0 = d(0);
        t[0] = d0[0];
        t[1] = d0[1];
        t[2] = d0[2];
        for k in 1..n {
            let dk = d(k);
            for i in 0..4 {
                t[3 + 4 * (k - 1) + i] = dk[i];
            }
        }
        t
    }
}

impl Problem for Cycle {
    type Info = OrbitInfo;
    /// The segments' monodromies' product, statistics and first node.
    type Seen = (Matrix4<f64>, OrbitStats, State);

    fn dim(&self) -> usize {
        4 * self.segments
    }

    fn scales(&self) -> (DVector<f64>, f64) {
        let (s, sc) = self.setup.state_scale();
        let n = self.segments;
        let mut v = DVector::zeros(4 * n);
        for i in 0..3 {
            v[i] = s[i];
        }
        for k in 1..n {
            for i in 0..4 {
                v[3 + 4 * (k - 1) + i] = s[i];
            }
        }
        v[4 * n - 1] = 2.0 * PI / sc.w_tors_rad_s;
        (v, self.setup.p_scale)
    }

    fn residual_scales(&self) -> DVector<f64> {
        let (s, _) = self.setup.state_scale();
        DVector::from_fn(4 * self.segments, |i, _| s[i % 4])
    }

    /// The segments' flows are those [`Problem::info`] integrates (the
    /// parameter's derivative column does not enter the steps' control),
    /// their monodromies multiplied in the same order.
    fn eval_seen(
        &self,
        u: &DVector<f64>,
        p: f64,
    ) -> Result<(Eval, Option<(Matrix4<f64>, OrbitStats, State)>), String> {
        let setup = &self.setup;
        let n = self.segments;
        let dim = 4 * n;
        let sys = setup.sys(p)?;
        let dp = setup.dp();
        let sys_p = setup.sys(p + dp)?;
        let t = self.period(u);
        if !(t.is_finite() && t > 0.0) {
            return Err(format!("period {t} s"));
        }
        let nodes = self.nodes(&sys, u);
        let dw_dp = (sys_p.omega_rad_s - sys.omega_rad_s) / dp;
        let mut f = DVector::zeros(dim);
        let mut f_u = DMatrix::zeros(dim, dim);
        let mut f_p = DVector::zeros(dim);
        // Column of node k's component i in u (None: w of the first node).
        let col = |k: usize, i: usize| -> Option<usize> {
            if k == 0 {
                (i < 3).then_some(i)
            } else {
                Some(3 + 4 * (k - 1) + i)
            }
        };
        let mut m = Matrix4::identity();
        let mut stats: Option<OrbitStats> = None;
        for k in 0..n {
            let fl = flow(
                &sys,
                Some(ParamShift { sys: &sys_p, dp }),
                0.0,
                nodes[k],
                t / n as f64,
                &setup.tol,
            )
            .map_err(|e| e.to_string())?;
            m = fl.m * m;
            stats = Some(match stats {
                None => fl.stats,
                Some(s) => s.merge(&fl.stats),
            });
            let next = (k + 1) % n;
            let r = fl.y - nodes[next];
            let mut fp = fl.dp.expect("asked for");
            // The first node's w is omega_mr(p).
            if k == 0 {
                fp += fl.m.column(3) * dw_dp;
            }
            if next == 0 {
                fp[3] -= dw_dp;
            }
            for i in 0..4 {
                let row = 4 * k + i;
                f[row] = r[i];
                f_p[row] = fp[i];
                for j in 0..4 {
                    if let Some(c) = col(k, j) {
                        f_u[(row, c)] += fl.m[(i, j)];
                    }
                }
                if let Some(c) = col(next, i) {
                    f_u[(row, c)] -= 1.0;
                }
                f_u[(row, dim - 1)] = fl.f_end[i] / n as f64;
            }
        }
        let seen = (m, stats.expect("one segment at least"), nodes[0]);
        Ok((Eval { f, f_u, f_p }, Some(seen)))
    }

    fn info(&self, u: &DVector<f64>, p: f64) -> Result<OrbitInfo, String> {
        let sys = self.setup.sys(p)?;
        let nodes = self.nodes(&sys, u);
        let t = self.period(u);
        let n = self.segments;
        let mut m = Matrix4::identity();
        let mut stats: Option<OrbitStats> = None;
        for y in &nodes {
            let fl = flow(&sys, None, 0.0, *y, t / n as f64, &self.setup.tol)
                .map_err(|e| e.to_string())?;
            m = fl.m * m;
            stats = Some(match stats {
                None => fl.stats,
                Some(s) => s.merge(&fl.stats),
            });
        }
        self.info_seen(u, p, (m, stats.expect("one segment at least"), nodes[0]))
    }

    fn info_seen(
        &self,
        u: &DVector<f64>,
        _p: f64,
        (m, stats, first): (Matrix4<f64>, OrbitStats, State),
    ) -> Result<OrbitInfo, String> {
        let (mu, k) = trivial_index(&m);
        Ok(OrbitInfo {
            multipliers: mu,
            trivial: Some(k),
            period_s: self.period(u),
            stats,
            state: first,
            eigenvalues: vec![],
            torus: None,
        })
    }

    fn tests(&self, info: &OrbitInfo) -> Vec<f64> {
        orbit_tests(info, self.setup.tol.stick_speed_rad_s)
    }

    fn stable(&self, info: &OrbitInfo) -> Option<bool> {
        Some(info.stable())
    }
}
