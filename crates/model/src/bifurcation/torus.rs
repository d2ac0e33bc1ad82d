//! The lobed model's stick-slip as an invariant torus, for the core.
//!
//! With `s0 > 0` the equations depend on time through the surface the bit
//! rides on, `sin(n_b (theta + omega_mr t))`, of period `T_s = 2 pi /
//! (n_b omega_mr)`. A stick-slip cycle of the autonomous model (`s0 = 0`)
//! of period `T_c` then becomes a quasi-periodic motion on a 2-torus, and
//! the torus is an **invariant circle of the return map to the section
//! `w = omega_mr`** in the extended phase space `(x, v, theta, vartheta)`,
//! `vartheta = 2 pi t / T_s` the phase of the surface. The section is the
//! one the cycles are continued on; it is chosen over the stroboscopic map
//! of period `T_s` (the one steady rotation's forced orbit is a fixed point
//! of) because on it the circle is smooth: at `s0 = 0` it is the straight
//! line `(x*, v*, theta*, vartheta)` (one Fourier mode), and the lobes move
//! it by a few harmonics of `vartheta`, where on the stroboscopic map it
//! would be the whole stick-slip orbit, stick onset's kink and all, whose
//! Fourier series converges slowly (docs/continuation.md, "Tori").
//!
//! The circle `u(s) = (X(s), V(s), Theta(s), s + P(s))`, `s` in `[0, 2 pi)`,
//! with `X, V, Theta, P` trigonometric polynomials of degree `N`, held by
//! their values at `M = 2N + 1` points `s_j = 2 pi j / M`, is invariant
//! with rotation `rho` when the return from `u(s_j)` lands on `u(s_j +
//! rho)` (Jorba's and Schilder-Osinga-Vogt's invariance equation; COCO's
//! `tor` writes the same on the flow's torus). `rho` is kept lifted:
//! `rho / 2 pi` is the mean return time in surface periods, the
//! rotation number its fractional part. Each return is a shooting of
//! unknown time `T_j` in `segments` pieces (multiple shooting, as the
//! cycles), from `(X_j, V_j, Theta_j, omega_mr)` at `t = (s_j + P_j) T_s
//! / 2 pi`, ending on the section. The phase condition is `mean P = 0`
//! (it removes the circle's reparametrisation `s -> s + c`).
//!
//! Unknowns, point by point: `[X, V, Theta, P, T, nodes 1..segments]`
//! (`4 segments + 1`), then `rho`. Equations, point by point: the
//! segments' ends on the next node, the last one's `(x, v, theta)` on the
//! circle at `s_j + rho` and its `w` on the section, the surface phase
//! `P_j + 2 pi T_j / T_s = rho + P(s_j + rho)`; then the phase condition.
//!
//! **Normal stability** is that of the circle's linearised map: with
//! `DR_j` the return map's 4x4 Jacobian at `u(s_j)` (the shooting's block
//! with the nodes and the return time eliminated), the transfer operator
//! `v(s_j + rho) = DR_j v(s_j)` has its spectrum on circles of radius
//! `|lambda|` (Jorba 2001); it is the spectrum of `W(-rho) diag(DR_j)`,
//! `W(-rho)` the interpolation's shift back by `rho`. The `M` values
//! nearest the unit circle are the circle's own direction; the other
//! `3 M` make three groups, each given by its largest modulus, a real
//! "multiplier" per normal direction. A normal modulus through 1 is the
//! fold of tori (where the stable and the unstable one meet, the core
//! sees it turn) or a loss of normal stability.
//!
//! **Where the circle cannot be followed** (a resonance locks the motion
//! on the torus to a periodic orbit, the torus breaks or loses
//! smoothness), the Fourier coefficients of its upper third stop being
//! small: the point is refused with that reason once their size, in the
//! case's natural scales, passes `tail_tol`, and the branch ends there.

use std::f64::consts::PI;

use nalgebra::{Complex, DMatrix, DVector};

use super::flow::{OrbitStats, ParamShift, flow};
use super::palc::{Eval, Problem};
use super::problems::{OrbitInfo, Setup, TorusInfo};
use crate::system::{DrillString, State};

/// Test functions of the torus, in this order.
pub const TORUS_TESTS: [&str; 3] = ["normal_stability", "grazing", "stick_onset"];

/// The invariant circle of the return map to `w = omega_mr` (`s0 >= 0`).
#[derive(Debug, Clone)]
pub struct Torus {
    /// What the families share.
    pub setup: Setup,
    /// Points on the circle `M` (odd, 2N + 1).
    pub points: usize,
    /// Shooting segments of each return (>= 1).
    pub segments: usize,
    /// Largest Fourier tail (upper third of the modes, natural scales)
    /// of a circle accepted.
    pub tail_tol: f64,
}

/// Point `j`'s shooting without the circle: its residual rows and their
/// Jacobian in its own unknowns (`[X, V, Theta, P, T, nodes]`), the
/// parameter derivative, and what its flows did (what the corrector keeps
/// of an evaluation, [`Problem::Seen`]; its fields are the torus's own).
#[derive(Debug)]
pub struct Local {
    f: DVector<f64>,
    jac: DMatrix<f64>,
    fp: DVector<f64>,
    stats: OrbitStats,
}

/// The weight of node `s_l` at `s_l + x` in the trigonometric interpolant
/// through `m` equispaced points, `(1 + 2 sum_k cos k x) / m`, and its
/// derivative in `x`.
fn kernel(m: usize, x: f64) -> (f64, f64) {
    let n = (m - 1) / 2;
    let (mut d, mut dd) = (1.0, 0.0);
    for k in 1..=n {
        let kf = k as f64;
        d += 2.0 * (kf * x).cos();
        dd -= 2.0 * kf * (kf * x).sin();
    }
    (d / m as f64, dd / m as f64)
}

/// The state `(x, v, theta)` on a torus's invariant circle (its points
/// `(x, v, theta, vartheta)` as [`super::BranchPoint::circle`] holds them)
/// at the surface phase `vartheta` (rad, any lift): the trigonometric
/// interpolant at the `s` where `s + P(s) = vartheta`, found by Newton.
/// `None` for fewer than three points or where the phase does not wind
/// once round the circle (`1 + P'` not positive).
pub fn circle_at(circle: &[[f64; 4]], vartheta: f64) -> Option<[f64; 3]> {
    let m = circle.len();
    if m < 3 || m % 2 == 0 {
        return None;
    }
    let sj = |j: usize| 2.0 * PI * j as f64 / m as f64;
    let interp = |c: usize, s: f64| -> (f64, f64) {
        let (mut v, mut dv) = (0.0, 0.0);
        for (j, pt) in circle.iter().enumerate() {
            let val = if c == 3 { pt[3] - sj(j) } else { pt[c] };
            let (w, dw) = kernel(m, s - sj(j));
            v += w * val;
            dv += dw * val;
        }
        (v, dv)
    };
    let target = vartheta.rem_euclid(2.0 * PI);
    let mut s = target;
    for _ in 0..50 {
        let (p, dp) = interp(3, s);
        let g = (s + p - target + PI).rem_euclid(2.0 * PI) - PI;
        if 1.0 + dp <= 0.0 {
            return None;
        }
        let step = g / (1.0 + dp);
        s -= step;
        if step.abs() < 1e-14 {
            break;
        }
    }
    Some([interp(0, s).0, interp(1, s).0, interp(2, s).0])
}

impl Torus {
    fn block(&self) -> usize {
        4 * self.segments + 1
    }

    fn s(&self, j: usize) -> f64 {
        2.0 * PI * j as f64 / self.points as f64
    }

    /// The shift `W(rho)[j][l]` (the interpolant at `s_j + rho` from the
    /// value at `s_l`) and its derivative in `rho`.
    fn shift(&self, rho: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let m = self.points;
        let mut w = DMatrix::zeros(m, m);
        let mut dw = DMatrix::zeros(m, m);
        for j in 0..m {
            for l in 0..m {
                let (d, dd) = kernel(m, self.s(j) + rho - self.s(l));
                w[(j, l)] = d;
                dw[(j, l)] = dd;
            }
        }
        (w, dw)
    }

    /// The unknowns of the circle of a cycle of the autonomous model
    /// through `y0` on the section with period `t_c` (`sys` with `s0 =
    /// 0`): every point the cycle's section point, `P = 0`, the nodes
    /// along the cycle, `rho = 2 pi t_c / T_s`.
    pub fn from_cycle(
        &self,
        sys: &DrillString,
        y0: State,
        t_c: f64,
    ) -> Result<DVector<f64>, String> {
        let (b, n) = (self.block(), self.dim());
        let mut nodes = vec![y0];
        let mut y = y0;
        for _ in 1..self.segments {
            y = flow(
                sys,
                None,
                0.0,
                y,
                t_c / self.segments as f64,
                &self.setup.tol,
            )
            .map_err(|e| e.to_string())?
            .y;
            nodes.push(y);
        }
        let mut u = DVector::zeros(n);
        for j in 0..self.points {
            let o = j * b;
            u[o] = y0[0];
            u[o + 1] = y0[1];
            u[o + 2] = y0[2];
            u[o + 4] = t_c;
            for (k, nd) in nodes.iter().enumerate().skip(1) {
                for i in 0..4 {
                    u[o + 5 + 4 * (k - 1) + i] = nd[i];
                }
            }
        }
        u[n - 1] = 2.0 * PI * t_c / sys.surface_period_s();
        Ok(u)
    }

    /// The circle `u` collapsed onto its mean (every point its mean
    /// state, return time and nodes, `P = 0`), with the rotation its mean
    /// return time gives at `p`: a guess past a resonance.
    pub fn collapsed(&self, u: &DVector<f64>, p: f64) -> Result<DVector<f64>, String> {
        let (m, b, n) = (self.points, self.block(), self.dim());
        let mut g = DVector::zeros(n);
        for i in 0..b {
            let mean = (0..m).map(|j| u[j * b + i]).sum::<f64>() / m as f64;
            for j in 0..m {
                g[j * b + i] = if i == 3 { 0.0 } else { mean };
            }
        }
        let ts = self.setup.sys(p)?.surface_period_s();
        g[n - 1] = 2.0 * PI * g[4] / ts;
        Ok(g)
    }

    /// Point `j`'s shooting (with the parameter's derivative when `sys_p`
    /// is given, at the shift `dp`).
    fn local(
        &self,
        sys: &DrillString,
        sys_p: Option<(&DrillString, f64)>,
        u: &DVector<f64>,
        j: usize,
    ) -> Result<Local, String> {
        let (b, sg) = (self.block(), self.segments);
        let o = j * b;
        let w = sys.omega_rad_s;
        let ts = sys.surface_period_s();
        let (dw, dts) = match sys_p {
            Some((q, dp)) => ((q.omega_rad_s - w) / dp, (q.surface_period_s() - ts) / dp),
            None => (0.0, 0.0),
        };
        let tj = u[o + 4];
        if !(tj.is_finite() && tj > 0.0) {
            return Err(format!("return time {tj} s at point {j} of the circle"));
        }
        let phase = self.s(j) + u[o + 3];
        let h = tj / sg as f64;
        let node = |k: usize| -> State {
            if k == 0 {
                State::new(u[o], u[o + 1], u[o + 2], w)
            } else {
                let c = o + 5 + 4 * (k - 1);
                State::new(u[c], u[c + 1], u[c + 2], u[c + 3])
            }
        };
        let mut f = DVector::zeros(b);
        let mut jac = DMatrix::zeros(b, b);
        let mut fp = DVector::zeros(b);
        let mut stats: Option<OrbitStats> = None;
        for k in 0..sg {
            let y0 = node(k);
            let t0 = phase * ts / (2.0 * PI) + k as f64 * h;
            let shift = sys_p.map(|(q, dp)| ParamShift { sys: q, dp });
            let fl = flow(sys, shift, t0, y0, h, &self.setup.tol).map_err(|e| e.to_string())?;
            stats = Some(match stats {
                None => fl.stats,
                Some(s) => s.merge(&fl.stats),
            });
            // The end's derivative in the start time at a fixed duration.
            let g = fl.f_end - fl.m * sys.rhs(t0, &y0);
            let mut d_p = fl.dp.unwrap_or_else(State::zeros) + g * (phase / (2.0 * PI) * dts);
            if k == 0 {
                d_p += fl.m.column(3) * dw;
            }
            let r = 4 * k;
            for i in 0..4 {
                for c in 0..4 {
                    let col = if k == 0 {
                        (c < 3).then_some(c)
                    } else {
                        Some(5 + 4 * (k - 1) + c)
                    };
                    if let Some(col) = col {
                        jac[(r + i, col)] += fl.m[(i, c)];
                    }
                }
                jac[(r + i, 3)] += g[i] * ts / (2.0 * PI);
                jac[(r + i, 4)] += g[i] * k as f64 / sg as f64 + fl.f_end[i] / sg as f64;
                fp[r + i] = d_p[i];
            }
            if k + 1 < sg {
                let next = node(k + 1);
                for i in 0..4 {
                    f[r + i] = fl.y[i] - next[i];
                    jac[(r + i, 5 + 4 * k + i)] -= 1.0;
                }
            } else {
                // (x, v, theta) go to the circle (the caller subtracts it);
                // w ends on the section.
                for i in 0..3 {
                    f[r + i] = fl.y[i];
                }
                f[r + 3] = fl.y[3] - w;
                fp[r + 3] -= dw;
            }
        }
        let r = b - 1;
        f[r] = u[o + 3] + 2.0 * PI * tj / ts - u[u.len() - 1];
        jac[(r, 3)] = 1.0;
        jac[(r, 4)] = 2.0 * PI / ts;
        fp[r] = -2.0 * PI * tj / (ts * ts) * dts;
        Ok(Local {
            f,
            jac,
            fp,
            stats: stats.expect("one segment at least"),
        })
    }

    /// The return map's Jacobian in `(x, v, theta, P)` at point `j` from
    /// its shooting block: the nodes and the return time eliminated.
    fn return_jacobian(&self, l: &Local) -> Result<DMatrix<f64>, String> {
        let b = self.block();
        let sg = self.segments;
        // Constraint rows: the nodes' continuity and w on the section;
        // output rows: the last segment's (x, v, theta) and the phase.
        let cons: Vec<usize> = (0..4 * (sg - 1)).chain([4 * (sg - 1) + 3]).collect();
        let outs: Vec<usize> = (0..3).map(|i| 4 * (sg - 1) + i).chain([b - 1]).collect();
        let a: Vec<usize> = (0..4).collect();
        let z: Vec<usize> = (4..b).collect();
        let pick = |rows: &[usize], cols: &[usize]| {
            DMatrix::from_fn(rows.len(), cols.len(), |i, c| l.jac[(rows[i], cols[c])])
        };
        let cz = pick(&cons, &z);
        let ca = pick(&cons, &a);
        let x = cz
            .lu()
            .solve(&ca)
            .ok_or("singular return-time block (the return grazes the section)")?;
        Ok(pick(&outs, &a) - pick(&outs, &z) * x)
    }

    /// The circle's Fourier tail, refused past `tail_tol`.
    fn check_tail(&self, u: &DVector<f64>) -> Result<f64, String> {
        let tail = self.tail(u);
        if tail > self.tail_tol {
            return Err(format!(
                "the invariant circle's Fourier tail {tail:.2e} passed {:.0e} (a resonance, or the torus breaking or losing smoothness)",
                self.tail_tol
            ));
        }
        Ok(tail)
    }

    /// What is known of the circle `u` (Fourier tail `tail`) from its
    /// returns' flows `locals` (one per point, [`Torus::local`]): its
    /// normal stability, rotation, size and statistics.
    fn info_of(
        &self,
        sys: &DrillString,
        u: &DVector<f64>,
        tail: f64,
        locals: &[Local],
    ) -> Result<OrbitInfo, String> {
        let (m, b, n) = (self.points, self.block(), self.dim());
        let rho = u[n - 1];
        let mut stats: Option<OrbitStats> = None;
        let mut big = DMatrix::zeros(4 * m, 4 * m);
        let (back, _) = self.shift(-rho);
        let mut jacs = Vec::with_capacity(m);
        for l in locals {
            stats = Some(match stats {
                None => l.stats,
                Some(s) => s.merge(&l.stats),
            });
            jacs.push(self.return_jacobian(l)?);
        }
        for j in 0..m {
            for (q, dr) in jacs.iter().enumerate() {
                let wq = back[(j, q)];
                if wq == 0.0 {
                    continue;
                }
                for i in 0..4 {
                    for c in 0..4 {
                        big[(4 * j + i, 4 * q + c)] = wq * dr[(i, c)];
                    }
                }
            }
        }
        let mut mods: Vec<f64> = big.complex_eigenvalues().iter().map(|z| z.norm()).collect();
        // The circle's own direction: the M values nearest the unit circle.
        mods.sort_by(|a, b| a.ln().abs().total_cmp(&b.ln().abs()));
        let tangential = mods[..m].iter().copied().fold(0.0, f64::max);
        let mut normal: Vec<f64> = mods[m..].to_vec();
        normal.sort_by(|a, b| b.total_cmp(a));
        let mut multipliers = vec![Complex::new(tangential, 0.0)];
        multipliers.extend(normal.chunks(m).map(|g| Complex::new(g[0], 0.0)));
        let ts = sys.surface_period_s();
        let stats = stats.expect("one point at least");
        // The statistics cover every return once: a circuit of the circle
        // of total time sum T_j; the times stuck and off the rock as shares
        // of it are those of the torus (to the discretisation).
        let total: f64 = (0..m).map(|j| u[j * b + 4]).sum();
        let period = rho * ts / (2.0 * PI);
        let scale = period / total;
        let stats = OrbitStats {
            stick_time_s: stats.stick_time_s * scale,
            bounce_time_s: stats.bounce_time_s * scale,
            ..stats
        };
        Ok(OrbitInfo {
            multipliers,
            trivial: Some(0),
            period_s: period,
            stats,
            state: State::new(u[0], u[1], u[2], sys.omega_rad_s),
            eigenvalues: vec![],
            torus: Some(TorusInfo {
                surface_periods_per_return: rho / (2.0 * PI),
                size: self.size(u),
                fourier_tail: tail,
                circle: (0..m)
                    .map(|j| {
                        let o = j * b;
                        [u[o], u[o + 1], u[o + 2], self.s(j) + u[o + 3]]
                    })
                    .collect(),
            }),
        })
    }

    /// The circle's Fourier tail: the largest, over the components in the
    /// case's natural scales, of the summed moduli of its modes above
    /// two thirds of the degree.
    fn tail(&self, u: &DVector<f64>) -> f64 {
        let (m, b) = (self.points, self.block());
        let (sc, _) = self.setup.state_scale();
        let n = (m - 1) / 2;
        let from = (2 * n).div_ceil(3).max(1);
        let mut worst: f64 = 0.0;
        for c in 0..4 {
            let scale = if c < 3 { sc[c] } else { 1.0 };
            let mut t = 0.0;
            for k in from..=n {
                let mut z = Complex::new(0.0, 0.0);
                for j in 0..m {
                    z += Complex::from_polar(u[j * b + c], -(k as f64) * self.s(j));
                }
                t += 2.0 * z.norm() / m as f64;
            }
            worst = worst.max(t / scale);
        }
        worst
    }

    /// The circle's size: the RMS over its points of their distance from
    /// its mean, in the natural scales (`P` in rad).
    fn size(&self, u: &DVector<f64>) -> f64 {
        let (m, b) = (self.points, self.block());
        let (sc, _) = self.setup.state_scale();
        let mut sum = 0.0;
        for c in 0..4 {
            let scale = if c < 3 { sc[c] } else { 1.0 };
            let mean = (0..m).map(|j| u[j * b + c]).sum::<f64>() / m as f64;
            sum += (0..m)
                .map(|j| ((u[j * b + c] - mean) / scale).powi(2))
                .sum::<f64>();
        }
        (sum / m as f64).sqrt()
    }
}

impl Problem for Torus {
    type Info = OrbitInfo;
    /// Each point's return, as [`Torus::local`] gives it.
    type Seen = Vec<Local>;

    fn dim(&self) -> usize {
        self.points * self.block() + 1
    }

    fn scales(&self) -> (DVector<f64>, f64) {
        let (s, sc) = self.setup.state_scale();
        let sys = self.setup.sys(self.setup.p_start).expect("validated");
        let b = self.block();
        let t_scale = 2.0 * PI / sc.w_tors_rad_s;
        let mut v = DVector::zeros(self.dim());
        for j in 0..self.points {
            let o = j * b;
            for i in 0..3 {
                v[o + i] = s[i];
            }
            v[o + 3] = 1.0;
            v[o + 4] = t_scale;
            for k in 1..self.segments {
                for i in 0..4 {
                    v[o + 5 + 4 * (k - 1) + i] = s[i];
                }
            }
        }
        let n = self.dim();
        v[n - 1] = 2.0 * PI * t_scale / sys.surface_period_s();
        (v, self.setup.p_scale)
    }

    fn residual_scales(&self) -> DVector<f64> {
        let (s, _) = self.setup.state_scale();
        let b = self.block();
        DVector::from_fn(self.dim(), |r, _| {
            let k = r % b;
            if r == self.dim() - 1 || k == b - 1 {
                1.0
            } else {
                s[k % 4]
            }
        })
    }

    /// The returns' flows are those [`Problem::info`] integrates (the
    /// parameter's derivative column does not enter the steps' control).
    fn eval_seen(&self, u: &DVector<f64>, p: f64) -> Result<(Eval, Option<Vec<Local>>), String> {
        let sys = self.setup.sys(p)?;
        let dp = self.setup.dp();
        let sys_p = self.setup.sys(p + dp)?;
        let (m, b, n) = (self.points, self.block(), self.dim());
        let rho = u[n - 1];
        let (w, dw) = self.shift(rho);
        let mut f = DVector::zeros(n);
        let mut f_u = DMatrix::zeros(n, n);
        let mut f_p = DVector::zeros(n);
        let last = 4 * (self.segments - 1);
        let mut locals = Vec::with_capacity(m);
        for j in 0..m {
            let o = j * b;
            let l = self.local(&sys, Some((&sys_p, dp)), u, j)?;
            f.rows_mut(o, b).copy_from(&l.f);
            f_u.view_mut((o, o), (b, b)).copy_from(&l.jac);
            f_p.rows_mut(o, b).copy_from(&l.fp);
            // The circle at s_j + rho: (x, v, theta) and the phase P.
            for (row, c) in [(last, 0), (last + 1, 1), (last + 2, 2), (b - 1, 3)] {
                let (mut at, mut d_at) = (0.0, 0.0);
                for q in 0..m {
                    at += w[(j, q)] * u[q * b + c];
                    d_at += dw[(j, q)] * u[q * b + c];
                    f_u[(o + row, q * b + c)] -= w[(j, q)];
                }
                f[o + row] -= at;
                f_u[(o + row, n - 1)] -= d_at;
            }
            f_u[(o + b - 1, n - 1)] -= 1.0;
            f[n - 1] += u[o + 3] / m as f64;
            f_u[(n - 1, o + 3)] = 1.0 / m as f64;
            locals.push(l);
        }
        Ok((Eval { f, f_u, f_p }, Some(locals)))
    }

    fn info(&self, u: &DVector<f64>, p: f64) -> Result<OrbitInfo, String> {
        let tail = self.check_tail(u)?;
        let sys = self.setup.sys(p)?;
        let locals = (0..self.points)
            .map(|j| self.local(&sys, None, u, j))
            .collect::<Result<Vec<_>, _>>()?;
        self.info_of(&sys, u, tail, &locals)
    }

    fn info_seen(&self, u: &DVector<f64>, p: f64, locals: Vec<Local>) -> Result<OrbitInfo, String> {
        let tail = self.check_tail(u)?;
        self.info_of(&self.setup.sys(p)?, u, tail, &locals)
    }

    fn tests(&self, info: &OrbitInfo) -> Vec<f64> {
        let normal = info
            .nontrivial()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        vec![
            normal - 1.0,
            info.stats.gap_min_m,
            info.stats.w_min_rad_s - self.setup.tol.stick_speed_rad_s,
        ]
    }

    fn stable(&self, info: &OrbitInfo) -> Option<bool> {
        Some(info.stable())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_interpolation_shift_moves_a_trigonometric_polynomial_exactly() {
        // u(s) = 0.3 + cos 2s - 0.5 sin 5s at 11 points (degree 5), shifted
        // by 0.7: the interpolant at s_j + 0.7 is u there to round-off, and
        // its derivative in rho is u'.
        let m = 11;
        let u = |s: f64| 0.3 + (2.0 * s).cos() - 0.5 * (5.0 * s).sin();
        let du = |s: f64| -2.0 * (2.0 * s).sin() - 2.5 * (5.0 * s).cos();
        let s = |j: usize| 2.0 * PI * j as f64 / m as f64;
        for j in 0..m {
            let (mut at, mut d_at) = (0.0, 0.0);
            for l in 0..m {
                let (w, dw) = kernel(m, s(j) + 0.7 - s(l));
                at += w * u(s(l));
                d_at += dw * u(s(l));
            }
            assert!((at - u(s(j) + 0.7)).abs() < 1e-13, "{j}");
            assert!((d_at - du(s(j) + 0.7)).abs() < 1e-12, "{j}");
        }
    }
}
