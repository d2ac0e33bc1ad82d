//! `drillsweep envelope`: the safe operating envelope at each depth and
//! weight on bit ([`drillsweep_model::bifurcation::envelope`]), each
//! interval checked by an attractor census at its middle, into
//! `envelope.parquet`, `manifest.json` and a picture.
//!
//! The (depth, WOB) pairs run in parallel on the rayon pool; each pair is
//! computed on its own, so the table does not depend on the thread count.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use drillsweep_model::bifurcation::ContinuationSettings;
use drillsweep_model::bifurcation::envelope::{Bound, EnvelopeClass, Interval, envelope};
use drillsweep_model::units::{klbf_to_n, rpm_to_rad_s};
use drillsweep_model::{Case, CensusOptions, InitialState, Params, Regime, census};
use polars::prelude::*;
use rayon::prelude::*;
use serde_json::json;

mod resume;

use crate::output::manifest::{iso_time, version_info, write_json};
use crate::output::table::{column_of, write_parquet};

/// The shooting tolerance of the envelope's branches: at 1800 m, WOB 2 to 20
/// klbf, every interval's end moves by at most 9e-4 rpm from its value at
/// the continuation's default 1e-10, for a quarter less time
/// (docs/envelope.md).
pub const ENVELOPE_RTOL: f64 = 1e-8;

/// The Newton tolerance that goes with [`ENVELOPE_RTOL`].
pub const ENVELOPE_NEWTON_TOL: f64 = 1e-6;

/// Most (depth, WOB) pairs of one run.
pub const MAX_PAIRS: usize = 10_000;

/// A resolved envelope job.
#[derive(Debug, Clone)]
pub struct Job {
    /// Name (output folder under `results/`).
    pub name: String,
    /// Base parameters (rock, string, laws).
    pub params: Params,
    /// Depths, m.
    pub depths_m: Vec<f64>,
    /// Weights on bit, klbf.
    pub wobs_klbf: Vec<f64>,
    /// The rotary-speed range searched, rpm.
    pub rpm_from: f64,
    /// Its top, rpm.
    pub rpm_to: f64,
    /// Random starts of each check point's census (0: no checks).
    pub check_starts: u32,
    /// Along a well instead of `depths_m` x `wobs_klbf`: one pair per
    /// stretch of its operating point (see [`Stretch`]).
    pub well: Option<Vec<Stretch>>,
}

/// A stretch of a well with one operating point: its envelope is computed
/// at its middle depth and its WOB, and the rig's logged speed is placed in
/// it.
#[derive(Debug, Clone)]
pub struct Stretch {
    /// Top and bottom of the stretch, m.
    pub from_m: f64,
    /// See `from_m`.
    pub to_m: f64,
    /// The parameters at the middle depth (the well's operating point).
    pub params: Params,
}

impl Stretch {
    /// The stretches of a depth sweep's well over its whole range (or
    /// samples every `every_m`).
    pub fn of_well(path: &Path, sets: &[String], every_m: Option<f64>) -> Result<Vec<Self>> {
        let w = crate::continuation::well::WellPath::load(path, sets)?;
        match every_m {
            Some(step) => Self::every(&w, step),
            None => Self::of_path(&w),
        }
        .with_context(|| format!("{}", path.display()))
    }

    /// Samples of a well every `step_m` (each standing for `step_m` of
    /// it, its operating point the well's at the sample's depth): for logs,
    /// whose operating point jumps from one metre to the next.
    pub fn every(w: &crate::continuation::well::WellPath, step_m: f64) -> Result<Vec<Self>> {
        if !(step_m.is_finite() && step_m > 0.0) {
            bail!("--every-m {step_m}: expected a distance > 0");
        }
        let (a, b) = w.range();
        let n = ((b - a) / step_m).floor() as usize + 1;
        if n > MAX_PAIRS {
            bail!("--every-m {step_m}: {n} samples, more than the {MAX_PAIRS} accepted");
        }
        (0..n)
            .map(|k| {
                let d = a + k as f64 * step_m;
                let params = w.at(d).map_err(|e| anyhow::anyhow!("{e}"))?;
                Ok(Self {
                    from_m: (d - 0.5 * step_m).max(a),
                    to_m: (d + 0.5 * step_m).min(b),
                    params,
                })
            })
            .collect()
    }

    /// The stretches of a well's path.
    pub fn of_path(w: &crate::continuation::well::WellPath) -> Result<Vec<Self>> {
        let (a, b) = w.range();
        w.stretches(a, b, crate::continuation::WELL_JUMP)
            .into_iter()
            .map(|(from, to)| {
                let params = w
                    .at(0.5 * (from + to))
                    .map_err(|e| anyhow::anyhow!("{e}"))?;
                Ok(Self {
                    from_m: from,
                    to_m: to,
                    params,
                })
            })
            .collect()
    }

    /// The rig's rotary speed here, rpm.
    pub fn rig_rpm(&self) -> f64 {
        drillsweep_model::units::rad_s_to_rpm(self.params.operating.omega_mr_rad_s)
    }
}

impl Job {
    /// Checks the job; messages name the flag.
    pub fn check(&self) -> Result<()> {
        crate::input::spec::check_name(&self.name)?;
        if !(self.rpm_from.is_finite()
            && self.rpm_to.is_finite()
            && self.rpm_from > 0.0
            && self.rpm_to > self.rpm_from)
        {
            bail!(
                "--rpm {}:{}: expected A:B with 0 < A < B",
                self.rpm_from,
                self.rpm_to
            );
        }
        if self.check_starts > crate::input::spec::MAX_CENSUS_STARTS {
            bail!(
                "--check-starts {}: expected 0 to {}",
                self.check_starts,
                crate::input::spec::MAX_CENSUS_STARTS
            );
        }
        if let Some(w) = &self.well {
            if w.is_empty() {
                bail!("--well: no stretch of the well to take an envelope of");
            }
            return Ok(());
        }
        if self.depths_m.is_empty() {
            bail!("--depth-m: no depths");
        }
        if self.wobs_klbf.is_empty() {
            bail!("--wob-klbf: no weights on bit");
        }
        let n = self.depths_m.len() * self.wobs_klbf.len();
        if n > MAX_PAIRS {
            bail!("{n} (depth, WOB) pairs, more than the {MAX_PAIRS} accepted");
        }
        for &d in &self.depths_m {
            for &w in &self.wobs_klbf {
                self.pair_params(d, w)
                    .with_context(|| format!("depth {d} m, WOB {w} klbf"))?;
            }
        }
        Ok(())
    }

    fn pair_params(&self, depth_m: f64, wob_klbf: f64) -> Result<Params> {
        let mut p = self.params.clone();
        p.operating.depth_m = depth_m;
        p.operating.f_b_n = klbf_to_n(wob_klbf);
        p.operating.omega_mr_rad_s = rpm_to_rad_s(self.rpm_from);
        p.validate()?;
        Ok(p)
    }
}

/// One interval with its check.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Row {
    /// Depth, m.
    pub depth_m: f64,
    /// WOB, klbf.
    pub wob_klbf: f64,
    /// The interval (None: the pair failed, see `error`).
    pub interval: Option<Interval>,
    /// The check point, rpm.
    pub check_rpm: Option<f64>,
    /// The regimes of the census's attractors there, sorted, comma-joined.
    pub check_regimes: Option<String>,
    /// Whether they are what the class says.
    pub check_agrees: Option<bool>,
    /// Why the pair failed.
    pub error: Option<String>,
}

/// Whether a census's attractor regimes fit a class.
fn agrees(class: EnvelopeClass, regimes: &[Regime]) -> bool {
    let normal = regimes.contains(&Regime::Normal);
    let stick = regimes.iter().any(|r| r.has_stick());
    let bounce = regimes.iter().any(|r| r.has_bounce());
    let (n, s, b) = class.expects();
    n.is_none_or(|x| x == normal) && s.is_none_or(|x| x == stick) && b.is_none_or(|x| x == bounce)
}

fn pair(job: &Job, depth_m: f64, wob_klbf: f64, given: Option<&Params>) -> Vec<Row> {
    let fail = |e: String| {
        vec![Row {
            depth_m,
            wob_klbf,
            interval: None,
            check_rpm: None,
            check_regimes: None,
            check_agrees: None,
            error: Some(e),
        }]
    };
    let p = match given {
        Some(p) => {
            let mut p = p.clone();
            p.operating.omega_mr_rad_s = rpm_to_rad_s(job.rpm_from);
            p
        }
        None => match job.pair_params(depth_m, wob_klbf) {
            Ok(p) => p,
            Err(e) => return fail(format!("{e:#}")),
        },
    };
    let settings = ContinuationSettings {
        from: job.rpm_from,
        to: job.rpm_to,
        rtol: ENVELOPE_RTOL,
        newton_tol: ENVELOPE_NEWTON_TOL,
        ..ContinuationSettings::default()
    };
    let env = match envelope(&p, &settings) {
        Ok(e) => e,
        Err(e) => return fail(e.to_string()),
    };
    env.intervals
        .iter()
        .map(|iv| {
            let mid = 0.5 * (iv.rpm_from + iv.rpm_to);
            let (regimes, ok) = if job.check_starts > 0 {
                let mut q = p.clone();
                q.operating.omega_mr_rad_s = rpm_to_rad_s(mid);
                let opts = CensusOptions {
                    random_starts: job.check_starts,
                    seed: 1,
                    early_stop: true,
                };
                match census(&Case::new(q, InitialState::Rest), &opts) {
                    Ok(c) => {
                        let mut r: Vec<Regime> =
                            c.attractors.iter().map(|a| a.summary.regime).collect();
                        r.retain(|r| *r != Regime::Unsettled);
                        let mut names: Vec<&str> = r.iter().map(|r| r.as_str()).collect();
                        names.sort_unstable();
                        names.dedup();
                        (Some(names.join(",")), Some(agrees(iv.class, &r)))
                    }
                    Err(e) => (Some(format!("census failed: {e}")), None),
                }
            } else {
                (None, None)
            };
            Row {
                depth_m,
                wob_klbf,
                interval: Some(*iv),
                check_rpm: (job.check_starts > 0).then_some(mid),
                check_regimes: regimes,
                check_agrees: ok,
                error: None,
            }
        })
        .collect()
}

/// The (depth, WOB) pairs of the job, in table order, with a stretch's
/// parameters.
pub fn pairs(job: &Job) -> Vec<(f64, f64, Option<&Params>)> {
    match &job.well {
        Some(w) => w
            .iter()
            .map(|s| {
                let o = &s.params.operating;
                (
                    o.depth_m,
                    drillsweep_model::units::n_to_klbf(o.f_b_n),
                    Some(&s.params),
                )
            })
            .collect(),
        None => job
            .depths_m
            .iter()
            .flat_map(|&d| job.wobs_klbf.iter().map(move |&w| (d, w, None)))
            .collect(),
    }
}

/// The rows of some pairs (each pair's intervals, or its error row).
pub fn rows_of(job: &Job, pairs: &[(f64, f64, Option<&Params>)]) -> Vec<Row> {
    pairs
        .iter()
        .flat_map(|&(d, w, p)| pair(job, d, w, p))
        .collect()
}

/// Computes every pair on `threads` workers (0 or None: all cores).
pub fn compute(job: &Job, threads: Option<usize>) -> Result<Vec<Row>> {
    let pool = crate::run::exec::worker_pool(threads)?;
    let pairs = pairs(job);
    Ok(pool.install(|| {
        pairs
            .par_iter()
            .map(|&(d, w, p)| pair(job, d, w, p))
            .collect::<Vec<_>>()
            .into_iter()
            .flatten()
            .collect()
    }))
}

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

/// What a run wrote.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Rows (intervals and failed pairs).
    pub rows: Vec<Row>,
    /// Check points that disagree with their interval's class.
    pub disagreements: usize,
    /// Pairs that failed.
    pub failed: usize,
}

/// Runs the job into `out` (refused when it holds results, unless
/// `force`), each batch of pairs kept as it finishes so that `resume`
/// computes only what a killed run had not (`resume.rs`). A shard (`K/N`,
/// N > 1) computes its batches only, and its tables carry `pair_index`
/// for `drillsweep merge` to put them in order.
pub fn run(
    job: &Job,
    out: &Path,
    threads: Option<usize>,
    force: bool,
    resume: bool,
    shard: crate::run::shard::Shard,
    resolved: &serde_json::Value,
) -> Result<Outcome> {
    let started = std::time::SystemTime::now();
    let t = Instant::now();
    let indexed = resume::rows(job, out, threads, force, resume, shard, resolved)?;
    let index: Vec<u32> = indexed.iter().map(|(i, _)| *i).collect();
    let rows = indexed.into_iter().map(|(_, r)| r).collect();
    // A shard's operating table holds its own stretches only (their
    // indices along the well are its pair_index there).
    let sharded = shard.count > 1;
    let stretches: Vec<usize> = (0..job.well.as_ref().map_or(0, Vec::len))
        .filter(|&i| !sharded || resume::in_shard(i, shard))
        .collect();
    let mine;
    let view = if sharded && job.well.is_some() {
        let mut j = job.clone();
        j.well = job
            .well
            .as_ref()
            .map(|w| stretches.iter().map(|&i| w[i].clone()).collect());
        mine = j;
        &mine
    } else {
        job
    };
    let mut c = assemble(
        view,
        rows,
        threads,
        resolved,
        started,
        t.elapsed().as_secs_f64(),
    )?;
    if sharded {
        c.envelope
            .with_column(Column::new(PAIR_INDEX.into(), index))?;
        if let Some(o) = &mut c.operating {
            let idx: Vec<u32> = stretches.iter().map(|&i| i as u32).collect();
            o.with_column(Column::new(PAIR_INDEX.into(), idx))?;
        }
        c.account["shard"] = json!({ "index": shard.index, "count": shard.count });
    }
    c.write(out, "manifest.json")?;
    resume::finish(out)?;
    Ok(c.outcome)
}

pub use crate::output::table::PAIR_INDEX;

/// The job of a depth sweep's `[envelope]`: the envelope along its well.
pub fn job_beside(
    spec: &crate::input::spec::SweepSpec,
    e: &crate::input::spec::EnvelopeSpec,
    params: &Params,
) -> Result<Job> {
    let well = crate::continuation::well::WellPath::from_spec(spec, params.clone())
        .context("[envelope]")?;
    let job = Job {
        name: spec.name.clone(),
        params: params.clone(),
        depths_m: vec![],
        wobs_klbf: vec![],
        rpm_from: e.rpm[0],
        rpm_to: e.rpm[1],
        check_starts: e.check_starts,
        well: Some(Stretch::of_path(&well)?),
    };
    job.check().context("[envelope]")?;
    Ok(job)
}

/// The `[envelope]` of a depth sweep: along its well, into its folder
/// beside its tables (the account in `envelope.json`).
pub fn beside_sweep(
    spec: &crate::input::spec::SweepSpec,
    e: &crate::input::spec::EnvelopeSpec,
    params: &Params,
    out: &Path,
    threads: Option<usize>,
) -> Result<Outcome> {
    let t = Instant::now();
    let job = job_beside(spec, e, params)?;
    let o = write(
        &job,
        out,
        threads,
        &json!({ "envelope": e }),
        "envelope.json",
    )?;
    eprintln!(
        "{}: envelope of {} stretches, {} intervals, {} check points disagree, in {:.1} s",
        spec.name,
        job.well.as_ref().map_or(0, Vec::len),
        o.rows.len() - o.failed,
        o.disagreements,
        t.elapsed().as_secs_f64()
    );
    Ok(o)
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

/// Computes the job's envelope on `threads` workers.
pub fn compute_all(
    job: &Job,
    threads: Option<usize>,
    resolved: &serde_json::Value,
) -> Result<Computed> {
    let started = std::time::SystemTime::now();
    let t = Instant::now();
    let rows = compute(job, threads)?;
    assemble(
        job,
        rows,
        threads,
        resolved,
        started,
        t.elapsed().as_secs_f64(),
    )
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
    /// Writes the tables and the account (named `account`) into `out`.
    pub fn write(&mut self, out: &Path, account: &str) -> Result<()> {
        write_parquet(&out.join("envelope.parquet"), &mut self.envelope)?;
        if let Some(o) = &mut self.operating {
            write_parquet(&out.join("operating.parquet"), o)?;
        }
        write_json(&out.join(account), &self.account)
    }
}

fn write(
    job: &Job,
    out: &Path,
    threads: Option<usize>,
    resolved: &serde_json::Value,
    account: &str,
) -> Result<Outcome> {
    let mut c = compute_all(job, threads, resolved)?;
    c.write(out, account)?;
    Ok(c.outcome)
}
