//! Grid axes: what an axis sweeps ([`AxisKind`], with every name and alias
//! accepted in specs and on the command line), its values ([`AxisSpec`],
//! built from integer indices), and the `v`, `a,b,c`, `start:stop:count`
//! text of the `grid` flags.

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

use drillsweep_model::bifurcation::ParamAxis;

use crate::input::params_io::{default_at, parameter_paths, params_with};

/// Cases per chunk of a grid when the spec does not say (written together;
/// the grain of resume and shards).
pub const DEFAULT_CHUNK_CASES: usize = 16;

/// Largest number of cases a grid accepts when the spec or the command line
/// does not say (a guard against typos: about half an hour on 2 cores).
pub const DEFAULT_MAX_CASES: u64 = 1_000_000;

/// What a grid axis sets.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisKind {
    /// Rotary speed in rpm.
    OmegaRpm,
    /// Rotary speed in rad/s.
    OmegaRadS,
    /// WOB in N.
    FbN,
    /// WOB in kN.
    FbKn,
    /// WOB in klbf.
    FbKlbf,
    /// WOB in kkgf.
    FbKkgf,
    /// Rock stiffness, N/m.
    KcNPerM,
    /// Depth, m.
    DepthM,
    /// Depth, ft.
    DepthFt,
    /// Any numeric model parameter by dotted path.
    Param(String),
}

/// The named axes: accepted names (the first is the canonical one and the
/// `cases.parquet` column; the others include each command-line flag's
/// name without its dashes, `--kc-n-per-m` as `kc_n_per_m`) and the kind.
/// These, and the parameter paths, are the one vocabulary of parameters:
/// grid axes, `continue --param` and `--second`, the Python keywords
/// (docs/parameters.md).
const NAMED: [(&[&str], AxisKind); 9] = [
    (&["omega_mr_rpm", "rpm"], AxisKind::OmegaRpm),
    (&["omega_mr_rad_s", "omega_rad_s"], AxisKind::OmegaRadS),
    (&["f_b_n", "wob_n"], AxisKind::FbN),
    (&["f_b_kn", "wob_kn"], AxisKind::FbKn),
    (&["f_b_klbf", "wob_klbf"], AxisKind::FbKlbf),
    (&["f_b_kkgf", "wob_kkgf"], AxisKind::FbKkgf),
    (&["k_c_n_per_m", "kc_n_per_m"], AxisKind::KcNPerM),
    (&["depth_m"], AxisKind::DepthM),
    (&["depth_ft"], AxisKind::DepthFt),
];

impl AxisKind {
    /// Parses an axis name (or alias, or parameter path).
    pub fn parse(name: &str) -> Result<Self> {
        if let Some((_, k)) = NAMED.iter().find(|(names, _)| names.contains(&name)) {
            return Ok(k.clone());
        }
        let paths = parameter_paths();
        if !paths.iter().any(|q| q == name) {
            let named: Vec<String> = NAMED.iter().map(|(n, _)| n.join(" or ")).collect();
            bail!(
                "unknown parameter `{name}`: expected {}, or a parameter path ({})",
                named.join(", "),
                paths.join(", ")
            );
        }
        if !matches!(default_at(name), Some(toml::Value::Float(_))) {
            bail!("parameter `{name}`: not a numeric parameter");
        }
        Ok(Self::Param(name.to_owned()))
    }

    /// The `cases.parquet` column that holds this axis's values, in the
    /// axis's own unit.
    pub fn column(&self) -> &str {
        match self {
            Self::Param(p) => p,
            k => NAMED
                .iter()
                .find(|(_, n)| n == k)
                .map(|(names, _)| names[0])
                .expect("every named kind is in the table"),
        }
    }

    /// Whether the column is one of the base columns every `cases.parquet`
    /// has (`omega_mr_rpm`, `f_b_n`, `k_c_n_per_m`, `depth_m`); the others
    /// are added for the grids that sweep them.
    pub fn is_base_column(&self) -> bool {
        matches!(
            self,
            Self::OmegaRpm | Self::FbN | Self::KcNPerM | Self::DepthM
        )
    }
}

impl AxisKind {
    /// The same axis for the bifurcation engine: the parameter set in its
    /// own unit (`omega_mr_rpm` in rpm, `f_b_klbf` in klbf, ...), a
    /// parameter path through the TOML parameters.
    pub fn param_axis(&self) -> ParamAxis {
        use drillsweep_model::units::{ft_to_m, kkgf_to_n, klbf_to_n, kn_to_n, rpm_to_rad_s};
        let name = self.column().to_owned();
        match self {
            Self::OmegaRpm => {
                ParamAxis::field(name, |p, v| p.operating.omega_mr_rad_s = rpm_to_rad_s(v))
            }
            Self::OmegaRadS => ParamAxis::field(name, |p, v| p.operating.omega_mr_rad_s = v),
            Self::FbN => ParamAxis::field(name, |p, v| p.operating.f_b_n = v),
            Self::FbKn => ParamAxis::field(name, |p, v| p.operating.f_b_n = kn_to_n(v)),
            Self::FbKlbf => ParamAxis::field(name, |p, v| p.operating.f_b_n = klbf_to_n(v)),
            Self::FbKkgf => ParamAxis::field(name, |p, v| p.operating.f_b_n = kkgf_to_n(v)),
            Self::KcNPerM => ParamAxis::field(name, |p, v| p.formation.k_c_n_per_m = v),
            Self::DepthM => ParamAxis::field(name, |p, v| p.operating.depth_m = v),
            Self::DepthFt => ParamAxis::field(name, |p, v| p.operating.depth_m = ft_to_m(v)),
            Self::Param(path) => {
                let path = path.clone();
                ParamAxis::new(name, move |p, v| {
                    let base = toml::Table::try_from(&*p).map_err(|e| e.to_string())?;
                    *p = params_with(&base, &[(&path, v)]).map_err(|e| format!("{e:#}"))?;
                    Ok(())
                })
            }
        }
    }
}

/// One axis of a grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// What the axis sweeps: `omega_mr_rpm`, `omega_mr_rad_s`, `f_b_n`,
    /// `f_b_kn`, `f_b_klbf`, `f_b_kkgf`, `k_c_n_per_m`, `depth_m`, `depth_ft`,
    /// or any numeric model parameter by its dotted path (`bit_rock.mu_e`).
    pub name: String,
    /// Explicit values.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<f64>>,
    /// Range start (with `stop` and `count`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// Range stop, included.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stop: Option<f64>,
    /// Number of values of the range (>= 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u64>,
    /// Spacing of the range.
    #[serde(default)]
    pub spacing: Spacing,
}

/// Spacing of a range axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    /// Evenly spaced.
    #[default]
    Linear,
    /// Evenly spaced in log10 (for k_c).
    Log,
}

impl AxisSpec {
    /// Parses the text of a `grid` flag: `v`, `a,b,c` or `start:stop:count`.
    pub fn parse_cli(name: &str, s: &str) -> Result<Self> {
        let mut ax = AxisSpec {
            name: name.to_owned(),
            values: None,
            start: None,
            stop: None,
            count: None,
            spacing: Spacing::Linear,
        };
        let num = |t: &str| -> Result<f64> {
            t.trim()
                .parse::<f64>()
                .with_context(|| format!("axis {name}: {t:?} is not a number"))
        };
        let parts: Vec<&str> = s.split(':').collect();
        match parts.as_slice() {
            [one] => ax.values = Some(one.split(',').map(num).collect::<Result<_>>()?),
            [a, b, n] => {
                ax.start = Some(num(a)?);
                ax.stop = Some(num(b)?);
                ax.count =
                    Some(n.trim().parse().with_context(|| {
                        format!("axis {name}: count {n:?} is not a whole number")
                    })?);
            }
            _ => bail!("axis {name}: {s:?}: expected a value, a comma list, or start:stop:count"),
        }
        Ok(ax)
    }

    /// The number of values, without building them.
    pub fn count(&self) -> Result<u64> {
        match (&self.values, self.start, self.stop, self.count) {
            (Some(v), None, None, None) => Ok(v.len() as u64),
            (None, Some(_), Some(_), Some(n)) => Ok(n),
            _ => bail!(
                "axis `{}`: give either `values = [...]` or all of `start`, `stop` and `count`",
                self.name
            ),
        }
    }

    /// The axis values, built from integer indices. Call after checking
    /// [`AxisSpec::count`] against a case limit.
    pub fn values(&self) -> Result<Vec<f64>> {
        let n = self.count()?;
        if n == 0 {
            bail!("axis `{}`: no values (count must be >= 1)", self.name);
        }
        let v = match (&self.values, self.start, self.stop) {
            (Some(v), _, _) => v.clone(),
            (None, Some(a), Some(b)) => {
                let n = usize::try_from(n)
                    .with_context(|| format!("axis `{}`: count {n} is too large", self.name))?;
                range(a, b, n, self.spacing).with_context(|| format!("axis `{}`", self.name))?
            }
            _ => unreachable!("count() checked the shape"),
        };
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            bail!("axis `{}`: value {x} is not finite", self.name);
        }
        Ok(v)
    }
}

/// `n` values from `a` to `b` inclusive, `a + i (b - a)/(n - 1)`.
pub fn range(a: f64, b: f64, n: usize, spacing: Spacing) -> Result<Vec<f64>> {
    if !(a.is_finite() && b.is_finite()) {
        bail!("range bounds must be finite");
    }
    let lin = |a: f64, b: f64| -> Vec<f64> {
        if n == 1 {
            vec![a]
        } else {
            (0..n)
                .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                .collect()
        }
    };
    Ok(match spacing {
        Spacing::Linear => lin(a, b),
        Spacing::Log => {
            if a <= 0.0 || b <= 0.0 {
                bail!("log spacing needs positive bounds");
            }
            lin(a.log10(), b.log10())
                .into_iter()
                .map(|e| 10f64.powf(e))
                .collect()
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One vocabulary: every name of a named axis is a `--set` key too,
    /// and setting 1234.5 through either changes the same field by the
    /// same amount (a name missing from `unit_alias`, or converted
    /// differently, fails here).
    #[test]
    fn every_axis_name_is_a_set_key_with_the_same_meaning() {
        use crate::input::params_io::build_params;
        let base = drillsweep_model::Params::default();
        for (names, kind) in NAMED.iter() {
            for name in names.iter() {
                let by_axis = kind.param_axis().params_at(&base, 1234.5).unwrap();
                let by_set =
                    build_params(None, &toml::Table::new(), &[format!("{name}=1234.5")]).unwrap();
                let (a, b) = (
                    toml::Table::try_from(&by_axis).unwrap(),
                    toml::Table::try_from(&by_set).unwrap(),
                );
                assert_eq!(a, b, "`{name}` as an axis and as --set");
                assert_ne!(
                    a,
                    toml::Table::try_from(&base).unwrap(),
                    "`{name}` changed nothing"
                );
            }
        }
    }

    #[test]
    fn ranges_come_from_indices() {
        let v = range(60.0, 200.0, 15, Spacing::Linear).unwrap();
        assert_eq!(v.len(), 15);
        assert_eq!(v[0], 60.0);
        assert_eq!(v[14], 200.0);
        assert!((v[1] - 70.0).abs() < 1e-12);
        let l = range(1e6, 1e8, 3, Spacing::Log).unwrap();
        assert!((l[1] - 1e7).abs() < 1e-3);
    }

    #[test]
    fn aliases_name_one_column() {
        for (alias, column) in [
            ("rpm", "omega_mr_rpm"),
            ("wob_klbf", "f_b_klbf"),
            ("f_b_klbf", "f_b_klbf"),
            ("depth_ft", "depth_ft"),
            ("bit_rock.mu_e", "bit_rock.mu_e"),
        ] {
            assert_eq!(AxisKind::parse(alias).unwrap().column(), column);
        }
        assert!(AxisKind::parse("wob_stone").is_err());
    }

    #[test]
    fn cli_text_parses_without_building_values() {
        let a = AxisSpec::parse_cli("omega_mr_rpm", "1:2:4000000000000000000").unwrap();
        assert_eq!(a.count().unwrap(), 4_000_000_000_000_000_000);
        let b = AxisSpec::parse_cli("f_b_klbf", "2,4,6").unwrap();
        assert_eq!(b.values().unwrap(), vec![2.0, 4.0, 6.0]);
        assert!(AxisSpec::parse_cli("x", "1:2").is_err());
    }
}
