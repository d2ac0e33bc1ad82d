//! Parameter files and `--set` overrides.
//!
//! A parameter file is TOML with the structure of
//! [`drillsweep_model::Params`] (`[bit_rock] mu_e = 0.8`); unknown keys are
//! rejected and a wrong type names its field. An override `key=value` names
//! a field by its dotted path (`bit_rock.mu_e`) or by its last part when
//! that is unique (`mu_e`). Merging happens on TOML values, which (unlike
//! JSON) hold NaN and infinities, so that `validate()` can name them.

use std::path::Path;

use anyhow::{Context, Result, bail};
use drillsweep_model::Params;
use serde::Deserialize;
use toml::{Table, Value};

/// The default parameters as a TOML table.
pub fn default_table() -> Table {
    Table::try_from(Params::default()).expect("params serialise to TOML")
}

/// Deserialises parameters from a TOML table, naming the field on error.
pub fn from_table(t: Table) -> Result<Params> {
    let v = Value::Table(t);
    serde_path_to_error::deserialize(v).map_err(|e| {
        let path = e.path().to_string();
        anyhow::anyhow!("`{path}`: {}", e.into_inner())
    })
}

/// Deep-merges `over` into `base` (tables merge, values replace).
pub fn merge(base: &mut Table, over: Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(Value::Table(b)), Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

fn leaf_paths(t: &Table, prefix: &str, out: &mut Vec<String>) {
    for (k, v) in t {
        let p = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(t) => leaf_paths(t, &p, out),
            _ => out.push(p),
        }
    }
}

/// All settable parameter paths (`bit_rock.mu_e`, ...).
pub fn parameter_paths() -> Vec<String> {
    let mut out = Vec::new();
    leaf_paths(&default_table(), "", &mut out);
    out
}

/// The default value at a dotted path.
pub fn default_at(path: &str) -> Option<Value> {
    let t = default_table();
    let mut cur = &Value::Table(t);
    for k in path.split('.') {
        cur = cur.as_table()?.get(k)?;
    }
    Some(cur.clone())
}

/// Resolves a key (full path or unique last part) to a full path.
pub fn resolve_key(key: &str) -> Result<String> {
    let paths = parameter_paths();
    if paths.iter().any(|p| p == key) {
        return Ok(key.to_owned());
    }
    let hits: Vec<&String> = paths
        .iter()
        .filter(|p| p.rsplit('.').next() == Some(key))
        .collect();
    match hits.as_slice() {
        [one] => Ok((*one).clone()),
        [] => bail!("unknown parameter `{key}` (known: {})", paths.join(", ")),
        many => bail!(
            "parameter `{key}` is ambiguous: {}",
            many.iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A parameter path and the conversion of a value to its SI unit.
pub type UnitAlias = (&'static str, fn(f64) -> f64);

/// The operating-point names in field units that grid axes take, as
/// `--set` keys too (one vocabulary for both): the parameter path each
/// sets and the conversion of its value to the path's SI unit.
pub fn unit_alias(key: &str) -> Option<UnitAlias> {
    use drillsweep_model::units::{ft_to_m, kkgf_to_n, klbf_to_n, kn_to_n, rpm_to_rad_s};
    let id = |v: f64| v;
    Some(match key {
        "omega_mr_rpm" | "rpm" => ("operating.omega_mr_rad_s", rpm_to_rad_s),
        "f_b_klbf" | "wob_klbf" => ("operating.f_b_n", klbf_to_n),
        "f_b_kn" | "wob_kn" => ("operating.f_b_n", kn_to_n),
        "f_b_kkgf" | "wob_kkgf" => ("operating.f_b_n", kkgf_to_n),
        "f_b_n" | "wob_n" => ("operating.f_b_n", id),
        "omega_mr_rad_s" | "omega_rad_s" => ("operating.omega_mr_rad_s", id),
        "k_c_n_per_m" | "kc_n_per_m" => ("formation.k_c_n_per_m", id),
        "depth_m" => ("operating.depth_m", id),
        "depth_ft" => ("operating.depth_m", ft_to_m),
        _ => return None,
    })
}

/// Sets `path` in a table of parameters.
pub fn set_path(root: &mut Table, path: &str, value: Value) {
    let parts: Vec<&str> = path.split('.').collect();
    let mut cur = root;
    for p in &parts[..parts.len() - 1] {
        let entry = cur
            .entry((*p).to_owned())
            .or_insert_with(|| Value::Table(Table::new()));
        if !entry.is_table() {
            *entry = Value::Table(Table::new());
        }
        cur = entry.as_table_mut().expect("just made a table");
    }
    cur.insert(parts[parts.len() - 1].to_owned(), value);
}

/// Parses the value of a `--set`: a TOML value (number, boolean, string,
/// `nan`), or a bare word taken as a string (`laws.friction=printed`). An
/// integer given for a float parameter is taken as a float.
fn parse_value(path: &str, s: &str) -> Value {
    let v = match toml::from_str::<Table>(&format!("v = {s}")) {
        Ok(mut t) => t.remove("v").unwrap_or(Value::String(s.to_owned())),
        Err(_) => Value::String(s.to_owned()),
    };
    match (default_at(path), v) {
        (Some(Value::Float(_)), Value::Integer(i)) => Value::Float(i as f64),
        (_, v) => v,
    }
}

/// Parameters given over a base: a parameter file, a table (a spec's
/// `[params]`) and `--set` overrides, applied in that order. Every command
/// that takes `--params FILE` and `--set` applies them the same way: over
/// the defaults for one case, over a well spec's own parameters along a
/// well (`--well`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// A parameter file (`--params FILE`, a spec's `params_file`).
    pub file: Option<std::path::PathBuf>,
    /// A table (a spec's `[params]`).
    pub table: Table,
    /// `--set KEY=VALUE` overrides.
    pub sets: Vec<String>,
}

impl Overrides {
    /// Applies these over `t` (a full parameter table), checking after each
    /// layer so that an error names the layer.
    pub fn apply(&self, t: &mut Table) -> Result<()> {
        if let Some(f) = &self.file {
            let text = std::fs::read_to_string(f)
                .with_context(|| format!("cannot read parameter file {}", f.display()))?;
            let over: Table = toml::from_str(&text)
                .map_err(|e| anyhow::anyhow!("{}: {}", f.display(), e.to_string().trim_end()))?;
            merge(t, over);
            from_table(t.clone()).with_context(|| format!("parameter file {}", f.display()))?;
        }
        if !self.table.is_empty() {
            merge(t, self.table.clone());
            from_table(t.clone()).context("[params]")?;
        }
        for s in &self.sets {
            let (k, val) = s.split_once('=').with_context(|| {
                format!("--set {s:?}: expected KEY=VALUE, for example mu_e=0.8")
            })?;
            if let Some((path, to_si)) = unit_alias(k.trim()) {
                let v: f64 = val.trim().parse().map_err(|_| {
                    anyhow::anyhow!("--set {s:?}: expected a number for `{}`", k.trim())
                })?;
                set_path(t, path, Value::Float(to_si(v)));
                from_table(t.clone()).with_context(|| format!("--set {s:?}"))?;
                continue;
            }
            let path = resolve_key(k.trim()).with_context(|| format!("--set {s:?}"))?;
            let v = parse_value(&path, val.trim());
            set_path(t, &path, v);
            from_table(t.clone()).with_context(|| format!("--set {s:?}"))?;
        }
        Ok(())
    }

    /// The parameters of a base (its file and table, as [`build_params`]
    /// takes them) with these over it, validated; a value that fails
    /// validation is named with the layer that gave it (the file, the
    /// table, the `--set`).
    pub fn over(&self, base: &Overrides) -> Result<Params> {
        let mut t = default_table();
        base.apply(&mut t)?;
        self.apply(&mut t)?;
        let p = from_table(t)?;
        if let Err(e) = p.validate() {
            let from = self.source_of(e.field).or_else(|| base.source_of(e.field));
            return Err(match from {
                Some(from) => anyhow::Error::from(e).context(from),
                None => e.into(),
            });
        }
        Ok(p)
    }

    /// Which of these layers gives the parameter at `path` last, in words.
    fn source_of(&self, path: &str) -> Option<String> {
        let set_path_of = |s: &str| {
            let k = s.split_once('=')?.0.trim();
            unit_alias(k)
                .map(|(p, _)| p.to_owned())
                .or_else(|| resolve_key(k).ok())
        };
        if let Some(s) = self
            .sets
            .iter()
            .rev()
            .find(|s| set_path_of(s).as_deref() == Some(path))
        {
            return Some(format!("--set {s:?}"));
        }
        if has_path(&self.table, path) {
            return Some("[params]".to_owned());
        }
        let f = self.file.as_ref()?;
        let t: Table = toml::from_str(&std::fs::read_to_string(f).ok()?).ok()?;
        has_path(&t, path).then(|| format!("parameter file {}", f.display()))
    }
}

/// Whether a table sets the dotted `path`.
fn has_path(t: &Table, path: &str) -> bool {
    let mut cur = t;
    let parts: Vec<&str> = path.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        match cur.get(*p) {
            Some(Value::Table(next)) => cur = next,
            _ => return false,
        }
    }
    cur.contains_key(parts[parts.len() - 1])
}

/// Builds a parameter set: defaults, then the file, then the table, then
/// the overrides. The result is validated.
pub fn build_params(file: Option<&Path>, table: &Table, sets: &[String]) -> Result<Params> {
    Overrides {
        file: file.map(Path::to_path_buf),
        table: table.clone(),
        sets: sets.to_vec(),
    }
    .over(&Overrides::default())
}

/// The name of an enum value as specs and tables write it (its serde
/// name, for example `stribeck_floor`).
pub fn name_of<T: serde::Serialize>(value: &T) -> String {
    match Value::try_from(value) {
        Ok(Value::String(s)) => s,
        _ => unreachable!("name_of is for enums of unit variants"),
    }
}

/// Parses an enum value from its serde name (for flags): the message lists
/// the accepted names.
pub fn parse_name<T: serde::de::DeserializeOwned>(s: &str) -> Result<T, String> {
    T::deserialize(Value::String(s.to_owned())).map_err(|e| format!("{s:?}: {e}"))
}

/// Parameters from a table that is known to be well-formed apart from the
/// swept values: used by grid axes over named parameters.
pub fn params_with(base: &Table, sets: &[(&str, f64)]) -> Result<Params> {
    let mut t = base.clone();
    for (p, v) in sets {
        set_path(&mut t, p, Value::Float(*v));
    }
    Params::deserialize(Value::Table(t)).map_err(|e| anyhow::anyhow!("{e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_by_full_and_short_name() {
        let p = build_params(
            None,
            &Table::new(),
            &["mu_e=0.9".into(), "laws.friction=printed".into()],
        )
        .unwrap();
        assert_eq!(p.bit_rock.mu_e, 0.9);
        assert_eq!(
            p.laws.friction,
            drillsweep_model::params::FrictionLaw::Printed
        );
        assert!(build_params(None, &Table::new(), &["nonsense=1".into()]).is_err());
        let e = build_params(None, &Table::new(), &["mu_d=2".into()]).unwrap_err();
        assert!(format!("{e:#}").contains("bit_rock.mu_d"), "{e:#}");
        let e = build_params(None, &Table::new(), &["mu_e=nan".into()]).unwrap_err();
        assert!(format!("{e:#}").contains("bit_rock.mu_e"), "{e:#}");
        let p = build_params(None, &Table::new(), &["depth_m=1600".into()]).unwrap();
        assert_eq!(p.operating.depth_m, 1600.0);
        // The grid's field-unit names, converted.
        let p = build_params(
            None,
            &Table::new(),
            &["omega_mr_rpm=60".into(), "f_b_klbf=10".into()],
        )
        .unwrap();
        assert!((p.operating.omega_mr_rad_s - 2.0 * std::f64::consts::PI).abs() < 1e-12);
        assert!((p.operating.f_b_n - 44_482.216_152_605).abs() < 1e-6);
    }

    #[test]
    fn wrong_types_name_the_field() {
        let t: Table = toml::from_str("[bit_rock]\nmu_e = \"high\"").unwrap();
        let e = build_params(None, &t, &[]).unwrap_err();
        assert!(format!("{e:#}").contains("bit_rock.mu_e"), "{e:#}");
    }
}
