//! The envelope's tables (`envelope.parquet`, `operating.parquet` along a
//! well) and the account of its run, from its rows.

use std::path::Path;

use anyhow::Result;
use drillsweep_model::envelope::{Bound, EnvelopeClass, Interval};
use polars::prelude::*;
use serde_json::json;

use super::Outcome;
use super::pairs::Row;
use super::spec::Job;
use super::well::Stretch;
use crate::output::manifest::{iso_time, remove_if_present, version_info, write_json};
use crate::output::table::{column_of, write_parquet};
use crate::run::exec::{TestPause, test_pause};

/// `envelope.parquet`.
pub fn frame(rows: &[Row]) -> Result<DataFrame> {
    Ok(DataFrame::new(
        rows.len(),
        vec![
            column_of("depth_m", rows, |r| r.depth_m),
            column_of("f_b_klbf", rows, |r| r.wob_klbf),
            column_of("rpm_from", rows, |r| r.interval.map(|i| i.rpm_from)),
            column_of("rpm_to", rows, |r| r.interval.map(|i| i.rpm_to)),
            column_of("class", rows, |r| r.interval.map(|i| i.class.as_str())),
            column_of("bound_from", rows, |r| {
                r.interval.map(|i| i.bound_from.as_str())
            }),
            column_of("bound_to", rows, |r| {
                r.interval.map(|i| i.bound_to.as_str())
            }),
            column_of("check_rpm", rows, |r| r.check_rpm),
            column_of("check_regimes", rows, |r| r.check_regimes.clone()),
            column_of("check_agrees", rows, |r| r.check_agrees),
            column_of("error", rows, |r| r.error.clone()),
        ],
    )?)
}

/// `operating.parquet` along a well: each stretch, the rig's logged speed
/// and WOB, the class there, and the safe margin: inside a `smooth_only`
/// interval the distance to its nearest bifurcation-bounded edge
/// (positive), outside the distance to the nearest `smooth_only` interval
/// (negative).
pub fn operating_frame(stretches: &[Stretch], rows: &[Row]) -> Result<DataFrame> {
    struct Op {
        from: f64,
        to: f64,
        depth: f64,
        wob: f64,
        rpm: f64,
        class: Option<&'static str>,
        safe: Option<f64>,
        distance: Option<f64>,
    }
    let ops: Vec<Op> = stretches
        .iter()
        .map(|s| {
            let depth = s.params.operating.depth_m;
            let rpm = s.rig_rpm();
            let mine: Vec<&Interval> = rows
                .iter()
                .filter(|r| r.depth_m == depth)
                .filter_map(|r| r.interval.as_ref())
                .collect();
            let class = mine
                .iter()
                .find(|i| rpm >= i.rpm_from && rpm <= i.rpm_to)
                .map(|i| i.class.as_str());
            // Inside a smooth-only interval: the nearest of its edges that a
            // bifurcation bounds (not the range's ends), and the margin to
            // it; outside: the nearest point of a smooth-only interval, the
            // distance to it negative.
            let inside = mine.iter().find(|i| {
                i.class == EnvelopeClass::SmoothOnly && rpm >= i.rpm_from && rpm <= i.rpm_to
            });
            let (safe, distance) = match inside {
                Some(i) => {
                    let edges = [
                        (i.bound_from != Bound::Range).then_some(i.rpm_from),
                        (i.bound_to != Bound::Range).then_some(i.rpm_to),
                    ];
                    let e = edges
                        .into_iter()
                        .flatten()
                        .min_by(|a, b| (a - rpm).abs().total_cmp(&(b - rpm).abs()));
                    (e, e.map(|e| (e - rpm).abs()))
                }
                None => {
                    let e = mine
                        .iter()
                        .filter(|i| i.class == EnvelopeClass::SmoothOnly)
                        .map(|i| rpm.clamp(i.rpm_from, i.rpm_to))
                        .min_by(|a, b| (a - rpm).abs().total_cmp(&(b - rpm).abs()));
                    (e, e.map(|e| -(e - rpm).abs()))
                }
            };
            Op {
                from: s.from_m,
                to: s.to_m,
                depth,
                wob: drillsweep_model::units::n_to_klbf(s.params.operating.f_b_n),
                rpm,
                class,
                safe,
                distance,
            }
        })
        .collect();
    Ok(DataFrame::new(
        ops.len(),
        vec![
            column_of("from_m", &ops, |o| o.from),
            column_of("to_m", &ops, |o| o.to),
            column_of("depth_m", &ops, |o| o.depth),
            column_of("f_b_klbf", &ops, |o| o.wob),
            column_of("rig_rpm", &ops, |o| o.rpm),
            column_of("class", &ops, |o| o.class),
            column_of("safe_edge_rpm", &ops, |o| o.safe),
            column_of("safe_margin_rpm", &ops, |o| o.distance),
        ],
    )?)
}

/// A computed envelope: its tables and the account of its run (the
/// manifest of `envelope`, `envelope.json` beside a sweep).
pub struct Computed {
    /// `envelope.parquet`.
    pub envelope: DataFrame,
    /// `operating.parquet`, along a well.
    pub operating: Option<DataFrame>,
    /// The account (JSON).
    pub account: serde_json::Value,
    /// Its rows and counts.
    pub outcome: Outcome,
}

/// The tables and account of computed rows.
pub fn assemble(
    job: &Job,
    rows: Vec<Row>,
    threads: Option<usize>,
    resolved: &serde_json::Value,
    started: std::time::SystemTime,
    wall_s: f64,
) -> Result<Computed> {
    let envelope = frame(&rows)?;
    let operating = match &job.well {
        Some(w) => Some(operating_frame(w, &rows)?),
        None => None,
    };
    let disagreements = rows
        .iter()
        .filter(|r| r.check_agrees == Some(false))
        .count();
    let failed = rows.iter().filter(|r| r.error.is_some()).count();
    let checked = rows.iter().filter(|r| r.check_agrees.is_some()).count();
    let account = json!({
        "kind": "envelope",
        "name": job.name,
        "status": "complete",
        "started": iso_time(started),
        "finished": iso_time(std::time::SystemTime::now()),
        "spec": resolved,
        "well": job.well.is_some(),
        "depths_m": job.depths_m,
        "wobs_klbf": job.wobs_klbf,
        "rpm": [job.rpm_from, job.rpm_to],
        "check_starts": job.check_starts,
        "checks": { "points": checked, "disagreements": disagreements },
        "failed_pairs": failed,
        "threads": threads,
        "cost": { "wall_s": wall_s },
        "build": version_info(),
    });
    Ok(Computed {
        envelope,
        operating,
        account,
        outcome: Outcome {
            rows,
            disagreements,
            failed,
        },
    })
}

impl Computed {
    /// Writes the tables and the account (named `account`) into `out`: the
    /// old account first removed, so that until the new one is written
    /// (last) no mix of old and new tables looks complete.
    pub fn write(&mut self, out: &Path, account: &str) -> Result<()> {
        remove_if_present(&out.join(account))?;
        write_parquet(&out.join("envelope.parquet"), &mut self.envelope)?;
        test_pause(out, TestPause::Written("envelope.parquet"));
        match &mut self.operating {
            Some(o) => write_parquet(&out.join("operating.parquet"), o)?,
            // A table of an earlier run along a well is not this run's.
            None => remove_if_present(&out.join("operating.parquet"))?,
        }
        write_json(&out.join(account), &self.account)
    }
}
