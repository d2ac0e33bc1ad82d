//! Command-line interface. Units are in every flag name.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use drillsweep_model::observe::Recorder;
use drillsweep_model::units::{kkgf_to_n, klbf_to_n, rad_s_to_rpm, rpm_to_rad_s};
use drillsweep_model::{Case, CensusOptions, Method, Summary, WindowMode, census_seeded, simulate};
use serde_json::json;

use crate::input::axis::DEFAULT_MAX_CASES;
use crate::input::params_io::{build_params, parse_name, resolve_key};
use crate::input::spec::{MAX_CENSUS_STARTS, QuickGrid, StartSpec, SweepSpec, WindowSpec};
use crate::output::plot::{self, Units};
use crate::run::exec::RunOptions;
use crate::run::plan::Plan;
use crate::run::shard::Shard;

/// Largest number of samples `simulate` records (64 bytes each).
const MAX_RECORDED_SAMPLES: f64 = 2e7;

/// Drill-string vibration sweeps: stick-slip and bit-bounce over depth and
/// operating parameters (the model of Vasconcellos and Savi).
///
/// All quantities are SI unless a flag's name says otherwise: `--depth-m`
/// in metres, `--rpm` in revolutions per minute, `--wob-klbf` in thousands
/// of pounds-force, `--kc-n-per-m` in newtons per metre.
#[derive(Parser, Debug)]
#[command(name = "drillsweep", version, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate one case and print its steady-state summary.
    Simulate(SimulateArgs),
    /// Run a sweep spec (TOML) into Parquet tables and plots.
    Run(RunArgs),
    /// Run a quick grid given on the command line (no spec file).
    Grid(GridArgs),
    /// Merge the outputs of shards into one result folder.
    Merge(MergeArgs),
    /// Draw the plots of a result folder.
    Plot(PlotArgs),
    /// Search the parameters the paper left blank so that labelled cases
    /// come out with their labelled regime.
    Calibrate(CalibrateArgs),
}

#[derive(Args, Debug)]
struct CalibrateArgs {
    /// The calibration spec (TOML), for example `sweeps/calibrate-paper.toml`.
    spec: PathBuf,
    /// Output folder (default `results/<name>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

/// Flags shared by `simulate` and `grid`: the simulation window and the
/// parameters.
#[derive(Args, Debug, Clone)]
struct SimFlags {
    /// How each case is summarised: `settled` (integrate until the motion
    /// has settled on its attractor, then summarise whole periods) or
    /// `fixed` (the paper's window). Default: settled, unless --duration-s
    /// or --transient-s is given.
    #[arg(long, value_parser = parse_name::<WindowMode>)]
    window: Option<WindowMode>,
    /// Fixed window: simulated time, s (default 200).
    #[arg(long, allow_negative_numbers = true)]
    duration_s: Option<f64>,
    /// Fixed window: transient discarded before the summary, s (default 150).
    #[arg(long, allow_negative_numbers = true)]
    transient_s: Option<f64>,
    /// Settled window: the longest simulated time before the motion is
    /// judged unsettled, s (default 2000).
    #[arg(long, allow_negative_numbers = true)]
    max_duration_s: Option<f64>,
    /// Settled window: tolerance of the settling detection (scaled
    /// distance, default 1e-3).
    #[arg(long, allow_negative_numbers = true)]
    settle_tolerance: Option<f64>,
    /// Initial state: `rest` (the table starts turning a still bit) or
    /// `rotating` (turning at the table speed, wound up to the static torque).
    #[arg(long, value_enum, default_value_t = StartSpec::Rest)]
    start: StartSpec,
    /// Parameter file (TOML with the sections of the model parameters).
    #[arg(long, value_name = "FILE.toml")]
    params: Option<PathBuf>,
    /// Override one parameter, by dotted path or unique name: `--set mu_e=0.8`,
    /// `--set laws.friction=printed`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Integrator: `auto` (default: an explicit Dormand-Prince method,
    /// RODAS4 on stiff steps), `rodas4` (stiff), `dopri5` or `dop853`
    /// (explicit).
    #[arg(long, value_parser = parse_name::<Method>)]
    method: Option<Method>,
    /// Relative tolerance of the integrator.
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// An attractor census of every case from rest, rotating, off-bottom
    /// pick-up and N seeded random starts (docs/census.md); needs the
    /// settled window.
    #[arg(long, value_name = "N")]
    census: Option<u32>,
    /// Seed of the census's random starts.
    #[arg(long, default_value_t = 1)]
    census_seed: u64,
}

impl SimFlags {
    fn census(&self) -> Option<CensusOptions> {
        self.census.map(|n| CensusOptions {
            random_starts: n,
            seed: self.census_seed,
            early_stop: true,
        })
    }
}

#[derive(Args, Debug)]
struct SimulateArgs {
    /// Bit depth, m.
    #[arg(long, allow_negative_numbers = true)]
    depth_m: Option<f64>,
    /// Rotary-table speed, rpm.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "omega_rad_s")]
    rpm: Option<f64>,
    /// Rotary-table speed, rad/s.
    #[arg(long, allow_negative_numbers = true)]
    omega_rad_s: Option<f64>,
    /// Nominal weight on bit, klbf.
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["wob_n", "wob_kkgf"])]
    wob_klbf: Option<f64>,
    /// Nominal weight on bit, N.
    #[arg(long, allow_negative_numbers = true, conflicts_with = "wob_kkgf")]
    wob_n: Option<f64>,
    /// Nominal weight on bit, kkgf (tonne-force).
    #[arg(long, allow_negative_numbers = true)]
    wob_kkgf: Option<f64>,
    /// Rock contact stiffness k_c, N/m.
    #[arg(long, allow_negative_numbers = true)]
    kc_n_per_m: Option<f64>,
    #[command(flatten)]
    sim: SimFlags,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
    /// Write the time history (t, x, x', phi, phi', phi_mr, WOB, TOB) here.
    #[arg(long, value_name = "FILE.parquet")]
    trajectory: Option<PathBuf>,
    /// Interval of the recorded time history, s.
    #[arg(long, default_value_t = 0.005)]
    record_dt_s: f64,
    /// Folder for the single-case plots.
    #[arg(long, default_value = "results/simulate")]
    plot_dir: PathBuf,
    /// Do not draw the single-case plots.
    #[arg(long)]
    no_plot: bool,
    /// Units of the plot axes: `si` or `field` (rpm, klbf, ft).
    #[arg(long, value_enum, default_value_t = Units::Si)]
    units: Units,
}

#[derive(Args, Debug, Clone)]
struct ExecFlags {
    /// Output folder (default `results/<name>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Run shard K of N (0-based), for example `--shard 0/4`. Also read
    /// from SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX (K) with
    /// DRILLSWEEP_SHARD_COUNT (N).
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Continue an interrupted run in the output folder.
    #[arg(long)]
    resume: bool,
    /// Replace results already in the output folder.
    #[arg(long)]
    force: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Do not draw the plots at the end.
    #[arg(long)]
    no_plot: bool,
    /// Units of the plot axes: `si` or `field`.
    #[arg(long, value_enum, default_value_t = Units::Si)]
    units: Units,
}

#[derive(Args, Debug)]
struct RunArgs {
    /// The sweep spec (TOML), for example `sweeps/reservoir-section.toml`.
    spec: PathBuf,
    /// Override one parameter of the spec: `--set mu_e=0.8`. Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Depth sweeps: start at this depth instead of the spec's, m.
    #[arg(long, allow_negative_numbers = true)]
    from_m: Option<f64>,
    /// Depth sweeps: stop at this depth instead of the spec's, m.
    #[arg(long, allow_negative_numbers = true)]
    to_m: Option<f64>,
    /// Depth sweeps: use this step instead of the spec's, m.
    #[arg(long, allow_negative_numbers = true)]
    step_m: Option<f64>,
    /// Print the spec's name (its output folder under results/) and stop.
    #[arg(long)]
    print_name: bool,
    /// An attractor census of every case with N random starts (instead of
    /// the spec's `[census]`; 0 turns it off).
    #[arg(long, value_name = "N")]
    census: Option<u32>,
    #[command(flatten)]
    exec: ExecFlags,
}

#[derive(Args, Debug)]
struct GridArgs {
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
    #[arg(long, default_value_t = DEFAULT_MAX_CASES)]
    max_cases: u64,
    #[command(flatten)]
    sim: SimFlags,
    #[command(flatten)]
    exec: ExecFlags,
}

#[derive(Args, Debug)]
struct MergeArgs {
    /// Shard output folders.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Merged output folder.
    #[arg(long)]
    out: PathBuf,
    /// Merge even if shards of the sweep are missing (the manifest then
    /// says `partial`).
    #[arg(long)]
    partial: bool,
    /// Replace results already in the output folder.
    #[arg(long)]
    force: bool,
    /// Do not draw the plots.
    #[arg(long)]
    no_plot: bool,
}

#[derive(Args, Debug)]
struct PlotArgs {
    /// A result folder (with cases.parquet and maxima.parquet).
    dir: PathBuf,
    /// Units of the plot axes: `si` or `field`.
    #[arg(long, value_enum, default_value_t = Units::Si)]
    units: Units,
}

/// Entry point; returns the exit code: 0 when the command did its work
/// (a sweep whose some cases failed included: their rows say why), 1 when
/// every case of a sweep failed, and an error (exit 2 from `main`) for bad
/// input or IO.
pub fn main() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Simulate(a) => simulate_cmd(a),
        Command::Run(a) => run_cmd(a),
        Command::Grid(a) => grid_cmd(a),
        Command::Merge(a) => {
            crate::run::merge::merge(&a.dirs, &a.out, a.partial, a.force)?;
            if !a.no_plot {
                report_plots(plot::plot_dir(&a.out, Units::Si));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Calibrate(a) => {
            let out = crate::calibrate::calibrate(&a.spec, a.out, a.threads)?;
            eprintln!("calibration written to {}", out.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Plot(a) => {
            let files = plot::plot_dir(&a.dir, a.units)?;
            for f in files {
                println!("{}", f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Writes to standard output; a reader that went away (`| head`) ends the
/// program quietly, as for any Unix tool, instead of a panic.
fn emit(text: &str) -> Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => Err(anyhow::Error::from(e).context("cannot write to standard output")),
    }
}

fn report_plots(r: Result<Vec<PathBuf>>) {
    match r {
        Ok(files) => {
            for f in files {
                eprintln!("plot: {}", f.display());
            }
        }
        Err(e) => eprintln!("drillsweep: warning: plots not drawn: {e:#}"),
    }
}

impl SimFlags {
    /// The window the flags ask for (the rule of [`WindowSpec::mode`]).
    fn window_spec(&self) -> Result<WindowSpec> {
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
        if let Some(m) = self.max_duration_s {
            w.settle.max_duration_s = m;
        }
        if let Some(t) = self.settle_tolerance {
            w.settle.tolerance = t;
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

fn apply_solver(case: &mut Case, sim: &SimFlags) {
    if let Some(m) = sim.method {
        case.solver.method = m;
    }
    if let Some(r) = sim.rtol {
        case.solver.rtol = r;
    }
}

fn simulate_cmd(a: SimulateArgs) -> Result<ExitCode> {
    let mut p = build_params(a.sim.params.as_deref(), &toml::Table::new(), &a.sim.sets)?;
    if let Some(d) = a.depth_m {
        p.operating.depth_m = d;
    }
    if let Some(r) = a.rpm {
        p.operating.omega_mr_rad_s = rpm_to_rad_s(r);
    }
    if let Some(w) = a.omega_rad_s {
        p.operating.omega_mr_rad_s = w;
    }
    if let Some(w) = a
        .wob_klbf
        .map(klbf_to_n)
        .or(a.wob_n)
        .or(a.wob_kkgf.map(kkgf_to_n))
    {
        p.operating.f_b_n = w;
    }
    if let Some(k) = a.kc_n_per_m {
        p.formation.k_c_n_per_m = k;
    }
    p.validate()?;
    let mut case = Case::new(p, a.sim.start.initial());
    case.window = a.sim.window_spec()?.first();
    apply_solver(&mut case, &a.sim);
    let want_record = a.trajectory.is_some() || !a.no_plot;
    let fixed = case.window.mode == WindowMode::Fixed;
    // The longest run the window can make, for the recording's size.
    let longest_s = if fixed {
        case.window.duration_s
    } else {
        let st = &case.window.settle;
        st.max_duration_s + st.chaos_test_s.max(st.min_summary_s)
    };
    if !(a.record_dt_s.is_finite() && a.record_dt_s > 0.0) {
        bail!("--record-dt-s {}: expected a number > 0", a.record_dt_s);
    }
    if want_record && longest_s / a.record_dt_s > MAX_RECORDED_SAMPLES {
        bail!(
            "--record-dt-s {}: up to {:.0} s recorded would be {:.2e} samples, more than the {MAX_RECORDED_SAMPLES:.0e} accepted (about {} MB); use a larger interval",
            a.record_dt_s,
            longest_s,
            longest_s / a.record_dt_s,
            MAX_RECORDED_SAMPLES as u64 * 64 / 1_000_000
        );
    }
    // The fixed window's summary starts at a known time; the settled one's
    // is found on the way, so everything is recorded.
    let mut rec = Recorder::new(
        if a.trajectory.is_some() || !fixed {
            0.0
        } else {
            case.window.transient_s
        },
        a.record_dt_s,
    );
    let t = std::time::Instant::now();
    let s = simulate(&case, want_record.then_some(&mut rec))?;
    let wall_ms = t.elapsed().as_secs_f64() * 1e3;
    let census = match a.sim.census() {
        // From rest, the census's own start from rest is the run above.
        Some(opts) => Some(census_seeded(
            &case,
            &opts,
            &[],
            (case.start == drillsweep_model::InitialState::Rest).then_some(&s),
        )?),
        None => None,
    };
    if let Some(f) = &a.trajectory {
        plot::write_trajectory(f, &rec.samples)?;
    }
    if a.json {
        let mut v = summary_json(&case, &s, wall_ms);
        if let Some(c) = &census {
            v["census"] = census_json(c);
        }
        emit(&(serde_json::to_string_pretty(&v)? + "\n"))?;
    } else {
        emit(&summary_text(&case, &s, wall_ms))?;
        if let Some(c) = &census {
            emit(&census_text(c))?;
        }
    }
    if !a.no_plot {
        std::fs::create_dir_all(&a.plot_dir)
            .with_context(|| format!("cannot create {}", a.plot_dir.display()))?;
        let from = s.settling.window_from_s;
        let steady: Vec<_> = rec
            .samples
            .iter()
            .filter(|x| x.t_s >= from)
            .copied()
            .collect();
        report_plots(plot::single_case(&a.plot_dir, &case, &s, &steady, a.units));
    }
    Ok(ExitCode::SUCCESS)
}

fn summary_json(case: &Case, s: &Summary, wall_ms: f64) -> serde_json::Value {
    let st = &s.settling;
    json!({
        "regime": s.regime.as_str(),
        "settled": st.kind.is_settled(),
        "attractor_kind": st.kind.name(),
        "settle_time_s": st.settle_time_s,
        "period_s": st.period_s,
        "section_returns": st.returns,
        "lyapunov_per_s": st.lyapunov_per_s,
        "summary_window_s": [st.window_from_s, st.window_to_s],
        "rotation": s.rotation,
        "stick": s.stick,
        "bounce": s.bounce,
        "stick_fraction": s.stick_fraction,
        "bounce_fraction": s.bounce_fraction,
        "ssi": s.ssi,
        "x_max": s.x_max_m,
        "x_max_t_s": s.x_max_t_s,
        "bit_speed_min_rad_s": s.bit_speed_min_rad_s,
        "bit_speed_max_rad_s": s.bit_speed_max_rad_s,
        "bit_speed_mean_rad_s": s.bit_speed_mean_rad_s,
        "min_gap_m": s.min_gap_m,
        "wob_mean_n": s.wob_mean_n,
        "tob_mean_n_m": s.tob_mean_n_m,
        "rop_m_per_h": s.rop_m_per_h,
        "rop_nominal_m_per_h": s.rop_nominal_m_per_h,
        "mse_pa": s.mse_pa,
        "stick_events": s.stick_events,
        "contact_losses": s.contact_losses,
        "solver": { "method": case.solver.method, "rtol": case.solver.rtol, "stats": s.stats, "wall_ms": wall_ms },
        "final_state": s.final_state,
        "start": case.start,
        "window": case.window,
        "params": case.params,
    })
}

/// The census as JSON: its attractors and the case's census columns.
fn census_json(c: &drillsweep_model::Census) -> serde_json::Value {
    let name = |r: Option<drillsweep_model::Regime>| r.map(|r| r.as_str());
    json!({
        "random_starts": c.random_starts,
        "n_attractors": c.attractors.len(),
        "multistable": c.multistable(),
        "stick_slip_basin_fraction": c.stick_slip_basin_fraction(),
        "bit_bounce_basin_fraction": c.bit_bounce_basin_fraction(),
        "regime_from_rest": name(c.regime_from(drillsweep_model::census::StartKind::Rest)),
        "regime_from_rotating": name(c.regime_from(drillsweep_model::census::StartKind::Rotating)),
        "worst_regime": name(c.worst_regime()),
        "attractors": c.attractors.iter().enumerate().map(|(i, a)| json!({
            "attractor_id": a.id,
            "regime": a.summary.regime.as_str(),
            "kind": a.summary.settling.kind.name(),
            "period_s": a.summary.settling.period_s,
            "basin_fraction": c.basin_fraction(i),
            "reached_from_rest": a.from_rest,
            "reached_from_rotating": a.from_rotating,
            "reached_from_pick_up": a.from_pick_up,
            "bit_speed_min_rad_s": a.summary.bit_speed_min_rad_s,
            "bit_speed_max_rad_s": a.summary.bit_speed_max_rad_s,
            "stick_fraction": a.summary.stick_fraction,
            "bounce_fraction": a.summary.bounce_fraction,
            "ssi": a.summary.ssi,
            "example_start": a.example_start,
        })).collect::<Vec<_>>(),
        "starts": c.starts,
    })
}

/// The census for people.
// writeln! into a String cannot fail: its Results carry nothing.
#[allow(unused_must_use)]
fn census_text(c: &drillsweep_model::Census) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let early = c.starts.iter().filter(|s| s.early).count();
    writeln!(
        out,
        "census            {} attractors from {} starts ({} random, {early} stopped early near an attractor found)",
        c.attractors.len(),
        c.starts.len(),
        c.random_starts
    );
    for (i, a) in c.attractors.iter().enumerate() {
        let s = &a.summary;
        let from: Vec<&str> = [
            (a.from_rest, "rest"),
            (a.from_rotating, "rotating"),
            (a.from_pick_up, "pick-up"),
        ]
        .iter()
        .filter(|(b, _)| *b)
        .map(|(_, n)| *n)
        .collect();
        writeln!(
            out,
            "  #{} {:<26} {:<15} basin {:>5}  bit speed {:.3} to {:.3} rad/s  stick {:.4}  bounce {:.4}  from {}",
            a.id,
            s.regime.as_str(),
            s.settling.kind.name(),
            c.basin_fraction(i)
                .map_or("-".to_owned(), |f| format!("{f:.3}")),
            s.bit_speed_min_rad_s,
            s.bit_speed_max_rad_s,
            s.stick_fraction,
            s.bounce_fraction,
            if from.is_empty() {
                "random starts only".to_owned()
            } else {
                from.join(", ")
            }
        );
    }
    let stayed = c.starts.iter().filter(|s| s.attractor.is_none()).count();
    if stayed > 0 {
        writeln!(
            out,
            "  {stayed} starts stayed on the linearly unstable steady rotation (no attractor)"
        );
    }
    out
}

/// The human summary of one case.
// writeln! into a String cannot fail: its Results carry nothing.
#[allow(unused_must_use)]
fn summary_text(case: &Case, s: &Summary, wall_ms: f64) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let p = &case.params;
    let xm = |f: fn(f64, f64) -> f64| s.x_max_m.iter().copied().reduce(f).unwrap_or(f64::NAN);
    writeln!(
        out,
        "depth {:.1} m, {:.1} rpm, WOB {:.0} N ({:.3} klbf), k_c {:.3e} N/m, {}",
        p.operating.depth_m,
        rad_s_to_rpm(p.operating.omega_mr_rad_s),
        p.operating.f_b_n,
        drillsweep_model::units::n_to_klbf(p.operating.f_b_n),
        p.formation.k_c_n_per_m,
        p.formation.lithology
    );
    writeln!(out, "regime            {}", s.regime.as_str());
    let st = &s.settling;
    let opt = |v: Option<f64>| v.map_or("none".to_owned(), |v| format!("{v:.3} s"));
    if st.kind == drillsweep_model::AttractorKind::NotJudged {
        writeln!(
            out,
            "attractor         not judged (the paper's fixed window)"
        );
    } else {
        writeln!(
            out,
            "attractor         {} (settled {}; settle time {}, period {}, {} section returns)",
            st.kind.name(),
            st.kind.is_settled(),
            opt(st.settle_time_s),
            opt(st.period_s),
            st.returns
        );
    }
    if let Some(l) = st.lyapunov_per_s {
        writeln!(out, "lyapunov          {l:.4} 1/s (finite-size)");
    }
    writeln!(
        out,
        "summary window    {:.2} to {:.2} s",
        st.window_from_s, st.window_to_s
    );
    match &s.rotation {
        Some(r) => writeln!(
            out,
            "steady rotation   {} (largest Floquet multiplier {:.5})",
            if r.stable { "stable" } else { "unstable" },
            r.max_multiplier
        ),
        None => writeln!(
            out,
            "steady rotation   not found (Newton shooting did not converge to smooth rotation)"
        ),
    };
    writeln!(
        out,
        "stick fraction    {:.4}  ({} stick events)",
        s.stick_fraction, s.stick_events
    );
    writeln!(
        out,
        "bounce fraction   {:.4}  ({} contact losses)",
        s.bounce_fraction, s.contact_losses
    );
    writeln!(out, "severity (ssi)    {:.4}", s.ssi);
    writeln!(
        out,
        "bit speed         {:.4} to {:.4} rad/s (table {:.4})",
        s.bit_speed_min_rad_s, s.bit_speed_max_rad_s, p.operating.omega_mr_rad_s
    );
    writeln!(
        out,
        "x maxima          {} from {:.6e} to {:.6e} m",
        s.x_max_m.len(),
        xm(f64::min),
        xm(f64::max)
    );
    writeln!(
        out,
        "mean WOB, TOB     {:.1} N, {:.1} N m",
        s.wob_mean_n, s.tob_mean_n_m
    );
    writeln!(
        out,
        "ROP               {:.3} m/h (eq. 8 at nominal: {:.3} m/h)",
        s.rop_m_per_h, s.rop_nominal_m_per_h
    );
    match s.mse_pa {
        Some(m) => writeln!(out, "MSE               {:.4e} Pa", m),
        None => writeln!(out, "MSE               none (no penetration)"),
    };
    writeln!(
        out,
        "solver            {}: {} steps, {} rejected, {} rhs, {} jac, {:.1} ms",
        crate::input::params_io::name_of(&case.solver.method),
        s.stats.steps,
        s.stats.rejected,
        s.stats.rhs_evals,
        s.stats.jac_evals,
        wall_ms
    );
    out
}

fn shard_of(flag: &Option<String>) -> Result<Shard> {
    match flag {
        Some(s) => Shard::parse(s),
        None => Ok(Shard::from_env()?.unwrap_or(Shard::ALL)),
    }
}

fn default_out(name: &str, shard: Shard) -> PathBuf {
    let base = Path::new("results").join(name);
    if shard.count > 1 {
        base.join(format!("shard-{}-of-{}", shard.index, shard.count))
    } else {
        base
    }
}

fn execute(spec: &SweepSpec, sets: &[String], exec: &ExecFlags) -> Result<ExitCode> {
    let params = build_params(spec.params_file.as_deref(), &spec.params, sets)
        .with_context(|| format!("sweep `{}`: parameters", spec.name))?;
    let plan = Plan::new(spec, params.clone())?;
    let shard = shard_of(&exec.shard)?;
    let out = exec
        .out
        .clone()
        .unwrap_or_else(|| default_out(&spec.name, shard));
    if let Some(log) = plan.well.as_ref().and_then(|w| w.log()) {
        eprintln!("log {}: {}", log.path.display(), log.report);
    }
    let resolved = json!({ "spec": spec, "params": params, "set": sets });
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
        plan.total_cases,
        out.display()
    );
    if !exec.no_plot {
        report_plots(plot::plot_dir(&out, exec.units));
    }
    Ok(if o.done > 0 && o.failed == o.done {
        eprintln!("{}: every case failed", spec.name);
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

fn run_cmd(a: RunArgs) -> Result<ExitCode> {
    let mut spec = SweepSpec::load(&a.spec)?;
    if a.print_name {
        println!("{}", spec.name);
        return Ok(ExitCode::SUCCESS);
    }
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
    execute(&spec, &a.sets, &a.exec)
}

fn grid_cmd(a: GridArgs) -> Result<ExitCode> {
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
    let spec = QuickGrid {
        name: a.name.clone(),
        params_file: a.sim.params.clone(),
        window: a.sim.window_spec()?,
        solver,
        start: a.sim.start,
        max_cases: a.max_cases,
        axes,
        census: a.sim.census(),
    }
    .spec()?;
    execute(&spec, &a.sim.sets, &a.exec)
}
