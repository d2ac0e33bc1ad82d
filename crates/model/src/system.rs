//! The equations of motion (eqs. 1 to 13), compiled for one case.
//!
//! State `y = (x, v, theta, w)`: bit axial displacement x (m, 0 at first
//! contact, positive into the rock), its velocity v (m/s), the twist
//! `theta = phi - phi_mr` (rad; phi the bit angle, `phi_mr = phi_mr0 + omega_mr
//! t` the rotary table) and the bit speed `w = phi'` (rad/s). The twist is
//! integrated instead of phi so that error control sees a bounded quantity;
//! `phi = theta + phi_mr` is recovered exactly.
//!
//! ```text
//! m_a x'' + c_a x' + k_a x = F_0 - WOB
//! I_t w'  + c_t w  + k_t theta = -TOB
//! g   = x - s0 sin(n_b phi)
//! WOB = k_c g                       for g >= eta
//!     = k_c (g + eta)^2 / (4 eta)   for |g| < eta   (C1 blend; or printed)
//!     = 0                           for g <= -eta
//! TOB = WOB (2/3 r_h mu(w) + zeta sqrt(r_h delta_c) s(w))
//! ```
//! with `s(w) = (2/pi) atan(eps w)` and `mu(w) = s(w) m(w)` the friction law.

use nalgebra::{Matrix4, Vector4};

use crate::bitrock::{
    depth_of_cut_m, direction_factor, direction_factor_dw, friction_magnitude, rop_eq8_m_per_s,
};
use crate::params::{
    ContactBand, CuttingTorque, DepthOfCut, FrictionLaw, Params, TorsionalDamping,
};
use crate::string::StringProperties;

/// State vector `(x [m], v [m/s], theta [rad], w [rad/s])`.
pub type State = Vector4<f64>;

/// Forces at the bit at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BitForces {
    /// Gap function `g = x - s0 sin(n_b phi)`, m (contact for g > 0).
    pub gap_m: f64,
    /// Weight on bit, N.
    pub wob_n: f64,
    /// Torque on bit, N m (positive resists positive rotation).
    pub tob_n_m: f64,
}

/// The natural scales of a case ([`DrillString::scales`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    /// Static penetration `|x_s|`, m (at least 1e-9).
    pub x_s_m: f64,
    /// In-contact axial frequency `sqrt((k_a + k_c) / m_a)`, rad/s.
    pub w_axial_rad_s: f64,
    /// Torsional frequency `sqrt(k_t / I_t)`, rad/s.
    pub w_tors_rad_s: f64,
    /// Static wind-up `|theta|` of steady rotation, rad (at least 1e-6).
    pub wind_up_rad: f64,
}

impl Scales {
    /// The state scale `(x_s, x_s w_axial, wind-up, omega)`: distances in
    /// it are relative to the static penetration, its rate, the wind-up and
    /// the table speed.
    pub fn state(&self, omega_rad_s: f64) -> State {
        State::new(
            self.x_s_m,
            self.x_s_m * self.w_axial_rad_s,
            self.wind_up_rad,
            omega_rad_s,
        )
    }

    /// The deviations from steady rotation that reach one of the model's
    /// nonlinearities, `(x_s, x_s w_axial, omega / w_tors, omega)`: the
    /// penetration (the bit leaves the rock), its rate, the twist whose
    /// torsional oscillation stops the bit, and the table speed (the bit
    /// stops). [`Self::state`] with the twist's nonlinear scale instead of
    /// the static wind-up (a resolution).
    pub fn nonlinearity(&self, omega_rad_s: f64) -> State {
        State::new(
            self.x_s_m,
            self.x_s_m * self.w_axial_rad_s,
            omega_rad_s / self.w_tors_rad_s,
            omega_rad_s,
        )
    }
}

/// All constants of the right-hand side of one case, precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct DrillString {
    /// Lumped string properties at the case's depth.
    pub props: StringProperties,
    /// Axial damping, N s/m.
    pub c_a_n_s_per_m: f64,
    /// Torsional damping, N m s/rad.
    pub c_t_n_m_s_per_rad: f64,
    /// Static axial pre-load F_0 = F_b (1 + k_a/k_c), N.
    pub f_0_n: f64,
    /// Rotary speed, rad/s.
    pub omega_rad_s: f64,
    /// Table angle at t = 0, rad.
    pub phi_mr0: f64,
    /// Rock stiffness, N/m.
    pub k_c_n_per_m: f64,
    /// Surface amplitude, m.
    pub s0_m: f64,
    /// Peaks per revolution.
    pub n_b: f64,
    /// Band half-width, m.
    pub eta_m: f64,
    /// Friction arm 2/3 r_h, m.
    pub r_f_m: f64,
    /// Cutting arm zeta sqrt(r_h delta_c), m.
    pub r_cut_m: f64,
    /// eps, s/rad.
    pub eps_s_per_rad: f64,
    /// tau, s/rad.
    pub tau_s_per_rad: f64,
    /// Static friction coefficient.
    pub mu_e: f64,
    /// Dynamic friction coefficient.
    pub mu_d: f64,
    /// Friction law.
    pub friction: FrictionLaw,
    /// Contact band.
    pub contact: ContactBand,
    /// Cutting torque form.
    pub cutting: CuttingTorque,
    /// Depth of cut used in the cutting torque, m.
    pub delta_c_m: f64,
    /// 1 / m_a, 1/kg, and 1 / I_t, 1/(kg m^2): the right-hand side multiplies.
    inv_m: f64,
    inv_i: f64,
}

/// How the constants of the right-hand side move with a parameter that
/// moves the rotary speed only ([`DrillString::speed_rates`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedRates {
    /// d omega_mr / dp, rad/s per the parameter's unit.
    pub omega_rad_s_per_p: f64,
    /// d r_cut / dp (the depth of cut follows the speed), m per unit.
    pub r_cut_m_per_p: f64,
}

/// The right-hand side and Jacobian at a point with the slopes its
/// derivatives in time and speed are made of.
struct Linearised {
    f: State,
    j: Matrix4<f64>,
    dg_dth: f64,
    dwob_dg: f64,
    dtob_dg: f64,
    /// The cutting weight times its direction factor (`TOB`'s slope in
    /// the cutting arm).
    wc_cut: f64,
}

/// Weights of the friction and cutting terms as functions of the gap, and
/// their slopes: TOB = wf(g) r_f mu(w) + wc(g) r_cut s(w).
struct Weights {
    wob: f64,
    dwob: f64,
    wf: f64,
    dwf: f64,
    wc: f64,
    dwc: f64,
}

impl DrillString {
    /// Compiles a validated parameter set. `phi_mr0_rad` is the table angle at
    /// t = 0 (continuation keeps the surface phase).
    pub fn new(p: &Params, phi_mr0_rad: f64) -> Self {
        let props = StringProperties::at_depth(&p.string, p.operating.depth_m);
        let omega = p.operating.omega_mr_rad_s;
        let delta_c_m = match p.laws.depth_of_cut {
            DepthOfCut::RopEq8 => {
                depth_of_cut_m(rop_eq8_m_per_s(&p.rop, p.operating.f_b_n, omega), omega)
            }
            DepthOfCut::Fixed => p.bit.fixed_depth_of_cut_m,
        };
        let k_c = p.formation.k_c_n_per_m;
        Self {
            props,
            c_a_n_s_per_m: p.damping.c_a_n_s_per_m,
            c_t_n_m_s_per_rad: match p.laws.torsional_damping {
                TorsionalDamping::Absolute => p.damping.c_t_n_m_s_per_rad,
                TorsionalDamping::CriticalFraction => {
                    p.damping.c_t_critical_fraction
                        * 2.0
                        * (props.k_t_n_m_per_rad * props.i_t_kg_m2).sqrt()
                }
            },
            f_0_n: p.operating.f_b_n * (1.0 + props.k_a_n_per_m / k_c),
            omega_rad_s: omega,
            phi_mr0: phi_mr0_rad,
            k_c_n_per_m: k_c,
            s0_m: p.formation.s0_m,
            n_b: f64::from(p.formation.n_b),
            eta_m: p.smoothing.eta_m,
            r_f_m: 2.0 / 3.0 * p.bit.radius_m,
            r_cut_m: p.bit_rock.zeta * (p.bit.radius_m * delta_c_m).sqrt(),
            eps_s_per_rad: p.smoothing.eps_s_per_rad,
            tau_s_per_rad: p.smoothing.tau_s_per_rad,
            mu_e: p.bit_rock.mu_e,
            mu_d: p.bit_rock.mu_d,
            friction: p.laws.friction,
            contact: p.laws.contact,
            cutting: p.laws.cutting,
            delta_c_m,
            inv_m: 1.0 / props.m_a_kg,
            inv_i: 1.0 / props.i_t_kg_m2,
        }
    }

    /// The surface period `2 pi / (n_b omega_mr)`, s: one lobe of the
    /// surface profile passing under a cutter, the period of the forced
    /// response (and of steady rotation's orbit).
    pub fn surface_period_s(&self) -> f64 {
        2.0 * std::f64::consts::PI / (self.n_b * self.omega_rad_s).abs().max(1e-12)
    }

    /// Rotary-table angle at time t, rad.
    #[inline]
    pub fn phi_mr(&self, t: f64) -> f64 {
        self.phi_mr0 + self.omega_rad_s * t
    }

    /// Bit angle phi at time t for state y, rad.
    #[inline]
    pub fn phi(&self, t: f64, y: &State) -> f64 {
        y[2] + self.phi_mr(t)
    }

    /// Gap `g = x - s0 sin(n_b phi)`, m.
    #[inline]
    pub fn gap(&self, t: f64, y: &State) -> f64 {
        y[0] - self.s0_m * (self.n_b * self.phi(t, y)).sin()
    }

    /// The gap and its rate `g' = x' - s0 n_b cos(n_b phi) w` at (t, y).
    #[inline]
    pub fn gap_and_rate(&self, t: f64, y: &State) -> (f64, f64) {
        let (sn, cs) = (self.n_b * self.phi(t, y)).sin_cos();
        (
            y[0] - self.s0_m * sn,
            y[1] - self.s0_m * self.n_b * cs * y[3],
        )
    }

    #[inline]
    fn weights(&self, g: f64) -> Weights {
        let (k, e) = (self.k_c_n_per_m, self.eta_m);
        if g >= e {
            let w = k * g;
            Weights {
                wob: w,
                dwob: k,
                wf: w,
                dwf: k,
                wc: w,
                dwc: k,
            }
        } else if g <= -e {
            Weights {
                wob: 0.0,
                dwob: 0.0,
                wf: 0.0,
                dwf: 0.0,
                wc: 0.0,
                dwc: 0.0,
            }
        } else {
            match self.contact {
                ContactBand::C1Blend => {
                    let w = k * (g + e) * (g + e) / (4.0 * e);
                    let dw = k * (g + e) / (2.0 * e);
                    Weights {
                        wob: w,
                        dwob: dw,
                        wf: w,
                        dwf: dw,
                        wc: w,
                        dwc: dw,
                    }
                }
                ContactBand::Printed => Weights {
                    wob: k * (g + e),
                    dwob: k,
                    wf: k * e,
                    dwf: 0.0,
                    wc: k * (g + e) / 2.0,
                    dwc: k / 2.0,
                },
            }
        }
    }

    /// Friction coefficient mu(w) and the cutting direction factor, with
    /// their derivatives in w.
    #[inline]
    fn speed_terms(&self, w: f64) -> (f64, f64, f64, f64) {
        let s = direction_factor(self.eps_s_per_rad, w);
        let ds = direction_factor_dw(self.eps_s_per_rad, w);
        let (m, dm) =
            friction_magnitude(self.friction, self.mu_e, self.mu_d, self.tau_s_per_rad, w);
        let (c, dc) = match self.cutting {
            CuttingTorque::Regularised => (s, ds),
            CuttingTorque::Printed => (1.0, 0.0),
        };
        (s * m, ds * m + s * dm, c, dc)
    }

    /// WOB, TOB and gap at (t, y).
    #[inline]
    pub fn forces(&self, t: f64, y: &State) -> BitForces {
        let g = self.gap(t, y);
        let wt = self.weights(g);
        let (mu, _, c, _) = self.speed_terms(y[3]);
        BitForces {
            gap_m: g,
            wob_n: wt.wob,
            tob_n_m: wt.wf * self.r_f_m * mu + wt.wc * self.r_cut_m * c,
        }
    }

    /// The right-hand side y' = f(t, y).
    #[inline(always)]
    pub fn rhs(&self, t: f64, y: &State) -> State {
        let p = &self.props;
        let f = self.forces(t, y);
        Vector4::new(
            y[1],
            (self.f_0_n - self.c_a_n_s_per_m * y[1] - p.k_a_n_per_m * y[0] - f.wob_n) * self.inv_m,
            y[3] - self.omega_rad_s,
            (-self.c_t_n_m_s_per_rad * y[3] - p.k_t_n_m_per_rad * y[2] - f.tob_n_m) * self.inv_i,
        )
    }

    /// WOB (N) and TOB (N m) recovered from the state and its rate through
    /// the equations of motion (the inverse of [`DrillString::rhs`]):
    /// `WOB = F_0 - c_a x' - k_a x - m x''` and `TOB = -c_t w - k_t theta -
    /// I w'`. Exact, up to rounding, when `f` is the right-hand side at `y`;
    /// observers use it at interpolated points with the interpolant's rate,
    /// which needs neither the sine of the profile nor the friction law.
    #[inline]
    pub fn forces_from_motion(&self, y: &State, f: &State) -> (f64, f64) {
        let p = &self.props;
        (
            self.f_0_n - self.c_a_n_s_per_m * y[1] - p.k_a_n_per_m * y[0] - p.m_a_kg * f[1],
            -self.c_t_n_m_s_per_rad * y[3] - p.k_t_n_m_per_rad * y[2] - p.i_t_kg_m2 * f[3],
        )
    }

    /// An upper bound of the stiffness rate `|d w' / d w|` at (t, y), 1/s:
    /// the torsional row's diagonal of the Jacobian, which the friction's
    /// direction factor makes about `1e4 1/s` in stick and small elsewhere.
    /// The contact weights are bounded with the gap's upper bound `x + s0`
    /// (no sine) and the direction factor by 1 (no arctangent), so it costs
    /// a few multiplications.
    #[inline]
    pub fn stiff_rate(&self, _t: f64, y: &State) -> f64 {
        let w = y[3];
        let wt = self.weights(y[0] + self.s0_m);
        let ds = direction_factor_dw(self.eps_s_per_rad, w).abs();
        let (m, dm) =
            friction_magnitude(self.friction, self.mu_e, self.mu_d, self.tau_s_per_rad, w);
        // |d(s m)/dw| <= |ds| m + |dm| since |s| <= 1.
        let dmu = ds * m.abs() + dm.abs();
        let dc = match self.cutting {
            CuttingTorque::Regularised => ds,
            CuttingTorque::Printed => 0.0,
        };
        (self.c_t_n_m_s_per_rad + wt.wf * self.r_f_m * dmu + wt.wc * self.r_cut_m * dc) * self.inv_i
    }

    /// The right-hand side together with its analytic Jacobian `df/dy` and
    /// time derivative `df/dt`.
    pub fn rhs_jac(&self, t: f64, y: &State) -> (State, Matrix4<f64>, State) {
        let d = self.linearised(t, y);
        let dg_dt = d.dg_dth * self.omega_rad_s;
        let ft = Vector4::new(
            0.0,
            -d.dwob_dg * dg_dt / self.props.m_a_kg,
            0.0,
            -d.dtob_dg * dg_dt / self.props.i_t_kg_m2,
        );
        (d.f, d.j, ft)
    }

    /// The right-hand side and its analytic Jacobian `df/dy`, without the
    /// time derivative [`DrillString::rhs_jac`] adds (its two divisions
    /// were paid at every stage of every shooting, which drops it).
    #[inline(always)]
    pub fn rhs_and_jac(&self, t: f64, y: &State) -> (State, Matrix4<f64>) {
        let d = self.linearised(t, y);
        (d.f, d.j)
    }

    /// Whether `moved` (this case at a parameter `dp` away) differs from
    /// it only in the rotary speed and what follows from the speed (the
    /// depth of cut, so the cutting arm), and if so how fast those move
    /// with the parameter: the derivative of the right-hand side in it is
    /// then [`DrillString::rhs_jac_dp`]'s, without a second right-hand side.
    pub fn speed_rates(&self, moved: &DrillString, dp: f64) -> Option<SpeedRates> {
        let mut only_speed = moved.clone();
        only_speed.omega_rad_s = self.omega_rad_s;
        only_speed.r_cut_m = self.r_cut_m;
        only_speed.delta_c_m = self.delta_c_m;
        (only_speed == *self && dp != 0.0).then(|| SpeedRates {
            omega_rad_s_per_p: (moved.omega_rad_s - self.omega_rad_s) / dp,
            r_cut_m_per_p: (moved.r_cut_m - self.r_cut_m) / dp,
        })
    }

    /// The right-hand side, its Jacobian `df/dy` and its derivative in a
    /// parameter that moves the constants at `rates` (a rotary speed): with
    /// the table angle `phi = theta + phi_mr0 + omega t`, the gap moves by
    /// `dg/dtheta t d omega`, the torsional row by `-d omega`, and the
    /// torque on bit by the cutting arm's rate as well.
    #[inline(always)]
    pub fn rhs_jac_dp(
        &self,
        t: f64,
        y: &State,
        rates: &SpeedRates,
    ) -> (State, Matrix4<f64>, State) {
        let d = self.linearised(t, y);
        let d_omega = rates.omega_rad_s_per_p;
        let dg = d.dg_dth * t * d_omega;
        let fp = Vector4::new(
            0.0,
            -d.dwob_dg * dg * self.inv_m,
            -d_omega,
            -(d.dtob_dg * dg + d.wc_cut * rates.r_cut_m_per_p) * self.inv_i,
        );
        (d.f, d.j, fp)
    }

    /// The right-hand side, its Jacobian and the slopes its derivatives in
    /// time and in the rotary speed are made of.
    #[inline(always)]
    fn linearised(&self, t: f64, y: &State) -> Linearised {
        let p = &self.props;
        let phi = self.phi(t, y);
        let (sn, cs) = (self.n_b * phi).sin_cos();
        let g = y[0] - self.s0_m * sn;
        // dg/dtheta (phi = theta + phi_mr0 + omega t).
        let dg_dth = -self.s0_m * self.n_b * cs;
        let wt = self.weights(g);
        let (mu, dmu, c, dc) = self.speed_terms(y[3]);
        let tob = wt.wf * self.r_f_m * mu + wt.wc * self.r_cut_m * c;
        let dtob_dg = wt.dwf * self.r_f_m * mu + wt.dwc * self.r_cut_m * c;
        let dtob_dw = wt.wf * self.r_f_m * dmu + wt.wc * self.r_cut_m * dc;
        let (m, i) = (p.m_a_kg, p.i_t_kg_m2);
        let f = Vector4::new(
            y[1],
            (self.f_0_n - self.c_a_n_s_per_m * y[1] - p.k_a_n_per_m * y[0] - wt.wob) * self.inv_m,
            y[3] - self.omega_rad_s,
            (-self.c_t_n_m_s_per_rad * y[3] - p.k_t_n_m_per_rad * y[2] - tob) * self.inv_i,
        );
        #[rustfmt::skip]
        let j = Matrix4::new(
            0.0, 1.0, 0.0, 0.0,
            (-p.k_a_n_per_m - wt.dwob) / m, -self.c_a_n_s_per_m / m, -wt.dwob * dg_dth / m, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -dtob_dg / i, 0.0, (-p.k_t_n_m_per_rad - dtob_dg * dg_dth) / i, (-self.c_t_n_m_s_per_rad - dtob_dw) / i,
        );
        Linearised {
            f,
            j,
            dg_dth,
            dwob_dg: wt.dwob,
            dtob_dg,
            wc_cut: wt.wc * c,
        }
    }

    /// Kinetic plus elastic energy of the string relative to the table, J:
    /// `m v^2/2 + k_a x^2/2 + I w^2/2 + k_t theta^2/2`.
    pub fn energy_j(&self, y: &State) -> f64 {
        let p = &self.props;
        0.5 * (p.m_a_kg * y[1] * y[1]
            + p.k_a_n_per_m * y[0] * y[0]
            + p.i_t_kg_m2 * y[3] * y[3]
            + p.k_t_n_m_per_rad * y[2] * y[2])
    }

    /// The twist of steady rotation, rad (negative: the table leads): the
    /// string wound up to `k_t theta = -(TOB(x_s, omega_mr) + c_t omega_mr)`,
    /// the torque on bit evaluated at t = 0 (this system's table angle).
    pub fn static_twist_rad(&self) -> f64 {
        let w = self.omega_rad_s;
        let y = State::new(self.static_x_m(), 0.0, 0.0, w);
        let tob = self.forces(0.0, &y).tob_n_m;
        -(tob + self.c_t_n_m_s_per_rad * w) / self.props.k_t_n_m_per_rad
    }

    /// The natural scales of the case: what the settling section, the
    /// shooting and the Lyapunov test measure distances in, and the step cap.
    pub fn scales(&self) -> Scales {
        let p = &self.props;
        Scales {
            x_s_m: self.static_x_m().abs().max(1e-9),
            w_axial_rad_s: ((p.k_a_n_per_m + self.k_c_n_per_m) / p.m_a_kg).sqrt(),
            w_tors_rad_s: (p.k_t_n_m_per_rad / p.i_t_kg_m2).sqrt(),
            wind_up_rad: self.static_twist_rad().abs().max(1e-6),
        }
    }

    /// Static axial equilibrium `x_s = F_b / k_c`, m (WOB = F_b without
    /// rotation, model notes item 5).
    pub fn static_x_m(&self) -> f64 {
        (self.f_0_n) / (self.props.k_a_n_per_m + self.k_c_n_per_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jac_fd_check(p: &Params, t: f64, y: State) {
        let s = DrillString::new(p, 0.3);
        let (f, j, ft) = s.rhs_jac(t, &y);
        assert_eq!(f, s.rhs(t, &y));
        assert_eq!(s.rhs_and_jac(t, &y), (f, j));
        for k in 0..4 {
            let typical = [1e-4, 1e-3, 1.0, 1.0][k];
            let h = 1e-6 * y[k].abs().max(typical);
            let mut yp = y;
            yp[k] += h;
            let mut ym = y;
            ym[k] -= h;
            let col = (s.rhs(t, &yp) - s.rhs(t, &ym)) / (2.0 * h);
            for r in 0..4 {
                let scale = j[(r, k)].abs().max(1e-3 * j.column(k).amax()).max(1e-12);
                assert!(
                    (col[r] - j[(r, k)]).abs() < 1e-4 * scale,
                    "J[{r},{k}] = {} vs fd {} at {y:?}",
                    j[(r, k)],
                    col[r]
                );
            }
        }
        let h = 1e-6;
        let fdt = (s.rhs(t + h, &y) - s.rhs(t - h, &y)) / (2.0 * h);
        for r in 0..4 {
            assert!(
                (fdt[r] - ft[r]).abs() < 1e-4 * ft[r].abs().max(1e-6),
                "ft[{r}]"
            );
        }
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        let mut p = Params::default();
        p.formation.s0_m = 1e-3;
        // In contact, turning; in contact, creeping; in the band; off contact.
        let x_s = p.operating.f_b_n / p.formation.k_c_n_per_m;
        for y in [
            Vector4::new(x_s, 1e-3, -2.0, 15.0),
            Vector4::new(x_s, -1e-3, -2.0, 2e-5),
            Vector4::new(1e-3 + 0.3e-6, 0.0, 0.1, 5.0),
            Vector4::new(-5e-3, 0.0, -1.0, 3.0),
        ] {
            jac_fd_check(&p, 1.7, y);
            p.laws.contact = ContactBand::Printed;
            jac_fd_check(&p, 1.7, y);
            p.laws.contact = ContactBand::C1Blend;
        }
    }

    #[test]
    fn c1_blend_is_continuous_at_both_edges() {
        let p = Params::default();
        let s = DrillString::new(&p, 0.0);
        let e = s.eta_m;
        for g in [e, -e] {
            let a = s.weights(g - 1e-15);
            let b = s.weights(g + 1e-15);
            assert!((a.wob - b.wob).abs() < 1e-6 * s.k_c_n_per_m * e);
            assert!((a.dwob - b.dwob).abs() < 1e-6 * s.k_c_n_per_m);
        }
    }

    #[test]
    fn static_state_has_wob_equal_to_f_b() {
        let p = Params::default();
        let s = DrillString::new(&p, 0.0);
        let y = Vector4::new(s.static_x_m(), 0.0, 0.0, 0.0);
        let f = s.forces(0.0, &y);
        assert!((f.wob_n / p.operating.f_b_n - 1.0).abs() < 1e-12);
        assert!(s.rhs(0.0, &y)[1].abs() < 1e-12);
    }
}
