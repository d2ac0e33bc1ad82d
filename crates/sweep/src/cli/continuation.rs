//! `drillsweep continue`: steady rotation and the cycle family followed in
//! one parameter (and their special points along a second), and `drillsweep
//! run` of a spec with a `[continue]` section.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Args;
use serde_json::json;

use super::console::{emit, report_page, report_plots};
use super::flags::{CaseFlags, FolderFlags, parse_whole};
use crate::continuation::spec::{ContinueSection, ContinueSpec, StartFamily};
use crate::continuation::{Job, Outcome};
use crate::input::axis::{AxisKind, AxisSpec};
use crate::input::params_io::resolve_key;
use crate::output::plot::{self, Units};
use crate::run::shard::Shard;

/// The flags of `continue`.
#[derive(Args, Debug)]
pub(crate) struct ContinueArgs {
    #[command(flatten)]
    case: CaseFlags,
    /// Parameter file (TOML with the sections of the model parameters).
    #[arg(long, value_name = "FILE.toml")]
    params: Option<PathBuf>,
    /// Override one parameter: `--set s0_m=0`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// The continued parameter: `rpm`, `wob_klbf`, `depth_m`,
    /// `k_c_n_per_m`, any grid axis name, or a parameter path
    /// (`bit_rock.mu_e`).
    #[arg(long, value_name = "NAME")]
    param: String,
    /// First value, in the parameter's units.
    #[arg(long, allow_negative_numbers = true)]
    from: f64,
    /// Last value, in the parameter's units.
    #[arg(long, allow_negative_numbers = true)]
    to: f64,
    /// A second parameter with its values, for two-parameter curves of the
    /// special points: `--second wob_klbf=2:20:10` (or a comma list).
    #[arg(long, value_name = "NAME=VALUES", allow_hyphen_values = true)]
    second: Option<String>,
    /// Continue in depth along this depth sweep's well (`--param depth_m`):
    /// the operating point its well gives at each depth, interpolated in
    /// between, the string lengthening with depth.
    #[arg(long, value_name = "SPEC.toml")]
    well: Option<PathBuf>,
    /// The family to start from: `steady-rotation` (and the cycle family
    /// from each Hopf point), `cycle` (the attractor a run from rest
    /// settles on at --from, `s0 = 0`), `torus` (the lobed model's
    /// stick-slip, `s0 > 0`) or `torus-from-ns` (the torus born at the
    /// Neimark-Sacker point of steady rotation in the range, `s0 > 0`).
    #[arg(long, value_enum, default_value_t = StartFamily::SteadyRotation)]
    start: StartFamily,
    /// Most points per branch.
    #[arg(long, allow_negative_numbers = true, value_parser = parse_whole::<usize>)]
    max_points: Option<usize>,
    /// Relative tolerance of the shooting flows (default 1e-10).
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Name of the run (output folder `results/<name>`).
    #[arg(long, default_value = "continue")]
    name: String,
    #[command(flatten)]
    pub(crate) folder: FolderFlags,
    /// Print the special points as JSON on standard output.
    #[arg(long)]
    json: bool,
    /// Do not draw the pictures.
    #[arg(long)]
    no_plot: bool,
    /// Draw the settled attractors of this result folder (a sweep or a
    /// census over the same parameter) over the branches.
    #[arg(long, value_name = "DIR")]
    overlay: Option<PathBuf>,
    /// Units of the pictures' bit speed: `si` (rad/s) or `field` (rpm).
    #[arg(long, value_enum, default_value_t = Units::Si)]
    units: Units,
}

/// The spec the flags describe (what the manifest records: `drillsweep
/// run` of it repeats the run).
fn spec_of(a: &ContinueArgs) -> Result<ContinueSpec> {
    // Along a well the well gives the operating point at every depth, and
    // the parameter file applies over the well's own parameters, as the
    // `--set`s do.
    let (params_file, params) = if a.well.is_some() {
        if let Some(flag) = a.case.given_flag() {
            bail!(
                "{flag} with --well: the well gives its own operating point (depth, rotary speed, WOB and k_c at each depth); change the well's spec, or use --set on a model parameter"
            );
        }
        (a.params.clone(), toml::Table::new())
    } else {
        let params = a.case.params(a.params.as_deref(), &a.sets)?;
        (None, toml::Table::try_from(&params).context("parameters")?)
    };
    let param = resolve_alias(&a.param)
        .and_then(|n| AxisKind::parse(&n))
        .map_err(|e| anyhow::anyhow!("--param {}: {e:#}", a.param))?
        .column()
        .to_owned();
    let second = match &a.second {
        Some(s) => {
            let (k, v) = s
                .split_once('=')
                .with_context(|| format!("--second {s:?}: expected NAME=VALUES"))?;
            let name = resolve_alias(k.trim())
                .and_then(|n| AxisKind::parse(&n))
                .map_err(|e| anyhow::anyhow!("--second {s:?}: {e:#}"))?
                .column()
                .to_owned();
            Some(AxisSpec::parse_cli(&name, v).map_err(|e| anyhow::anyhow!("--second: {e:#}"))?)
        }
        None => None,
    };
    Ok(ContinueSpec {
        name: a.name.clone(),
        params_file,
        params,
        cont: ContinueSection {
            param,
            from: a.from,
            to: a.to,
            start: a.start,
            second,
            well: a.well.clone(),
            max_points: a.max_points,
            rtol: a.rtol,
            ds: None,
            ds_max: None,
        },
    })
}

/// An axis name as given: a grid axis name or alias, else a parameter
/// path or its unique last part (`mu_e`).
fn resolve_alias(name: &str) -> Result<String> {
    match AxisKind::parse(name) {
        Ok(_) => Ok(name.to_owned()),
        // The unique last part of a path (`mu_e`), else the axis's refusal,
        // which lists every name.
        Err(e) => resolve_key(name).map_err(|_| e),
    }
}

/// Runs `continue`.
/// The job the flags give, and what its manifest records of them.
pub(crate) fn job_of(a: &ContinueArgs) -> Result<(Job, serde_json::Value)> {
    let spec = spec_of(a)?;
    // The --sets again: idempotent on the parameters, and they reach a
    // well's own (--well).
    let job = spec.job(&a.sets)?;
    Ok((job, json!({ "spec": spec })))
}

pub(crate) fn continue_cmd(a: ContinueArgs) -> Result<ExitCode> {
    let (job, resolved) = job_of(&a)?;
    let out = a
        .folder
        .out
        .clone()
        .unwrap_or_else(|| super::flags::default_out(&job.name, Shard::ALL));
    let o = execute(
        &job,
        &out,
        a.folder.threads,
        a.folder.force,
        &resolved,
        !a.no_plot,
        a.overlay.as_deref(),
        a.units,
    )?;
    if a.json {
        emit(&(serde_json::to_string_pretty(&specials_json(&o))? + "\n"))?;
    }
    Ok(exit_code(&o))
}

/// Runs a continuation spec (`drillsweep run` of a file with `[continue]`).
pub(crate) fn run_spec(
    path: &Path,
    sets: &[String],
    out: Option<PathBuf>,
    threads: Option<usize>,
    force: bool,
    plots: bool,
    units: Units,
) -> Result<ExitCode> {
    let (job, resolved) = spec_job(path, sets)?;
    let out = out.unwrap_or_else(|| super::flags::default_out(&job.name, Shard::ALL));
    let o = execute(&job, &out, threads, force, &resolved, plots, None, units)?;
    Ok(exit_code(&o))
}

/// A continuation spec's job (with `--set`) and what its manifest records
/// of it.
pub(crate) fn spec_job(path: &Path, sets: &[String]) -> Result<(Job, serde_json::Value)> {
    let spec = ContinueSpec::load(path)?;
    let job = spec
        .job(sets)
        .with_context(|| format!("{}", path.display()))?;
    let resolved = json!({ "spec": spec, "set": sets });
    Ok((job, resolved))
}

#[allow(clippy::too_many_arguments)]
fn execute(
    job: &Job,
    out: &Path,
    threads: Option<usize>,
    force: bool,
    resolved: &serde_json::Value,
    plots: bool,
    overlay: Option<&Path>,
    units: Units,
) -> Result<Outcome> {
    if let Some(o) = overlay {
        if !o.join("cases.parquet").exists() {
            bail!(
                "--overlay {}: not a sweep result folder (no cases.parquet)",
                o.display()
            );
        }
        // Read as the picture will read it, before the run.
        plot::check_overlay(o, job.axis.column())?;
    }
    let o = crate::continuation::run(job, out, threads, force, resolved)?;
    eprintln!(
        "{}: {} branches, {} special points, in {}",
        job.name,
        o.branches,
        o.specials,
        out.display()
    );
    for s in &o.slices {
        if let Err(e) = &s.branches {
            eprintln!(
                "drillsweep: warning: second value {:?}: {e}",
                s.second_value
            );
        }
    }
    if plots {
        report_plots(plot::continuation(out, overlay, units));
        report_page(out);
    }
    Ok(o)
}

fn exit_code(o: &Outcome) -> ExitCode {
    if !o.slices.is_empty() && o.failed_slices == o.slices.len() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

fn specials_json(o: &Outcome) -> serde_json::Value {
    let mut id = 0u64;
    let mut out = Vec::new();
    for s in &o.slices {
        for b in s.branches.iter().flatten() {
            for sp in &b.specials {
                out.push(json!({
                    "branch_id": id,
                    "family": b.family.as_str(),
                    "kind": sp.kind.as_str(),
                    "param": b.param,
                    "param_value": sp.point.param_value,
                    "second_value": s.second_value,
                    "converged": sp.converged,
                    "bracket": sp.bracket,
                    "period_s": sp.point.period_s,
                    "max_multiplier": sp.point.max_multiplier,
                    "multipliers": sp.point.multipliers,
                    "bit_speed_min_rad_s": sp.point.bit_speed_min_rad_s,
                    "bit_speed_max_rad_s": sp.point.bit_speed_max_rad_s,
                }));
            }
            id += 1;
        }
    }
    json!({ "special_points": out })
}
