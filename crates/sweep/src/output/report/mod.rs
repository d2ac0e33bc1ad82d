//! `report.html`: one self-contained page for a result folder (a depth
//! sweep, a grid, a census, a continuation, an envelope, or the main job's
//! sweep with its envelope along the well). It opens from a file with no
//! server and no network: the tables are embedded as JSON, the pictures are
//! drawn by the page's own script (`report.js`, plain JavaScript, no
//! library) as SVG, with hover, click and zoom; the Parquet files and the
//! static pictures are linked beside it.
//!
//! What the page shows is decided here (which charts, on which columns);
//! the script only draws what it is given, so a folder the page does not
//! know gets its tables and its manifest in words, and no guessed chart.

mod columns;
mod page;
mod words;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow};
use serde_json::{Value, json};

use crate::input::axis::AxisKind;
use crate::output::plot::{CLASSES, REGIMES, census_class, regime_color, regime_label};
use crate::output::table::{read_parquet, strings};

/// The folder's tables, read once: (name, frame), in [`TABLES`]' order.
type Frames = Vec<(&'static str, polars::prelude::DataFrame)>;

/// The tables a page knows, in the order it shows them.
const TABLES: [&str; 9] = [
    "operating",
    "envelope",
    "cases",
    "attractors",
    "maxima",
    "branches",
    "points",
    "curves",
    "verify",
];

/// Reads a JSON file of the folder, if it is there.
fn read_json(path: &Path) -> Result<Option<Value>> {
    if !path.exists() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text)
        .map(Some)
        .with_context(|| format!("{}: not valid JSON", path.display()))
}

/// The varying axes of a grid, as `cases.parquet` columns, in the spec's
/// order (an axis of one value does not vary).
fn grid_axes(spec: &Value) -> Vec<String> {
    spec["grid"]["axis"]
        .as_array()
        .map(|axes| {
            axes.iter()
                .filter(|a| {
                    a["values"]
                        .as_array()
                        .map_or(a["count"].as_u64().unwrap_or(1), |v| v.len() as u64)
                        > 1
                })
                .filter_map(|a| AxisKind::parse(a["name"].as_str()?).ok())
                .map(|k| k.column().to_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// The census class of each row of `cases` from its attractors (the class
/// the regime maps draw), or None without a census.
fn census_classes(frames: &Frames) -> Result<Option<Vec<Value>>> {
    let frame = |name: &str| frames.iter().find(|(t, _)| *t == name).map(|(_, df)| df);
    let (Some(att), Some(cases)) = (frame("attractors"), frame("cases")) else {
        return Ok(None);
    };
    let ids: Vec<Option<u64>> = att.column("case_id")?.u64()?.iter().collect();
    let regimes = strings(att, "regime")?;
    let mut by_case: HashMap<u64, Vec<String>> = HashMap::new();
    for (id, r) in ids.into_iter().zip(regimes) {
        if let (Some(id), Some(r)) = (id, r) {
            by_case.entry(id).or_default().push(r);
        }
    }
    let ids: Vec<Option<u64>> = cases.column("case_id")?.u64()?.iter().collect();
    Ok(Some(
        ids.into_iter()
            .map(|id| match id.and_then(|id| by_case.get(&id)) {
                Some(r) => json!(census_class(r)),
                None => Value::Null,
            })
            .collect(),
    ))
}

/// Failures by message: `[{"table", "count", "message"}]`, from each
/// table's `error` column.
fn failures(frames: &Frames) -> Result<Vec<Value>> {
    let mut out = Vec::new();
    for (t, df) in frames {
        if !matches!(*t, "cases" | "envelope" | "operating" | "verify") {
            continue;
        }
        if df.column("error").is_err() {
            continue;
        }
        let mut counts: Vec<(String, usize)> = Vec::new();
        for e in strings(df, "error")?.into_iter().flatten() {
            match counts.iter_mut().find(|(m, _)| *m == e) {
                Some((_, n)) => *n += 1,
                None => counts.push((e, 1)),
            }
        }
        out.extend(
            counts
                .into_iter()
                .map(|(m, n)| json!({"table": t, "count": n, "message": m})),
        );
    }
    Ok(out)
}

/// The pictures in the folder (linked), and the trajectory pictures of
/// cases (`cases/ID/case.svg` or `.png`, what `simulate --plot-dir` writes).
fn pictures(dir: &Path) -> Result<(Vec<String>, serde_json::Map<String, Value>)> {
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .with_context(|| format!("cannot list {}", dir.display()))?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".png") || n.ends_with(".svg"))
        .collect();
    files.sort();
    let mut cases = serde_json::Map::new();
    if let Ok(entries) = std::fs::read_dir(dir.join("cases")) {
        for e in entries.flatten() {
            let Ok(id) = e.file_name().into_string() else {
                continue;
            };
            for ext in ["svg", "png"] {
                if e.path().join(format!("case.{ext}")).exists() {
                    cases.insert(id.clone(), json!(format!("cases/{id}/case.{ext}")));
                    break;
                }
            }
        }
    }
    Ok((files, cases))
}

/// The charts the folder's tables make.
fn charts(frames: &Frames, manifest: &Value, tables: &[String]) -> Result<Vec<Value>> {
    let has = |t: &str| tables.iter().any(|x| x == t);
    let spec = &manifest["spec"]["spec"];
    let mut out = Vec::new();
    if has("operating") && has("envelope") {
        out.push(json!({"kind": "envelope_well", "title": "The envelope along the well, with the rig's logged speed"}));
    } else if has("envelope") {
        out.push(json!({"kind": "envelope_pairs", "title": "The envelope: rotary-speed intervals at each depth and WOB"}));
    }
    if has("cases") && has("maxima") && spec["depth"].is_object() {
        out.push(json!({"kind": "depth", "title": "Bifurcation diagram over depth: x maxima of the bit, coloured by regime"}));
    }
    if has("cases") && spec["grid"].is_object() {
        let axes = grid_axes(spec);
        out.push(json!({"kind": "map", "title": "Regime map", "axes": axes, "color": "regime"}));
        if let Some(classes) = census_classes(frames)? {
            out.push(json!({
                "kind": "map",
                "title": "Census map: the coexisting attractors of each case",
                "axes": axes,
                "color": "census_class",
                "values": classes,
            }));
        }
    }
    if has("branches") {
        out.push(json!({"kind": "branches", "title": "Branches: x maxima against the continuation parameter (solid stable, dashed unstable)"}));
    }
    if has("curves") {
        out.push(json!({"kind": "curves", "title": "Two-parameter curves of the special points"}));
    }
    Ok(out)
}

/// Maxima a page holds in full; above this many, [`thinned_maxima`].
const MAXIMA_IN_FULL: usize = 200_000;

/// Levels the x maxima are told apart by in a thinned table: a thousandth
/// of their range, finer than a pixel of the diagram (about 270 px high).
const MAXIMA_LEVELS: f64 = 1000.0;

/// The maxima with, of each case's, one per thousandth of the range of all
/// (the first in time): what the diagram draws, in a tenth to a third of
/// the rows of a long well's (Volve F-5 at every sample: 986,769).
fn thinned_maxima(df: &polars::prelude::DataFrame) -> Result<polars::prelude::DataFrame> {
    let ids: Vec<Option<u64>> = df.column("case_id")?.u64()?.iter().collect();
    let x: Vec<Option<f64>> = df.column("x_max_m")?.f64()?.iter().collect();
    let (lo, hi) = x
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let step = ((hi - lo) / MAXIMA_LEVELS).max(f64::MIN_POSITIVE);
    let mut seen = std::collections::HashSet::new();
    let keep: polars::prelude::BooleanChunked = ids
        .iter()
        .zip(&x)
        .map(|(id, v)| match (id, v) {
            (Some(id), Some(v)) => seen.insert((*id, ((v - lo) / step).round() as i64)),
            _ => true,
        })
        .collect();
    Ok(df.filter(&keep)?)
}

/// What the folder is, for the page's title.
fn kind_of(manifest: &Value, tables: &[String]) -> &'static str {
    let has = |t: &str| tables.iter().any(|x| x == t);
    match manifest["kind"].as_str() {
        Some("continuation") => "continuation",
        Some("envelope") if has("operating") => "envelope along a well",
        Some("envelope") => "envelope",
        _ if manifest["spec"]["spec"]["depth"].is_object() => "depth sweep",
        _ if has("attractors") => "grid with a census",
        _ => "grid",
    }
}

/// The palette the pictures of `plot` use, so the page and the PNGs agree.
fn palette() -> Value {
    let hex = |c: plotters::style::RGBColor| format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2);
    json!({
        "regimes": REGIMES.iter().map(|r| json!([r, hex(regime_color(Some(r))), regime_label(r)])).collect::<Vec<_>>(),
        "failed": hex(regime_color(None)),
        "classes": CLASSES.iter().map(|(n, c, name, _)| json!([n, hex(*c), name])).collect::<Vec<_>>(),
    })
}

/// Writes `dir/report.html` and returns its path.
pub fn write(dir: &Path) -> Result<PathBuf> {
    if !dir.is_dir() {
        return Err(anyhow!("{}: no such folder", dir.display()));
    }
    let manifest = read_json(&dir.join("manifest.json"))?.ok_or_else(|| {
        anyhow!(
            "{} is not a drillsweep result folder: one holds manifest.json beside its tables (a sweep, a grid, a continuation or an envelope)",
            dir.display()
        )
    })?;
    let beside = read_json(&dir.join("envelope.json"))?;
    // Each table read once, in the page's order.
    let mut frames: Frames = Vec::new();
    for t in TABLES {
        let path = dir.join(format!("{t}.parquet"));
        if path.exists() {
            frames.push((t, read_parquet(&path)?));
        }
    }
    let tables: Vec<String> = frames.iter().map(|(t, _)| (*t).to_owned()).collect();
    if tables.is_empty() {
        return Err(anyhow!(
            "{}: no table to report (expected one of {}.parquet)",
            dir.display(),
            TABLES.join(".parquet, ")
        ));
    }
    let mut words = match manifest["kind"].as_str() {
        Some("continuation") => words::continuation(&manifest),
        Some("envelope") => words::envelope(&manifest),
        _ => words::sweep(&manifest),
    };
    if let Some(e) = &beside {
        words.extend(words::envelope(e));
    }
    let params = if manifest["spec"]["params"].is_object() {
        &manifest["spec"]["params"]
    } else {
        &manifest["spec"]["spec"]["params"]
    };
    let (files, case_pictures) = pictures(dir)?;
    let kind = kind_of(&manifest, &tables);
    let name = manifest["spec"]["spec"]["name"]
        .as_str()
        .or(manifest["name"].as_str())
        .unwrap_or("result");
    let manifest_files: Vec<&str> = std::iter::once("manifest.json")
        .chain(beside.as_ref().map(|_| "envelope.json"))
        .collect();
    let meta = json!({
        "title": format!("{name}: {kind}"),
        "kind": kind,
        "folder": dir.file_name().map(|n| n.to_string_lossy().into_owned()),
        "words": words,
        "parameters": words::parameters(params),
        "set": manifest["spec"]["set"],
        "failures": failures(&frames)?,
        "charts": charts(&frames, &manifest, &tables)?,
        "pictures": files,
        "case_pictures": case_pictures,
        "palette": palette(),
        "manifest_files": manifest_files,
    });
    let mut data = String::from("{\"meta\":");
    data.push_str(&serde_json::to_string(&meta)?);
    data.push_str(",\"tables\":{");
    for (i, (t, df)) in frames.iter().enumerate() {
        let file = format!("{t}.parquet");
        let whole = df.height();
        let thinned = (*t == "maxima" && whole > MAXIMA_IN_FULL)
            .then(|| thinned_maxima(df))
            .transpose()?;
        if i > 0 {
            data.push(',');
        }
        data.push_str(&serde_json::to_string(t)?);
        data.push(':');
        data.push_str(&columns::table_json(
            &file,
            thinned.as_ref().unwrap_or(df),
            whole,
        )?);
    }
    data.push_str("}}");
    let path = dir.join("report.html");
    crate::output::manifest::write_text(&path, &page::html(&meta["title"], &data))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use polars::prelude::*;

    #[test]
    fn thinned_maxima_keep_one_per_level_of_each_case() {
        // Case 0: three maxima within a thousandth of the range, one apart;
        // case 1: the same value as one of case 0's, kept apart from them.
        let df = df!(
            "case_id" => [0u64, 0, 0, 0, 1],
            "x_max_m" => [0.0, 1.0e-4, 2.0e-4, 0.5, 1.0],
            "t_s" => [1.0, 2.0, 3.0, 4.0, 5.0],
        )
        .unwrap();
        let t = super::thinned_maxima(&df).unwrap();
        let kept: Vec<f64> = t
            .column("t_s")
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect();
        assert_eq!(kept, [1.0, 4.0, 5.0]);
    }
}
