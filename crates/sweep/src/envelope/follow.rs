//! `drillsweep envelope --well SPEC --follow`: the envelope of each sample
//! of a log as the rig writes it, one JSON line on stdout a sample.
//!
//! The samples are not known in advance, so the lattice of
//! [`drillsweep_model::envelope::atlas`] is open ([`Atlas::open`]): its
//! depth nodes span the spec's depths, its WOB and k_c axes are laid
//! through each group's first sample, and its nodes are computed as
//! samples need them, by threads of their own ([`super::workers`]), and
//! ahead of them while the log is idle. At start-up the nodes of the rows
//! already written are computed. A sample whose nodes are in is
//! interpolated in microseconds and gets its line at once; one whose nodes
//! are not gets a provisional line at once (`method` "provisional": the
//! envelope of the last sample computed, at this sample's rig speed) and
//! its own line once they are in. One the lattice cannot interpolate (a
//! family changes shape between its nodes) is computed at the sample, as
//! in a batch run, and says so (`method`, `method_reason`).
//!
//! Rows are read by [`LiveCsv`] (a half-written line waits, a replaced
//! file is read again from its head); a depth's sample is the median of
//! its rows, as in a whole file, so a row that repeats the last depth
//! revises that sample (a new line, `revision` counting up). Ctrl-C (or
//! SIGTERM) ends the run: the tables of every sample seen are written as
//! a batch run's (`envelope.parquet`, `operating.parquet`,
//! `manifest.json`), and the exit code is 130.

use std::collections::VecDeque;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use drillsweep_model::Params;
use drillsweep_model::envelope::atlas::{Atlas, Node, NodeEdges, NodeFamily, NodeKey};
use drillsweep_model::envelope::edges::{Edges, RotationState};
use drillsweep_model::envelope::{Bound, EnvelopeClass, Interval};
use drillsweep_model::units::{n_to_klbf, rad_s_to_rpm, rpm_to_rad_s};
use serde_json::json;

use super::pairs::{Method, Row, settings_of};
use super::spec::Job;
use super::tables::{Standing, assemble};
use super::tracked::{TrackedInfo, fold_in_play, own_or, sample_rows, smooth_wob_down};
use super::well::Stretch;
use super::workers::Workers;
use crate::input::log::LogSample;
use crate::input::log::live::{LiveCsv, LiveRow};
use crate::input::params_io::Overrides;
use crate::input::spec::SweepSpec;
use crate::input::well::Well;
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

/// One sample seen: its rows and, once computed, its envelope.
struct Seen {
    line: u64,
    depth_m: f64,
    rows: Vec<LogSample>,
    params: Params,
    /// Its place in the atlas, or why it has none.
    place: Result<usize, String>,
    /// Its number among the samples seen (the key of the families
    /// computed at it: [`own_key`]).
    serial: u64,
    read_at: Instant,
    /// None while its nodes are being computed.
    computed: Option<Computed>,
}

/// A sample's rows and its WOB advice ([`smooth_wob_down`]).
type Computed = (Vec<Row>, Option<(f64, Bound)>);

/// What a followed run saw.
#[derive(Debug, Clone, Copy)]
pub struct Followed {
    /// Samples (depths) with an envelope.
    pub samples: usize,
    /// Rows skipped.
    pub skipped: usize,
    /// Lines that were provisional.
    pub provisional: usize,
}

/// Follows the job's well's log (`spec`), writing JSON lines to `lines`,
/// until SIGINT or SIGTERM; then writes the tables of what was seen into
/// `out`. The signals set a flag the loop reads between rows.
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
    let started = std::time::SystemTime::now();
    let t0 = Instant::now();
    let atlas_settings = job.tracked.unwrap_or_default();
    super::resume::refuse_finished(out, force)?;
    let threads_n = match crate::run::exec::check_threads(threads)? {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    let (well, mut live) = LiveWell::open(spec, over)?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    // What is written so far, read before the nodes are laid.
    let first = live.poll()?;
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
    // off-bottom WOB, k_c nodes at any k_c; k_c from lithology intervals
    // changes in steps, an estimated one continuously.
    let bounds = [
        well.depth_m,
        (n_to_klbf(live.off_bottom_below_n()).max(1e-3), 1e4),
        (1e3, 1e12),
    ];
    let kc_in_steps = !well.well.estimates_k_c();
    let map = Atlas::open(
        &atlas_settings,
        bounds,
        kc_in_steps,
        job.rpm_from,
        job.rpm_to,
    );
    let mut f = Follower {
        map,
        well,
        job,
        workers: Workers::start(&settings, threads_n),
        seen: Vec::new(),
        pending: VecDeque::new(),
        last: None,
        serial: 0,
        skipped: 0,
        provisional: 0,
    };
    // Start-up: the nodes of the rows already written.
    for r in &first {
        if let LiveRow::Sample { sample, .. } = r {
            if let Ok(p) = f
                .well
                .params_at(sample.depth_m, std::slice::from_ref(sample))
            {
                if let Ok(i) = f.map.push(&p) {
                    let need = f.map.missing(i);
                    f.workers.urgent(need);
                }
            }
        }
    }
    if !f.workers.is_idle() {
        eprintln!(
            "{}: computing the nodes of the {} rows written (Ctrl-C to stop)",
            job.name,
            first.len()
        );
    }
    while !f.workers.is_idle() && !stop.load(Ordering::Relaxed) {
        f.workers.wait_one(&mut f.map);
    }
    let startup_s = t0.elapsed().as_secs_f64();
    eprintln!(
        "{}: following {}: {} nodes ({} failed) for the {} rows written, in {startup_s:.1} s",
        job.name,
        live.path().display(),
        f.workers.computed,
        f.workers.failed,
        first.len(),
    );
    let mut batch = first;
    let mut read_at = Instant::now();
    let mut ready = false;
    loop {
        for r in batch {
            if stop.load(Ordering::Relaxed) {
                break;
            }
            f.row(r, read_at, lines)?;
        }
        f.workers.drain(&mut f.map);
        f.finish_ready(lines)?;
        if !ready {
            ready = true;
            emit(
                lines,
                json!({"event": "ready", "startup_s": startup_s, "nodes": f.workers.computed,
                       "nodes_failed": f.workers.failed, "samples": f.seen.len(),
                       "rpm": [job.rpm_from, job.rpm_to]}),
            )?;
        }
        if stop.load(Ordering::Relaxed) {
            break;
        }
        read_at = Instant::now();
        batch = live.poll()?;
        if batch.is_empty() {
            f.idle();
            std::thread::sleep(Duration::from_millis(follow.poll_ms));
        }
    }
    // The samples whose nodes are in are finished; those still waiting
    // are rows with their error (the tables hold every sample seen).
    f.workers.drain(&mut f.map);
    f.finish_ready(lines)?;
    f.interrupt_pending(lines)?;
    let samples = f.seen.len();
    let (skipped, provisional) = (f.skipped, f.provisional);
    let nodes = (f.workers.computed, f.workers.failed);
    let stretches = stretches_of(&f.seen);
    let mut rows: Vec<Row> = Vec::new();
    let mut wob_down = Vec::new();
    let (mut full, mut in_play) = (0, 0);
    for (i, s) in f.seen.iter().enumerate() {
        let (r, w) = s.computed.clone().unwrap_or_default();
        full += usize::from(r.first().is_some_and(|r| r.method != Method::Tracked));
        let rig = drillsweep_model::units::rad_s_to_rpm(s.params.operating.omega_mr_rad_s);
        in_play += usize::from(fold_in_play(&r, rig).is_some());
        rows.extend(r.into_iter().map(|mut r| {
            r.pair = i as u32;
            r
        }));
        wob_down.push(w);
    }
    let mut j = job.clone();
    j.well = Some(stretches);
    let info = TrackedInfo {
        atlas: atlas_settings,
        nodes: nodes.0,
        nodes_failed: nodes.1,
        full,
        lobed: [in_play, 0],
        verified: vec![],
        wob_down,
        cost_s: [startup_s, t0.elapsed().as_secs_f64() - startup_s, 0.0],
    };
    let mut resolved = resolved.clone();
    resolved["follow"] = json!({ "log": live.path(), "poll_ms": follow.poll_ms });
    let mut c = assemble(
        &j,
        rows,
        threads,
        &resolved,
        started,
        t0.elapsed().as_secs_f64(),
        Some(&info),
    )?;
    c.account["follow"] = json!({
        "ended_by": "signal", "startup_s": startup_s, "samples": samples,
        "skipped_rows": skipped, "provisional_lines": provisional,
    });
    c.write(out, "manifest.json")?;
    Ok(Followed {
        samples,
        skipped,
        provisional,
    })
}

fn emit(lines: &mut dyn Write, v: serde_json::Value) -> Result<()> {
    writeln!(lines, "{v}")?;
    lines.flush()?;
    Ok(())
}

/// A followed log's state.
struct Follower<'a> {
    map: Atlas,
    well: LiveWell,
    job: &'a Job,
    workers: Workers,
    /// Every sample seen, in depth order.
    seen: Vec<Seen>,
    /// Samples (indices in `seen`) waiting for their nodes, in order.
    pending: VecDeque<usize>,
    /// The last sample's place in the atlas.
    last: Option<usize>,
    /// Samples seen, counted.
    serial: u64,
    skipped: usize,
    provisional: usize,
}

impl Follower<'_> {
    /// One row of the log.
    fn row(&mut self, r: LiveRow, read_at: Instant, lines: &mut dyn Write) -> Result<()> {
        match r {
            LiveRow::Sample {
                line,
                sample,
                duplicated,
            } => self.sample(line, sample, duplicated, read_at, lines),
            LiveRow::Skipped { line, reason } => {
                self.skipped += 1;
                emit(
                    lines,
                    json!({"event": "skipped", "line": line, "reason": reason}),
                )
            }
            LiveRow::Replaced { reason } => {
                emit(
                    lines,
                    json!({"event": "replaced", "reason": reason, "samples_dropped": self.seen.len()}),
                )?;
                self.seen.clear();
                self.pending.clear();
                Ok(())
            }
        }
    }

    /// A used row: its depth's sample (new, or revised for a repeated
    /// depth), its line at once or, while its nodes are computed, a
    /// provisional one.
    fn sample(
        &mut self,
        line: u64,
        sample: LogSample,
        duplicated: bool,
        read_at: Instant,
        lines: &mut dyn Write,
    ) -> Result<()> {
        let depth = sample.depth_m;
        // A repeated depth revises its sample: the median of its rows.
        let revises = duplicated && self.seen.last().is_some_and(|s| s.depth_m == depth);
        let mut rows = match (revises, self.seen.last()) {
            (true, Some(s)) => s.rows.clone(),
            _ => vec![],
        };
        rows.push(sample);
        let params = match self.well.params_at(depth, &rows) {
            Ok(p) => p,
            Err(e) => {
                self.skipped += 1;
                return emit(
                    lines,
                    json!({"event": "skipped", "line": line, "depth_m": depth, "reason": e}),
                );
            }
        };
        if revises {
            let k = self.seen.len() - 1;
            self.pending.retain(|&i| i != k);
            self.seen.pop();
        }
        let place = self.map.push(&params);
        if let Ok(i) = place {
            self.last = Some(i);
        }
        self.serial += 1;
        self.seen.push(Seen {
            line,
            depth_m: depth,
            rows,
            params,
            place,
            serial: self.serial,
            read_at,
            computed: None,
        });
        let k = self.seen.len() - 1;
        let need = self.wants(k);
        if need.is_empty() {
            self.finish(k);
            emit(lines, self.line(k))
        } else {
            self.workers.urgent(need);
            self.pending.push_back(k);
            self.provisional += 1;
            emit(lines, self.provisional_line(k))
        }
    }

    /// Sample `k`'s families interpolated, or why they cannot be.
    fn interpolated(&self, k: usize) -> (Result<RotEdges, String>, Result<Edges<bool>, String>) {
        match &self.seen[k].place {
            Ok(i) => (
                self.map.rotation_at(*i).map_err(String::from),
                self.map.cycles_at(*i).map_err(String::from),
            ),
            Err(e) => (Err(e.clone()), Err(e.clone())),
        }
    }

    /// The nodes sample `k` waits for that are not computed: its
    /// stencils' nodes, then, where a family cannot be interpolated, that
    /// family computed at the sample.
    fn wants(&self, k: usize) -> Vec<Node> {
        let s = &self.seen[k];
        if let Ok(i) = &s.place {
            let m = self.map.missing(*i);
            if !m.is_empty() {
                return m;
            }
        }
        let (rot, cyc) = self.interpolated(k);
        [
            (NodeFamily::Rotation, rot.is_err()),
            (NodeFamily::Cycles, cyc.is_err()),
        ]
        .into_iter()
        .filter(|&(f, fails)| fails && self.map.computed(&own_key(s.serial, f)).is_none())
        .map(|(f, _)| {
            let mut q = s.params.clone();
            q.operating.omega_mr_rad_s = rpm_to_rad_s(self.job.rpm_from);
            Node {
                key: own_key(s.serial, f),
                params: q,
            }
        })
        .collect()
    }

    /// The pending samples whose nodes are all in, in order: computed and
    /// their lines written.
    fn finish_ready(&mut self, lines: &mut dyn Write) -> Result<()> {
        // What every waiting sample still needs, given at once: the
        // families of those whose stencils are in but cannot be
        // interpolated, computed at their samples, on every thread.
        let need: Vec<Node> = self.pending.iter().flat_map(|&k| self.wants(k)).collect();
        self.workers.urgent(need);
        while let Some(&k) = self.pending.front() {
            if !self.wants(k).is_empty() {
                break;
            }
            self.pending.pop_front();
            self.finish(k);
            emit(lines, self.line(k))?;
        }
        Ok(())
    }

    /// The samples still waiting for their nodes at the end: a row each
    /// with the error, and their lines.
    fn interrupt_pending(&mut self, lines: &mut dyn Write) -> Result<()> {
        while let Some(k) = self.pending.pop_front() {
            let why = "interrupted before its nodes were computed".to_owned();
            let p = &self.seen[k].params;
            let rows = sample_rows(0, p, &self.map, Err(why.clone()), Err(why), &[]);
            self.seen[k].computed = Some((rows, None));
            emit(lines, self.line(k))?;
        }
        Ok(())
    }

    /// While the log is idle: the nodes near the last sample given to the
    /// threads, once they have nothing else to do.
    fn idle(&mut self) {
        self.workers.drain(&mut self.map);
        if let (true, Some(i)) = (self.workers.is_idle(), self.last) {
            let ahead = self.map.ahead(i);
            self.workers.ahead(ahead);
        }
    }

    /// Sample `k`'s envelope, its nodes in ([`Follower::wants`]):
    /// interpolated where the lattice can, each family computed at the
    /// sample where not.
    fn finish(&mut self, k: usize) {
        let (rot, cyc) = self.interpolated(k);
        let s = &self.seen[k];
        let p = &s.params;
        let own = |f| self.map.computed(&own_key(s.serial, f));
        let mut why = Vec::new();
        let rotation = own_or(
            &rot,
            own(NodeFamily::Rotation),
            &mut why,
            NodeEdges::rotation,
        );
        let cycles = own_or(&cyc, own(NodeFamily::Cycles), &mut why, NodeEdges::cycles);
        let rows = sample_rows(0, p, &self.map, rotation, cycles, &why);
        let wob_down = s.place.as_ref().ok().and_then(|&i| {
            smooth_wob_down(
                &self.map,
                i,
                n_to_klbf(p.operating.f_b_n),
                rad_s_to_rpm(p.operating.omega_mr_rad_s),
            )
        });
        self.seen[k].computed = Some((rows, wob_down));
    }

    /// Sample `k`'s line, its envelope computed.
    fn line(&self, k: usize) -> serde_json::Value {
        let s = &self.seen[k];
        let (rows, wob_down) = s.computed.as_ref().expect("computed before its line");
        let first = rows.first();
        let mut v = self.fields(s, rows);
        v["smooth_wob_down_klbf"] = json!(wob_down.map(|w| w.0));
        v["smooth_wob_edge"] = json!(wob_down.map(|w| w.1.as_str()));
        v["method"] = json!(first.map(|r| r.method.as_str()));
        v["method_reason"] = json!(first.and_then(|r| r.method_reason.clone()));
        v["error"] = json!(first.and_then(|r| r.error.clone()));
        v
    }

    /// Sample `k`'s provisional line: the envelope of the last sample
    /// computed, at its own rig speed.
    fn provisional_line(&self, k: usize) -> serde_json::Value {
        let s = &self.seen[k];
        let prior = self.seen[..k].iter().rev().find(|p| p.computed.is_some());
        let rows = prior
            .and_then(|p| p.computed.as_ref())
            .map_or(&[][..], |c| &c.0);
        let mut v = self.fields(s, rows);
        v["method"] = json!("provisional");
        v["method_reason"] = json!(match prior {
            Some(p) => format!(
                "its nodes are being computed: the envelope of line {} ({} m) until its own line",
                p.line, p.depth_m
            ),
            None => "its nodes are being computed; no sample computed yet".to_owned(),
        });
        v
    }

    /// The fields of a sample's line with the envelope `rows`.
    fn fields(&self, s: &Seen, rows: &[Row]) -> serde_json::Value {
        let ivs: Vec<&Interval> = rows.iter().filter_map(|r| r.interval.as_ref()).collect();
        let p = &s.params;
        let rig = rad_s_to_rpm(p.operating.omega_mr_rad_s);
        let at = Standing::of(rig, &ivs);
        let windows: Vec<[f64; 2]> = ivs
            .iter()
            .filter(|i| i.class == EnvelopeClass::SmoothOnly)
            .map(|i| [i.rpm_from, i.rpm_to])
            .collect();
        let bound = |b: Option<(f64, Bound)>| b.map(|x| x.1.as_str());
        json!({
            "event": "sample",
            "line": s.line,
            "revision": s.rows.len() - 1,
            "rows": s.rows.len(),
            "depth_m": s.depth_m,
            "f_b_klbf": n_to_klbf(p.operating.f_b_n),
            "rig_rpm": rig,
            "k_c_n_per_m": p.formation.k_c_n_per_m,
            "lithology": p.formation.lithology,
            "class": at.class.map(|c| c.as_str()),
            "safe_edge_rpm": at.safe_edge_rpm,
            "safe_margin_rpm": at.safe_margin_rpm,
            "smooth_rpm_down": at.smooth_down.map(|d| d.0),
            "smooth_edge_down": bound(at.smooth_down),
            "smooth_rpm_up": at.smooth_up.map(|d| d.0),
            "smooth_edge_up": bound(at.smooth_up),
            "smooth_wob_down_klbf": null,
            "smooth_wob_edge": null,
            "smooth_windows_rpm": windows,
            "latency_ms": s.read_at.elapsed().as_secs_f64() * 1e3,
        })
    }
}

/// Steady rotation's edges.
type RotEdges = Edges<RotationState>;

/// The key of a family computed at the sample numbered `serial` (apart
/// from every lattice node's: their group is an index).
fn own_key(serial: u64, family: NodeFamily) -> NodeKey {
    (usize::MAX, family, [serial as i64, -1, -1, -1])
}

/// The samples seen as stretches ([`Stretch::around`]).
fn stretches_of(seen: &[Seen]) -> Vec<Stretch> {
    let pts: Vec<(f64, Params)> = seen.iter().map(|s| (s.depth_m, s.params.clone())).collect();
    Stretch::around(&pts)
}
