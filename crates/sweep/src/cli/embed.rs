//! The commands as library calls, for embedding (the Python package).
//!
//! Each call takes its command's flags as an argument list, parsed by the
//! same clap definitions as the command line (one vocabulary, the same
//! defaults and the same checks), and returns what the command would write
//! or print: the JSON of `simulate --json`, the time history, a sweep's
//! tables. Nothing is printed. A sweep runs on a pool of its own and stops
//! before its next case once [`Progress::cancel`] is set.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Parser, ValueEnum};
use polars::prelude::DataFrame;
use serde_json::{Value, json};

use super::sweep::{Prepared, grid_spec, overridden, prepare};
use super::{Cli, Command};
use crate::continuation::spec::ContinueSpec;
use crate::input::spec::SweepSpec;
use crate::output::manifest::{fresh_folder, iso_time, version_info, write_json};
use crate::output::plot::{self, Units};
use crate::output::table::write_parquet;
pub use crate::run::exec::Progress;
use crate::run::exec::{batch_cases, check_shardable};
use crate::run::memory::run_tables;
pub use crate::run::memory::{Interrupted, Tables};
use crate::run::shard::Shard;

/// What went wrong, for the embedding's exception classes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Failure {
    /// Bad input: a flag, a spec, a parameter (Python `ValueError`).
    Input,
    /// A file that cannot be read or written (`OSError`).
    Io,
    /// The model could not integrate a case (`RuntimeError`).
    Model,
    /// Stopped through [`Progress::cancel`] (`KeyboardInterrupt`).
    Interrupted,
}

/// The kind of an error of these calls.
pub fn failure(e: &anyhow::Error) -> Failure {
    if e.downcast_ref::<Interrupted>().is_some() {
        return Failure::Interrupted;
    }
    for c in e.chain() {
        if c.downcast_ref::<std::io::Error>().is_some() {
            return Failure::Io;
        }
        if c.downcast_ref::<drillsweep_model::SimError>().is_some() {
            return Failure::Model;
        }
    }
    Failure::Input
}

/// The error's message as the command line prints it (its causes joined).
pub fn message(e: &anyhow::Error) -> String {
    format!("{e:#}")
}

/// Parses `args` as the flags of `command`; clap's message without its
/// usage lines on error.
fn parse(command: &str, args: &[String]) -> Result<Command> {
    let argv = ["drillsweep", command]
        .into_iter()
        .map(str::to_owned)
        .chain(args.iter().cloned());
    Cli::try_parse_from(argv).map(|c| c.command).map_err(|e| {
        let text = e.render().to_string();
        let first = text.split("\n\n").next().unwrap_or(&text);
        anyhow!("{}", first.trim().trim_start_matches("error: "))
    })
}

/// `simulate --json`: the summary of one case (and its census).
pub fn simulate(args: &[String]) -> Result<Value> {
    let Command::Simulate(a) = parse("simulate", args)? else {
        unreachable!("parsed as simulate")
    };
    Ok(super::simulate::compute(&a, false, false)?.json())
}

/// `simulate --trajectory`: the summary and the time history from t = 0
/// (the columns of `simulate --trajectory`).
pub fn trajectory(args: &[String]) -> Result<(Value, DataFrame)> {
    let Command::Simulate(a) = parse("simulate", args)? else {
        unreachable!("parsed as simulate")
    };
    let r = super::simulate::compute(&a, true, true)?;
    Ok((r.json(), plot::trajectory_frame(&r.recorder.samples)?))
}

/// What a command computed: the tables and the JSON documents of its
/// result folder, in memory.
pub struct Output {
    /// The run's name.
    pub name: String,
    /// Each table by its file stem (`cases`, `maxima`, `attractors`,
    /// `envelope`, `operating`, `branches`, `points`, `curves`).
    pub tables: Vec<(&'static str, DataFrame)>,
    /// Each JSON document by its file name (`manifest.json`, and
    /// `envelope.json` beside a sweep).
    pub documents: Vec<(&'static str, Value)>,
}

/// The shard `--shard K/N` asks for (the whole sweep without it: unlike
/// the command line, a library call does not read a job array's
/// environment, which a cluster's workers may carry for other work).
fn shard_flag(flag: &Option<String>) -> Result<Shard> {
    flag.as_deref()
        .map(Shard::parse)
        .transpose()
        .map(|s| s.unwrap_or(Shard::ALL))
}

/// `grid`: the flags of the command line's `grid` (no folder is written;
/// with `--shard K/N` the shard's cases, as `grid --shard K/N` writes them).
pub fn grid(args: &[String], progress: &Progress) -> Result<Output> {
    let Command::Grid(a) = parse("grid", args)? else {
        unreachable!("parsed as grid")
    };
    let shard = shard_flag(&a.exec.shard)?;
    sweep(
        &grid_spec(&a)?,
        &a.sim.sets,
        a.exec.threads,
        shard,
        progress,
    )
}

/// `run SPEC`: a sweep spec, or a continuation spec (`[continue]`).
pub fn run(args: &[String], progress: &Progress) -> Result<Output> {
    let Command::Run(a) = parse("run", args)? else {
        unreachable!("parsed as run")
    };
    let text = std::fs::read_to_string(&a.spec)
        .with_context(|| format!("cannot read sweep spec {}", a.spec.display()))?;
    if ContinueSpec::is_continuation(&text) {
        if a.exec.shard.is_some() {
            bail!(
                "{}: a continuation runs in one piece (seconds to minutes): no shard",
                a.spec.display()
            );
        }
        if a.census.is_some() || a.from_m.is_some() || a.to_m.is_some() || a.step_m.is_some() {
            bail!(
                "{}: a continuation spec takes no census, from_m, to_m or step_m",
                a.spec.display()
            );
        }
        let (job, resolved) = super::continuation::spec_job(&a.spec, &a.sets)?;
        return continuation_output(&job, a.exec.threads, &resolved);
    }
    let spec = overridden(SweepSpec::load(&a.spec)?, &a)?;
    let shard = shard_flag(&a.exec.shard)?;
    sweep(&spec, &a.sets, a.exec.threads, shard, progress)
}

fn sweep(
    spec: &SweepSpec,
    sets: &[String],
    threads: Option<usize>,
    shard: Shard,
    progress: &Progress,
) -> Result<Output> {
    let Prepared {
        params,
        mut plan,
        resolved,
    } = prepare(spec, sets)?;
    let total = plan.total_cases;
    check_shardable(&plan, shard)?;
    if shard.count > 1 {
        // The batches `grid --shard K/N` runs (`run::exec::run`).
        let all = std::mem::take(&mut plan.batches);
        plan.batches = all
            .into_iter()
            .enumerate()
            .filter(|&(i, _)| shard.holds(i))
            .map(|(_, b)| b)
            .collect();
        plan.total_cases = plan.batches.iter().map(batch_cases).sum();
    }
    let started = SystemTime::now();
    let tables = run_tables(&plan, threads, progress)?;
    let envelope = match &spec.envelope {
        // As on the command line, a shard takes no [envelope].
        Some(_) if shard.count > 1 => None,
        Some(e) => {
            let job = crate::envelope::job_beside(spec, e, &params)?;
            Some(crate::envelope::compute_all(
                &job,
                threads,
                &json!({ "envelope": e }),
            )?)
        }
        None => None,
    };
    let done = tables.cases.height() as u64;
    let mut manifest = json!({
        "status": "complete",
        "version": version_info(),
        "spec": resolved,
        "shard": { "index": shard.index, "count": shard.count },
        "started_at": iso_time(started),
        "finished_at": iso_time(SystemTime::now()),
        "wall_s": started.elapsed().map_or(0.0, |d| d.as_secs_f64()),
        "threads": tables.threads,
        "cases": { "planned": plan.total_cases, "done": done, "failed": tables.failed, "total_in_sweep": total },
        "via": "python",
    });
    if let Some(log) = plan.well.as_ref().and_then(|w| w.log()) {
        manifest["log_import"] =
            json!({ "file": log.path.display().to_string(), "report": log.report });
    }
    let mut out = Output {
        name: spec.name.clone(),
        tables: vec![("cases", tables.cases), ("maxima", tables.maxima)],
        documents: vec![("manifest.json", manifest)],
    };
    if let Some(a) = tables.attractors {
        out.tables.push(("attractors", a));
    }
    if let Some(e) = envelope {
        out.tables.push(("envelope", e.envelope));
        if let Some(o) = e.operating {
            out.tables.push(("operating", o));
        }
        out.documents.push(("envelope.json", e.account));
    }
    Ok(out)
}

/// `continue`: both families in one parameter (and their special points
/// along a second); the tables of its folder.
pub fn continuation(args: &[String]) -> Result<Output> {
    let Command::Continue(a) = parse("continue", args)? else {
        unreachable!("parsed as continue")
    };
    let (job, resolved) = super::continuation::job_of(&a)?;
    continuation_output(&job, a.folder.threads, &resolved)
}

fn continuation_output(
    job: &crate::continuation::Job,
    threads: Option<usize>,
    resolved: &Value,
) -> Result<Output> {
    let c = crate::continuation::compute_all(job, Path::new(""), threads, resolved)?;
    let mut out = Output {
        name: job.name.clone(),
        tables: vec![("branches", c.branches), ("points", c.points)],
        documents: vec![("manifest.json", c.manifest)],
    };
    if let Some(cv) = c.curves {
        out.tables.push(("curves", cv));
    }
    Ok(out)
}

/// `envelope`: the safe rotary-speed window at each depth and WOB (or
/// along a well); the tables of its folder.
pub fn envelope(args: &[String]) -> Result<Output> {
    let Command::Envelope(a) = parse("envelope", args)? else {
        unreachable!("parsed as envelope")
    };
    let (job, resolved) = super::envelope::job_of(&a)?;
    let shard = shard_flag(&a.shard)?;
    if shard.count > 1 {
        // A shard of an envelope is the command line's: written to its
        // folder (resumable, for a retried task), then read back.
        let Some(out) = &a.folder.out else {
            bail!("--shard: an envelope's shard is written to its folder; give --out (out=)");
        };
        super::envelope::run_into(&a, &job, out, shard, &resolved)?;
        return load(out);
    }
    let e = crate::envelope::compute_all(&job, a.folder.threads, &resolved)?;
    let mut out = Output {
        name: job.name.clone(),
        tables: vec![("envelope", e.envelope)],
        documents: vec![("manifest.json", e.account)],
    };
    if let Some(o) = e.operating {
        out.tables.push(("operating", o));
    }
    if let Some(v) = e.verify {
        out.tables.push(("verify", v));
    }
    Ok(out)
}

/// `merge DIRS --out OUT` (`--partial`, `--force`): the shard folders
/// merged into `out`, and what it then holds.
pub fn merge(dirs: &[PathBuf], out: &Path, partial: bool, force: bool) -> Result<Output> {
    if dirs.is_empty() {
        bail!("merge: no shard folders given");
    }
    crate::run::merge::merge(dirs, out, partial, force)?;
    load(out)
}

/// The tables and documents a result folder holds (its name from the
/// folder's).
pub fn load(dir: &Path) -> Result<Output> {
    let manifest = dir.join("manifest.json");
    let text = std::fs::read_to_string(&manifest)
        .with_context(|| format!("cannot read {}", manifest.display()))?;
    let m: Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a manifest", manifest.display()))?;
    let mut out = Output {
        name: dir
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        tables: vec![],
        documents: vec![("manifest.json", m)],
    };
    for name in TABLES {
        let f = dir.join(format!("{name}.parquet"));
        if f.exists() {
            out.tables
                .push((name, crate::output::table::read_parquet(&f)?));
        }
    }
    let e = dir.join("envelope.json");
    if e.exists() {
        let text =
            std::fs::read_to_string(&e).with_context(|| format!("cannot read {}", e.display()))?;
        out.documents.push((
            "envelope.json",
            serde_json::from_str(&text).with_context(|| format!("{}: not JSON", e.display()))?,
        ));
    }
    Ok(out)
}

/// The tables a result folder can hold, by file stem.
const TABLES: [&str; 9] = [
    "cases",
    "maxima",
    "attractors",
    "envelope",
    "operating",
    "verify",
    "branches",
    "points",
    "curves",
];

impl Output {
    /// The table `name`, if the run has it.
    pub fn table(&self, name: &str) -> Option<&DataFrame> {
        self.tables.iter().find(|(n, _)| *n == name).map(|(_, t)| t)
    }

    /// Writes the folder `run` (or `continue`, `envelope`) would write into
    /// `out` (refused where it holds results, unless `force`), and the
    /// plots and `report.html` when `units` is given (`si` or `field`);
    /// returns their files.
    pub fn write(&mut self, out: &Path, force: bool, units: Option<&str>) -> Result<Vec<PathBuf>> {
        let units = units
            .map(|u| {
                Units::from_str(u, true).map_err(|_| anyhow!("units {u:?}: expected si or field"))
            })
            .transpose()?;
        if (out.join("cases.parquet").exists() || out.join("manifest.json").exists()) && !force {
            bail!(
                "{} already holds results: pass force=True to replace them",
                out.display()
            );
        }
        fresh_folder(out, true)?;
        for (name, t) in &mut self.tables {
            write_parquet(&out.join(format!("{name}.parquet")), t)?;
        }
        for (name, v) in &self.documents {
            write_json(&out.join(name), v)?;
        }
        match units {
            Some(u) => {
                let mut files = plot::plot_dir(out, u)?;
                files.push(report(out)?);
                Ok(files)
            }
            None => Ok(Vec::new()),
        }
    }
}

/// `report DIR`: writes the folder's `report.html`, returns its path.
pub fn report(dir: &Path) -> Result<PathBuf> {
    crate::output::report::write(dir)
}
