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
use super::tracked::{TrackedInfo, Verified};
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
            column_of("k_c_n_per_m", rows, |r| r.k_c_n_per_m),
            column_of("lithology", rows, |r| r.lithology.as_str()),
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
            column_of("method", rows, |r| r.method.as_str()),
            column_of("method_reason", rows, |r| r.method_reason.clone()),
        ],
    )?)
}

/// `verify.parquet`: the tracked samples computed in full as well.
pub fn verify_frame(v: &[Verified]) -> Result<DataFrame> {
    Ok(DataFrame::new(
        v.len(),
        vec![
            column_of("pair", v, |r| r.pair),
            column_of("depth_m", v, |r| r.depth_m),
            column_of("rig_rpm", v, |r| r.rig_rpm),
            column_of("class_tracked", v, |r| r.class_tracked),
            column_of("class_full", v, |r| r.class_full),
            column_of("same_intervals", v, |r| r.same_intervals),
            column_of("max_edge_diff_rpm", v, |r| r.max_edge_diff_rpm),
            column_of("worst_edge", v, |r| r.worst_edge),
            column_of("difference", v, |r| r.difference.clone()),
            column_of("error", v, |r| r.error.clone()),
            column_of("check_points", v, |r| r.check_points),
            column_of("check_disagreements", v, |r| r.check_disagreements),
        ],
    )?)
}

/// Where the rig stands in one stretch's envelope, and what it can do
/// about it at its logged WOB.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Standing {
    /// The class of the interval holding the rig's speed (None: outside
    /// the searched range, or the pair failed).
    pub class: Option<EnvelopeClass>,
    /// Inside a `smooth_only` interval, its nearest edge that a
    /// bifurcation bounds; outside, the nearest point of a `smooth_only`
    /// interval, rpm.
    pub safe_edge_rpm: Option<f64>,
    /// The distance to `safe_edge_rpm`, positive inside, negative outside.
    pub safe_margin_rpm: Option<f64>,
    /// The nearest speed at or below the rig's where only smooth drilling
    /// remains (the rig's own inside a `smooth_only` interval), rpm, and
    /// what bounds it there.
    pub smooth_down: Option<(f64, Bound)>,
    /// The same at or above the rig's speed.
    pub smooth_up: Option<(f64, Bound)>,
}

impl Standing {
    /// The rig at `rpm` among one pair's intervals.
    pub fn of(rpm: f64, intervals: &[&Interval]) -> Self {
        let holds = |i: &&&Interval| rpm >= i.rpm_from && rpm <= i.rpm_to;
        let class = intervals.iter().find(holds).map(|i| i.class);
        let smooth: Vec<&Interval> = intervals
            .iter()
            .copied()
            .filter(|i| i.class == EnvelopeClass::SmoothOnly)
            .collect();
        let nearest = |a: &f64, b: &f64| (a - rpm).abs().total_cmp(&(b - rpm).abs());
        let inside = smooth.iter().find(|i| rpm >= i.rpm_from && rpm <= i.rpm_to);
        let (safe, margin) = match inside {
            Some(i) => {
                let e = [
                    (i.bound_from != Bound::Range).then_some(i.rpm_from),
                    (i.bound_to != Bound::Range).then_some(i.rpm_to),
                ]
                .into_iter()
                .flatten()
                .min_by(nearest);
                (e, e.map(|e| (e - rpm).abs()))
            }
            None => {
                let e = smooth
                    .iter()
                    .map(|i| rpm.clamp(i.rpm_from, i.rpm_to))
                    .min_by(nearest);
                (e, e.map(|e| -(e - rpm).abs()))
            }
        };
        let (down, up) = match inside {
            // No change of speed needed: the rig's own speed, bounded by
            // the interval's own ends.
            Some(i) => (Some((rpm, i.bound_from)), Some((rpm, i.bound_to))),
            None => (
                smooth
                    .iter()
                    .filter(|i| i.rpm_to < rpm)
                    .max_by(|a, b| a.rpm_to.total_cmp(&b.rpm_to))
                    .map(|i| (i.rpm_to, i.bound_to)),
                smooth
                    .iter()
                    .filter(|i| i.rpm_from > rpm)
                    .min_by(|a, b| a.rpm_from.total_cmp(&b.rpm_from))
                    .map(|i| (i.rpm_from, i.bound_from)),
            ),
        };
        Self {
            class,
            safe_edge_rpm: safe,
            safe_margin_rpm: margin,
            smooth_down: down,
            smooth_up: up,
        }
    }
}

/// `operating.parquet` along a well: each stretch with the operating point
/// its envelope was taken at (so that a row reruns as one `envelope` or
/// `simulate` case), the rig's logged speed and WOB, the class there, the
/// safe margin ([`Standing`]) and the advice: the nearest speeds down and
/// up at the logged WOB where only smooth drilling remains, and the edge
/// that bounds each.
pub fn operating_frame(
    stretches: &[Stretch],
    rows: &[Row],
    wob_down: Option<&[Option<(f64, Bound)>]>,
) -> Result<DataFrame> {
    struct Op<'a> {
        s: &'a Stretch,
        rpm: f64,
        at: Standing,
        first: Option<&'a Row>,
        wob: Option<(f64, Bound)>,
    }
    // The rows of each stretch (by its index; the rows are in pair order,
    // a shard's hold its own pairs only).
    let mut of: std::collections::BTreeMap<u32, Vec<&Row>> = Default::default();
    for r in rows {
        of.entry(r.pair).or_default().push(r);
    }
    let wob = |i: usize| wob_down.and_then(|w| w.get(i).copied().flatten());
    let ops: Vec<Op> = stretches
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let rpm = s.rig_rpm();
            let mine = of.get(&(i as u32)).map_or(&[][..], Vec::as_slice);
            let ivs: Vec<&Interval> = mine.iter().filter_map(|r| r.interval.as_ref()).collect();
            Op {
                s,
                rpm,
                at: Standing::of(rpm, &ivs),
                first: mine.first().copied(),
                wob: wob(i),
            }
        })
        .collect();
    let bound = |b: Option<(f64, Bound)>| b.map(|(_, e)| e.as_str());
    Ok(DataFrame::new(
        ops.len(),
        vec![
            column_of("from_m", &ops, |o| o.s.from_m),
            column_of("to_m", &ops, |o| o.s.to_m),
            column_of("depth_m", &ops, |o| o.s.params.operating.depth_m),
            column_of("f_b_klbf", &ops, |o| {
                drillsweep_model::units::n_to_klbf(o.s.params.operating.f_b_n)
            }),
            column_of("rig_rpm", &ops, |o| o.rpm),
            column_of("k_c_n_per_m", &ops, |o| o.s.params.formation.k_c_n_per_m),
            column_of("lithology", &ops, |o| {
                o.s.params.formation.lithology.as_str()
            }),
            column_of("class", &ops, |o| o.at.class.map(|c| c.as_str())),
            column_of("safe_edge_rpm", &ops, |o| o.at.safe_edge_rpm),
            column_of("safe_margin_rpm", &ops, |o| o.at.safe_margin_rpm),
            column_of("smooth_rpm_down", &ops, |o| o.at.smooth_down.map(|d| d.0)),
            column_of("smooth_edge_down", &ops, |o| bound(o.at.smooth_down)),
            column_of("smooth_rpm_up", &ops, |o| o.at.smooth_up.map(|u| u.0)),
            column_of("smooth_edge_up", &ops, |o| bound(o.at.smooth_up)),
            column_of("smooth_wob_down_klbf", &ops, |o| o.wob.map(|w| w.0)),
            column_of("smooth_wob_edge", &ops, |o| bound(o.wob)),
            column_of("method", &ops, |o| o.first.map(|r| r.method.as_str())),
            column_of("method_reason", &ops, |o| {
                o.first.and_then(|r| r.method_reason.clone())
            }),
            column_of("error", &ops, |o| o.first.and_then(|r| r.error.clone())),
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
    /// `verify.parquet`, of a tracked run that verified samples.
    pub verify: Option<DataFrame>,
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
    tracked: Option<&TrackedInfo>,
) -> Result<Computed> {
    let envelope = frame(&rows)?;
    let operating = match &job.well {
        Some(w) => Some(operating_frame(
            w,
            &rows,
            tracked.map(|t| t.wob_down.as_slice()),
        )?),
        None => None,
    };
    // At every sample the census checks are those of the verified samples.
    let verified = tracked.map_or(&[][..], |t| t.verified.as_slice());
    let disagreements = rows
        .iter()
        .filter(|r| r.check_agrees == Some(false))
        .count()
        + verified
            .iter()
            .map(|v| v.check_disagreements as usize)
            .sum::<usize>();
    let failed = rows.iter().filter(|r| r.error.is_some()).count();
    let checked = rows.iter().filter(|r| r.check_agrees.is_some()).count()
        + verified
            .iter()
            .map(|v| v.check_points as usize)
            .sum::<usize>();
    let mut account = json!({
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
    let mut verify = None;
    if let Some(t) = tracked {
        account["tracked"] = tracked_account(t);
        verify = Some(verify_frame(&t.verified)?);
    }
    Ok(Computed {
        envelope,
        operating,
        verify,
        account,
        outcome: Outcome {
            rows,
            disagreements,
            failed,
        },
    })
}

/// The account of a tracked run: its lattice, nodes, the samples computed
/// in full, its cost and its verification.
fn tracked_account(t: &TrackedInfo) -> serde_json::Value {
    let v = &t.verified;
    let classes_differ = v
        .iter()
        .filter(|r| r.error.is_none() && r.class_tracked != r.class_full)
        .count();
    let shapes_differ = v
        .iter()
        .filter(|r| r.error.is_none() && !r.same_intervals)
        .count();
    let max_diff = v
        .iter()
        .filter_map(|r| r.max_edge_diff_rpm)
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
    json!({
        "atlas": t.atlas,
        "nodes": t.nodes,
        "nodes_failed": t.nodes_failed,
        "samples_full": t.full,
        "samples_lobed_edge_in_play": t.lobed[0],
        "samples_lobed_edge_computed": t.lobed[1],
        "cost_s": { "nodes": t.cost_s[0], "samples": t.cost_s[1], "verify": t.cost_s[2] },
        "verify": {
            "samples": v.len(),
            "failed": v.iter().filter(|r| r.error.is_some()).count(),
            "classes_at_rig_differ": classes_differ,
            "intervals_differ": shapes_differ,
            "max_edge_diff_rpm": max_diff,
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
        // A table of an earlier run that this one does not write is not
        // this run's.
        for (name, t) in [
            ("operating.parquet", &mut self.operating),
            ("verify.parquet", &mut self.verify),
        ] {
            match t {
                Some(t) => write_parquet(&out.join(name), t)?,
                None => remove_if_present(&out.join(name))?,
            }
        }
        write_json(&out.join(account), &self.account)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use drillsweep_model::bifurcation::SpecialKind;

    fn iv(from: f64, to: f64, class: EnvelopeClass, a: Bound, b: Bound) -> Interval {
        Interval {
            rpm_from: from,
            rpm_to: to,
            class,
            bound_from: a,
            bound_to: b,
        }
    }

    /// The sample well's shape at one depth: smooth only up to the Hopf
    /// point at 40 rpm, stick-slip only to 60, bistable to the fold of
    /// cycles at 150, smooth only above it.
    fn envelope() -> Vec<Interval> {
        use EnvelopeClass::*;
        let hopf = Bound::Rotation(SpecialKind::Hopf);
        vec![
            iv(20.0, 40.0, SmoothOnly, Bound::Range, hopf),
            iv(40.0, 60.0, StickSlipOnly, hopf, hopf),
            iv(60.0, 150.0, Bistable, hopf, Bound::CycleFold),
            iv(150.0, 200.0, SmoothOnly, Bound::CycleFold, Bound::Range),
        ]
    }

    #[test]
    fn a_rig_in_a_bistable_window_is_told_the_nearest_smooth_speeds_and_their_edges() {
        let e = envelope();
        let refs: Vec<&Interval> = e.iter().collect();
        let s = Standing::of(120.0, &refs);
        assert_eq!(s.class, Some(EnvelopeClass::Bistable));
        assert_eq!(s.smooth_up, Some((150.0, Bound::CycleFold)));
        assert_eq!(
            s.smooth_down,
            Some((40.0, Bound::Rotation(SpecialKind::Hopf)))
        );
        assert_eq!(s.safe_edge_rpm, Some(150.0));
        assert_eq!(s.safe_margin_rpm, Some(-30.0));
    }

    #[test]
    fn a_rig_in_a_smooth_window_needs_no_change_and_keeps_its_margin() {
        let e = envelope();
        let refs: Vec<&Interval> = e.iter().collect();
        let s = Standing::of(170.0, &refs);
        assert_eq!(s.class, Some(EnvelopeClass::SmoothOnly));
        assert_eq!(s.smooth_up, Some((170.0, Bound::Range)));
        assert_eq!(s.smooth_down, Some((170.0, Bound::CycleFold)));
        // The range's end is no edge: the margin is to the fold.
        assert_eq!(s.safe_edge_rpm, Some(150.0));
        assert_eq!(s.safe_margin_rpm, Some(20.0));
        // Outside the range: no class, the nearest smooth speed below.
        let s = Standing::of(250.0, &refs);
        assert_eq!(s.class, None);
        assert_eq!(s.smooth_up, None);
        assert_eq!(s.smooth_down, Some((200.0, Bound::Range)));
        assert_eq!(s.safe_margin_rpm, Some(-50.0));
    }
}
