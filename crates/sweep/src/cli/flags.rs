//! Flags shared by several commands: the case, the simulation window and
//! parameters, and the execution of a sweep.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::Args;
use drillsweep_model::units::{kkgf_to_n, klbf_to_n, rpm_to_rad_s};
use drillsweep_model::{Case, CensusOptions, Method, Params, WindowMode};

use crate::input::params_io::{build_params, parse_name};
use crate::input::short;
use crate::input::spec::{MAX_CENSUS_STARTS, StartSpec, WindowSpec};
use crate::output::plot::Units;
use crate::run::shard::Shard;

/// Flags shared by `simulate`, `grid` and `continue`: the simulation
/// window and the parameters.
#[derive(Args, Debug, Clone)]
pub(crate) struct SimFlags {
    /// How each case is summarised: `settled` (integrate until the motion
    /// has settled on its attractor, then summarise whole periods) or
    /// `fixed` (the paper's window). Default: settled, unless --duration-s
    /// or --transient-s is given.
    #[arg(long, value_parser = parse_name::<WindowMode>)]
    pub(crate) window: Option<WindowMode>,
    /// Fixed window: simulated time, s (default 200).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) duration_s: Option<f64>,
    /// Fixed window: transient discarded before the summary, s (default 150).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) transient_s: Option<f64>,
    /// Settled window: the longest simulated time before the motion is
    /// judged unsettled, s (default 2000).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) max_duration_s: Option<f64>,
    /// Settled window: tolerance of the settling detection (scaled
    /// distance, default 1e-3).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) settle_tolerance: Option<f64>,
    /// Initial state: `rest` (the table starts turning a still bit) or
    /// `rotating` (turning at the table speed, wound up to the static torque).
    #[arg(long, value_enum, default_value_t = StartSpec::Rest)]
    pub(crate) start: StartSpec,
    /// Parameter file (TOML with the sections of the model parameters).
    #[arg(long, value_name = "FILE.toml")]
    pub(crate) params: Option<PathBuf>,
    /// Override one parameter, by dotted path or unique name: `--set mu_e=0.8`,
    /// `--set laws.friction=printed`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub(crate) sets: Vec<String>,
    /// Integrator: `auto` (default: an explicit Dormand-Prince method,
    /// RODAS4 on stiff steps), `rodas4` (stiff), `dopri5` or `dop853`
    /// (explicit).
    #[arg(long, value_parser = parse_name::<Method>)]
    pub(crate) method: Option<Method>,
    /// Relative tolerance of the integrator.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) rtol: Option<f64>,
    /// An attractor census of every case from rest, rotating, off-bottom
    /// pick-up and N seeded random starts (docs/census.md); needs the
    /// settled window.
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = parse_starts)]
    pub(crate) census: Option<u32>,
    /// Seed of the census's random starts.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = parse_seed)]
    pub(crate) census_seed: u64,
}

impl SimFlags {
    pub(crate) fn census(&self) -> Option<CensusOptions> {
        self.census.map(|n| CensusOptions {
            random_starts: n,
            seed: self.census_seed,
            early_stop: true,
        })
    }
}

/// The number of a census's random starts: a whole number from 0 to
/// [`MAX_CENSUS_STARTS`].
pub(crate) fn parse_starts(s: &str) -> Result<u32, String> {
    match s.trim().parse::<i64>() {
        Ok(n) if (0..=i64::from(MAX_CENSUS_STARTS)).contains(&n) => Ok(n as u32),
        _ => Err(format!(
            "expected a whole number of random starts from 0 to {MAX_CENSUS_STARTS}"
        )),
    }
}

/// A whole-number flag (a count, a number of threads): parsed here, with
/// negative values taken as values (`--refine -1`), so that clap's refusal
/// names the flag and says what was expected.
pub(crate) fn parse_whole<T: TryFrom<u64>>(s: &str) -> Result<T, String> {
    let t = s.trim();
    match t.parse::<u64>() {
        Ok(n) => T::try_from(n).map_err(|_| format!("{t} is too large")),
        Err(_) => Err("expected a whole number, 0 or more".to_owned()),
    }
}

/// A seed: a whole number from 0 to 2^64 - 1.
pub(crate) fn parse_seed(s: &str) -> Result<u64, String> {
    s.trim()
        .parse::<u64>()
        .map_err(|_| "expected a whole number from 0 to 18446744073709551615".to_owned())
}

/// The operating point of one case, in the units of the flag names (the
/// flags of `simulate` and `continue`).
#[derive(Args, Debug, Clone)]
pub(crate) struct CaseFlags {
    /// Bit depth, m.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) depth_m: Option<f64>,
    /// Rotary-table speed, rpm.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "omega_rad_s")]
    pub(crate) rpm: Option<f64>,
    /// Rotary-table speed, rad/s.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) omega_rad_s: Option<f64>,
    /// Nominal weight on bit, klbf.
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["wob_n", "wob_kkgf"])]
    pub(crate) wob_klbf: Option<f64>,
    /// Nominal weight on bit, N.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "wob_kkgf")]
    pub(crate) wob_n: Option<f64>,
    /// Nominal weight on bit, kkgf (tonne-force).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) wob_kkgf: Option<f64>,
    /// Rock contact stiffness k_c, N/m.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) kc_n_per_m: Option<f64>,
}

impl CaseFlags {
    /// The first of these flags that was given (`--rpm`), if any: for the
    /// commands where something else gives the operating point.
    pub(crate) fn given_flag(&self) -> Option<&'static str> {
        [
            ("--depth-m", self.depth_m),
            ("--rpm", self.rpm),
            ("--omega-rad-s", self.omega_rad_s),
            ("--wob-klbf", self.wob_klbf),
            ("--wob-n", self.wob_n),
            ("--wob-kkgf", self.wob_kkgf),
            ("--kc-n-per-m", self.kc_n_per_m),
        ]
        .into_iter()
        .find_map(|(flag, v)| v.map(|_| flag))
    }

    /// The parameters of the case: a parameter file and `--set`s, then
    /// these flags, validated.
    pub(crate) fn params(&self, file: Option<&std::path::Path>, sets: &[String]) -> Result<Params> {
        let mut p = build_params(file, &toml::Table::new(), sets)?;
        if let Some(d) = self.depth_m {
            p.operating.depth_m = d;
        }
        if let Some(r) = self.rpm {
            p.operating.omega_mr_rad_s = rpm_to_rad_s(r);
        }
        if let Some(w) = self.omega_rad_s {
            p.operating.omega_mr_rad_s = w;
        }
        if let Some(w) = self
            .wob_klbf
            .map(klbf_to_n)
            .or(self.wob_n)
            .or(self.wob_kkgf.map(kkgf_to_n))
        {
            p.operating.f_b_n = w;
        }
        if let Some(k) = self.kc_n_per_m {
            p.formation.k_c_n_per_m = k;
        }
        p.validate()?;
        Ok(p)
    }
}

/// Where a one-piece run (`continue`, `envelope`) writes, and on how many
/// threads.
#[derive(Args, Debug, Clone)]
pub(crate) struct FolderFlags {
    /// Output folder (default `results/<name>`).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Worker threads (default, or 0: all cores).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_whole::<usize>)]
    pub(crate) threads: Option<usize>,
    /// Replace results already in the output folder.
    #[arg(long)]
    pub(crate) force: bool,
}

/// Flags of the commands that write a result folder.
#[derive(Args, Debug, Clone)]
pub(crate) struct ExecFlags {
    /// Output folder (default `results/<name>`).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_whole::<usize>)]
    pub(crate) threads: Option<usize>,
    /// Run shard K of N (0-based), for example `--shard 0/4`. Also read
    /// from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX (K) with
    /// DRILLSWEEP_SHARD_COUNT (N).
    #[arg(long, value_name = "K/N")]
    pub(crate) shard: Option<String>,
    /// Continue an interrupted run in the output folder.
    #[arg(long)]
    pub(crate) resume: bool,
    /// Replace results already in the output folder.
    #[arg(long)]
    pub(crate) force: bool,
    /// No progress bar.
    #[arg(long)]
    pub(crate) quiet: bool,
    /// Do not draw the plots at the end.
    #[arg(long)]
    pub(crate) no_plot: bool,
    /// Units of the plot axes: `si` or `field`.
    #[arg(long, value_enum, default_value_t = Units::Si)]
    pub(crate) units: Units,
}

impl SimFlags {
    /// The window the flags ask for (the rule of [`WindowSpec::mode`]).
    pub(crate) fn window_spec(&self) -> Result<WindowSpec> {
        let mut w = WindowSpec {
            mode: self.window,
            duration_s: self.duration_s,
            transient_s: self.transient_s,
            ..WindowSpec::default()
        };
        if w.mode() == WindowMode::Fixed
            && (self.max_duration_s.is_some() || self.settle_tolerance.is_some())
        {
            bail!(
                "--max-duration-s and --settle-tolerance set the settled window; the fixed one is set by --duration-s and --transient-s"
            );
        }
        // The flags' own values are checked here, so that a refusal names
        // the flag and the number as typed (the spec's checks name its
        // keys).
        if let Some(m) = self.max_duration_s {
            let min = w.settle.min_summary_s;
            if !(m.is_finite() && m >= min && m <= drillsweep_model::case::MAX_SIMULATED_S) {
                bail!(
                    "--max-duration-s {}: expected a cap from the settled summary window (min_summary_s, {} s) to {} s",
                    short(m),
                    short(min),
                    short(drillsweep_model::case::MAX_SIMULATED_S)
                );
            }
            w.settle.max_duration_s = m;
        }
        if let Some(t) = self.settle_tolerance {
            if !(t.is_finite() && t > 0.0) {
                bail!("--settle-tolerance {}: expected a number > 0", short(t));
            }
            w.settle.tolerance = t;
        }
        for (flag, v) in [
            ("--duration-s", self.duration_s),
            ("--transient-s", self.transient_s),
        ] {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                bail!(
                    "{flag} {}: expected a number of seconds, 0 or more",
                    short(v)
                );
            }
        }
        w.check()?;
        if let Some(n) = self.census {
            if n > MAX_CENSUS_STARTS {
                bail!("--census {n}: expected at most {MAX_CENSUS_STARTS} random starts");
            }
        }
        Ok(w)
    }
}

pub(crate) fn apply_solver(case: &mut Case, sim: &SimFlags) {
    if let Some(m) = sim.method {
        case.solver.method = m;
    }
    if let Some(r) = sim.rtol {
        case.solver.rtol = r;
    }
}

/// The shard of `--shard K/N`, or of a job array's environment
/// (`SLURM_ARRAY_TASK_ID` or `JOB_COMPLETION_INDEX`, with
/// `DRILLSWEEP_SHARD_COUNT`), or the whole run.
pub(crate) fn shard_of(flag: &Option<String>) -> Result<Shard> {
    match flag {
        Some(s) => Shard::parse(s),
        None => Ok(Shard::from_env()?.unwrap_or(Shard::ALL)),
    }
}

/// The folder a command writes to without `--out`: `results/NAME`, and a
/// shard's own folder under it.
pub(crate) fn default_out(name: &str, shard: Shard) -> PathBuf {
    let base = Path::new("results").join(name);
    if shard.count > 1 {
        base.join(format!("shard-{}-of-{}", shard.index, shard.count))
    } else {
        base
    }
}
