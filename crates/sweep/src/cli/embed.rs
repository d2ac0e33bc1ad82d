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
use crate::run::memory::run_tables;
pub use crate::run::memory::{Interrupted, Tables};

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

/// A sweep run in memory: the tables `run` writes, and its manifest.
pub struct Sweep {
    /// The sweep's name.
    pub name: String,
    /// `cases`, `maxima` and `attractors`.
    pub tables: Tables,
    /// The `[envelope]` of a depth sweep's spec.
    pub envelope: Option<crate::envelope::Computed>,
    /// What `manifest.json` holds.
    pub manifest: Value,
}

/// `grid`: the flags of the command line's `grid` (no folder is written).
pub fn grid(args: &[String], progress: &Progress) -> Result<Sweep> {
    let Command::Grid(a) = parse("grid", args)? else {
        unreachable!("parsed as grid")
    };
    sweep(&grid_spec(&a)?, &a.sim.sets, a.exec.threads, progress)
}

/// `run SPEC`: a sweep spec (continuation specs are the command line's).
pub fn run(args: &[String], progress: &Progress) -> Result<Sweep> {
    let Command::Run(a) = parse("run", args)? else {
        unreachable!("parsed as run")
    };
    let text = std::fs::read_to_string(&a.spec)
        .with_context(|| format!("cannot read sweep spec {}", a.spec.display()))?;
    if ContinueSpec::is_continuation(&text) {
        bail!(
            "{}: a continuation spec ([continue]); run it with the command line's `drillsweep run`",
            a.spec.display()
        );
    }
    let spec = overridden(SweepSpec::load(&a.spec)?, &a)?;
    sweep(&spec, &a.sets, a.exec.threads, progress)
}

fn sweep(
    spec: &SweepSpec,
    sets: &[String],
    threads: Option<usize>,
    progress: &Progress,
) -> Result<Sweep> {
    let Prepared {
        params,
        plan,
        resolved,
    } = prepare(spec, sets)?;
    let started = SystemTime::now();
    let tables = run_tables(&plan, threads, progress)?;
    let envelope = match &spec.envelope {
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
        "shard": { "index": 0, "count": 1 },
        "started_at": iso_time(started),
        "finished_at": iso_time(SystemTime::now()),
        "wall_s": started.elapsed().map_or(0.0, |d| d.as_secs_f64()),
        "threads": tables.threads,
        "cases": { "planned": done, "done": done, "failed": tables.failed, "total_in_sweep": done },
        "via": "python",
    });
    if let Some(log) = plan.well.as_ref().and_then(|w| w.log()) {
        manifest["log_import"] =
            json!({ "file": log.path.display().to_string(), "report": log.report });
    }
    Ok(Sweep {
        name: spec.name.clone(),
        tables,
        envelope,
        manifest,
    })
}

impl Sweep {
    /// Writes the tables and the manifest into `out` as `run` does
    /// (refused where it holds results, unless `force`), and the plots
    /// when `units` is given (`si` or `field`); returns the plot files.
    pub fn write(&mut self, out: &Path, force: bool, units: Option<&str>) -> Result<Vec<PathBuf>> {
        let units = units
            .map(|u| {
                Units::from_str(u, true).map_err(|_| anyhow!("units {u:?}: expected si or field"))
            })
            .transpose()?;
        if out.join("cases.parquet").exists() && !force {
            bail!(
                "{} already holds results: pass force=True to replace them",
                out.display()
            );
        }
        fresh_folder(out, true)?;
        write_parquet(&out.join("cases.parquet"), &mut self.tables.cases)?;
        write_parquet(&out.join("maxima.parquet"), &mut self.tables.maxima)?;
        if let Some(a) = &mut self.tables.attractors {
            write_parquet(&out.join("attractors.parquet"), a)?;
        }
        if let Some(e) = &mut self.envelope {
            e.write(out, "envelope.json")?;
        }
        write_json(&out.join("manifest.json"), &self.manifest)?;
        match units {
            Some(u) => plot::plot_dir(out, u),
            None => Ok(Vec::new()),
        }
    }
}
