//! Drill-string properties against depth, from geometry.
//!
//! The BHA is a rigid lumped mass and inertia; the drill pipe (length
//! `L_p = depth - l_BHA`) gives the stiffness and a lumped fraction of its
//! mass and inertia (1/3 for a uniform rod):
//!
//! ```text
//! k_a = E A_p / L_p        k_t = G J_p / L_p
//! m_a = m_BHA + f rho A_p L_p      I_t = I_BHA + f rho J_p L_p
//! ```

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::params::StringGeometry;

/// Lumped properties of the string at one depth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StringProperties {
    /// Drill-pipe length, m.
    pub pipe_length_m: f64,
    /// Axial stiffness k_a, N/m.
    pub k_a_n_per_m: f64,
    /// Torsional stiffness k_t, N m/rad.
    pub k_t_n_m_per_rad: f64,
    /// Axial mass m_a, kg.
    pub m_a_kg: f64,
    /// Torsional inertia I_t, kg m^2.
    pub i_t_kg_m2: f64,
}

/// Cross-section area of a tube, m^2.
pub fn tube_area_m2(outer_m: f64, inner_m: f64) -> f64 {
    PI / 4.0 * (outer_m.powi(2) - inner_m.powi(2))
}

/// Polar second moment of area of a tube, m^4.
pub fn tube_polar_moment_m4(outer_m: f64, inner_m: f64) -> f64 {
    PI / 32.0 * (outer_m.powi(4) - inner_m.powi(4))
}

impl StringProperties {
    /// Properties of the string with the bit at `depth_m` (m).
    pub fn at_depth(g: &StringGeometry, depth_m: f64) -> Self {
        let l_p = depth_m - g.bha_length_m;
        let a_p = tube_area_m2(g.pipe_outer_diameter_m, g.pipe_inner_diameter_m);
        let j_p = tube_polar_moment_m4(g.pipe_outer_diameter_m, g.pipe_inner_diameter_m);
        let a_b = tube_area_m2(g.bha_outer_diameter_m, g.bha_inner_diameter_m);
        let j_b = tube_polar_moment_m4(g.bha_outer_diameter_m, g.bha_inner_diameter_m);
        let rho = g.steel_density_kg_per_m3;
        let f = g.pipe_lumped_fraction;
        Self {
            pipe_length_m: l_p,
            k_a_n_per_m: g.youngs_modulus_pa * a_p / l_p,
            k_t_n_m_per_rad: g.shear_modulus_pa * j_p / l_p,
            m_a_kg: rho * a_b * g.bha_length_m + f * rho * a_p * l_p,
            i_t_kg_m2: rho * j_b * g.bha_length_m + f * rho * j_p * l_p,
        }
    }

    /// Natural frequency of the free axial mode, Hz.
    pub fn axial_frequency_hz(&self) -> f64 {
        (self.k_a_n_per_m / self.m_a_kg).sqrt() / (2.0 * PI)
    }

    /// Natural frequency of the free torsional mode, Hz.
    pub fn torsional_frequency_hz(&self) -> f64 {
        (self.k_t_n_m_per_rad / self.i_t_kg_m2).sqrt() / (2.0 * PI)
    }

    /// Critical torsional damping `2 sqrt(k_t I_t)`, N m s/rad.
    pub fn critical_torsional_damping(&self) -> f64 {
        2.0 * (self.k_t_n_m_per_rad * self.i_t_kg_m2).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_of_the_model_notes_at_1500_m() {
        // model-notes.md: k_a = 5.5e5 N/m, k_t = 738 N m/rad, m_a = 5.5e4 kg,
        // I_t = 298 kg m2; axial 0.5 Hz, torsional 0.25 Hz (two or three digits).
        let p = StringProperties::at_depth(&StringGeometry::default(), 1500.0);
        assert!((p.k_a_n_per_m / 5.5e5 - 1.0).abs() < 0.01, "{p:?}");
        assert!((p.k_t_n_m_per_rad / 738.0 - 1.0).abs() < 0.005, "{p:?}");
        assert!((p.m_a_kg / 5.53e4 - 1.0).abs() < 0.01, "{p:?}");
        assert!((p.i_t_kg_m2 / 298.0 - 1.0).abs() < 0.005, "{p:?}");
        assert!((p.axial_frequency_hz() - 0.5).abs() < 0.02);
        assert!((p.torsional_frequency_hz() - 0.25).abs() < 0.01);
        // 2 sqrt(738 * 298) = 938 N m s/rad, the "1 % of critical" of c_t = 10.
        assert!((p.critical_torsional_damping() / 938.0 - 1.0).abs() < 0.01);
    }

    #[test]
    fn stiffness_falls_as_one_over_pipe_length() {
        let g = StringGeometry::default();
        let a = StringProperties::at_depth(&g, 1200.0);
        let b = StringProperties::at_depth(&g, 2200.0);
        assert!((a.k_a_n_per_m / b.k_a_n_per_m - 2.0).abs() < 1e-12);
        assert!((a.k_t_n_m_per_rad / b.k_t_n_m_per_rad - 2.0).abs() < 1e-12);
        assert!(b.m_a_kg > a.m_a_kg && b.i_t_kg_m2 > a.i_t_kg_m2);
    }
}
