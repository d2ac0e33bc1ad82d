//! `drillsweep run` and `drillsweep grid`: a sweep into a result folder.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use drillsweep_model::CensusOptions;
use serde_json::json;

use super::console::{report_page, report_plots};
use super::flags::{ExecFlags, SimFlags, default_out, parse_whole};
use crate::continuation::spec::ContinueSpec;
use crate::input::axis::DEFAULT_MAX_CASES;
use crate::input::params_io::{build_params, resolve_key};
use crate::input::spec::{QuickGrid, SweepSpec};
use crate::output::plot;
use crate::run::exec::RunOptions;
use crate::run::plan::Plan;

/// The flags of `run`.
#[derive(Args, Debug)]
pub(crate) struct RunArgs {
    /// The sweep spec (TOML), for example `sweeps/reservoir-section.toml`.
    pub(crate) spec: PathBuf,
    /// Override one parameter of the spec: `--set mu_e=0.8`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(crate) sets: Vec<String>,
    /// Depth sweeps: start at this depth instead of the spec's, m.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) from_m: Option<f64>,
    /// Depth sweeps: stop at this depth instead of the spec's, m.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) to_m: Option<f64>,
    /// Depth sweeps: use this step instead of the spec's, m.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) step_m: Option<f64>,
    /// Print the spec's name (its output folder under results/) and stop.
    #[arg(long)]
    print_name: bool,
    /// An attractor census of every case with N random starts (instead of
    /// the spec's `[census]`; 0 turns it off).
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = super::flags::parse_starts)]
    pub(crate) census: Option<u32>,
    #[command(flatten)]
    pub(crate) exec: ExecFlags,
}

/// The flags of `grid`.
#[derive(Args, Debug)]
pub(crate) struct GridArgs {
    /// Name of the grid (output folder `results/<name>`).
    #[arg(long, default_value = "grid")]
    name: String,
    /// Rotary speed axis, rpm: `120`, `60,90,120` or `start:stop:count`.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "omega_rad_s")]
    rpm: Option<String>,
    /// Rotary speed axis, rad/s.
    #[arg(long, allow_hyphen_values = true)]
    omega_rad_s: Option<String>,
    /// WOB axis, klbf.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["wob_n", "wob_kkgf"])]
    wob_klbf: Option<String>,
    /// WOB axis, N.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "wob_kkgf")]
    wob_n: Option<String>,
    /// WOB axis, kkgf.
    #[arg(long, allow_hyphen_values = true)]
    wob_kkgf: Option<String>,
    /// Rock stiffness axis, N/m.
    #[arg(long, allow_hyphen_values = true)]
    kc_n_per_m: Option<String>,
    /// Depth axis, m.
    #[arg(long, allow_hyphen_values = true)]
    depth_m: Option<String>,
    /// Any other axis: `--axis bit_rock.mu_e=0.4:0.9:6`. Repeatable.
    #[arg(long = "axis", value_name = "PARAM=VALUES")]
    axes: Vec<String>,
    /// Largest number of cases accepted.
    #[arg(long, default_value_t = DEFAULT_MAX_CASES, allow_negative_numbers = true, value_parser = parse_whole::<u64>)]
    max_cases: u64,
    /// Refine the map N times: every cell of the first two axes with
    /// several values whose corners disagree (regime, set of attractors,
    /// rotation_stable) is split in four, N times over.
    #[arg(long, value_name = "N", default_value_t = 0, allow_negative_numbers = true, value_parser = parse_whole::<u32>)]
    refine: u32,
    #[command(flatten)]
    pub(crate) sim: SimFlags,
    #[command(flatten)]
    pub(crate) exec: ExecFlags,
}

/// A sweep ready to run: its parameters, plan and the resolved spec the
/// manifest records.
pub(crate) struct Prepared {
    pub(crate) params: drillsweep_model::Params,
    pub(crate) plan: Plan,
    pub(crate) resolved: serde_json::Value,
}

pub(crate) fn prepare(spec: &SweepSpec, sets: &[String]) -> Result<Prepared> {
    let params = build_params(spec.params_file.as_deref(), &spec.params, sets)
        .with_context(|| format!("sweep `{}`: parameters", spec.name))?;
    let plan = Plan::new(spec, params.clone())?;
    let resolved = json!({ "spec": spec, "params": params, "set": sets });
    Ok(Prepared {
        params,
        plan,
        resolved,
    })
}

fn execute(spec: &SweepSpec, sets: &[String], exec: &ExecFlags) -> Result<ExitCode> {
    let Prepared {
        params,
        plan,
        resolved,
    } = prepare(spec, sets)?;
    let shard = super::flags::shard_of(&exec.shard)?;
    let out = exec
        .out
        .clone()
        .unwrap_or_else(|| default_out(&spec.name, shard));
    if let Some(log) = plan.well.as_ref().and_then(|w| w.log()) {
        eprintln!("log {}: {}", log.path.display(), log.report);
    }
    let opts = RunOptions {
        out: out.clone(),
        threads: exec.threads,
        shard,
        resume: exec.resume,
        force: exec.force,
        quiet: exec.quiet,
    };
    if let Some(note) = plan
        .well
        .as_ref()
        .and_then(|w| w.log())
        .and_then(|l| l.decoding.note())
    {
        eprintln!("log: {note}");
    }
    let o = crate::run::exec::run(&plan, &resolved, &opts)?;
    eprintln!(
        "{}: {} cases ({} failed) of {} in the sweep, in {}",
        spec.name,
        o.done,
        o.failed,
        plan.total_cases.max(o.planned),
        out.display()
    );
    if let Some(e) = &spec.envelope {
        if shard.count > 1 {
            eprintln!(
                "{}: the [envelope] is taken by an unsharded run (or `drillsweep envelope --well`), not by a shard",
                spec.name
            );
        } else {
            crate::envelope::beside_sweep(spec, e, &params, &out, exec.threads)?;
        }
    }
    if !exec.no_plot {
        report_plots(plot::plot_dir(&out, exec.units));
        report_page(&out);
    }
    Ok(if o.done > 0 && o.failed == o.done {
        eprintln!("{}: every case failed", spec.name);
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

pub(crate) fn run_cmd(a: RunArgs) -> Result<ExitCode> {
    let text = std::fs::read_to_string(&a.spec)
        .with_context(|| format!("cannot read sweep spec {}", a.spec.display()))?;
    if ContinueSpec::is_continuation(&text) {
        if a.print_name {
            println!("{}", ContinueSpec::load(&a.spec)?.name);
            return Ok(ExitCode::SUCCESS);
        }
        if a.census.is_some() || a.from_m.is_some() || a.to_m.is_some() || a.step_m.is_some() {
            anyhow::bail!(
                "{}: a continuation spec takes no --census, --from-m, --to-m or --step-m",
                a.spec.display()
            );
        }
        if a.exec.shard.is_some() || a.exec.resume {
            anyhow::bail!(
                "{}: a continuation runs in one piece (seconds to minutes): no --shard or --resume",
                a.spec.display()
            );
        }
        return super::continuation::run_spec(
            &a.spec,
            &a.sets,
            a.exec.out.clone(),
            a.exec.threads,
            a.exec.force,
            !a.exec.no_plot,
            a.exec.units,
        );
    }
    let spec = SweepSpec::load(&a.spec)?;
    if a.print_name {
        println!("{}", spec.name);
        return Ok(ExitCode::SUCCESS);
    }
    execute(&overridden(spec, &a)?, &a.sets, &a.exec)
}

/// The spec with the flags of `run` that change it applied (and checked).
pub(crate) fn overridden(mut spec: SweepSpec, a: &RunArgs) -> Result<SweepSpec> {
    if let Some(n) = a.census {
        spec.census = (n > 0).then(|| CensusOptions {
            random_starts: n,
            ..spec.census.unwrap_or_default()
        });
        spec.check()?;
    }
    if a.from_m.is_some() || a.to_m.is_some() || a.step_m.is_some() {
        let d = spec
            .depth
            .as_mut()
            .context("--from-m, --to-m and --step-m apply to depth sweeps only")?;
        d.from_m = a.from_m.unwrap_or(d.from_m);
        d.to_m = a.to_m.unwrap_or(d.to_m);
        d.step_m = a.step_m.unwrap_or(d.step_m);
        spec.check()?;
    }
    Ok(spec)
}

pub(crate) fn grid_cmd(a: GridArgs) -> Result<ExitCode> {
    execute(&grid_spec(&a)?, &a.sim.sets, &a.exec)
}

/// The spec of the grid the flags give.
pub(crate) fn grid_spec(a: &GridArgs) -> Result<SweepSpec> {
    let mut axes: Vec<(String, String)> = [
        ("depth_m", &a.depth_m),
        ("omega_mr_rpm", &a.rpm),
        ("omega_mr_rad_s", &a.omega_rad_s),
        ("f_b_klbf", &a.wob_klbf),
        ("f_b_n", &a.wob_n),
        ("f_b_kkgf", &a.wob_kkgf),
        ("k_c_n_per_m", &a.kc_n_per_m),
    ]
    .into_iter()
    .filter_map(|(n, v)| v.as_ref().map(|v| (n.to_owned(), v.clone())))
    .collect();
    for s in &a.axes {
        let (k, v) = s
            .split_once('=')
            .with_context(|| format!("--axis {s:?}: expected PARAM=VALUES"))?;
        axes.push((resolve_key(k.trim())?, v.to_owned()));
    }
    let mut solver = drillsweep_model::SolverOptions::default();
    if let Some(m) = a.sim.method {
        solver.method = m;
    }
    if let Some(r) = a.sim.rtol {
        solver.rtol = r;
    }
    QuickGrid {
        name: a.name.clone(),
        params_file: a.sim.params.clone(),
        window: a.sim.window_spec()?,
        solver,
        start: a.sim.start,
        max_cases: a.max_cases,
        axes,
        census: a.sim.census(),
        refine: a.refine,
    }
    .spec()
}
