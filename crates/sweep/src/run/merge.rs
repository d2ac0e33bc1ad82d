//! Merging shard outputs into one result folder.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use polars::prelude::*;
use serde_json::{Value, json};

use crate::output::manifest::{iso_time, version_info, write_json};
use crate::output::table::{read_parquet, write_parquet};

/// The shards `K/N` of the sweep that the manifests' shard entries lack
/// (every entry must have the same N).
fn missing_shards(shards: &[Value]) -> Vec<String> {
    let count = shards
        .iter()
        .filter_map(|s| s["count"].as_u64())
        .max()
        .unwrap_or(1);
    (0..count)
        .filter(|k| {
            !shards
                .iter()
                .any(|s| s["index"].as_u64() == Some(*k) && s["count"].as_u64() == Some(count))
        })
        .map(|k| format!("{k}/{count}"))
        .collect()
}

fn read_manifest(d: &Path) -> Result<Value> {
    let mpath = d.join("manifest.json");
    serde_json::from_str(
        &std::fs::read_to_string(&mpath)
            .with_context(|| format!("cannot read {}", mpath.display()))?,
    )
    .with_context(|| format!("{}: not valid JSON", mpath.display()))
}

/// The row order that sorts `keys` (stable).
fn stable_order<T: Ord + Copy>(keys: &[T]) -> IdxCa {
    let mut order: Vec<IdxSize> = (0..keys.len() as IdxSize).collect();
    order.sort_by_key(|&i| (keys[i as usize], i));
    IdxCa::from_vec("idx".into(), order)
}

/// The rows of `df` in the order of its `key` column (stable), `key`
/// dropped.
fn sorted_by(df: DataFrame, key: &str) -> Result<DataFrame> {
    let k: Vec<u32> = df.column(key)?.u32()?.into_no_null_iter().collect();
    Ok(df.take(&stable_order(&k))?.drop(key)?)
}

/// `t` appended to the rows gathered so far (the first table starts them).
fn append(acc: &mut Option<DataFrame>, t: DataFrame) -> PolarsResult<()> {
    match acc.as_mut() {
        None => *acc = Some(t),
        Some(a) => {
            a.vstack_mut(&t)?;
        }
    }
    Ok(())
}

/// The shards of the run that the manifests' entries lack; an error
/// naming them unless `partial` (`what`: the sweep or the envelope, of
/// `given` folders).
fn require_all(shards: &[Value], partial: bool, what: &str, given: usize) -> Result<Vec<String>> {
    let missing = missing_shards(shards);
    if !missing.is_empty() && !partial {
        bail!(
            "shards {} of the {what} are missing ({given} given); merge them all, or pass --partial",
            missing.join(", "),
        );
    }
    Ok(missing)
}

/// Merges the folders of `envelope --shard K/N` runs: their tables in pair
/// order (`pair_index`, then dropped), as the unsharded run writes them.
fn merge_envelopes(dirs: &[PathBuf], out: &Path, partial: bool, force: bool) -> Result<()> {
    use crate::output::table::PAIR_INDEX;
    if !force && out.join("envelope.parquet").exists() {
        bail!(
            "{} already holds results: pass --force to replace them",
            out.display()
        );
    }
    let first = read_manifest(&dirs[0])?;
    let mut shards = Vec::new();
    let mut tables: [Option<DataFrame>; 2] = [None, None];
    let mut seen = std::collections::BTreeSet::new();
    for d in dirs {
        let m = read_manifest(d)?;
        if m["kind"] != "envelope" || m["shard"].is_null() {
            bail!(
                "{}: not the folder of an `envelope --shard K/N` run",
                d.display()
            );
        }
        if m["spec"] != first["spec"] {
            bail!(
                "{}: comes from a different envelope than {}",
                d.display(),
                dirs[0].display()
            );
        }
        shards.push(m["shard"].clone());
        for (k, name) in ["envelope.parquet", "operating.parquet"].iter().enumerate() {
            let p = d.join(name);
            if !p.exists() {
                continue;
            }
            let t = read_parquet(&p)?;
            if k == 0 {
                let idx: std::collections::BTreeSet<u32> =
                    t.column(PAIR_INDEX)?.u32()?.into_no_null_iter().collect();
                if let Some(i) = idx.iter().find(|i| seen.contains(*i)) {
                    bail!("pair {i} appears in more than one shard ({})", d.display());
                }
                seen.extend(idx);
            }
            append(&mut tables[k], t)?;
        }
    }
    let missing = require_all(&shards, partial, "envelope", dirs.len())?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let [envelope, operating] = tables;
    let mut e = sorted_by(
        envelope.context("no envelope.parquet in the shards")?,
        PAIR_INDEX,
    )?;
    write_parquet(&out.join("envelope.parquet"), &mut e)?;
    if let Some(o) = operating {
        write_parquet(
            &out.join("operating.parquet"),
            &mut sorted_by(o, PAIR_INDEX)?,
        )?;
    }
    let mut m = first;
    m["status"] = json!(if missing.is_empty() {
        "complete"
    } else {
        "partial"
    });
    m["shard"] = Value::Null;
    m["shards"] = json!(shards);
    m["missing_shards"] = json!(missing);
    m["merged_from"] = json!(
        dirs.iter()
            .map(|d| d.display().to_string())
            .collect::<Vec<_>>()
    );
    m["finished"] = json!(iso_time(std::time::SystemTime::now()));
    write_json(&out.join("manifest.json"), &m)?;
    eprintln!(
        "merged {} envelope shards: {} rows into {}",
        dirs.len(),
        e.height(),
        out.display()
    );
    Ok(())
}

fn sorted_by_case(df: DataFrame) -> Result<DataFrame> {
    let ids: Vec<u64> = df.column("case_id")?.u64()?.into_no_null_iter().collect();
    Ok(df.take(&stable_order(&ids))?)
}

/// Merges the `cases.parquet` and `maxima.parquet` of several shard folders
/// into `out`, sorted by case id. The shards must come from the same spec
/// and parameters, no case may appear twice, every shard of the sweep must
/// be there (unless `partial`: the manifest then says `partial`), and `out`
/// must not hold other results (unless `force`).
pub fn merge(dirs: &[PathBuf], out: &Path, partial: bool, force: bool) -> Result<()> {
    if let Some(first) = dirs.first() {
        if read_manifest(first)?["kind"] == "envelope" {
            return merge_envelopes(dirs, out, partial, force);
        }
    }
    if !force && out.join("cases.parquet").exists() {
        bail!(
            "{} already holds results: pass --force to replace them",
            out.display()
        );
    }
    let mut spec: Option<Value> = None;
    let mut cases: Option<DataFrame> = None;
    let mut maxima: Option<DataFrame> = None;
    let mut attractors: Option<DataFrame> = None;
    let (mut planned, mut total) = (0u64, 0u64);
    let mut shards = Vec::new();
    for d in dirs {
        let m = read_manifest(d)?;
        if m["status"] != "complete" {
            bail!(
                "{}: the shard is not complete (status {}); resume it first",
                d.display(),
                m["status"]
            );
        }
        match &spec {
            None => spec = Some(m["spec"].clone()),
            Some(s) if *s != m["spec"] => {
                bail!(
                    "{}: comes from a different spec or parameters than {}",
                    d.display(),
                    dirs[0].display()
                )
            }
            _ => {}
        }
        planned += m["cases"]["planned"].as_u64().unwrap_or(0);
        total = m["cases"]["total_in_sweep"].as_u64().unwrap_or(0);
        shards.push(m["shard"].clone());
        let c = read_parquet(&d.join("cases.parquet"))?;
        let x = read_parquet(&d.join("maxima.parquet"))?;
        append(&mut cases, c)
            .map_err(anyhow::Error::from)
            .with_context(|| format!("{}: cases.parquet has other columns", d.display()))?;
        append(&mut maxima, x)?;
        let apath = d.join("attractors.parquet");
        if apath.exists() {
            append(&mut attractors, read_parquet(&apath)?)?;
        }
    }
    let mut cases = sorted_by_case(cases.context("no shard folders")?)?;
    let mut maxima = sorted_by_case(maxima.context("no shard folders")?)?;
    let ids: Vec<u64> = cases
        .column("case_id")?
        .u64()?
        .into_no_null_iter()
        .collect();
    if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
        bail!("case {} appears in more than one shard", w[0]);
    }
    let missing = require_all(&shards, partial, "sweep", dirs.len())?;

    let failed = cases
        .column("status")?
        .str()?
        .iter()
        .filter(|s| *s == Some("error"))
        .count();
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    write_parquet(&out.join("cases.parquet"), &mut cases)?;
    write_parquet(&out.join("maxima.parquet"), &mut maxima)?;
    if let Some(a) = attractors {
        write_parquet(&out.join("attractors.parquet"), &mut sorted_by_case(a)?)?;
    }
    write_json(
        &out.join("manifest.json"),
        &json!({
            "status": if missing.is_empty() { "complete" } else { "partial" },
            "missing_shards": missing,
            "version": version_info(),
            "spec": spec,
            "merged_from": dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>(),
            "shards": shards,
            "cases": { "planned": planned, "done": ids.len(), "failed": failed, "total_in_sweep": total },
            "finished_at": iso_time(std::time::SystemTime::now()),
        }),
    )?;
    if (ids.len() as u64) < total {
        eprintln!(
            "merge: warning: {} of {total} cases present; some shards are missing",
            ids.len()
        );
    }
    eprintln!(
        "merged {} shards: {} cases ({failed} failed) into {}",
        dirs.len(),
        ids.len(),
        out.display()
    );
    Ok(())
}
