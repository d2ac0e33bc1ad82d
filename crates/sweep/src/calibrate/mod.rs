//! `drillsweep calibrate`: search the blanks the paper left, inside stated
//! bounds, so that labelled cases come out with their labelled regime.
//!
//! The search: a seeded Latin-hypercube sample of the box for each friction
//! law (all cores), then Nelder-Mead on the unit cube from the best draws.
//! The objective is the number of mismatched labels plus a soft margin term
//! in [0, 1) per label, so that the simplex is pulled towards matches:
//! how far the bit speed stays above the stick threshold (relative to the
//! table speed) where stick-slip is wanted, how far the gap stays above zero
//! (relative to the static penetration) where bit-bounce is wanted, and the
//! stick or bounce fraction where they are not.

mod objective;
mod report;
pub mod rop;
mod search;
pub mod spec;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use drillsweep_model::params::FrictionLaw;
use rayon::prelude::*;
use serde_json::json;

use crate::calibrate::objective::{Eval, Problem};
use crate::calibrate::search::{Rng, latin_hypercube, nelder_mead};
use crate::calibrate::spec::CalibrationSpec;
use crate::input::params_io::{build_params, name_of};

/// One draw of the Latin-hypercube sample: its index, friction law, point
/// of the unit cube and objective.
pub(crate) struct Draw {
    index: usize,
    law: FrictionLaw,
    u: Vec<f64>,
    eval: Eval,
}

/// The best point found.
pub(crate) struct Best {
    law: FrictionLaw,
    u: Vec<f64>,
    eval: Eval,
}

/// Runs a calibration spec on `threads` workers (all cores by default).
/// Returns the output folder.
pub fn calibrate(
    spec_path: &Path,
    out: Option<PathBuf>,
    threads: Option<usize>,
) -> Result<PathBuf> {
    let (spec, labels) = CalibrationSpec::load(spec_path)?;
    let base_params = build_params(None, &spec.params, &[])
        .with_context(|| format!("{}: [params]", spec_path.display()))?;
    let out = out.unwrap_or_else(|| Path::new("results").join(&spec.name));
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let pool = crate::run::exec::worker_pool(threads)?;
    let problem = Problem {
        spec,
        base: toml::Table::try_from(&base_params)?,
        labels,
    };
    let t0 = Instant::now();
    let (draws, box_fraction) = pool.install(|| sample_box(&problem));
    let best = pool.install(|| refine(&problem, &draws))?;
    let robustness = pool.install(|| robustness(&problem, &best));
    let report = json!({
        "version": crate::output::manifest::version_info(),
        "spec": problem.spec,
        "best": {
            "friction_law": name_of(&best.law),
            "values": report::best_values(&problem, &best.u),
            "mismatches": best.eval.mismatches,
            "objective": best.eval.objective,
        },
        "box_fraction_reproducing_all_labels": box_fraction,
        "one_at_a_time_ranges": robustness,
        "wall_s": t0.elapsed().as_secs_f64(),
    });
    report::write(&out, &problem, &best, &draws, &report)?;
    report::print(&problem, &best, &box_fraction);
    Ok(out)
}

/// A seeded Latin-hypercube sample of the box for each friction law, and
/// the share of each law's draws that reproduces every label.
fn sample_box(problem: &Problem) -> (Vec<Draw>, serde_json::Map<String, serde_json::Value>) {
    let spec = &problem.spec;
    let mut rng = Rng(spec.seed);
    let mut draws = Vec::new();
    let mut box_fraction = serde_json::Map::new();
    for &law in &spec.friction_laws {
        let pts = latin_hypercube(spec.samples, spec.bound.len(), &mut rng);
        let evals: Vec<Eval> = pts.par_iter().map(|u| problem.evaluate(law, u)).collect();
        let all = evals.iter().filter(|e| e.mismatches == 0).count();
        // The share of the box that reproduces each label on its own.
        let per_label: serde_json::Map<String, serde_json::Value> = problem
            .labels
            .iter()
            .enumerate()
            .map(|(k, (l, want))| {
                let hits = evals
                    .iter()
                    .filter(|e| {
                        e.results
                            .get(k)
                            .and_then(|r| r.summary.as_ref().ok())
                            .is_some_and(|s| s.regime == *want)
                    })
                    .count();
                (l.name.clone(), json!(hits as f64 / spec.samples as f64))
            })
            .collect();
        box_fraction.insert(
            name_of(&law),
            json!({ "draws": spec.samples, "reproduce_all_labels": all, "fraction": all as f64 / spec.samples as f64, "per_label": per_label }),
        );
        for (u, eval) in pts.into_iter().zip(evals) {
            draws.push(Draw {
                index: draws.len(),
                law,
                u,
                eval,
            });
        }
    }
    (draws, box_fraction)
}

/// Nelder-Mead from the best draws; the best point found.
fn refine(problem: &Problem, draws: &[Draw]) -> Result<Best> {
    let spec = &problem.spec;
    let mut order: Vec<&Draw> = draws.iter().collect();
    order.sort_by(|a, b| a.eval.objective.total_cmp(&b.eval.objective));
    // The best draw, unless a refinement beats it (refine_best may be 0).
    let mut best: Option<(FrictionLaw, Vec<f64>, f64)> = order
        .first()
        .map(|d| (d.law, d.u.clone(), d.eval.objective));
    for d in order.iter().take(spec.refine_best) {
        let f = |u: &[f64]| problem.evaluate(d.law, u).objective;
        let (u, v) = nelder_mead(&f, &d.u, 0.08, spec.refine_evaluations);
        let (u, v) = if v <= d.eval.objective {
            (u, v)
        } else {
            (d.u.clone(), d.eval.objective)
        };
        if best.as_ref().is_none_or(|b| v < b.2) {
            best = Some((d.law, u, v));
        }
    }
    let (law, u, _) = best.context("no samples")?;
    let eval = problem.evaluate(law, &u);
    Ok(Best { law, u, eval })
}

/// How far each parameter can move from the best point (the others fixed)
/// before a label's regime flips: eight steps to the bound, then four
/// bisections of the first step that flips.
fn robustness(problem: &Problem, best: &Best) -> Vec<serde_json::Value> {
    let u_best = &best.u;
    let scan = |k: usize, dir: f64| -> f64 {
        let holds = |t: f64| {
            let mut u = u_best.clone();
            u[k] = (u_best[k] + dir * t).clamp(0.0, 1.0);
            let e = problem.evaluate(best.law, &u);
            e.results.iter().zip(&best.eval.results).all(|(a, b)| {
                a.summary.as_ref().map(|s| s.regime).ok()
                    == b.summary.as_ref().map(|s| s.regime).ok()
            })
        };
        let room = if dir > 0.0 {
            1.0 - u_best[k]
        } else {
            u_best[k]
        };
        let mut ok = 0.0;
        let mut bad = None;
        for i in 1..=8 {
            let t = room * f64::from(i) / 8.0;
            if holds(t) {
                ok = t;
            } else {
                bad = Some(t);
                break;
            }
        }
        if let Some(mut hi) = bad {
            for _ in 0..4 {
                let mid = 0.5 * (ok + hi);
                if holds(mid) { ok = mid } else { hi = mid }
            }
        }
        (u_best[k] + dir * ok).clamp(0.0, 1.0)
    };
    let d = problem.spec.bound.len();
    let tasks: Vec<(usize, f64)> = (0..d).flat_map(|k| [(k, -1.0), (k, 1.0)]).collect();
    let edges: Vec<f64> = tasks.par_iter().map(|&(k, dir)| scan(k, dir)).collect();
    problem
        .spec
        .bound
        .iter()
        .enumerate()
        .map(|(k, b)| {
            json!({
                "param": b.param,
                "best": problem.value(k, u_best[k]),
                "labels_hold_from": problem.value(k, edges[2 * k]),
                "labels_hold_to": problem.value(k, edges[2 * k + 1]),
                "at_lower_bound": edges[2 * k] <= 0.0,
                "at_upper_bound": edges[2 * k + 1] >= 1.0,
                "bounds": [b.min, b.max],
                "log": b.log,
                "why": b.why,
            })
        })
        .collect()
}
