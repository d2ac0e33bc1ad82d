//! A run's manifest in words: what was run, with which parameters, how
//! long, how many cases failed and why. Each kind of manifest (a sweep's,
//! a continuation's, an envelope's) has its own sentences; what a sentence
//! needs and the manifest lacks is left out, never guessed.

use serde_json::Value;

/// A number as a person writes it (no trailing zeros, at most 6 significant
/// digits).
pub(super) fn num(v: &Value) -> String {
    match v.as_f64() {
        Some(x) if x.fract() == 0.0 && x.abs() < 1e12 => format!("{x:.0}"),
        Some(x) => {
            let s = format!("{:.6}", x);
            let g = format!("{:.5e}", x);
            let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
            if s.len() <= 10 && s != "0" && s != "-0" {
                s
            } else {
                let (m, e) = g.split_once('e').unwrap_or((&g, "0"));
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
        }
        None => v.as_str().map_or_else(|| v.to_string(), str::to_owned),
    }
}

fn list(v: &Value) -> String {
    v.as_array()
        .map(|a| a.iter().map(num).collect::<Vec<_>>().join(", "))
        .unwrap_or_default()
}

/// How long and when, and with which build.
fn cost(m: &Value, wall: &Value) -> String {
    let started = m["started_at"].as_str().or(m["started"].as_str());
    let finished = m["finished_at"].as_str().or(m["finished"].as_str());
    let mut s = match wall.as_f64() {
        Some(w) if w >= 120.0 => format!("It took {} min {:.0} s", (w / 60.0).floor(), w % 60.0),
        Some(w) => format!("It took {w:.2} s"),
        None => "Its duration is not recorded".to_string(),
    };
    if let Some(t) = m["threads"].as_u64() {
        s += &format!(" on {t} threads");
    }
    if let (Some(a), Some(b)) = (started, finished) {
        s += &format!(", from {a} to {b}");
    }
    let b = if m["version"].is_object() {
        &m["version"]
    } else {
        &m["build"]
    };
    if let Some(v) = b["drillsweep_version"].as_str() {
        s += &format!(", with drillsweep {v}");
        if let Some(c) = b["git_commit"].as_str() {
            s += &format!(" (commit {c})");
        }
    }
    s + "."
}

/// The sweep's axes in words.
fn sweep_what(spec: &Value, m: &Value) -> String {
    let name = spec["name"].as_str().unwrap_or("unnamed");
    let d = &spec["depth"];
    if d.is_object() {
        let mut s = format!(
            "Depth sweep `{name}` from {} to {} m every {} m",
            num(&d["from_m"]),
            num(&d["to_m"]),
            num(&d["step_m"])
        );
        if d["at_log_samples"] == true {
            s = format!("Depth sweep `{name}` at every logged sample");
        }
        if let Some(p) = d["well"]["log"]["path"].as_str() {
            s += &format!(", on the well log {p}");
            let r = &m["log_import"]["report"];
            if r.is_object() {
                s += &format!(
                    " ({} of {} rows used)",
                    num(&r["used_rows"]),
                    num(&r["rows"])
                );
            }
        }
        if let Some(c) = d["continuation"].as_str() {
            let how = if c == "both" {
                "forward and backward"
            } else {
                c
            };
            s += &format!(
                ", continued {how}, each segment starting from {}",
                d["start"].as_str().unwrap_or("rest")
            );
        }
        return s + ".";
    }
    let g = &spec["grid"];
    let axes: Vec<String> = g["axis"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|x| {
                    let n = x["name"].as_str().unwrap_or("?");
                    if x["values"].is_array() {
                        format!("{n} at {}", list(&x["values"]))
                    } else {
                        format!(
                            "{n} from {} to {} ({} {} values)",
                            num(&x["start"]),
                            num(&x["stop"]),
                            num(&x["count"]),
                            x["spacing"].as_str().unwrap_or("linear")
                        )
                    }
                })
                .collect()
        })
        .unwrap_or_default();
    let mut s = format!("Grid `{name}` over {}", axes.join("; "));
    if g["refine"].as_u64().is_some_and(|r| r > 0) {
        s += &format!(", its boundaries refined {} times", num(&g["refine"]));
    }
    if let Some(st) = g["start"].as_str() {
        s += &format!(", every case from {st}");
    }
    s + "."
}

fn window(spec: &Value) -> Option<String> {
    let w = &spec["window"];
    if w["mode"] == "fixed" {
        return Some(format!(
            "Window: the paper's fixed window ({} s, the last {} s summarised).",
            num(&w["duration_s"]),
            num(&w["summary_s"])
        ));
    }
    let s = &w["settle"];
    s.is_object().then(|| {
        format!(
            "Window: settled on the attractor (tolerance {}, cap {} s; a chaotic verdict must persist to {} s).",
            num(&s["tolerance"]),
            num(&s["max_duration_s"]),
            num(&s["chaos_confirm_to_s"])
        )
    })
}

fn census(spec: &Value) -> Option<String> {
    let c = &spec["census"];
    c.is_object().then(|| {
        format!(
            "Attractor census of every case: rest, rotating and pick-up starts and {} seeded random starts (seed {}).",
            num(&c["random_starts"]),
            num(&c["seed"])
        )
    })
}

/// The sentences of a sweep's manifest (`manifest.json` of `run` / `grid`).
pub(super) fn sweep(m: &Value) -> Vec<String> {
    let spec = &m["spec"]["spec"];
    let mut out = vec![sweep_what(spec, m)];
    out.extend(window(spec));
    out.extend(census(spec));
    let c = &m["cases"];
    out.push(format!(
        "{} of {} cases done ({} failed), status {}{}.",
        num(&c["done"]),
        num(&c["planned"]),
        num(&c["failed"]),
        m["status"].as_str().unwrap_or("unknown"),
        match (m["shard"]["index"].as_u64(), m["shard"]["count"].as_u64()) {
            (Some(i), Some(n)) if n > 1 => format!(", shard {i} of {n}"),
            _ => String::new(),
        }
    ));
    out.push(cost(m, &m["wall_s"]));
    out
}

/// The sentences of a continuation's manifest.
pub(super) fn continuation(m: &Value) -> Vec<String> {
    let st = &m["settings"];
    let mut s = format!(
        "Continuation `{}` in {} from {} to {}, starting from {}",
        m["name"].as_str().unwrap_or("continue"),
        m["param"].as_str().unwrap_or("?"),
        num(&st["from"]),
        num(&st["to"]),
        m["start"].as_str().unwrap_or("?")
    );
    if let Some(p) = m["second_param"].as_str() {
        s += &format!(", for each value of {p}");
    }
    let mut out = vec![s + "."];
    if let Some(bs) = m["branches"].as_array() {
        for b in bs {
            out.push(format!(
                "Branch {} ({}{}): {} points, {} special; it ended: {}.",
                num(&b["branch_id"]),
                b["family"].as_str().unwrap_or("?"),
                if b["second_value"].is_null() {
                    String::new()
                } else {
                    format!(" at {}", num(&b["second_value"]))
                },
                num(&b["points"]),
                num(&b["special_points"]),
                b["end"].as_str().unwrap_or("not recorded")
            ));
        }
    }
    if let Some(f) = m["failed_slices"].as_array().filter(|f| !f.is_empty()) {
        out.push(format!(
            "{} values of the second parameter failed: {}.",
            f.len(),
            Value::Array(f.clone())
        ));
    }
    out.push(format!(
        "Status {}.",
        m["status"].as_str().unwrap_or("unknown")
    ));
    out.push(cost(m, &m["cost"]["wall_s"]));
    out
}

/// The sentences of an envelope's manifest (`manifest.json` of `envelope`,
/// or `envelope.json` beside a depth sweep).
pub(super) fn envelope(m: &Value) -> Vec<String> {
    let rpm = list(&m["rpm"]).replace(", ", " to ");
    let mut out = vec![if m["well"] == true {
        format!(
            "Envelope `{}` along the well, at every sample of its log, over {rpm} rpm.",
            m["name"].as_str().unwrap_or("envelope")
        )
    } else {
        format!(
            "Envelope `{}` at {} m for WOB {} klbf, over {rpm} rpm.",
            m["name"].as_str().unwrap_or("envelope"),
            list(&m["depths_m"]),
            list(&m["wobs_klbf"])
        )
    }];
    let t = &m["tracked"];
    if t.is_object() {
        let mut line = format!(
            "Tracked: {} nodes of the atlas computed ({} failed), {} samples computed in full",
            num(&t["nodes"]),
            num(&t["nodes_failed"]),
            num(&t["samples_full"]),
        );
        let v = &t["verify"];
        if v["samples"].as_u64().is_some_and(|n| n > 0) {
            line += &format!(
                "; {} samples verified against the full envelope: classes at the rig's rpm differ at {}, intervals at {}, largest edge difference {} rpm",
                num(&v["samples"]),
                num(&v["classes_at_rig_differ"]),
                num(&v["intervals_differ"]),
                num(&v["max_edge_diff_rpm"])
            );
        }
        out.push(line + ".");
    }
    if m["check_starts"].as_u64().is_some_and(|n| n > 0) {
        out.push(format!(
            "Each interval checked by a census of {} random starts: {} check points, {} disagreements.",
            num(&m["check_starts"]),
            num(&m["checks"]["points"]),
            num(&m["checks"]["disagreements"])
        ));
    }
    out.push(format!(
        "{} (depth, WOB) pairs failed; status {}.",
        num(&m["failed_pairs"]),
        m["status"].as_str().unwrap_or("unknown")
    ));
    out.push(cost(m, &m["cost"]["wall_s"]));
    out
}

/// `section.field = value` for every parameter, in the manifest's order.
pub(super) fn parameters(params: &Value) -> Vec<(String, String)> {
    let mut out = Vec::new();
    if let Some(o) = params.as_object() {
        for (section, fields) in o {
            match fields.as_object() {
                Some(f) => {
                    for (k, v) in f {
                        out.push((format!("{section}.{k}"), num(v)));
                    }
                }
                None => out.push((section.clone(), num(fields))),
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn numbers_read_as_written() {
        assert_eq!(num(&json!(1800.0)), "1800");
        assert_eq!(num(&json!(0.00033)), "0.00033");
        assert_eq!(num(&json!(1.09e7)), "10900000");
        assert_eq!(num(&json!(1e-10)), "1e-10");
        assert_eq!(num(&json!(132.21173)), "132.21173");
        assert_eq!(num(&json!("shale")), "shale");
    }

    #[test]
    fn a_grid_manifest_says_its_axes_and_its_failures() {
        let m = json!({
            "spec": {"spec": {"name": "g", "grid": {"axis": [
                {"name": "omega_mr_rpm", "start": 60.0, "stop": 200.0, "count": 8, "spacing": "linear"},
                {"name": "depth_m", "values": [1800.0]}], "start": "rest"}}},
            "cases": {"done": 8, "planned": 8, "failed": 2},
            "status": "complete", "wall_s": 1.5, "threads": 2
        });
        let s = sweep(&m).join(" ");
        assert!(
            s.contains("omega_mr_rpm from 60 to 200 (8 linear values); depth_m at 1800"),
            "{s}"
        );
        assert!(s.contains("8 of 8 cases done (2 failed)"), "{s}");
        assert!(s.contains("It took 1.50 s on 2 threads"), "{s}");
    }
}
