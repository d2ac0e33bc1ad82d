//! `drillsweep envelope`: the safe rotary-speed window at each depth and
//! weight on bit, from the continuation's curves, checked by censuses.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use serde_json::json;

use super::console::report_plots;
use super::flags::{FolderFlags, parse_starts};
use crate::envelope::Job;
use crate::input::axis::AxisSpec;
use crate::input::params_io::Overrides;
use crate::output::plot;

/// The flags of `envelope`.
#[derive(Args, Debug)]
pub(crate) struct EnvelopeArgs {
    /// Depths, m: `1800`, `1500,1800` or `start:stop:count`.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "well")]
    depth_m: Option<String>,
    /// Weights on bit, klbf: a value, a comma list or `start:stop:count`.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "well")]
    wob_klbf: Option<String>,
    /// Along this depth sweep's well instead: one envelope per stretch of
    /// its operating point (at its middle depth and its WOB), and the rig's
    /// logged speed placed in it (`operating.parquet`).
    #[arg(long, value_name = "SPEC.toml", conflicts_with = "depth_m")]
    well: Option<PathBuf>,
    /// With --well and --wob-klbf: the (rpm, WOB) map at this one depth of
    /// the well (its string, k_c and lithology there), over the WOBs given.
    #[arg(long, requires_all = ["well", "wob_klbf"], conflicts_with = "every_m", allow_negative_numbers = true)]
    at_depth_m: Option<f64>,
    /// With --well: one envelope every this many metres instead of one per
    /// stretch (a log's operating point jumps from one metre to the next).
    #[arg(long, requires = "well", allow_negative_numbers = true)]
    every_m: Option<f64>,
    /// The rotary-speed range searched, rpm: `A:B`.
    #[arg(long, default_value = "20:200", allow_hyphen_values = true)]
    rpm: String,
    /// Rock contact stiffness k_c, N/m.
    #[arg(long, allow_negative_numbers = true)]
    kc_n_per_m: Option<f64>,
    /// Parameter file (TOML with the sections of the model parameters).
    #[arg(long, value_name = "FILE.toml")]
    params: Option<PathBuf>,
    /// Override one parameter: `--set mu_e=0.8`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Random starts of the census at the middle of each interval (0: no
    /// check points).
    #[arg(long, default_value_t = 8, allow_negative_numbers = true, value_parser = parse_starts)]
    check_starts: u32,
    /// Name of the run (output folder `results/<name>`).
    #[arg(long, default_value = "envelope")]
    name: String,
    #[command(flatten)]
    pub(crate) folder: FolderFlags,
    /// Continue an interrupted run in the output folder (its finished
    /// batches of pairs are kept).
    #[arg(long)]
    resume: bool,
    /// Run shard K of N (0-based), for example `--shard 0/4`; `drillsweep
    /// merge` joins the shards' folders. Also read from SLURM_ARRAY_TASK_ID
    /// or JOB_COMPLETION_INDEX (K) with DRILLSWEEP_SHARD_COUNT (N).
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Do not draw the picture.
    #[arg(long)]
    no_plot: bool,
}

fn values(flag: &str, text: &str) -> Result<Vec<f64>> {
    AxisSpec::parse_cli(flag, text)
        .and_then(|a| {
            let n = a.count()?;
            if n > crate::envelope::MAX_PAIRS as u64 {
                anyhow::bail!("{n} values, more than {}", crate::envelope::MAX_PAIRS);
            }
            a.values()
        })
        .map_err(|e| anyhow::anyhow!("--{flag} {text:?}: {e:#}"))
}

/// The job the flags give, and what its manifest records of them.
pub(crate) fn job_of(a: &EnvelopeArgs) -> Result<(Job, serde_json::Value)> {
    if a.well.is_none() {
        if let Some(z) = a.at_depth_m {
            anyhow::bail!(
                "--at-depth-m {z}: picks one depth of a well; give --well SPEC.toml (or --depth-m {z} for a depth without a well)"
            );
        }
    } else if a.kc_n_per_m.is_some() && a.at_depth_m.is_none() {
        anyhow::bail!(
            "--kc-n-per-m with --well: the well gives k_c at each depth (its lithology or its spec); add --at-depth-m D for one depth with this k_c"
        );
    }
    // The parameter file and the --sets: over the defaults, or over the
    // well's own parameters along a well.
    let over = Overrides {
        file: a.params.clone(),
        table: toml::Table::new(),
        sets: a.sets.clone(),
    };
    let mut params = over.over(&Overrides::default())?;
    if let Some(k) = a.kc_n_per_m {
        params.formation.k_c_n_per_m = k;
    }
    params.validate()?;
    let (from, to) = a
        .rpm
        .split_once(':')
        .and_then(|(x, y)| Some((x.trim().parse::<f64>().ok()?, y.trim().parse::<f64>().ok()?)))
        .with_context(|| format!("--rpm {:?}: expected A:B in rpm", a.rpm))?;
    if a.every_m.is_some() && a.well.is_none() {
        anyhow::bail!("--every-m samples a well: give --well SPEC.toml");
    }
    let list = |flag: &str, v: &Option<String>| match v {
        Some(t) => values(flag, t),
        None => Ok(vec![]),
    };
    let mut depths_m = list("depth-m", &a.depth_m)?;
    let well = match (&a.well, a.at_depth_m) {
        (Some(w), Some(z)) => {
            // One depth of the well: its parameters there, the WOBs given.
            let path = crate::continuation::well::WellPath::load(w, &over)?;
            let (lo, hi) = path.range();
            if !(z.is_finite() && (lo..=hi).contains(&z)) {
                anyhow::bail!(
                    "--at-depth-m {z}: expected a depth of the well {} ({lo} to {hi} m)",
                    w.display()
                );
            }
            params = path
                .at(z)
                .map_err(|e| anyhow::anyhow!("--at-depth-m {z}: {e}"))?;
            if let Some(k) = a.kc_n_per_m {
                params.formation.k_c_n_per_m = k;
            }
            depths_m = vec![z];
            None
        }
        (Some(w), None) => {
            if a.wob_klbf.is_some() {
                anyhow::bail!(
                    "--wob-klbf with --well: the well gives its own WOB; add --at-depth-m D for the (rpm, WOB) map at one depth"
                );
            }
            Some(crate::envelope::Stretch::of_well(w, &over, a.every_m)?)
        }
        (None, _) => None,
    };
    let job = Job {
        name: a.name.clone(),
        params: params.clone(),
        depths_m,
        wobs_klbf: list("wob-klbf", &a.wob_klbf)?,
        rpm_from: from,
        rpm_to: to,
        check_starts: a.check_starts,
        well,
    };
    job.check()?;
    let resolved = json!({
        "depth_m": a.depth_m, "wob_klbf": a.wob_klbf, "rpm": a.rpm, "well": a.well,
        "at_depth_m": a.at_depth_m,
        "params": params, "params_file": a.params, "set": a.sets,
        "kc_n_per_m": a.kc_n_per_m, "check_starts": a.check_starts,
    });
    Ok((job, resolved))
}

/// Runs `envelope`.
pub(crate) fn envelope_cmd(a: EnvelopeArgs) -> Result<ExitCode> {
    let (job, resolved) = job_of(&a)?;
    let pairs = job
        .well
        .as_ref()
        .map_or(job.depths_m.len() * job.wobs_klbf.len(), Vec::len);
    let shard = super::flags::shard_of(&a.shard)?;
    let out = a
        .folder
        .out
        .clone()
        .unwrap_or_else(|| super::flags::default_out(&job.name, shard));
    let o = crate::envelope::run(
        &job,
        &out,
        a.folder.threads,
        a.folder.force,
        a.resume,
        shard,
        &resolved,
    )?;
    let checked = o.rows.iter().filter(|r| r.check_agrees.is_some()).count();
    eprintln!(
        "{}: {} intervals over {} (depth, WOB) pairs ({} failed); {} check points, {} disagree; in {}",
        job.name,
        o.rows.len() - o.failed,
        pairs,
        o.failed,
        checked,
        o.disagreements,
        out.display()
    );
    if !a.no_plot {
        report_plots(plot::plot_dir(&out, plot::Units::Si));
    }
    Ok(if o.failed == pairs {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
