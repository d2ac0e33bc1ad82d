//! What a calibration writes (`best-params.toml`, `labels.parquet`,
//! `samples.parquet`, `calibration.json`, each atomically) and prints.

use std::path::Path;

use anyhow::Result;
use drillsweep_model::Summary;
use drillsweep_model::units::klbf_to_n;
use polars::prelude::*;

use crate::calibrate::objective::{Eval, Problem};
use crate::calibrate::{Best, Draw};
use crate::input::params_io::name_of;
use crate::output::manifest::{write_json, write_text};
use crate::output::table::{column_of, write_parquet};

/// The best value of each bound, by parameter.
pub(crate) fn best_values(
    problem: &Problem,
    u: &[f64],
) -> serde_json::Map<String, serde_json::Value> {
    problem
        .spec
        .bound
        .iter()
        .enumerate()
        .map(|(k, b)| (b.param.clone(), serde_json::json!(problem.value(k, u[k]))))
        .collect()
}

/// Writes the calibration's files into `out`.
pub(crate) fn write(
    out: &Path,
    problem: &Problem,
    best: &Best,
    draws: &[Draw],
    report: &serde_json::Value,
) -> Result<()> {
    let best_params = problem.params(best.law, &best.u)?;
    let toml_text = format!(
        "# Best parameters of calibration `{}` ({} of {} labels reproduced).\n# Written by drillsweep calibrate; use with --params.\n{}",
        problem.spec.name,
        problem.labels.len() - best.eval.mismatches,
        problem.labels.len(),
        toml::to_string(&best_params)?
    );
    write_text(&out.join("best-params.toml"), &toml_text)?;
    write_parquet(
        &out.join("labels.parquet"),
        &mut labels_frame(problem, &best.eval)?,
    )?;
    write_parquet(
        &out.join("samples.parquet"),
        &mut samples_frame(problem, draws)?,
    )?;
    write_json(&out.join("calibration.json"), report)
}

/// Prints the verdict: each label, the best values, the box fractions.
pub(crate) fn print(
    problem: &Problem,
    best: &Best,
    box_fraction: &serde_json::Map<String, serde_json::Value>,
) {
    println!(
        "calibration `{}`: best {} ({} of {} labels), objective {:.4}",
        problem.spec.name,
        name_of(&best.law),
        problem.labels.len() - best.eval.mismatches,
        problem.labels.len(),
        best.eval.objective
    );
    for (r, (l, _)) in best.eval.results.iter().zip(&problem.labels) {
        match &r.summary {
            Ok(s) => println!(
                "  {:<20} want {:<26} ({}) {} {:<26} stick {:.3} bounce {:.3} min speed {:.2e} rad/s min gap {:.2e} m",
                l.name,
                r.want.as_str(),
                name_of(&l.claim),
                if r.matched { "holds:" } else { "fails:" },
                s.regime.as_str(),
                s.stick_fraction,
                s.bounce_fraction,
                s.bit_speed_min_rad_s,
                s.min_gap_m
            ),
            Err(e) => println!("  {:<20} want {:<26} failed: {e}", l.name, r.want.as_str()),
        }
    }
    for (k, b) in problem.spec.bound.iter().enumerate() {
        println!("  {:<28} {:.4e}", b.param, problem.value(k, best.u[k]));
    }
    for (law, f) in box_fraction {
        println!(
            "  box fraction reproducing all labels ({law}): {}; each label: {}",
            f["fraction"], f["per_label"]
        );
    }
}

fn labels_frame(p: &Problem, e: &Eval) -> Result<DataFrame> {
    let labels = || p.labels.iter().map(|l| &l.0);
    let summaries = || e.results.iter().map(|r| r.summary.as_ref().ok());
    let s = |f: &dyn Fn(&Summary) -> f64| -> Vec<Option<f64>> {
        summaries().map(|x| x.map(f)).collect()
    };
    Ok(DataFrame::new(
        p.labels.len(),
        vec![
            column_of("name", labels(), |l| l.name.clone()),
            column_of("depth_m", labels(), |l| l.depth_m),
            column_of("omega_mr_rpm", labels(), |l| l.rpm),
            column_of("f_b_n", labels(), |l| klbf_to_n(l.wob_klbf)),
            column_of("k_c_n_per_m", labels(), |l| l.k_c_n_per_m),
            column_of("label", &p.labels, |l| l.1.as_str().to_owned()),
            column_of("claim", labels(), |l| name_of(&l.claim)),
            column_of("predicted", summaries(), |x| {
                x.map(|s| s.regime.as_str().to_owned())
            }),
            column_of("match", &e.results, |r| r.matched),
            Column::new("stick_fraction".into(), s(&|s| s.stick_fraction)),
            Column::new("bounce_fraction".into(), s(&|s| s.bounce_fraction)),
            Column::new("bit_speed_min_rad_s".into(), s(&|s| s.bit_speed_min_rad_s)),
            Column::new("min_gap_m".into(), s(&|s| s.min_gap_m)),
            Column::new("ssi".into(), s(&|s| s.ssi)),
        ],
    )?)
}

fn samples_frame(p: &Problem, rows: &[Draw]) -> Result<DataFrame> {
    let mut cols = vec![
        column_of("sample", rows, |r| r.index as u64),
        column_of("friction_law", rows, |r| name_of(&r.law)),
    ];
    for (k, b) in p.spec.bound.iter().enumerate() {
        cols.push(column_of(b.param.as_str(), rows, |r| p.value(k, r.u[k])));
    }
    cols.push(column_of("mismatches", rows, |r| r.eval.mismatches as u32));
    cols.push(column_of("objective", rows, |r| r.eval.objective));
    for (i, (l, _)) in p.labels.iter().enumerate() {
        cols.push(column_of(&format!("predicted_{}", l.name), rows, |r| {
            r.eval
                .results
                .get(i)
                .and_then(|x| x.summary.as_ref().ok())
                .map(|s| s.regime.as_str().to_owned())
        }));
    }
    Ok(DataFrame::new(rows.len(), cols)?)
}
