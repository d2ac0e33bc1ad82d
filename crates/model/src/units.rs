//! Field-unit conversions, each a small pure function.
//!
//! drillsweep computes in SI (m, s, N, rad, kg). Drilling engineers read rpm,
//! klbf, kkgf, ft, ft/h and ppg; these functions convert once, at the edge.
//! Every constant is exact by definition (international foot and pound,
//! standard gravity 9.80665 m/s^2, US gallon).

use std::f64::consts::PI;

/// Standard gravity, m/s^2 (exact by definition).
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.806_65;
/// One international foot, m (exact).
pub const FOOT_M: f64 = 0.3048;
/// One inch, m (exact).
pub const INCH_M: f64 = 0.0254;
/// One pound-force, N (exact: 0.45359237 kg times standard gravity).
pub const POUND_FORCE_N: f64 = 0.453_592_37 * STANDARD_GRAVITY_M_PER_S2;
/// One US gallon, m^3 (exact: 231 cubic inches).
pub const US_GALLON_M3: f64 = 231.0 * INCH_M * INCH_M * INCH_M;

/// Revolutions per minute to rad/s.
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * 2.0 * PI / 60.0
}
/// rad/s to revolutions per minute.
pub fn rad_s_to_rpm(rad_s: f64) -> f64 {
    rad_s * 60.0 / (2.0 * PI)
}
/// Kilo-pound-force (1000 lbf) to N.
pub fn klbf_to_n(klbf: f64) -> f64 {
    klbf * 1000.0 * POUND_FORCE_N
}
/// N to kilo-pound-force.
pub fn n_to_klbf(n: f64) -> f64 {
    n / (1000.0 * POUND_FORCE_N)
}
/// Kilo-kilogram-force (WITSML `kkgf`, one tonne-force) to N.
pub fn kkgf_to_n(kkgf: f64) -> f64 {
    kkgf * 1000.0 * STANDARD_GRAVITY_M_PER_S2
}
/// N to kilo-kilogram-force.
pub fn n_to_kkgf(n: f64) -> f64 {
    n / (1000.0 * STANDARD_GRAVITY_M_PER_S2)
}
/// Kilonewton to N.
pub fn kn_to_n(kn: f64) -> f64 {
    kn * 1000.0
}
/// Feet to metres.
pub fn ft_to_m(ft: f64) -> f64 {
    ft * FOOT_M
}
/// Metres to feet.
pub fn m_to_ft(m: f64) -> f64 {
    m / FOOT_M
}
/// Inches to metres.
pub fn in_to_m(inch: f64) -> f64 {
    inch * INCH_M
}
/// Metres to inches.
pub fn m_to_in(m: f64) -> f64 {
    m / INCH_M
}
/// Metres per second to metres per hour.
pub fn m_per_s_to_m_per_h(m_s: f64) -> f64 {
    m_s * 3600.0
}
/// Metres per hour to metres per second.
pub fn m_per_h_to_m_per_s(m_h: f64) -> f64 {
    m_h / 3600.0
}
/// Feet per hour to metres per second.
pub fn ft_per_h_to_m_per_s(ft_h: f64) -> f64 {
    ft_h * FOOT_M / 3600.0
}
/// Metres per second to feet per hour.
pub fn m_per_s_to_ft_per_h(m_s: f64) -> f64 {
    m_s * 3600.0 / FOOT_M
}
/// Pounds per US gallon (mud weight) to kg/m^3.
pub fn ppg_to_kg_per_m3(ppg: f64) -> f64 {
    ppg * 0.453_592_37 / US_GALLON_M3
}
/// kg/m^3 to pounds per US gallon.
pub fn kg_per_m3_to_ppg(kg_m3: f64) -> f64 {
    kg_m3 * US_GALLON_M3 / 0.453_592_37
}
/// Foot-pound-force (torque) to N m.
pub fn ft_lbf_to_n_m(ft_lbf: f64) -> f64 {
    ft_lbf * FOOT_M * POUND_FORCE_N
}
/// N m to foot-pound-force.
pub fn n_m_to_ft_lbf(n_m: f64) -> f64 {
    n_m / (FOOT_M * POUND_FORCE_N)
}
/// Degrees to radians.
pub fn deg_to_rad(deg: f64) -> f64 {
    deg * PI / 180.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    #[test]
    fn hand_computed_values() {
        // 4.395 klbf = 4395 lbf * 4.4482216152605 N/lbf = 19549.93 N
        assert!(close(klbf_to_n(4.395), 19_549.933_999, 1e-9));
        // 163.1 rpm = 163.1 * 2 pi / 60 = 17.0798 rad/s
        assert!(close(rpm_to_rad_s(163.1), 17.079_792_06, 1e-9));
        // 12.5 ppg is 1497.83 kg/m^3, the paper's Table 1
        assert!(close(ppg_to_kg_per_m3(12.5), 1497.83, 2e-6));
        // 1 kkgf = 9.80665 kN (the Volve README)
        assert!(close(kkgf_to_n(1.0), 9806.65, 1e-12));
        // 100 ft/h = 30.48 m/h
        assert!(close(
            m_per_s_to_m_per_h(ft_per_h_to_m_per_s(100.0)),
            30.48,
            1e-12
        ));
        // 1000 ft lbf = 1355.818 N m
        assert!(close(ft_lbf_to_n_m(1000.0), 1_355.817_948, 1e-9));
        // 12.25 in = 311.15 mm, Table 1
        assert!(close(in_to_m(12.25), 0.311_15, 1e-12));
    }

    #[test]
    fn round_trips() {
        for v in [0.1, 1.0, 17.3, 250.0] {
            assert!(close(rad_s_to_rpm(rpm_to_rad_s(v)), v, 1e-14));
            assert!(close(n_to_klbf(klbf_to_n(v)), v, 1e-14));
            assert!(close(n_to_kkgf(kkgf_to_n(v)), v, 1e-14));
            assert!(close(m_to_ft(ft_to_m(v)), v, 1e-14));
            assert!(close(m_to_in(in_to_m(v)), v, 1e-14));
            assert!(close(m_per_s_to_ft_per_h(ft_per_h_to_m_per_s(v)), v, 1e-14));
            assert!(close(kg_per_m3_to_ppg(ppg_to_kg_per_m3(v)), v, 1e-14));
            assert!(close(n_m_to_ft_lbf(ft_lbf_to_n_m(v)), v, 1e-14));
        }
    }
}
