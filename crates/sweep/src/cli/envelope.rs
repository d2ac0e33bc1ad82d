//! `drillsweep envelope`: the safe rotary-speed window at each depth and
//! weight on bit, from the continuation's curves, checked by censuses.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use serde_json::json;

use super::console::{report_page, report_plots};
use super::flags::{FolderFlags, parse_starts};
use crate::envelope::Job;
use crate::input::axis::AxisSpec;
use crate::input::params_io::Overrides;
use crate::output::plot;
use drillsweep_model::envelope::StickSlipEdge;
use drillsweep_model::envelope::atlas::AtlasSettings;

/// `--method`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum MethodFlag {
    /// Interpolated between nodes, the exceptions in full.
    Tracked,
    /// Every sample in full.
    Full,
}

/// `--stick-slip-edge`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum EdgeFlag {
    /// `torus` for an envelope at given depths (`--depth-m`, `--at-depth-m`),
    /// `flat-cycles` along a well's log (its samples, `--every-m`,
    /// `--per-stretch`), whose rows are the tracked envelope's.
    Auto,
    /// The fold of the same case's cycles without its lobes (s0 = 0).
    FlatCycles,
    /// Where the lobed model's stable stick-slip tori end (10 to 35 s a pair
    /// at 1800 m, 4 minutes where no start near the flat fold holds); where
    /// they show no end, where runs of the lobed model stop stick-slipping.
    Torus,
    /// Where runs of the lobed model stop stick-slipping below the flat
    /// fold (a fraction of a second a pair above the flat cycles).
    Runs,
}

impl EdgeFlag {
    /// The edge it asks for: `along_log` for an envelope along a well's
    /// log (not at one of its depths).
    fn resolve(self, along_log: bool) -> StickSlipEdge {
        match self {
            Self::Auto if along_log => StickSlipEdge::FlatCycles,
            Self::Auto | Self::Torus => StickSlipEdge::Torus,
            Self::FlatCycles => StickSlipEdge::FlatCycles,
            Self::Runs => StickSlipEdge::Runs,
        }
    }
}

/// The flags of `envelope`.
#[derive(Args, Debug)]
pub(crate) struct EnvelopeArgs {
    /// Depths, m: `1800`, `1500,1800` or `start:stop:count`.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "well")]
    depth_m: Option<String>,
    /// Weights on bit, klbf: a value, a comma list or `start:stop:count`.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "well")]
    wob_klbf: Option<String>,
    /// Along this depth sweep's well instead: the envelope at every logged
    /// depth of its log (its depth steps without a log), and the rig's
    /// logged speed placed in it (`operating.parquet`).
    #[arg(long, value_name = "SPEC.toml", conflicts_with = "depth_m")]
    well: Option<PathBuf>,
    /// With --well: one envelope per stretch of one operating point (at its
    /// middle depth and WOB) instead of one per sample.
    #[arg(long, requires = "well", conflicts_with_all = ["every_m", "at_depth_m"])]
    per_stretch: bool,
    /// With --well, at every sample: `tracked` interpolates each sample
    /// between the families' edges computed at nodes about the samples (a
    /// sample where an edge appears or two meet is computed in full);
    /// `full` computes every sample in full.
    #[arg(long, value_enum, default_value = "tracked")]
    method: MethodFlag,
    /// With a tracked envelope: this many samples, picked at random (seed
    /// one), computed in full as well, with their census checks, and
    /// compared (`verify.parquet`, the manifest's `tracked.verify`).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = parse_starts)]
    verify_samples: u32,
    /// The tracked envelope's nodes: depth between them, m.
    #[arg(long, allow_negative_numbers = true)]
    node_depth_step_m: Option<f64>,
    /// The tracked envelope's nodes: WOB between them, klbf.
    #[arg(long, allow_negative_numbers = true)]
    node_wob_step_klbf: Option<f64>,
    /// The tracked envelope's nodes of steady rotation: k_c between them,
    /// relative (0.2, the default: 20 %).
    #[arg(long, allow_negative_numbers = true)]
    node_kc_step: Option<f64>,
    /// The tracked envelope's refinement: times the cells about a sample
    /// whose nodes differ in shape are halved (0: none).
    #[arg(long)]
    node_refine_levels: Option<u32>,
    /// With --well and --wob-klbf: the (rpm, WOB) map at this one depth of
    /// the well (its string, k_c and lithology there), over the WOBs given.
    #[arg(long, requires_all = ["well", "wob_klbf"], conflicts_with = "every_m", allow_negative_numbers = true)]
    at_depth_m: Option<f64>,
    /// With --well: one envelope every this many metres instead of one per
    /// stretch (a log's operating point jumps from one metre to the next).
    #[arg(long, requires = "well", allow_negative_numbers = true)]
    every_m: Option<f64>,
    /// The rotary-speed range searched, rpm: `A:B` (default 20:200; along
    /// a well up to 10 % above the rig's fastest logged speed where that is
    /// higher, so that every sample's speed is inside).
    #[arg(long, allow_hyphen_values = true)]
    rpm: Option<String>,
    /// Rock contact stiffness k_c, N/m.
    #[arg(long, allow_negative_numbers = true)]
    kc_n_per_m: Option<f64>,
    /// Parameter file (TOML with the sections of the model parameters).
    #[arg(long, value_name = "FILE.toml")]
    params: Option<PathBuf>,
    /// Override one parameter: `--set mu_e=0.8`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Where the stick-slip edge comes from with a lobed surface: `torus`
    /// (where the lobed model's own stable stick-slip tori end: their fold
    /// or their loss of normal stability; the flat fold where they show
    /// neither, then where runs of the lobed model stop stick-slipping;
    /// `bound_to` says which), `runs` (where runs of the lobed model stop
    /// stick-slipping below the flat fold: `run_end`; a fraction of a
    /// second more than the flat edge), `flat-cycles` (the fold of the
    /// cycles without the lobes; fast), or `auto`: `torus` at given
    /// depths, `flat-cycles` along a well's log. A tracked envelope takes
    /// `torus` or `runs` at the samples whose rig speed lies within 25 %
    /// below the flat fold, where the lobed edge could change its class,
    /// and interpolates the flat edge elsewhere; not with --follow.
    #[arg(long, value_enum, default_value = "auto")]
    stick_slip_edge: EdgeFlag,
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
    pub(crate) resume: bool,
    /// Run shard K of N (0-based), for example `--shard 0/4`; `drillsweep
    /// merge` joins the shards' folders. Also read from SLURM_ARRAY_TASK_ID
    /// or JOB_COMPLETION_INDEX (K) with DRILLSWEEP_SHARD_COUNT (N).
    #[arg(long, value_name = "K/N")]
    pub(crate) shard: Option<String>,
    /// With --well: follow the well's CSV log as it is written, one JSON
    /// line on stdout for each new sample (its class at the rig's speed,
    /// safe windows, margin and advice), until Ctrl-C, which writes the
    /// tables of every sample seen and exits 130.
    #[arg(long, requires = "well", conflicts_with_all = ["per_stretch", "every_m", "at_depth_m", "resume"])]
    follow: bool,
    /// With --follow: how long to wait, ms, before looking again at a log
    /// that has nothing new.
    #[arg(long, requires = "follow", default_value_t = 5)]
    follow_poll_ms: u64,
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
    let rpm = a.rpm.as_deref().unwrap_or("20:200");
    let (from, mut to) = rpm
        .split_once(':')
        .and_then(|(x, y)| Some((x.trim().parse::<f64>().ok()?, y.trim().parse::<f64>().ok()?)))
        .with_context(|| format!("--rpm {rpm:?}: expected A:B in rpm"))?;
    let samples =
        a.well.is_some() && a.at_depth_m.is_none() && !a.per_stretch && a.every_m.is_none();
    if a.follow && a.method == MethodFlag::Full {
        anyhow::bail!(
            "--method full with --follow: a followed log is interpolated on its nodes (a sample they cannot hold is computed in full)"
        );
    }
    if a.follow && a.verify_samples > 0 {
        anyhow::bail!(
            "--verify-samples with --follow: verify a batch run of the same log (`envelope --well SPEC --verify-samples N`)"
        );
    }
    let given = |f: bool, flag: &str| -> Result<()> {
        if f {
            anyhow::bail!(
                "{flag}: for an envelope at every sample of a well (--well without --per-stretch, --every-m or --at-depth-m)"
            );
        }
        Ok(())
    };
    given(!samples && a.method != MethodFlag::Tracked, "--method")?;
    let tracked_only = [
        (a.verify_samples > 0, "--verify-samples"),
        (a.node_depth_step_m.is_some(), "--node-depth-step-m"),
        (a.node_wob_step_klbf.is_some(), "--node-wob-step-klbf"),
        (a.node_kc_step.is_some(), "--node-kc-step"),
        (a.node_refine_levels.is_some(), "--node-refine-levels"),
    ];
    for (f, flag) in tracked_only {
        given(f && !(samples && a.method == MethodFlag::Tracked), flag)?;
    }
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
        (Some(_), None) if a.follow => {
            if a.wob_klbf.is_some() {
                anyhow::bail!("--wob-klbf with --follow: the log gives its own WOB");
            }
            // Read as it is written (crate::envelope::follow).
            Some(vec![])
        }
        (Some(w), None) => {
            if a.wob_klbf.is_some() {
                anyhow::bail!(
                    "--wob-klbf with --well: the well gives its own WOB; add --at-depth-m D for the (rpm, WOB) map at one depth"
                );
            }
            let along = match (a.every_m, a.per_stretch) {
                (Some(m), _) => crate::envelope::Along::EveryM(m),
                (None, true) => crate::envelope::Along::Stretches,
                (None, false) => crate::envelope::Along::Samples,
            };
            let s = crate::envelope::Stretch::of_well(w, &over, along)?;
            // The rig's fastest speed inside the range unless --rpm says.
            let fastest = s.iter().map(|s| s.rig_rpm()).fold(0.0, f64::max);
            if a.rpm.is_none() {
                to = crate::envelope::well::rpm_top(fastest, to);
            }
            Some(s)
        }
        (None, _) => None,
    };
    let defaults = AtlasSettings::default();
    let tracked = (samples && a.method == MethodFlag::Tracked).then(|| AtlasSettings {
        depth_step_m: a.node_depth_step_m.unwrap_or(defaults.depth_step_m),
        wob_step_klbf: a.node_wob_step_klbf.unwrap_or(defaults.wob_step_klbf),
        kc_step_rel: a.node_kc_step.unwrap_or(defaults.kc_step_rel),
        refine_levels: a.node_refine_levels.unwrap_or(defaults.refine_levels),
    });
    let edge = a
        .stick_slip_edge
        .resolve(a.well.is_some() && a.at_depth_m.is_none());
    if a.follow && edge != StickSlipEdge::FlatCycles {
        anyhow::bail!(
            "--stick-slip-edge {} with --follow: a followed log takes the flat edge (its manifest counts the samples where the lobed edge could change the class); rerun the log with --well and --stick-slip-edge {} for it",
            edge.as_str(),
            edge.as_str()
        );
    }
    let job = Job {
        name: a.name.clone(),
        params: params.clone(),
        depths_m,
        wobs_klbf: list("wob-klbf", &a.wob_klbf)?,
        rpm_from: from,
        rpm_to: to,
        check_starts: a.check_starts,
        well,
        tracked,
        verify_samples: a.verify_samples,
        stick_slip_edge: edge,
    };
    if a.follow {
        job.check_settings()?;
    } else {
        job.check()?;
    }
    let resolved = json!({
        "depth_m": a.depth_m, "wob_klbf": a.wob_klbf, "rpm": a.rpm, "well": a.well,
        "at_depth_m": a.at_depth_m,
        "params": params, "params_file": a.params, "set": a.sets,
        "kc_n_per_m": a.kc_n_per_m, "check_starts": a.check_starts,
        "per_stretch": a.per_stretch, "every_m": a.every_m,
        "method": samples.then_some(if tracked.is_some() { "tracked" } else { "full" }),
        "atlas": tracked, "verify_samples": a.verify_samples, "rpm_searched": [from, to],
        "follow": a.follow,
        "stick_slip_edge": edge.as_str(),
    });
    Ok((job, resolved))
}

/// The envelope of `job` (or its `shard`) written into `out` with the
/// flags' threads, `--force` and `--resume`.
pub(crate) fn run_into(
    a: &EnvelopeArgs,
    job: &Job,
    out: &std::path::Path,
    shard: crate::run::shard::Shard,
    resolved: &serde_json::Value,
) -> Result<crate::envelope::Outcome> {
    crate::envelope::run(
        job,
        out,
        a.folder.threads,
        a.folder.force,
        a.resume,
        shard,
        resolved,
    )
}

/// Runs `envelope`.
pub(crate) fn envelope_cmd(a: EnvelopeArgs) -> Result<ExitCode> {
    let (job, resolved) = job_of(&a)?;
    let pairs = job
        .well
        .as_ref()
        .map_or(job.depths_m.len() * job.wobs_klbf.len(), Vec::len);
    let shard = super::flags::shard_of(&a.shard)?;
    if a.follow && shard.count > 1 {
        anyhow::bail!(
            "--shard with --follow: a followed log runs in one piece (shard a batch envelope of it)"
        );
    }
    let out = a
        .folder
        .out
        .clone()
        .unwrap_or_else(|| super::flags::default_out(&job.name, shard));
    if a.follow {
        return follow_cmd(&a, &job, &out, &resolved);
    }
    let o = run_into(&a, &job, &out, shard, &resolved)?;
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
        report_page(&out);
    }
    Ok(if o.failed == pairs {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// `envelope --well SPEC --follow`.
fn follow_cmd(
    a: &EnvelopeArgs,
    job: &Job,
    out: &std::path::Path,
    resolved: &serde_json::Value,
) -> Result<ExitCode> {
    let spec = a.well.as_ref().context("--follow needs --well")?;
    let over = Overrides {
        file: a.params.clone(),
        table: toml::Table::new(),
        sets: a.sets.clone(),
    };
    let follow = crate::envelope::follow::Follow {
        poll_ms: a.follow_poll_ms,
        rpm_given: a.rpm.is_some(),
    };
    let stdout = std::io::stdout();
    let mut lines = stdout.lock();
    let f = crate::envelope::follow::run(
        job,
        spec,
        &over,
        &follow,
        out,
        a.folder.threads,
        a.folder.force,
        resolved,
        &mut lines,
    )?;
    eprintln!(
        "{}: followed {} samples ({} rows skipped, {} provisional lines); tables in {}",
        job.name,
        f.samples,
        f.skipped,
        f.provisional,
        out.display()
    );
    if !a.no_plot && f.samples > 0 {
        report_plots(plot::plot_dir(out, plot::Units::Si));
        report_page(out);
    }
    Ok(ExitCode::from(130))
}
