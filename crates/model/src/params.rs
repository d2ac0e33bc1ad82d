//! Model parameters: typed, documented, serde-(de)serialisable, with the unit
//! in every name.
//!
//! Defaults are the readings of `shared/design/model-notes.md`. Where the
//! paper left a value blank, the doc comment says **blank in the paper** and
//! why the default was chosen; `drillsweep calibrate` is the way to revisit
//! them.

use serde::{Deserialize, Serialize};

use crate::units::{in_to_m, klbf_to_n, rpm_to_rad_s};

/// A parameter value that is not finite or out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter `{field}` = {value}: expected {expected}")]
pub struct ParamError {
    /// Dotted path of the field, as in the TOML parameter file (`bit_rock.mu_e`).
    pub field: &'static str,
    /// The offending value.
    pub value: f64,
    /// What was expected, in words.
    pub expected: &'static str,
}

/// Every parameter of one case of the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// Drill-string geometry and steel.
    pub string: StringGeometry,
    /// Depth, rotary speed and nominal weight on bit.
    pub operating: OperatingPoint,
    /// Formation (rock) at the bit.
    pub formation: Formation,
    /// PDC bit geometry.
    pub bit: Bit,
    /// Bit-rock friction and cutting constants.
    pub bit_rock: BitRock,
    /// Regularisation constants of the non-smooth terms.
    pub smoothing: Smoothing,
    /// Linear viscous damping.
    pub damping: Damping,
    /// Rate-of-penetration constants of eq. 8.
    pub rop: RopConstants,
    /// The modelling choices the paper leaves open.
    pub laws: Laws,
}

/// String geometry (Table 1) and steel properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StringGeometry {
    /// BHA length, m (Table 1: 200 m).
    pub bha_length_m: f64,
    /// BHA (drill collar) outer diameter, m (Table 1: 8 in).
    pub bha_outer_diameter_m: f64,
    /// BHA inner diameter, m (Table 1: 3 in).
    pub bha_inner_diameter_m: f64,
    /// Drill-pipe outer diameter, m. **Blank in the paper**: 5 in, the
    /// common 19.5 lb/ft pipe of a 12 1/4 in section.
    pub pipe_outer_diameter_m: f64,
    /// Drill-pipe inner diameter, m. **Blank in the paper**: 4.276 in (5 in,
    /// 19.5 lb/ft).
    pub pipe_inner_diameter_m: f64,
    /// Young's modulus of steel, Pa.
    pub youngs_modulus_pa: f64,
    /// Shear modulus of steel, Pa.
    pub shear_modulus_pa: f64,
    /// Steel density, kg/m^3.
    pub steel_density_kg_per_m3: f64,
    /// Fraction of the drill-pipe mass and inertia lumped at the bit
    /// (dimensionless). 1/3 is the equivalent mass of a uniform rod fixed at
    /// one end; the paper does not say.
    pub pipe_lumped_fraction: f64,
}

/// Depth and operating point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OperatingPoint {
    /// Well (measured) depth of the bit, m. Sets the drill-pipe length
    /// `depth_m - bha_length_m`.
    pub depth_m: f64,
    /// Rotary-table speed omega_mr, rad/s.
    pub omega_mr_rad_s: f64,
    /// Nominal weight on bit F_b, N (the static WOB without rotation).
    pub f_b_n: f64,
}

/// The formation at the bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Formation {
    /// Lithology name (free text: shale, basalt, sandstone, limestone).
    pub lithology: String,
    /// Contact stiffness k_c of the rock, N/m.
    pub k_c_n_per_m: f64,
    /// Amplitude s0 of the formation surface profile, m. **Printed as 0.01
    /// under a "mm" row**: read as 0.01 mm = 1e-5 m (the other plausible
    /// reading, 1 mm, is a calibration candidate).
    pub s0_m: f64,
    /// Number of surface peaks per bit revolution n_b. **Blank in the
    /// paper**; its own rule gives 1 for a PDC bit.
    pub n_b: u32,
}

/// PDC bit geometry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Bit {
    /// Bit radius r_h, m (12 1/4 in hole: 0.155575 m).
    pub radius_m: f64,
    /// Number of cutters N_s (Table 1: 65).
    pub cutters: u32,
    /// Cutter diameter d_c, m. **Blank in the paper**: 13 mm, the common
    /// PDC cutter (the size the model notes use).
    pub cutter_diameter_m: f64,
    /// Cutter backrake theta, degrees (Table 1 prints 10).
    pub backrake_deg: f64,
    /// Cutter siderake alpha, degrees (Table 1 prints 10).
    pub siderake_deg: f64,
    /// Depth of cut delta_c used when `laws.depth_of_cut = "fixed"`, m.
    pub fixed_depth_of_cut_m: f64,
}

/// Bit-rock interaction constants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BitRock {
    /// Static friction coefficient mu_e (dimensionless). **Blank in the paper.**
    pub mu_e: f64,
    /// Dynamic friction coefficient mu_d (dimensionless), `mu_d <= mu_e`.
    /// **Blank in the paper.**
    pub mu_d: f64,
    /// Cutting-torque constant zeta (dimensionless, eq. 3). **Blank in the
    /// paper.**
    pub zeta: f64,
}

/// Regularisation of the non-smooth terms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Smoothing {
    /// Steepness epsilon of the arctan direction factor, s/rad (Table 1: 1e4).
    pub eps_s_per_rad: f64,
    /// Stribeck decay tau of the friction law, s/rad (Table 1: 10.9).
    pub tau_s_per_rad: f64,
    /// Half-width eta of the contact transition band, m (Table 1: 1e-6).
    pub eta_m: f64,
}

/// Linear viscous damping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Damping {
    /// Axial damping c_a, N s/m (Table 1: 4000, about 1 % of critical).
    pub c_a_n_s_per_m: f64,
    /// Torsional damping c_t, N m s/rad, with `laws.torsional_damping =
    /// "absolute"` (the default). **Not given by the paper**; see the crate
    /// docs for the value chosen.
    pub c_t_n_m_s_per_rad: f64,
    /// Torsional damping as a fraction of the critical `2 sqrt(k_t I_t)` at
    /// each depth (dimensionless), with `laws.torsional_damping =
    /// "critical_fraction"`: damping that follows the string's length, as
    /// the paper's axial 1 % of critical does. Default 0.01.
    pub c_t_critical_fraction: f64,
}

/// Constants of the ROP law, eq. 8: `ROP = c1 F_b sqrt(omega) + c2`, with ROP
/// in m/s, F_b in N and omega in rad/s (the only reading that gives
/// physical values; model notes item 8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RopConstants {
    /// c1, m/s per (N sqrt(rad/s)) (Table 1: 1.35e-8).
    pub c1: f64,
    /// c2, m/s (Table 1: -1.9e-4).
    pub c2_m_per_s: f64,
}

/// Friction coefficient against bit speed (eq. 10 and its repair).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionLaw {
    /// `(2/pi) atan(eps w) (mu_d + (mu_e - mu_d)/(1 + tau |w|))`: Stribeck
    /// decay from mu_e to a dynamic floor mu_d. **Default**: the paper's text
    /// says the law goes "from -mu_d to +mu_d", which needs the floor.
    StribeckFloor,
    /// Eq. 10 as printed, with the direction corrected:
    /// `(2/pi) atan(eps w) (mu_e - mu_d)/(1 + tau |w|)`; friction fades to
    /// zero at speed.
    Printed,
}

/// The contact transition band `|g| < eta`, `g = x - s0 sin(n_b phi)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactBand {
    /// `WOB = k_c (g + eta)^2 / (4 eta)`: matches value and slope at both
    /// edges (C1). **Default**: no jump, so steps need not resolve one.
    C1Blend,
    /// Eqs. 11 to 13 as printed: `WOB = k_c (g + eta)` in the band (a jump of
    /// `k_c eta` at `g = eta`) and the printed band torque
    /// `k_c (2/3 mu r_h eta + zeta sqrt(r_h delta_c) (g + eta)/2)`.
    Printed,
}

/// The cutting torque `zeta sqrt(r_h delta_c) WOB` at low bit speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CuttingTorque {
    /// Multiplied by the friction's direction factor `(2/pi) atan(eps w)`, so
    /// it resists rotation and vanishes at rest. **Default** (model notes
    /// item 3).
    Regularised,
    /// As printed: constant sign; it drives a stuck bit backwards.
    Printed,
}

/// Where the depth of cut delta_c in the cutting torque comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DepthOfCut {
    /// Eqs. 8 and 9 at the nominal operating point: `delta_c = 2 pi ROP /
    /// omega_mr`. **Default** (the paper's chain).
    RopEq8,
    /// `bit.fixed_depth_of_cut_m`.
    Fixed,
}

/// The named modelling choices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Laws {
    /// Friction law.
    pub friction: FrictionLaw,
    /// Contact transition band.
    pub contact: ContactBand,
    /// Cutting torque at low speed.
    pub cutting: CuttingTorque,
    /// Depth of cut source.
    pub depth_of_cut: DepthOfCut,
    /// How the torsional damping is given.
    pub torsional_damping: TorsionalDamping,
}

/// How the torsional damping c_t is given (the paper gives none).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TorsionalDamping {
    /// `damping.c_t_n_m_s_per_rad`, the same at every depth. **Default**
    /// (the readings the tests and calibration started from).
    Absolute,
    /// `damping.c_t_critical_fraction` of critical at each depth.
    CriticalFraction,
}

impl Default for StringGeometry {
    fn default() -> Self {
        Self {
            bha_length_m: 200.0,
            bha_outer_diameter_m: in_to_m(8.0),
            bha_inner_diameter_m: in_to_m(3.0),
            pipe_outer_diameter_m: in_to_m(5.0),
            pipe_inner_diameter_m: in_to_m(4.276),
            youngs_modulus_pa: 210e9,
            shear_modulus_pa: 80.8e9,
            steel_density_kg_per_m3: 7850.0,
            pipe_lumped_fraction: 1.0 / 3.0,
        }
    }
}

impl Default for OperatingPoint {
    fn default() -> Self {
        // The paper's normal-drilling point, 1500 m in shale.
        Self {
            depth_m: 1500.0,
            omega_mr_rad_s: rpm_to_rad_s(163.1),
            f_b_n: klbf_to_n(4.395),
        }
    }
}

impl Default for Formation {
    fn default() -> Self {
        Self {
            lithology: "shale".to_owned(),
            k_c_n_per_m: 6e6,
            s0_m: 1e-5,
            n_b: 1,
        }
    }
}

impl Default for Bit {
    fn default() -> Self {
        Self {
            radius_m: in_to_m(12.25) / 2.0,
            cutters: 65,
            cutter_diameter_m: 0.013,
            backrake_deg: 10.0,
            siderake_deg: 10.0,
            fixed_depth_of_cut_m: 3.3e-4,
        }
    }
}

impl Default for BitRock {
    fn default() -> Self {
        Self {
            mu_e: 0.8,
            mu_d: 0.5,
            zeta: 0.5,
        }
    }
}

impl Default for Smoothing {
    fn default() -> Self {
        Self {
            eps_s_per_rad: 1e4,
            tau_s_per_rad: 10.9,
            eta_m: 1e-6,
        }
    }
}

impl Default for Damping {
    fn default() -> Self {
        Self {
            c_a_n_s_per_m: 4000.0,
            c_t_n_m_s_per_rad: 10.0,
            c_t_critical_fraction: 0.01,
        }
    }
}

impl Default for RopConstants {
    fn default() -> Self {
        Self {
            c1: 1.35e-8,
            c2_m_per_s: -1.9e-4,
        }
    }
}

impl Default for Laws {
    fn default() -> Self {
        Self {
            friction: FrictionLaw::StribeckFloor,
            contact: ContactBand::C1Blend,
            cutting: CuttingTorque::Regularised,
            depth_of_cut: DepthOfCut::RopEq8,
            torsional_damping: TorsionalDamping::Absolute,
        }
    }
}

/// What a value must be.
#[derive(Clone, Copy)]
enum Range {
    Positive,
    NonNegative,
    Finite,
    /// Closed interval.
    Within(f64, f64),
}

fn check(field: &'static str, value: f64, range: Range) -> Result<(), ParamError> {
    let (ok, expected) = match range {
        Range::Positive => (value.is_finite() && value > 0.0, "a finite number > 0"),
        Range::NonNegative => (value.is_finite() && value >= 0.0, "a finite number >= 0"),
        Range::Finite => (value.is_finite(), "a finite number"),
        Range::Within(lo, hi) => (
            value.is_finite() && (lo..=hi).contains(&value),
            match (lo, hi) {
                (0.0, 1.0) => "a number in [0, 1]",
                (0.0, 90.0) => "an angle in [0, 90] degrees",
                _ => "a number in its stated range",
            },
        ),
    };
    if ok {
        Ok(())
    } else {
        Err(ParamError {
            field,
            value,
            expected,
        })
    }
}

impl Params {
    /// Checks every value: finite, in range, and consistent (inner diameters
    /// below outer ones, depth beyond the BHA, `mu_d <= mu_e`).
    pub fn validate(&self) -> Result<(), ParamError> {
        use Range::*;
        let s = &self.string;
        check("string.bha_length_m", s.bha_length_m, Positive)?;
        check(
            "string.bha_outer_diameter_m",
            s.bha_outer_diameter_m,
            Positive,
        )?;
        check(
            "string.bha_inner_diameter_m",
            s.bha_inner_diameter_m,
            NonNegative,
        )?;
        if s.bha_inner_diameter_m >= s.bha_outer_diameter_m {
            return Err(ParamError {
                field: "string.bha_inner_diameter_m",
                value: s.bha_inner_diameter_m,
                expected: "less than string.bha_outer_diameter_m",
            });
        }
        check(
            "string.pipe_outer_diameter_m",
            s.pipe_outer_diameter_m,
            Positive,
        )?;
        check(
            "string.pipe_inner_diameter_m",
            s.pipe_inner_diameter_m,
            NonNegative,
        )?;
        if s.pipe_inner_diameter_m >= s.pipe_outer_diameter_m {
            return Err(ParamError {
                field: "string.pipe_inner_diameter_m",
                value: s.pipe_inner_diameter_m,
                expected: "less than string.pipe_outer_diameter_m",
            });
        }
        check("string.youngs_modulus_pa", s.youngs_modulus_pa, Positive)?;
        check("string.shear_modulus_pa", s.shear_modulus_pa, Positive)?;
        check(
            "string.steel_density_kg_per_m3",
            s.steel_density_kg_per_m3,
            Positive,
        )?;
        check(
            "string.pipe_lumped_fraction",
            s.pipe_lumped_fraction,
            Within(0.0, 1.0),
        )?;

        let o = &self.operating;
        check("operating.depth_m", o.depth_m, Positive)?;
        if o.depth_m <= s.bha_length_m {
            return Err(ParamError {
                field: "operating.depth_m",
                value: o.depth_m,
                expected: "greater than string.bha_length_m (the string needs drill pipe)",
            });
        }
        check("operating.omega_mr_rad_s", o.omega_mr_rad_s, Positive)?;
        check("operating.f_b_n", o.f_b_n, Positive)?;

        let f = &self.formation;
        check("formation.k_c_n_per_m", f.k_c_n_per_m, Positive)?;
        check("formation.s0_m", f.s0_m, NonNegative)?;
        if f.n_b == 0 {
            return Err(ParamError {
                field: "formation.n_b",
                value: 0.0,
                expected: "an integer >= 1 (1 for a PDC bit, 3 for a tri-cone)",
            });
        }

        let b = &self.bit;
        check("bit.radius_m", b.radius_m, Positive)?;
        if b.cutters == 0 {
            return Err(ParamError {
                field: "bit.cutters",
                value: 0.0,
                expected: "an integer >= 1",
            });
        }
        check("bit.cutter_diameter_m", b.cutter_diameter_m, Positive)?;
        check("bit.backrake_deg", b.backrake_deg, Within(0.0, 90.0))?;
        check("bit.siderake_deg", b.siderake_deg, Within(0.0, 90.0))?;
        check(
            "bit.fixed_depth_of_cut_m",
            b.fixed_depth_of_cut_m,
            NonNegative,
        )?;

        let r = &self.bit_rock;
        check("bit_rock.mu_e", r.mu_e, NonNegative)?;
        check("bit_rock.mu_d", r.mu_d, NonNegative)?;
        if r.mu_d > r.mu_e {
            return Err(ParamError {
                field: "bit_rock.mu_d",
                value: r.mu_d,
                expected: "at most bit_rock.mu_e (dynamic friction below static)",
            });
        }
        check("bit_rock.zeta", r.zeta, NonNegative)?;

        let m = &self.smoothing;
        check("smoothing.eps_s_per_rad", m.eps_s_per_rad, Positive)?;
        check("smoothing.tau_s_per_rad", m.tau_s_per_rad, NonNegative)?;
        check("smoothing.eta_m", m.eta_m, Positive)?;

        check(
            "damping.c_a_n_s_per_m",
            self.damping.c_a_n_s_per_m,
            NonNegative,
        )?;
        check(
            "damping.c_t_n_m_s_per_rad",
            self.damping.c_t_n_m_s_per_rad,
            NonNegative,
        )?;
        check(
            "damping.c_t_critical_fraction",
            self.damping.c_t_critical_fraction,
            NonNegative,
        )?;
        check("rop.c1", self.rop.c1, Finite)?;
        check("rop.c2_m_per_s", self.rop.c2_m_per_s, Finite)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        Params::default().validate().unwrap();
    }

    #[test]
    fn bad_values_name_their_field() {
        let mut p = Params::default();
        p.bit_rock.mu_e = f64::NAN;
        assert_eq!(p.validate().unwrap_err().field, "bit_rock.mu_e");

        let mut p = Params::default();
        p.string.bha_length_m = -5.0;
        assert_eq!(p.validate().unwrap_err().field, "string.bha_length_m");

        let mut p = Params::default();
        p.string.pipe_inner_diameter_m = p.string.pipe_outer_diameter_m;
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "string.pipe_inner_diameter_m");
        assert!(
            e.to_string()
                .contains("less than string.pipe_outer_diameter_m")
        );

        let mut p = Params::default();
        p.operating.depth_m = 150.0;
        assert_eq!(p.validate().unwrap_err().field, "operating.depth_m");
    }

    #[test]
    fn toml_like_round_trip_through_serde() {
        let p = Params::default();
        let s = serde_json::to_string(&p).unwrap();
        let q: Params = serde_json::from_str(&s).unwrap();
        assert_eq!(p, q);
        // Unknown keys are rejected.
        let bad = r#"{"bit_rock": {"mu_e": 0.5, "mu_x": 1.0}}"#;
        assert!(serde_json::from_str::<Params>(bad).is_err());
    }
}
