//! `drillsweep continue`: the bifurcation engine of the model crate
//! ([`drillsweep_model::bifurcation`]) over one parameter, or over one
//! parameter at each value of a second (two-parameter curves of the
//! special points), into `branches.parquet`, `points.parquet`,
//! `curves.parquet`, `manifest.json` and the pictures.
//!
//! The job comes from a spec file with a `[continue]` section (run by
//! `drillsweep run`) or from the flags of `drillsweep continue`. The second
//! parameter's values run in parallel on the rayon pool; each value's
//! branches (steady rotation, then the cycle family from each Hopf point)
//! are computed in order, so tables do not depend on the thread count.

pub mod spec;
pub mod tables;
pub mod well;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Result, bail};
use drillsweep_model::bifurcation::{
    Branch, ContinuationSettings, ParamAxis, continue_families, cycle_from_run, steady_rotation,
    tori_from_cycle, tori_from_hopf,
};
use drillsweep_model::{Case, InitialState, Params, simulate};
use polars::prelude::DataFrame;
use rayon::prelude::*;
use serde_json::json;

use self::spec::StartFamily;
use crate::input::axis::AxisKind;
use crate::output::manifest::{iso_time, remove_if_present, version_info, write_json};
use crate::output::table::write_parquet;
use crate::run::exec::{TestPause, test_pause};

/// Along a well, the relative jump of WOB, rotary speed or rock stiffness
/// from one depth to the next that starts a new stretch.
pub const WELL_JUMP: f64 = 0.05;

/// The branches of one value of the second parameter (or of the one run).
#[derive(Debug, Clone)]
pub struct Slice {
    /// The second parameter's value (None without one).
    pub second_value: Option<f64>,
    /// Its parameters (the second parameter set).
    pub params: Params,
    /// The continued parameter's first value in this slice (where a
    /// torus's branch in `s0` is computed).
    pub from: f64,
    /// Its branches, or why none could start.
    pub branches: Result<Vec<Branch>, String>,
    /// Wall time of this slice, s.
    pub wall_s: f64,
}

/// A resolved continuation job.
#[derive(Debug, Clone)]
pub struct Job {
    /// Name (output folder under `results/`).
    pub name: String,
    /// Base parameters (the operating point included).
    pub params: Params,
    /// The continued parameter.
    pub axis: AxisKind,
    /// The second parameter and its values.
    pub second: Option<(AxisKind, Vec<f64>)>,
    /// Settings of every branch.
    pub settings: ContinuationSettings,
    /// Which family starts the run.
    pub start: StartFamily,
    /// Continuation in depth along a well: its operating points (the
    /// continued parameter is then `depth_m`).
    pub well: Option<self::well::WellPath>,
}

impl Job {
    /// The continued parameter's axis.
    pub fn param_axis(&self) -> ParamAxis {
        match &self.well {
            Some(w) => w.axis(),
            None => self.axis.param_axis(),
        }
    }
}

/// The branches of one slice, over `settings`' range; along a well, within
/// its stretch `[settings.from, settings.to]`.
fn slice_branches(
    job: &Job,
    params: &Params,
    settings: &ContinuationSettings,
) -> Result<Vec<Branch>, String> {
    let axis = match &job.well {
        Some(w) => w.axis_within(settings.from, settings.to),
        None => job.axis.param_axis(),
    };
    let err = |e: drillsweep_model::bifurcation::ContinuationError| e.to_string();
    // Every start but steady rotation's own has steady rotation beside it.
    let started = match job.start {
        StartFamily::SteadyRotation => {
            return continue_families(params, &axis, settings).map_err(err);
        }
        StartFamily::Cycle => {
            let (y, period) = settled_cycle(params, &axis, settings)?;
            vec![cycle_from_run(params, &axis, settings, y, period).map_err(err)?]
        }
        StartFamily::Torus => tori_from_rest(params, &axis, settings)?,
        StartFamily::TorusFromNs => tori_from_hopf(params, &axis, settings).map_err(err)?,
    };
    let rot = steady_rotation(params, &axis, settings).map_err(err)?;
    Ok(std::iter::once(rot).chain(started).collect())
}

/// The lobed model's stick-slip tori from the cycle a run from rest with
/// the surface flat settles on at `settings.from`, converged on its
/// section.
fn tori_from_rest(
    params: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
) -> Result<Vec<Branch>, String> {
    let mut flat = params.clone();
    flat.formation.s0_m = 0.0;
    let (y, period) = settled_cycle(&flat, axis, settings)?;
    let one = ContinuationSettings {
        max_points: 2,
        ..settings.clone()
    };
    let cycle = cycle_from_run(&flat, axis, &one, y, period).map_err(|e| e.to_string())?;
    let Some(c) = cycle.points.first() else {
        return Err(format!(
            "the flat model's cycle at the start: {}",
            cycle.end
        ));
    };
    tori_from_cycle(
        params,
        axis,
        settings,
        [c.state[0], c.state[1], c.state[2]],
        c.period_s,
    )
    .map_err(|e| e.to_string())
}

/// The periodic attractor a run from rest settles on at `settings.from`
/// (`params` there): a state on it and its period.
fn settled_cycle(
    params: &Params,
    axis: &ParamAxis,
    settings: &ContinuationSettings,
) -> Result<([f64; 4], f64), String> {
    let p0 = axis.params_at(params, settings.from)?;
    let s = simulate(&Case::new(p0, InitialState::Rest), None)
        .map_err(|e| format!("the run from rest at the start: {e}"))?;
    let Some(period) = s.settling.period_s else {
        return Err(format!(
            "the run from rest at {} = {} settled on no periodic attractor ({}): no cycle to continue",
            axis.name,
            settings.from,
            s.settling.kind.name()
        ));
    };
    let y = s.final_state;
    Ok(([y.x_m, y.v_m_s, y.twist_rad, y.phi_dot_rad_s], period))
}

/// An error when no slice's branches could start (a `cycle` start where
/// the run from rest finds no cycle, say): the start, the point and each
/// reason, instead of a folder without a branch.
fn nothing_started(job: &Job, slices: &[Slice]) -> Result<()> {
    if slices.is_empty() || slices.iter().any(|s| s.branches.is_ok()) {
        return Ok(());
    }
    let o = &job.params.operating;
    let point = format!(
        "{} = {} (depth {} m, {} rpm, WOB {} klbf, k_c {} N/m)",
        job.axis.column(),
        crate::input::short(job.settings.from),
        crate::input::short(o.depth_m),
        crate::input::short(drillsweep_model::units::rad_s_to_rpm(o.omega_mr_rad_s)),
        crate::input::short(drillsweep_model::units::n_to_klbf(o.f_b_n)),
        crate::input::short(job.params.formation.k_c_n_per_m),
    );
    let second = job.second.as_ref().map(|(k, _)| k.column());
    let why: Vec<String> = slices
        .iter()
        .filter_map(|s| {
            let e = s.branches.as_ref().err()?;
            Some(match (second, s.second_value) {
                (Some(k), Some(v)) => format!("{k} = {}: {e}", crate::input::short(v)),
                _ => e.clone(),
            })
        })
        .collect();
    let start = clap::ValueEnum::to_possible_value(&job.start)
        .map_or_else(String::new, |v| v.get_name().to_owned());
    bail!(
        "--start {start} (continue.start) at {point}: no branch could start: {}",
        why.join("; ")
    )
}

/// Runs the job on `threads` workers (None: all cores).
pub fn compute(job: &Job, threads: Option<usize>) -> Result<Vec<Slice>> {
    let pool = crate::run::exec::worker_pool(threads)?;
    // One slice per value of the second parameter; along a well, one per
    // stretch of smoothly changing operating point (each with its own
    // range of depth).
    let tasks: Vec<(Option<f64>, f64, f64)> = match (&job.second, &job.well) {
        (Some((_, v)), _) => v
            .iter()
            .map(|&x| (Some(x), job.settings.from, job.settings.to))
            .collect(),
        (None, Some(w)) => w
            .stretches(job.settings.from, job.settings.to, WELL_JUMP)
            .into_iter()
            .map(|(a, b)| (None, a, b))
            .collect(),
        (None, None) => vec![(None, job.settings.from, job.settings.to)],
    };
    let second_axis = job.second.as_ref().map(|(k, _)| k.param_axis());
    let slices = pool.install(|| {
        tasks
            .par_iter()
            .map(|&(v, from, to)| {
                let t = Instant::now();
                let params = match (v, &second_axis) {
                    (Some(v), Some(ax)) => ax.params_at(&job.params, v),
                    _ => Ok(job.params.clone()),
                };
                let settings = ContinuationSettings {
                    from,
                    to,
                    ..job.settings.clone()
                };
                let (params, branches) = match params {
                    Ok(p) if from != to => {
                        let b = slice_branches(job, &p, &settings);
                        (p, b)
                    }
                    Ok(p) => (p, Err(format!("a stretch of one depth ({from} m)"))),
                    Err(e) => (job.params.clone(), Err(e)),
                };
                Slice {
                    second_value: v,
                    params,
                    from,
                    branches,
                    wall_s: t.elapsed().as_secs_f64(),
                }
            })
            .collect::<Vec<_>>()
    });
    Ok(slices)
}

/// What a run wrote.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The output folder.
    pub out: PathBuf,
    /// Branches computed.
    pub branches: usize,
    /// Special points found.
    pub specials: usize,
    /// Slices whose branches could not start.
    pub failed_slices: usize,
    /// The slices themselves.
    pub slices: Vec<Slice>,
}

/// A computed continuation: its tables and its manifest.
pub struct Computed {
    /// `branches.parquet`.
    pub branches: DataFrame,
    /// `points.parquet`.
    pub points: DataFrame,
    /// `curves.parquet`, with a second parameter.
    pub curves: Option<DataFrame>,
    /// `manifest.json`.
    pub manifest: serde_json::Value,
    /// Counts and slices.
    pub outcome: Outcome,
}

/// Computes the job on `threads` workers (the folder `out` is named in
/// its outcome only).
pub fn compute_all(
    job: &Job,
    out: &Path,
    threads: Option<usize>,
    resolved: &serde_json::Value,
) -> Result<Computed> {
    let started = std::time::SystemTime::now();
    let t = Instant::now();
    let slices = compute(job, threads)?;
    let wall_s = t.elapsed().as_secs_f64();
    nothing_started(job, &slices)?;
    test_pause(out, TestPause::Computed);
    let tabs = tables::Tables::new(job, &slices);
    let branches = tabs.branches()?;
    let points = tabs.points()?;
    let curves = if job.second.is_some() {
        Some(tabs.curves()?)
    } else {
        None
    };
    let failed_slices = slices.iter().filter(|s| s.branches.is_err()).count();
    let manifest = json!({
        "kind": "continuation",
        "name": job.name,
        "status": "complete",
        "started": iso_time(started),
        "finished": iso_time(std::time::SystemTime::now()),
        "spec": resolved,
        "param": job.axis.column(),
        "second_param": job.second.as_ref().map(|(k, _)| k.column().to_owned()),
        "settings": job.settings,
        "start": job.start,
        "threads": threads,
        "cost": {
            "wall_s": wall_s,
            "slice_wall_s": slices.iter().map(|s| s.wall_s).collect::<Vec<_>>(),
        },
        "branches": tabs.summary(),
        "failed_slices": slices.iter().filter_map(|s| s.branches.as_ref().err().map(|e| json!({
            "second_value": s.second_value, "error": e,
        }))).collect::<Vec<_>>(),
        "build": version_info(),
    });
    Ok(Computed {
        branches,
        points,
        curves,
        manifest,
        outcome: Outcome {
            out: out.to_path_buf(),
            branches: tabs.branch_count(),
            specials: tabs.special_count(),
            failed_slices,
            slices,
        },
    })
}

impl Computed {
    /// Writes the tables and the manifest into `out`.
    /// The old manifest is removed first and the new one written last:
    /// a kill in between leaves a folder without one, which nothing takes
    /// for a finished result (a rerun writes it whole).
    pub fn write(&mut self, out: &Path) -> Result<()> {
        remove_if_present(&out.join("manifest.json"))?;
        write_parquet(&out.join("branches.parquet"), &mut self.branches)?;
        test_pause(out, TestPause::Written("branches.parquet"));
        write_parquet(&out.join("points.parquet"), &mut self.points)?;
        match &mut self.curves {
            Some(c) => write_parquet(&out.join("curves.parquet"), c)?,
            // An earlier run's curves are not this run's.
            None => remove_if_present(&out.join("curves.parquet"))?,
        }
        write_json(&out.join("manifest.json"), &self.manifest)
    }
}

/// Runs the job into `out` (refused when it holds results, unless `force`).
pub fn run(
    job: &Job,
    out: &Path,
    threads: Option<usize>,
    force: bool,
    resolved: &serde_json::Value,
) -> Result<Outcome> {
    crate::output::manifest::fresh_folder(out, force)?;
    let mut c = compute_all(job, out, threads, resolved)?;
    c.write(out)?;
    Ok(c.outcome)
}
