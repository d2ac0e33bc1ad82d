//! `drillsweep envelope --well SPEC --follow`: the envelope of each sample
//! of a log as the rig writes it, one JSON line on stdout a sample.
//!
//! The lattice of [`drillsweep_model::envelope::atlas`] cannot wait for the
//! samples: it is planned at start-up over what the well is expected to
//! span ([`Expected`]: the spec's depths, the WOBs of the rows written so
//! far widened by a margin or `--follow-wob-klbf`, each lithology's k_c)
//! and all its nodes are computed then. A sample is then interpolated in
//! microseconds; one the lattice cannot hold (outside it, a lithology it
//! was not planned for) or where a family changes shape between its nodes
//! is computed at the sample, as in a batch run, and says so (`method`,
//! `method_reason`) and how long it took (`latency_ms`).
//!
//! Rows are read by [`LiveCsv`] (a half-written line waits, a replaced
//! file is read again from its head); a depth's sample is the median of
//! its rows, as in a whole file, so a row that repeats the last depth
//! revises that sample (a new line, `revision` counting up). Ctrl-C (or
//! SIGTERM) ends the run: the tables of every sample seen are written as
//! a batch run's (`envelope.parquet`, `operating.parquet`,
//! `manifest.json`), and the exit code is 130.

use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use drillsweep_model::Params;
use drillsweep_model::envelope::atlas::{Atlas, Node, NodeEdges, NodeFamily, node_edges};
use drillsweep_model::envelope::{EnvelopeClass, Interval};
use drillsweep_model::units::{n_to_klbf, rad_s_to_rpm, rpm_to_rad_s};
use rayon::prelude::*;
use serde_json::json;

use super::pairs::{Method, Row, settings_of};
use super::spec::Job;
use super::tables::{Standing, assemble};
use super::tracked::{TrackedInfo, own_or, sample_rows, smooth_wob_down};
use super::well::Stretch;
use crate::input::log::LogSample;
use crate::input::log::live::{LiveCsv, LiveRow};
use crate::input::params_io::Overrides;
use crate::input::spec::SweepSpec;
use crate::input::well::Well;
use crate::run::exec::progress_bar;
use crate::run::plan::{depth_params, estimate_point_k_c};

/// How a log is followed.
#[derive(Debug, Clone)]
pub struct Follow {
    /// How long to wait when the log has nothing new, ms.
    pub poll_ms: u64,
    /// Whether the rotary-speed range was given (else it is widened, as
    /// along a batch well, to 10 % above the fastest speed written at
    /// start-up).
    pub rpm_given: bool,
}

/// The well of a followed log: its parameters and intervals, the log's
/// rows given one depth at a time.
struct LiveWell {
    base: Params,
    well: Well,
    depth_m: (f64, f64),
}

impl LiveWell {
    fn open(path: &Path, over: &Overrides) -> Result<(Self, LiveCsv)> {
        let spec = SweepSpec::load(path)?;
        let Some(d) = &spec.depth else {
            bail!("{}: --well needs a depth sweep spec", path.display());
        };
        let Some(log) = &d.well.log else {
            bail!(
                "{}: --follow reads a log as it is written: the spec's [depth.well] has no `log`",
                path.display()
            );
        };
        let live = LiveCsv::new(log).with_context(|| format!("{}", path.display()))?;
        let own = Overrides {
            file: spec.params_file.clone(),
            table: spec.params.clone(),
            sets: vec![],
        };
        let base = over
            .over(&own)
            .with_context(|| format!("{}: parameters", path.display()))?;
        let well = d
            .well
            .load_without_log()
            .with_context(|| format!("{}", path.display()))?;
        Ok((
            Self {
                base,
                well,
                depth_m: (d.from_m, d.to_m),
            },
            live,
        ))
    }

    /// The parameters of the sample at `depth_m` from its rows, as a batch
    /// run at every logged depth takes them, or why there are none.
    fn params_at(&mut self, depth_m: f64, rows: &[LogSample]) -> Result<Params, String> {
        let (a, b) = self.depth_m;
        if !(a..=b).contains(&depth_m) {
            return Err(format!(
                "depth {depth_m} m is outside the spec's {a} to {b} m"
            ));
        }
        self.well.set_log_samples(rows.to_vec());
        let mut pt = self.well.at(depth_m, 0.0);
        if let Some(p) = pt.problem {
            return Err(p);
        }
        if self.well.estimates_k_c() {
            estimate_point_k_c(&self.base, &mut pt);
        }
        Ok(depth_params(&self.base, depth_m, &pt))
    }
}

/// One sample seen: its rows and what was computed.
struct Seen {
    line: u64,
    depth_m: f64,
    rows: Vec<LogSample>,
    params: Params,
    computed: Vec<Row>,
    wob_down: Option<(f64, drillsweep_model::envelope::Bound)>,
}

/// What a followed run saw.
#[derive(Debug, Clone, Copy)]
pub struct Followed {
    /// Samples (depths) with an envelope.
    pub samples: usize,
    /// Rows skipped.
    pub skipped: usize,
    /// Whether it ended on a signal (Ctrl-C).
    pub interrupted: bool,
}

/// Follows the job's well's log (`spec`), writing one JSON line a sample
/// to `lines`, until `stop` is set (the signal handler); then writes the
/// tables of what was seen into `out`.
pub fn run(
    job: &Job,
    spec: &Path,
    over: &Overrides,
    follow: &Follow,
    out: &Path,
    threads: Option<usize>,
    force: bool,
    resolved: &serde_json::Value,
    lines: &mut dyn Write,
) -> Result<Followed> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop))?;
    }
    run_until(
        job, spec, over, follow, out, threads, force, resolved, lines, &stop,
    )
}

/// [`run`] with its stop flag given.
pub fn run_until(
    job: &Job,
    spec: &Path,
    over: &Overrides,
    follow: &Follow,
    out: &Path,
    threads: Option<usize>,
    force: bool,
    resolved: &serde_json::Value,
    lines: &mut dyn Write,
    stop: &AtomicBool,
) -> Result<Followed> {
    let started = std::time::SystemTime::now();
    let t0 = Instant::now();
    let atlas_settings = job.tracked.unwrap_or_default();
    super::resume::refuse_finished(out, force)?;
    let (mut well, mut live) = LiveWell::open(spec, over)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let pool = crate::run::exec::worker_pool(threads)?;
    // What is written so far, read before the lattice is planned.
    let first = live.poll()?;
    let written: Vec<f64> = first
        .iter()
        .filter_map(|r| match r {
            LiveRow::Sample { sample, .. } => Some(n_to_klbf(sample.wob_n)),
            _ => None,
        })
        .collect();
    let fastest = first
        .iter()
        .filter_map(|r| match r {
            LiveRow::Sample { sample, .. } => Some(rad_s_to_rpm(sample.omega_rad_s)),
            _ => None,
        })
        .fold(0.0, f64::max);
    let mut job = job.clone();
    if !follow.rpm_given {
        job.rpm_to = super::well::rpm_top(fastest, job.rpm_to);
    }
    let job = &job;
    let settings = settings_of(job);
    // Depth nodes over the spec's depths, WOB nodes down to the log's
    // off-bottom WOB, k_c nodes at any k_c.
    let bounds = [
        well.depth_m,
        (n_to_klbf(live.off_bottom_below_n()).max(1e-3), 1e4),
        (1e3, 1e12),
    ];
    // k_c from lithology intervals changes in steps, an estimated one
    // continuously.
    let kc_in_steps = !well.well.estimates_k_c();
    let mut map = Atlas::open(
        &atlas_settings,
        bounds,
        kc_in_steps,
        job.rpm_from,
        job.rpm_to,
    );
    let mut ctx = Ctx {
        map: &mut map,
        well: &mut well,
        settings: &settings,
        job,
        pool: &pool,
        nodes: 0,
        nodes_failed: 0,
    };
    // The nodes the rows written so far need, all at once.
    let mut want = Vec::new();
    for r in &first {
        if let LiveRow::Sample { sample, .. } = r {
            if let Ok(p) = ctx
                .well
                .params_at(sample.depth_m, std::slice::from_ref(sample))
            {
                if let Ok(i) = ctx.map.push(&p) {
                    want.extend(ctx.map.missing(i));
                }
            }
        }
    }
    want.sort_by_key(|n| n.key);
    want.dedup_by_key(|n| n.key);
    ctx.compute(want, stop, true);
    let startup_s = t0.elapsed().as_secs_f64();
    eprintln!(
        "{}: following {}: {} nodes ({} failed) for the {} rows written, in {startup_s:.1} s",
        job.name,
        live.path().display(),
        ctx.nodes,
        ctx.nodes_failed,
        written.len(),
    );
    let mut seen: Vec<Seen> = Vec::new();
    let mut skipped = 0;
    let emit = |lines: &mut dyn Write, v: serde_json::Value| -> Result<()> {
        writeln!(lines, "{v}")?;
        lines.flush()?;
        Ok(())
    };
    let mut batch = first;
    let mut read_at = Instant::now();
    let mut ready = false;
    loop {
        for r in batch {
            if stop.load(Ordering::Relaxed) {
                break;
            }
            match r {
                LiveRow::Sample {
                    line,
                    sample,
                    duplicated,
                } => match ctx.take(&mut seen, line, sample, duplicated, read_at) {
                    Ok(v) => emit(lines, v)?,
                    Err(v) => {
                        skipped += 1;
                        emit(lines, v)?;
                    }
                },
                LiveRow::Skipped { line, reason } => {
                    skipped += 1;
                    emit(
                        lines,
                        json!({"event": "skipped", "line": line, "reason": reason}),
                    )?;
                }
                LiveRow::Replaced { reason } => {
                    emit(
                        lines,
                        json!({"event": "replaced", "reason": reason, "samples_dropped": seen.len()}),
                    )?;
                    seen.clear();
                }
            }
        }
        if !ready {
            ready = true;
            emit(
                lines,
                json!({"event": "ready", "startup_s": startup_s, "nodes": ctx.nodes,
                       "nodes_failed": ctx.nodes_failed, "samples": seen.len(),
                       "rpm": [job.rpm_from, job.rpm_to]}),
            )?;
        }
        if stop.load(Ordering::Relaxed) {
            break;
        }
        read_at = Instant::now();
        batch = live.poll()?;
        if batch.is_empty() {
            std::thread::sleep(Duration::from_millis(follow.poll_ms));
        }
    }
    // The tables of what was seen, as a batch run's.
    let stretches = stretches_of(&seen);
    let mut j = job.clone();
    j.well = Some(stretches);
    let rows: Vec<Row> = seen
        .iter()
        .enumerate()
        .flat_map(|(i, s)| {
            s.computed.iter().cloned().map(move |mut r| {
                r.pair = i as u32;
                r
            })
        })
        .collect();
    let info = TrackedInfo {
        atlas: atlas_settings,
        nodes: ctx.nodes,
        nodes_failed: ctx.nodes_failed,
        full: seen
            .iter()
            .filter(|s| {
                s.computed
                    .first()
                    .is_some_and(|r| r.method != Method::Tracked)
            })
            .count(),
        verified: vec![],
        wob_down: seen.iter().map(|s| s.wob_down).collect(),
        cost_s: [startup_s, t0.elapsed().as_secs_f64() - startup_s, 0.0],
    };
    let mut resolved = resolved.clone();
    resolved["follow"] = json!({
        "log": live.path(), "poll_ms": follow.poll_ms, "skipped_rows": skipped,
        "lines": seen.iter().map(|s| s.line).max(),
    });
    let mut c = assemble(
        &j,
        rows,
        threads,
        &resolved,
        started,
        t0.elapsed().as_secs_f64(),
        Some(&info),
    )?;
    c.account["follow"] = json!({ "ended_by": "signal", "startup_s": startup_s });
    c.write(out, "manifest.json")?;
    Ok(Followed {
        samples: seen.len(),
        skipped,
        interrupted: true,
    })
}

/// What [`Ctx::take`] needs.
struct Ctx<'a> {
    map: &'a mut Atlas,
    well: &'a mut LiveWell,
    settings: &'a drillsweep_model::bifurcation::ContinuationSettings,
    job: &'a Job,
    pool: &'a rayon::ThreadPool,
    /// Nodes computed, and of them failed.
    nodes: usize,
    nodes_failed: usize,
}

impl Ctx<'_> {
    /// Computes nodes on the pool (skipped once `stop` is set).
    fn compute(&mut self, nodes: Vec<Node>, stop: &AtomicBool, bar: bool) {
        if nodes.is_empty() {
            return;
        }
        let bar = progress_bar(!bar, nodes.len() as u64, 0, "nodes");
        let settings = self.settings;
        let computed: Vec<_> = self.pool.install(|| {
            nodes
                .par_iter()
                .map(|n| {
                    if stop.load(Ordering::Relaxed) {
                        return (n.key, Err("interrupted".to_owned()));
                    }
                    let e = node_edges(n, settings);
                    bar.inc(1);
                    (n.key, e)
                })
                .collect()
        });
        bar.finish_and_clear();
        self.nodes += computed.len();
        self.nodes_failed += computed.iter().filter(|(_, r)| r.is_err()).count();
        self.map.fill(computed);
    }

    /// A used row: its depth's sample (new, or revised for a repeated
    /// depth), its envelope and the JSON line.
    fn take(
        &mut self,
        seen: &mut Vec<Seen>,
        line: u64,
        sample: LogSample,
        duplicated: bool,
        read_at: Instant,
    ) -> Result<serde_json::Value, serde_json::Value> {
        let depth = sample.depth_m;
        // A repeated depth revises its sample: the median of its rows.
        let revises = duplicated && seen.last().is_some_and(|s| s.depth_m == depth);
        let mut rows = if revises {
            seen.last().map(|s| s.rows.clone()).unwrap_or_default()
        } else {
            vec![]
        };
        rows.push(sample);
        let revision = rows.len() - 1;
        let params = match self.well.params_at(depth, &rows) {
            Ok(p) => p,
            Err(e) => {
                return Err(
                    json!({"event": "skipped", "line": line, "depth_m": depth, "reason": e}),
                );
            }
        };
        if revises {
            seen.pop();
        }
        let (computed, wob_down) = self.envelope(&params);
        let ivs: Vec<&Interval> = computed
            .iter()
            .filter_map(|r| r.interval.as_ref())
            .collect();
        let rig = rad_s_to_rpm(params.operating.omega_mr_rad_s);
        let at = Standing::of(rig, &ivs);
        let first = computed.first();
        let windows: Vec<[f64; 2]> = ivs
            .iter()
            .filter(|i| i.class == EnvelopeClass::SmoothOnly)
            .map(|i| [i.rpm_from, i.rpm_to])
            .collect();
        let bound = |b: Option<(f64, drillsweep_model::envelope::Bound)>| b.map(|x| x.1.as_str());
        let v = json!({
            "event": "sample",
            "line": line,
            "revision": revision,
            "rows": rows.len(),
            "depth_m": depth,
            "f_b_klbf": n_to_klbf(params.operating.f_b_n),
            "rig_rpm": rig,
            "k_c_n_per_m": params.formation.k_c_n_per_m,
            "lithology": params.formation.lithology,
            "class": at.class.map(|c| c.as_str()),
            "safe_edge_rpm": at.safe_edge_rpm,
            "safe_margin_rpm": at.safe_margin_rpm,
            "smooth_rpm_down": at.smooth_down.map(|d| d.0),
            "smooth_edge_down": bound(at.smooth_down),
            "smooth_rpm_up": at.smooth_up.map(|d| d.0),
            "smooth_edge_up": bound(at.smooth_up),
            "smooth_wob_down_klbf": wob_down.map(|w| w.0),
            "smooth_wob_edge": bound(wob_down),
            "smooth_windows_rpm": windows,
            "method": first.map(|r| r.method.as_str()),
            "method_reason": first.and_then(|r| r.method_reason.clone()),
            "error": first.and_then(|r| r.error.clone()),
            "latency_ms": read_at.elapsed().as_secs_f64() * 1e3,
        });
        seen.push(Seen {
            line,
            depth_m: depth,
            rows,
            params,
            computed,
            wob_down,
        });
        Ok(v)
    }

    /// A sample's rows and WOB advice: interpolated on the lattice where it
    /// can be, each family computed at the sample where not.
    fn envelope(
        &mut self,
        p: &Params,
    ) -> (Vec<Row>, Option<(f64, drillsweep_model::envelope::Bound)>) {
        let placed = self.map.push(p);
        if let Ok(i) = placed {
            let need = self.map.missing(i);
            self.compute(need, &AtomicBool::new(false), false);
        }
        let (rot, cyc) = match &placed {
            Ok(i) => (self.map.rotation_at(*i), self.map.cycles_at(*i)),
            Err(e) => (Err(e.clone()), Err(e.clone())),
        };
        let own = |f: NodeFamily, needed: bool| {
            needed.then(|| {
                let mut q = p.clone();
                q.operating.omega_mr_rad_s = rpm_to_rad_s(self.job.rpm_from);
                node_edges(
                    &Node {
                        key: (0, f, [-1, -1, -1]),
                        params: q,
                    },
                    self.settings,
                )
            })
        };
        let own_rot = own(NodeFamily::Rotation, rot.is_err());
        let own_cyc = own(NodeFamily::Cycles, cyc.is_err());
        let mut why = Vec::new();
        let rotation = own_or(&rot, own_rot.as_ref(), &mut why, NodeEdges::rotation);
        let cycles = own_or(&cyc, own_cyc.as_ref(), &mut why, NodeEdges::cycles);
        let rows = sample_rows(0, p, self.map, rotation, cycles, &why);
        let wob_down = placed.ok().and_then(|i| {
            smooth_wob_down(
                self.map,
                i,
                n_to_klbf(p.operating.f_b_n),
                rad_s_to_rpm(p.operating.omega_mr_rad_s),
            )
        });
        (rows, wob_down)
    }
}

/// The samples seen as stretches ([`Stretch::around`]).
fn stretches_of(seen: &[Seen]) -> Vec<Stretch> {
    let pts: Vec<(f64, Params)> = seen.iter().map(|s| (s.depth_m, s.params.clone())).collect();
    Stretch::around(&pts)
}
