//! Parameter files and `--set` overrides.
//!
//! A parameter file is TOML with the structure of
//! [`drillsweep_model::Params`] (`[bit_rock] mu_e = 0.8`); unknown keys are
//! rejected. An override `key=value` names a field by its dotted path
//! (`bit_rock.mu_e`) or by its last part when that is unique (`mu_e`).

use std::path::Path;

use anyhow::{Context, Result, bail};
use drillsweep_model::Params;
use serde_json::Value;

/// Deep-merges `over` into `base` (tables merge, values replace).
fn merge(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

fn leaf_paths(v: &Value, prefix: &str, out: &mut Vec<String>) {
    if let Value::Object(m) = v {
        for (k, v) in m {
            let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            if v.is_object() { leaf_paths(v, &p, out) } else { out.push(p) }
        }
    }
}

/// All settable parameter paths (`bit_rock.mu_e`, ...).
pub fn parameter_paths() -> Vec<String> {
    let mut out = Vec::new();
    leaf_paths(&serde_json::to_value(Params::default()).expect("params serialise"), "", &mut out);
    out
}

/// Resolves a key (full path or unique last part) to a full path.
pub fn resolve_key(key: &str) -> Result<String> {
    let paths = parameter_paths();
    if paths.iter().any(|p| p == key) {
        return Ok(key.to_owned());
    }
    let hits: Vec<&String> = paths.iter().filter(|p| p.rsplit('.').next() == Some(key)).collect();
    match hits.as_slice() {
        [one] => Ok((*one).clone()),
        [] => bail!("unknown parameter `{key}` (known: {})", paths.join(", ")),
        many => bail!(
            "parameter `{key}` is ambiguous: {}",
            many.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// Sets `path` in a JSON tree of parameters.
pub fn set_path(root: &mut Value, path: &str, value: Value) {
    let mut cur = root;
    let parts: Vec<&str> = path.split('.').collect();
    for p in &parts[..parts.len() - 1] {
        cur = cur
            .as_object_mut()
            .expect("parameter tables are objects")
            .entry((*p).to_owned())
            .or_insert_with(|| Value::Object(Default::default()));
    }
    cur.as_object_mut().expect("parameter tables are objects").insert(parts[parts.len() - 1].to_owned(), value);
}

/// Parses the value of a `--set`: a TOML value (number, boolean, string),
/// or a bare word taken as a string (`laws.friction=printed`).
fn parse_value(s: &str) -> Value {
    match toml::from_str::<toml::Table>(&format!("v = {s}")) {
        Ok(t) => serde_json::to_value(&t["v"]).unwrap_or(Value::String(s.to_owned())),
        Err(_) => Value::String(s.to_owned()),
    }
}

/// Builds a parameter set: defaults, then the file, then the table, then
/// the overrides. The result is validated.
pub fn build_params(file: Option<&Path>, table: &toml::Table, sets: &[String]) -> Result<Params> {
    let mut v = serde_json::to_value(Params::default())?;
    if let Some(f) = file {
        let text = std::fs::read_to_string(f)
            .with_context(|| format!("cannot read parameter file {}", f.display()))?;
        let t: toml::Table = toml::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}: {}", f.display(), e.to_string().trim_end()))?;
        // Check the file alone first, so that its own mistakes name it.
        let mut alone = serde_json::to_value(Params::default())?;
        merge(&mut alone, serde_json::to_value(&t)?);
        serde_json::from_value::<Params>(alone)
            .map_err(|e| anyhow::anyhow!("{}: {e}", f.display()))?;
        merge(&mut v, serde_json::to_value(t)?);
    }
    if !table.is_empty() {
        merge(&mut v, serde_json::to_value(table)?);
        serde_json::from_value::<Params>(v.clone()).map_err(|e| anyhow::anyhow!("[params]: {e}"))?;
    }
    for s in sets {
        let (k, val) = s
            .split_once('=')
            .with_context(|| format!("--set {s:?}: expected KEY=VALUE, for example mu_e=0.8"))?;
        let path = resolve_key(k.trim()).with_context(|| format!("--set {s:?}"))?;
        set_path(&mut v, &path, parse_value(val.trim()));
        serde_json::from_value::<Params>(v.clone()).map_err(|e| anyhow::anyhow!("--set {s:?}: {e}"))?;
    }
    let p: Params = serde_json::from_value(v)?;
    p.validate()?;
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_by_full_and_short_name() {
        let p = build_params(None, &toml::Table::new(), &["mu_e=0.9".into(), "laws.friction=printed".into()])
            .unwrap();
        assert_eq!(p.bit_rock.mu_e, 0.9);
        assert_eq!(p.laws.friction, drillsweep_model::params::FrictionLaw::Printed);
        assert!(build_params(None, &toml::Table::new(), &["nonsense=1".into()]).is_err());
        let e = build_params(None, &toml::Table::new(), &["mu_d=2".into()]).unwrap_err();
        assert!(format!("{e:#}").contains("bit_rock.mu_d"), "{e:#}");
    }
}
