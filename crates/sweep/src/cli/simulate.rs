//! `drillsweep simulate`: one case, its summary, census, trajectory and
//! pictures.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::Args;
use drillsweep_model::observe::Recorder;
use drillsweep_model::simulate::{simulate_with_rotation, steady_rotation_of};
use drillsweep_model::{Case, WindowMode, census_seeded};

use super::console::{emit, report_plots};
use super::flags::{CaseFlags, SimFlags, apply_solver};
use super::render::{census_json, census_text, summary_json, summary_text};
use crate::output::plot::{self, Units};

/// Largest number of samples `simulate` records (64 bytes each).
const MAX_RECORDED_SAMPLES: f64 = 2e7;

/// The flags of `simulate`.
#[derive(Args, Debug)]
pub(crate) struct SimulateArgs {
    #[command(flatten)]
    case: CaseFlags,
    #[command(flatten)]
    sim: SimFlags,
    /// Print one JSON object instead of the human summary.
    #[arg(long)]
    json: bool,
    /// Write the time history (t, x, x', phi, phi', phi_mr, WOB, TOB) here.
    #[arg(long, value_name = "FILE.parquet")]
    trajectory: Option<PathBuf>,
    /// Interval of the recorded time history, s.
    #[arg(long, default_value_t = 0.005, allow_negative_numbers = true)]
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

/// One simulated case: what `simulate` prints and draws.
pub(crate) struct Simulated {
    pub(crate) case: Case,
    pub(crate) summary: drillsweep_model::Summary,
    pub(crate) census: Option<drillsweep_model::Census>,
    /// The recorded time history (empty unless asked for).
    pub(crate) recorder: Recorder,
    /// The run's time: integration, settling and summary, ms.
    pub(crate) wall_ms: f64,
    /// The steady rotation's Newton shooting and Floquet multipliers, timed
    /// apart (before the run), ms.
    pub(crate) rotation_ms: f64,
}

impl Simulated {
    /// What `simulate --json` prints.
    pub(crate) fn json(&self) -> serde_json::Value {
        let mut v = summary_json(&self.case, &self.summary, self.wall_ms, self.rotation_ms);
        if let Some(c) = &self.census {
            v["census"] = census_json(c);
        }
        v
    }
}

/// Simulates the case the flags give, recording its time history when
/// `record` (from t = 0 when `from_start` or the window is settled, else
/// from the fixed window's transient end).
pub(crate) fn compute(a: &SimulateArgs, record: bool, from_start: bool) -> Result<Simulated> {
    let p = a.case.params(a.sim.params.as_deref(), &a.sim.sets)?;
    let mut case = Case::new(p, a.sim.start.initial());
    case.window = a.sim.window_spec()?.first();
    apply_solver(&mut case, &a.sim);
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
    if record && longest_s / a.record_dt_s > MAX_RECORDED_SAMPLES {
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
        if from_start || !fixed {
            0.0
        } else {
            case.window.transient_s
        },
        a.record_dt_s,
    );
    let t = std::time::Instant::now();
    let rotation = steady_rotation_of(&case)?;
    let rotation_ms = t.elapsed().as_secs_f64() * 1e3;
    let t = std::time::Instant::now();
    let s = simulate_with_rotation(&case, record.then_some(&mut rec), rotation)?;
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
    Ok(Simulated {
        case,
        summary: s,
        census,
        recorder: rec,
        wall_ms,
        rotation_ms,
    })
}

/// Runs `simulate`.
pub(crate) fn simulate_cmd(a: SimulateArgs) -> Result<ExitCode> {
    let want_record = a.trajectory.is_some() || !a.no_plot;
    let r = compute(&a, want_record, a.trajectory.is_some())?;
    let (case, s, census, rec) = (&r.case, &r.summary, &r.census, &r.recorder);
    if let Some(f) = &a.trajectory {
        plot::write_trajectory(f, &rec.samples)?;
    }
    if a.json {
        emit(&(serde_json::to_string_pretty(&r.json())? + "\n"))?;
    } else {
        emit(&summary_text(case, s, r.wall_ms, r.rotation_ms))?;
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
        report_plots(plot::single_case(&a.plot_dir, case, s, &steady, a.units));
    }
    Ok(ExitCode::SUCCESS)
}
