//! `envelope --well SPEC --follow`: a log read as a writer appends to it,
//! against the batch envelope of the same rows, through the faults of a
//! live feed.

use std::io::{BufRead, BufReader, Write};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::Duration;

use crate::common::*;

/// The sample well's spec and its lithology and label files in `d`, its
/// log `wells/reservoir-section.csv` holding the comment, the header and
/// its first `rows` rows; the log's lines.
fn sample_well_copy(d: &Path, rows: usize) -> Vec<String> {
    let src = sample_well();
    let wells = src.parent().unwrap().join("wells");
    std::fs::create_dir_all(d.join("wells")).unwrap();
    for f in [
        "reservoir-section-lithology.csv",
        "reservoir-section-labels.csv",
    ] {
        std::fs::copy(wells.join(f), d.join("wells").join(f)).unwrap();
    }
    std::fs::copy(&src, d.join("well.toml")).unwrap();
    let text = std::fs::read_to_string(wells.join("reservoir-section.csv")).unwrap();
    let lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut head = lines[..2 + rows].join("\n");
    head.push('\n');
    std::fs::write(d.join("wells/reservoir-section.csv"), head).unwrap();
    lines
}

/// The follower, its JSON lines arriving on a channel.
fn follow(d: &Path, out: &str) -> (Child, Receiver<serde_json::Value>) {
    let mut child = Command::new(BIN)
        .args([
            "envelope",
            "--well",
            "well.toml",
            "--follow",
            "--out",
            out,
            "--no-plot",
        ])
        .current_dir(d)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let (tx, rx) = channel();
    let stdout = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for l in BufReader::new(stdout).lines() {
            let l = l.unwrap();
            let v: serde_json::Value =
                serde_json::from_str(&l).unwrap_or_else(|e| panic!("not a JSON line: {l:?}: {e}"));
            if tx.send(v).is_err() {
                break;
            }
        }
    });
    (child, rx)
}

/// Lines until one satisfies `stop` (the program's own output is the
/// condition waited for; the minute is only a guard against a hang).
fn until(
    rx: &Receiver<serde_json::Value>,
    mut stop: impl FnMut(&serde_json::Value) -> bool,
) -> Vec<serde_json::Value> {
    let mut got = Vec::new();
    loop {
        let v = rx
            .recv_timeout(Duration::from_secs(120))
            .unwrap_or_else(|e| panic!("no line for two minutes ({e}); so far {got:?}"));
        let done = stop(&v);
        got.push(v);
        if done {
            return got;
        }
    }
}

fn append(path: &Path, text: &str) {
    let mut f = std::fs::OpenOptions::new().append(true).open(path).unwrap();
    f.write_all(text.as_bytes()).unwrap();
    f.flush().unwrap();
}

fn event(v: &serde_json::Value) -> &str {
    v["event"].as_str().unwrap_or("")
}

#[test]
fn a_followed_log_gives_its_batch_envelope_through_a_live_feeds_faults() {
    let d = tmp("follow");
    let log = d.join("wells/reservoir-section.csv");
    // 60 rows written before the follower starts, 540 more appended by a
    // writer at one row per 10 ms (1,470 to 1,619.75 m: shale, two basalts,
    // sandstone), with a pause, a row written in two halves, a null row and
    // an off-bottom row among them.
    let lines = sample_well_copy(&d, 60);
    let (mut child, rx) = follow(&d, "live");
    let start = until(&rx, |v| event(v) == "ready");
    let ready = start.last().unwrap();
    assert_eq!(ready["samples"], 60, "{ready}");
    let rows: Vec<String> = lines[62..602].to_vec();
    let log_w = log.clone();
    let writer = std::thread::spawn(move || {
        for (k, r) in rows.iter().enumerate() {
            match k {
                100 => std::thread::sleep(Duration::from_millis(500)),
                200 => {
                    // Half a line, a pause, the rest.
                    let (a, b) = r.split_at(r.len() - 3);
                    append(&log_w, a);
                    std::thread::sleep(Duration::from_millis(300));
                    append(&log_w, &format!("{b}\n"));
                    continue;
                }
                300 => {
                    let depth: f64 = r.split(',').next().unwrap().parse().unwrap();
                    append(&log_w, &format!("{depth},,150.0\n{depth},0.1,150.0\n"));
                }
                _ => {}
            }
            append(&log_w, &format!("{r}\n"));
            std::thread::sleep(Duration::from_millis(10));
        }
    });
    // A sample's own line comes as soon as its nodes are in, so a later
    // sample's may come before an earlier one's: wait until every row of
    // the log has its own (comment, header, 600 rows, the two bad rows).
    let last_line = 2 + 540 + 60 + 2;
    let own = |v: &serde_json::Value| event(v) == "sample" && v["method"] != "provisional";
    let mut owned: std::collections::BTreeSet<u64> = start
        .iter()
        .filter(|v| own(v))
        .map(|v| v["line"].as_u64().unwrap())
        .collect();
    let mut missing = 600 - owned.len();
    let got = until(&rx, |v| {
        if own(v) {
            let line = v["line"].as_u64().unwrap();
            if line <= last_line as u64 && owned.insert(line) {
                missing -= 1;
            }
        }
        missing == 0
    });
    writer.join().unwrap();
    let all: Vec<&serde_json::Value> = start
        .iter()
        .chain(&got)
        .filter(|v| event(v) == "sample")
        .collect();
    // A row whose nodes were not in had a provisional line first (the last
    // sample's envelope), then its own.
    let provisional = |v: &&&serde_json::Value| v["method"] == "provisional";
    let mut samples: Vec<&serde_json::Value> =
        all.iter().filter(|v| !provisional(v)).copied().collect();
    samples.sort_by_key(|v| v["line"].as_u64());
    assert_eq!(samples.len(), 600, "one line per row (no repeated depths)");
    for p in all.iter().filter(provisional) {
        let own = samples.iter().position(|v| v["line"] == p["line"]);
        let at = all.iter().position(|v| std::ptr::eq(*v, *p)).unwrap();
        let own_at = all
            .iter()
            .position(|v| v["line"] == p["line"] && !provisional(&v));
        assert!(own.is_some() && own_at > Some(at), "{p}");
    }
    // The half-written row was read once, whole.
    let half = &lines[62 + 200];
    let wob: f64 = half.split(',').nth(1).unwrap().parse().unwrap();
    let its: Vec<_> = samples
        .iter()
        .filter(|v| v["line"] == (2 + 60 + 200 + 1) as u64)
        .collect();
    assert_eq!(its.len(), 1, "{its:?}");
    assert!((its[0]["f_b_klbf"].as_f64().unwrap() - wob).abs() < 1e-9);
    // The null and off-bottom rows: a line each saying so.
    let skipped: Vec<&serde_json::Value> = got.iter().filter(|v| event(v) == "skipped").collect();
    assert_eq!(skipped.len(), 2, "{skipped:?}");
    assert!(skipped[0]["reason"].as_str().unwrap().contains("null"));
    assert!(
        skipped[1]["reason"]
            .as_str()
            .unwrap()
            .contains("off bottom")
    );

    // The batch envelope of the same file: the same class at the rig's
    // speed at every sample, every edge within 0.1 rpm (two lattices laid
    // differently, docs/envelope.md).
    let batch = d.join("batch");
    std::fs::create_dir_all(batch.join("wells")).unwrap();
    for f in [
        "reservoir-section.csv",
        "reservoir-section-lithology.csv",
        "reservoir-section-labels.csv",
    ] {
        std::fs::copy(d.join("wells").join(f), batch.join("wells").join(f)).unwrap();
    }
    std::fs::copy(d.join("well.toml"), batch.join("well.toml")).unwrap();
    ok(
        &[
            "envelope",
            "--well",
            "well.toml",
            "--check-starts",
            "0",
            "--out",
            "b",
            "--no-plot",
        ],
        &batch,
    );
    let o = read(&batch.join("b/operating.parquet"));
    assert_eq!(o.height(), 600);
    let (z, class, edge) = (
        f64s(&o, "depth_m"),
        strs(&o, "class"),
        f64s(&o, "safe_edge_rpm"),
    );
    for (i, v) in samples.iter().enumerate() {
        assert_eq!(v["depth_m"].as_f64().unwrap(), z[i]);
        assert_eq!(v["class"].as_str().unwrap(), class[i], "{v}");
        let e = v["safe_edge_rpm"].as_f64().unwrap();
        assert!((e - edge[i]).abs() < 0.1, "{v} against {} rpm", edge[i]);
        assert_eq!(v["rig_rpm"].as_f64().unwrap(), f64s(&o, "rig_rpm")[i]);
    }

    // The file replaced by another (renamed over it): read from its head.
    let mut fresh = lines[..2 + 5].join("\n");
    fresh.push('\n');
    std::fs::write(d.join("wells/new.csv"), fresh).unwrap();
    std::fs::rename(d.join("wells/new.csv"), &log).unwrap();
    let after = until(&rx, |v| {
        event(v) == "sample" && v["line"] == 7 && v["method"] != "provisional"
    });
    let replaced: Vec<_> = after.iter().filter(|v| event(v) == "replaced").collect();
    assert_eq!(replaced.len(), 1, "{after:?}");
    assert_eq!(replaced[0]["samples_dropped"], 600);
    // Its rows' nodes were computed for the first file: no provisional line.
    assert_eq!(after.iter().filter(|v| event(v) == "sample").count(), 5);

    // Ctrl-C: exit 130, the tables of the samples seen since.
    let ok_kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok_kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let t = read(&d.join("live/operating.parquet"));
    assert_eq!(t.height(), 5);
    assert_eq!(&f64s(&t, "depth_m"), &z[..5]);
    let e = read(&d.join("live/envelope.parquet"));
    assert!(e.height() >= 5);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("live/manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["follow"]["ended_by"], "signal");
}

#[test]
fn follow_refuses_what_it_cannot_follow_naming_it() {
    let d = tmp("follow-refusals");
    sample_well_copy(&d, 5);
    let spec = std::fs::read_to_string(d.join("well.toml")).unwrap();
    let refused = |args: &[&str], says: &[&str]| {
        let o = run(args, &d);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for s in says {
            assert!(err.contains(s), "{args:?}: {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
    };
    // A Parquet log, a LAS log.
    for ext in ["parquet", "las"] {
        let name = format!("{ext}.toml");
        write_spec(
            &d,
            &name,
            &spec.replace("wells/reservoir-section.csv", &format!("wells/x.{ext}")),
        );
        refused(
            &["envelope", "--well", &name, "--follow", "--out", "o"],
            &[&format!("x.{ext}"), "cannot be followed"],
        );
    }
    // Sharded.
    refused(
        &[
            "envelope",
            "--well",
            "well.toml",
            "--follow",
            "--shard",
            "0/2",
            "--out",
            "o",
        ],
        &["--shard", "--follow"],
    );
    // A header without the mapped WOB column, and one without rpm.
    for (col, field) in [("wob_klbf", "columns.wob"), ("rpm", "columns.rotary_speed")] {
        let log = std::fs::read_to_string(d.join("wells/reservoir-section.csv")).unwrap();
        std::fs::write(
            d.join(format!("wells/no-{col}.csv")),
            log.replace(col, "other"),
        )
        .unwrap();
        let name = format!("no-{col}.toml");
        write_spec(
            &d,
            &name,
            &spec.replace(
                "wells/reservoir-section.csv",
                &format!("wells/no-{col}.csv"),
            ),
        );
        refused(
            &["envelope", "--well", &name, "--follow", "--out", "o"],
            &[&format!("no-{col}.csv"), "line 2", col, field],
        );
    }
    // Flags of a batch run.
    refused(
        &[
            "envelope",
            "--well",
            "well.toml",
            "--follow",
            "--method",
            "full",
            "--out",
            "o",
        ],
        &["--method full", "--follow"],
    );
    refused(
        &[
            "envelope",
            "--well",
            "well.toml",
            "--follow",
            "--verify-samples",
            "3",
            "--out",
            "o",
        ],
        &["--verify-samples", "--follow"],
    );
}
