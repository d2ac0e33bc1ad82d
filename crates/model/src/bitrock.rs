//! Bit-rock interaction: friction, direction factor, the Hareland-Rampersad
//! cutter areas (eqs. 5, 6), ROP (eqs. 7, 8), depth of cut (eq. 9) and a
//! k_c estimator.

use std::f64::consts::PI;

use crate::params::{Bit, FrictionLaw, Params, RopConstants};
use crate::units::{deg_to_rad, m_to_in};

/// The regularised direction factor `(2/pi) atan(eps w)`, in (-1, 1).
///
/// Where `|eps w| >= 64` (the bit faster than 6.4e-3 rad/s at the default
/// eps: every slip and smooth-drilling evaluation) it is `sign(z) - (2/pi)
/// atan(1/z)` with the arctangent of `u = 1/z` by its odd series through
/// `u^7` (the first term left out, `u^9/9`, is below 6e-18, under a
/// twentieth of the result's rounding): the same value to rounding (the
/// test below bounds the difference by 3e-16), at a division and four
/// multiply-adds instead of the library arctangent (a sixth of a case's
/// instructions, measured by callgrind on the paper's 1580 m point). In
/// stick (`|z| < 64`) the library arctangent.
#[inline]
pub fn direction_factor(eps_s_per_rad: f64, w_rad_s: f64) -> f64 {
    let z = eps_s_per_rad * w_rad_s;
    if z.abs() < 64.0 {
        return 2.0 / PI * z.atan();
    }
    let u = 1.0 / z;
    let u2 = u * u;
    let atan_u = u * (1.0 - u2 * (1.0 / 3.0 - u2 * (1.0 / 5.0 - u2 * (1.0 / 7.0))));
    1.0f64.copysign(z) - std::f64::consts::FRAC_2_PI * atan_u
}

/// Derivative of [`direction_factor`] with respect to w, s/rad.
pub fn direction_factor_dw(eps_s_per_rad: f64, w_rad_s: f64) -> f64 {
    let z = eps_s_per_rad * w_rad_s;
    2.0 / PI * eps_s_per_rad / (1.0 + z * z)
}

/// Magnitude of the friction coefficient at bit speed `w` (before the
/// direction factor), dimensionless, and its derivative with respect to w.
pub fn friction_magnitude(
    law: FrictionLaw,
    mu_e: f64,
    mu_d: f64,
    tau_s_per_rad: f64,
    w_rad_s: f64,
) -> (f64, f64) {
    let d = 1.0 + tau_s_per_rad * w_rad_s.abs();
    let decay = (mu_e - mu_d) / d;
    let ddecay = -(mu_e - mu_d) * tau_s_per_rad * w_rad_s.signum() / (d * d);
    match law {
        FrictionLaw::StribeckFloor => (mu_d + decay, ddecay),
        FrictionLaw::Printed => (decay, ddecay),
    }
}

/// Signed friction coefficient mu(w) (direction factor times magnitude).
pub fn friction_coefficient(p: &Params, w_rad_s: f64) -> f64 {
    let s = direction_factor(p.smoothing.eps_s_per_rad, w_rad_s);
    let (m, _) = friction_magnitude(
        p.laws.friction,
        p.bit_rock.mu_e,
        p.bit_rock.mu_d,
        p.smoothing.tau_s_per_rad,
        w_rad_s,
    );
    s * m
}

/// The common factor of eqs. 5 and 6 (m^2): the area of the circular
/// segment of a cutter of diameter d_c engaged to the height
/// `h = delta_c / cos(theta)`, before the `sin theta` (and `cos alpha`)
/// projections: `(d/2)^2 acos(1 - 2h/d) - (d/2 - h) sqrt(d h - h^2)`.
///
/// The printed eq. 5 has `sqrt((d h - h^2)(d h / 2))` for the second term,
/// which is not the segment's and gives areas ten times too large at the
/// paper's depths of cut; the geometric segment is used here (it reproduces
/// the model notes' 2 GPa check of eq. 4). Heights beyond the cutter are
/// clamped to the full cutter.
fn hr_segment_m2(cutter_diameter_m: f64, backrake_rad: f64, depth_of_cut_m: f64) -> f64 {
    let d = cutter_diameter_m;
    let h = (depth_of_cut_m / backrake_rad.cos()).clamp(0.0, d);
    let r = d / 2.0;
    r * r * (1.0 - h / r).acos() - (r - h) * (d * h - h * h).max(0.0).sqrt()
}

/// Projected area A_p of one cutter, eq. 5, m^2.
pub fn projected_area_m2(bit: &Bit, depth_of_cut_m: f64) -> f64 {
    let th = deg_to_rad(bit.backrake_deg);
    th.sin() * hr_segment_m2(bit.cutter_diameter_m, th, depth_of_cut_m)
}

/// Area in front of one cutter A_v, eq. 6, m^2.
pub fn front_area_m2(bit: &Bit, depth_of_cut_m: f64) -> f64 {
    deg_to_rad(bit.siderake_deg).cos() * projected_area_m2(bit, depth_of_cut_m)
}

/// Hareland-Rampersad ROP, eq. 7, **in field units** as the constant 14.14
/// requires: `ROP[ft/h] = 14.14 N_s RPM A_v[in^2] / d_h[in]`. Returned in
/// m/s. `omega_rpm` is the rotary speed in rpm.
pub fn rop_hareland_rampersad_m_per_s(bit: &Bit, depth_of_cut_m: f64, omega_rpm: f64) -> f64 {
    let a_v_in2 = m_to_in(m_to_in(front_area_m2(bit, depth_of_cut_m)));
    let d_h_in = m_to_in(2.0 * bit.radius_m);
    let ft_per_h = 14.14 * f64::from(bit.cutters) * omega_rpm * a_v_in2 / d_h_in;
    ft_per_h * crate::units::FOOT_M / 3600.0
}

/// ROP of eq. 8, m/s: `c1 F_b sqrt(omega) + c2`, floored at zero (a bit
/// below the threshold weight does not drill backwards).
pub fn rop_eq8_m_per_s(rop: &RopConstants, f_b_n: f64, omega_rad_s: f64) -> f64 {
    (rop.c1 * f_b_n * omega_rad_s.max(0.0).sqrt() + rop.c2_m_per_s).max(0.0)
}

/// Depth of cut per revolution, eq. 9, m: `2 pi ROP / omega`.
pub fn depth_of_cut_m(rop_m_per_s: f64, omega_rad_s: f64) -> f64 {
    2.0 * PI * rop_m_per_s / omega_rad_s
}

/// The Hareland-Rampersad k_c estimator, with the conversion the paper
/// omits (model notes item 6).
///
/// Eq. 4, `F_b / (N_s A_p)`, is a contact *stress* sigma (Pa), not a
/// stiffness. The stiffness that gives the same force at the same
/// penetration is the force per unit depth of cut: `k_c = F_b / delta_c`
/// (N/m), with delta_c from eqs. 8 and 9. Both are returned, so the chain is
/// visible: `k_c = sigma N_s A_p / delta_c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KcEstimate {
    /// Depth of cut from eqs. 8, 9, m.
    pub depth_of_cut_m: f64,
    /// Projected area of one cutter (eq. 5), m^2.
    pub projected_area_m2: f64,
    /// Eq. 4 as printed: contact stress, Pa.
    pub contact_stress_pa: f64,
    /// Stiffness `F_b / delta_c`, N/m.
    pub k_c_n_per_m: f64,
}

/// Estimates k_c from the operating point (F_b in N, omega in rad/s).
/// Returns `None` when eq. 8 predicts no penetration.
pub fn estimate_k_c(p: &Params, f_b_n: f64, omega_rad_s: f64) -> Option<KcEstimate> {
    let rop = rop_eq8_m_per_s(&p.rop, f_b_n, omega_rad_s);
    if rop <= 0.0 {
        return None;
    }
    let dc = depth_of_cut_m(rop, omega_rad_s);
    let ap = projected_area_m2(&p.bit, dc);
    Some(KcEstimate {
        depth_of_cut_m: dc,
        projected_area_m2: ap,
        contact_stress_pa: f_b_n / (f64::from(p.bit.cutters) * ap),
        k_c_n_per_m: f_b_n / dc,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::{klbf_to_n, rpm_to_rad_s};

    #[test]
    fn direction_factor_is_the_arctangent_to_rounding() {
        // Both branches and the switch at |z| = 64, over twelve decades of
        // z, both signs: within 3e-16 (about one rounding of a number near
        // 1) of the library arctangent.
        let mut worst = 0.0f64;
        for k in 0..=24_000 {
            let z = 10f64.powf(-1.0 + k as f64 * 12.0 / 24_000.0);
            for z in [z, -z, 64.0, -64.0, 64.0 - 1e-12] {
                let exact = 2.0 / PI * z.atan();
                worst = worst.max((direction_factor(1.0, z) - exact).abs());
            }
        }
        assert!(worst <= 3e-16, "worst difference {worst:e}");
    }

    #[test]
    fn eq8_gives_the_model_notes_values() {
        let p = Params::default();
        // 100 kN at 100 rpm: about 15 m/h.
        let rop = rop_eq8_m_per_s(&p.rop, 100e3, rpm_to_rad_s(100.0));
        assert!((rop * 3600.0 - 15.0).abs() < 0.3, "{}", rop * 3600.0);
        // 4.395 klbf at 163.1 rpm: delta_c about 0.33 mm.
        let w = rpm_to_rad_s(163.1);
        let dc = depth_of_cut_m(rop_eq8_m_per_s(&p.rop, klbf_to_n(4.395), w), w);
        assert!((dc - 3.3e-4).abs() < 0.1e-4, "{dc}");
    }

    #[test]
    fn k_c_estimator_reproduces_the_2_gpa_of_eq4() {
        // Model notes item 6: F_b = 19.5 kN, 13 mm cutter, 10 deg backrake,
        // delta_c = 0.33 mm gives about 2 GPa.
        let p = Params::default();
        let est = estimate_k_c(&p, klbf_to_n(4.395), rpm_to_rad_s(163.1)).unwrap();
        assert!(
            est.contact_stress_pa > 1.5e9 && est.contact_stress_pa < 2.6e9,
            "{est:?}"
        );
        // The stiffness reading: F_b / delta_c, about 5.9e7 N/m.
        let expect = klbf_to_n(4.395) / est.depth_of_cut_m;
        assert!((est.k_c_n_per_m / expect - 1.0).abs() < 1e-12);
        assert!(est.k_c_n_per_m > 1e7 && est.k_c_n_per_m < 1e8);
    }

    #[test]
    fn eq7_in_field_units_matches_a_hand_computation() {
        // 13 mm cutter, 10 deg back and side rake, delta_c = 0.33 mm:
        // A_v = cos 10 sin 10 (segment of height 0.335 mm) = 1.5823e-7 m^2
        // = 2.4526e-4 in^2; 14.14 * 65 * 163.1 rpm * A_v / 12.25 in = 3.0012 ft/h.
        let bit = Bit::default();
        assert!((front_area_m2(&bit, 3.3e-4) / 1.582_299_5e-7 - 1.0).abs() < 1e-6);
        let rop = rop_hareland_rampersad_m_per_s(&bit, 3.3e-4, 163.1);
        let ft_h = crate::units::m_per_s_to_ft_per_h(rop);
        assert!((ft_h - 3.001_248).abs() < 1e-5, "{ft_h}");
        // Linear in the rotary speed.
        let twice = rop_hareland_rampersad_m_per_s(&bit, 3.3e-4, 326.2);
        assert!((twice / rop - 2.0).abs() < 1e-12);
    }

    #[test]
    fn segment_area_limits() {
        let bit = Bit::default();
        assert!(projected_area_m2(&bit, 0.0).abs() < 1e-18);
        // Full cutter (delta_c = d_c cos theta): pi d^2/4 sin theta.
        let th = deg_to_rad(bit.backrake_deg);
        let full = projected_area_m2(&bit, bit.cutter_diameter_m * th.cos());
        // Half the cutter engaged: half the disc.
        let half = projected_area_m2(&bit, bit.cutter_diameter_m / 2.0 * th.cos());
        assert!((half / (full / 2.0) - 1.0).abs() < 1e-9);
        let expect = PI * bit.cutter_diameter_m.powi(2) / 4.0 * th.sin();
        assert!((full / expect - 1.0).abs() < 1e-9);
        assert!(front_area_m2(&bit, 1e-3) < projected_area_m2(&bit, 1e-3));
    }

    #[test]
    fn friction_resists_and_has_its_floor() {
        let mut p = Params::default();
        for w in [-5.0, -1e-3, 1e-3, 5.0] {
            assert!(friction_coefficient(&p, w) * w > 0.0);
        }
        // Far above the Stribeck speed the floor mu_d remains.
        let mu = friction_coefficient(&p, 1e4);
        assert!((mu - p.bit_rock.mu_d).abs() < 0.01);
        p.laws.friction = FrictionLaw::Printed;
        assert!(friction_coefficient(&p, 1e4) < 0.01);
    }

    #[test]
    fn friction_derivative_matches_finite_difference() {
        for w in [0.05, 0.7, 3.0, -2.0] {
            let (m0, dm) = friction_magnitude(FrictionLaw::StribeckFloor, 0.8, 0.5, 10.9, w);
            let h = 1e-7;
            let (m1, _) = friction_magnitude(FrictionLaw::StribeckFloor, 0.8, 0.5, 10.9, w + h);
            assert!(((m1 - m0) / h - dm).abs() < 1e-5 * dm.abs().max(1.0));
        }
    }
}
