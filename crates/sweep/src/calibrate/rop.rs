//! The ROP constants of eq. 8 fitted to a well's logged ROP (`drillsweep
//! calibrate` of a spec with an `[rop_fit]` table).
//!
//! Eq. 8, `ROP = c1 F_b sqrt(omega) + c2`, is linear in `(c1, c2)`, so the
//! fit is ordinary least squares of the logged ROP (m/s) on `x = F_b
//! sqrt(omega)` over the depths of a depth sweep's log (each depth bin's
//! median WOB, rotary speed and ROP, as the sweep reads them), inside the
//! stated box: the unconstrained minimum where it lies in the box, else
//! the best of the box's edges and corners (exact for two parameters). The
//! floor at zero of eq. 8 is left out of the fit and applied in the
//! reported figures. Each test well is then scored with the fitted
//! constants, beside the defaults.
//!
//! ```toml
//! name = "rop-fit-f5"
//! [rop_fit]
//! fit = "volve-f5.toml"          # a depth sweep over a log with an ROP column
//! test = ["volve-f7.toml"]       # scored with the fitted constants
//! c1 = [0.0, 1e-5]               # bounds, m/(N s) per sqrt(rad/s)
//! c2_m_per_s = [-0.02, 0.02]     # bounds, m/s
//! ```

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use drillsweep_model::Params;
use drillsweep_model::params::RopConstants;
use drillsweep_model::units::{m_per_h_to_m_per_s, m_per_s_to_m_per_h};
use polars::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::input::params_io::build_params;
use crate::input::spec::{SweepSpec, check_name, two_values};
use crate::output::manifest::{version_info, write_json, write_text};
use crate::output::table::{column_of, write_parquet};
use crate::run::plan::Plan;

/// A spec with an `[rop_fit]` table.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RopFitSpec {
    /// Name; output in `results/<name>`.
    pub name: String,
    /// The fit.
    pub rop_fit: RopFit,
}

/// The `[rop_fit]` table.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RopFit {
    /// The depth sweep (over a log with an ROP column) fitted to, relative
    /// to this spec.
    pub fit: PathBuf,
    /// Depth sweeps scored with the fitted constants.
    #[serde(default)]
    pub test: Vec<PathBuf>,
    /// Bounds of c1.
    #[serde(default = "default_c1", deserialize_with = "two_values")]
    pub c1: [f64; 2],
    /// Bounds of c2, m/s.
    #[serde(default = "default_c2", deserialize_with = "two_values")]
    pub c2_m_per_s: [f64; 2],
}

fn default_c1() -> [f64; 2] {
    [0.0, 1e-5]
}

fn default_c2() -> [f64; 2] {
    [-0.02, 0.02]
}

impl RopFitSpec {
    /// Whether a TOML text is an ROP fit.
    pub fn is_rop_fit(text: &str) -> bool {
        toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("rop_fit"))
    }
}

/// One depth of a log: `x = F_b sqrt(omega)` and the measured ROP.
#[derive(Debug, Clone, Copy)]
struct Sample {
    depth_m: f64,
    x: f64,
    rop_m_per_s: f64,
}

/// A well's samples: what its depth sweep reads from the log.
struct WellData {
    name: String,
    samples: Vec<Sample>,
    defaults: RopConstants,
}

fn well(path: &Path) -> Result<WellData> {
    let spec = SweepSpec::load(path)?;
    if spec.depth.is_none() {
        bail!(
            "{}: an ROP fit needs a depth sweep over a log",
            path.display()
        );
    }
    let params: Params = build_params(spec.params_file.as_deref(), &spec.params, &[])
        .with_context(|| format!("{}: parameters", path.display()))?;
    let plan = Plan::new(&spec, params.clone())?;
    let samples: Vec<Sample> = plan
        .depth_cases()
        .into_iter()
        .filter_map(|c| {
            let w = c.well?;
            let rop = w.measured_rop_m_per_h.filter(|_| w.problem.is_none())?;
            Some(Sample {
                depth_m: c.params.operating.depth_m,
                x: w.f_b_n * w.omega_rad_s.max(0.0).sqrt(),
                rop_m_per_s: m_per_h_to_m_per_s(rop),
            })
        })
        .collect();
    if samples.len() < 3 {
        bail!(
            "{}: {} depths with a logged ROP (give the log's `rop` column); at least 3 are needed",
            path.display(),
            samples.len()
        );
    }
    Ok(WellData {
        name: spec.name,
        samples,
        defaults: params.rop,
    })
}

/// Sum of squared residuals of `c1 x + c2`.
fn sse(s: &[Sample], c1: f64, c2: f64) -> f64 {
    s.iter()
        .map(|p| (c1 * p.x + c2 - p.rop_m_per_s).powi(2))
        .sum()
}

/// The least-squares `(c1, c2)` in the box.
fn fit(s: &[Sample], b1: [f64; 2], b2: [f64; 2]) -> (f64, f64) {
    let n = s.len() as f64;
    let (sx, sy) = s
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.x, b + p.rop_m_per_s));
    let (sxx, sxy) = s.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + p.x * p.x, b + p.x * p.rop_m_per_s)
    });
    let det = n * sxx - sx * sx;
    let inside = |c1: f64, c2: f64| c1 >= b1[0] && c1 <= b1[1] && c2 >= b2[0] && c2 <= b2[1];
    let mut cands = Vec::new();
    if det.abs() > 0.0 {
        let c1 = (n * sxy - sx * sy) / det;
        let c2 = (sy - c1 * sx) / n;
        cands.push((c1, c2));
    }
    // Edges: one parameter at a bound, the other its best value, clamped.
    for c1 in b1 {
        cands.push((c1, ((sy - c1 * sx) / n).clamp(b2[0], b2[1])));
    }
    if sxx > 0.0 {
        for c2 in b2 {
            cands.push((((sxy - c2 * sx) / sxx).clamp(b1[0], b1[1]), c2));
        }
    }
    cands
        .into_iter()
        .filter(|&(a, b)| inside(a, b))
        .min_by(|a, b| sse(s, a.0, a.1).total_cmp(&sse(s, b.0, b.1)))
        .unwrap_or((b1[0], b2[0]))
}

/// Bias (m/h) and R^2 of eq. 8 with `(c1, c2)` (floored at zero) against
/// the log.
fn score(s: &[Sample], c1: f64, c2: f64) -> (f64, f64) {
    let pred = |p: &Sample| (c1 * p.x + c2).max(0.0);
    let n = s.len() as f64;
    let mean = s.iter().map(|p| p.rop_m_per_s).sum::<f64>() / n;
    let bias = s.iter().map(|p| pred(p) - p.rop_m_per_s).sum::<f64>() / n;
    let ss_res: f64 = s.iter().map(|p| (pred(p) - p.rop_m_per_s).powi(2)).sum();
    let ss_tot: f64 = s.iter().map(|p| (p.rop_m_per_s - mean).powi(2)).sum();
    (m_per_s_to_m_per_h(bias), 1.0 - ss_res / ss_tot)
}

/// Runs the fit of `path` into `out` (default `results/<name>`); returns
/// the folder.
pub fn run(path: &Path, text: &str, out: Option<PathBuf>) -> Result<PathBuf> {
    let spec: RopFitSpec = toml::from_str(text)
        .map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim_end()))?;
    check_name(&spec.name).with_context(|| format!("{}", path.display()))?;
    let f = &spec.rop_fit;
    for (key, b) in [("c1", f.c1), ("c2_m_per_s", f.c2_m_per_s)] {
        if !(b[0].is_finite() && b[1].is_finite() && b[0] < b[1]) {
            bail!(
                "{}: rop_fit.{key} = [{}, {}]: expected finite bounds [min, max] with min < max",
                path.display(),
                b[0],
                b[1]
            );
        }
    }
    let base = path.parent().unwrap_or(Path::new("."));
    let fitted = well(&base.join(&f.fit))?;
    let (c1, c2) = fit(&fitted.samples, f.c1, f.c2_m_per_s);
    let out = out.unwrap_or_else(|| Path::new("results").join(&spec.name));
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut wells = vec![(fitted, "fit")];
    for t in &f.test {
        wells.push((well(&base.join(t))?, "test"));
    }
    let mut report = Vec::new();
    let mut rows: Vec<(String, Sample, f64, f64)> = Vec::new();
    for (w, role) in &wells {
        let d = &w.defaults;
        let (b0, r0) = score(&w.samples, d.c1, d.c2_m_per_s);
        let (b1, r1) = score(&w.samples, c1, c2);
        report.push(json!({
            "well": w.name, "role": role, "depths": w.samples.len(),
            "measured_mean_m_per_h": m_per_s_to_m_per_h(
                w.samples.iter().map(|p| p.rop_m_per_s).sum::<f64>() / w.samples.len() as f64),
            "defaults": { "c1": d.c1, "c2_m_per_s": d.c2_m_per_s, "bias_m_per_h": b0, "r2": r0 },
            "fitted": { "bias_m_per_h": b1, "r2": r1 },
        }));
        for s in &w.samples {
            rows.push((
                w.name.clone(),
                *s,
                (d.c1 * s.x + d.c2_m_per_s).max(0.0),
                (c1 * s.x + c2).max(0.0),
            ));
        }
    }
    let h = m_per_s_to_m_per_h;
    let mut df = DataFrame::new(
        rows.len(),
        vec![
            column_of("well", &rows, |r| r.0.clone()),
            column_of("depth_m", &rows, |r| r.1.depth_m),
            column_of("measured_rop_m_per_h", &rows, |r| h(r.1.rop_m_per_s)),
            column_of("eq8_default_m_per_h", &rows, |r| h(r.2)),
            column_of("eq8_fitted_m_per_h", &rows, |r| h(r.3)),
            column_of("residual_m_per_h", &rows, |r| h(r.3 - r.1.rop_m_per_s)),
        ],
    )?;
    write_parquet(&out.join("rop-fit.parquet"), &mut df)?;
    write_text(
        &out.join("rop-fit.toml"),
        &format!(
            "# Eq. 8's constants fitted by least squares to the logged ROP of `{}`\n# ({} depths; bounds c1 {:?}, c2 {:?} m/s), by `drillsweep calibrate {}`.\n# Use as a sweep's params_file or `--params`.\n[rop]\nc1 = {c1:e}\nc2_m_per_s = {c2:e}\n",
            wells[0].0.name,
            wells[0].0.samples.len(),
            f.c1,
            f.c2_m_per_s,
            path.display()
        ),
    )?;
    write_json(
        &out.join("rop-fit.json"),
        &json!({
            "name": spec.name, "spec": spec, "c1": c1, "c2_m_per_s": c2,
            "wells": report, "build": version_info(),
        }),
    )?;
    for r in &report {
        eprintln!(
            "{} ({}, {} depths): eq. 8 defaults bias {:+.1} m/h R^2 {:.2}; fitted bias {:+.1} m/h R^2 {:.2}",
            r["well"].as_str().unwrap_or(""),
            r["role"].as_str().unwrap_or(""),
            r["depths"],
            r["defaults"]["bias_m_per_h"].as_f64().unwrap_or(f64::NAN),
            r["defaults"]["r2"].as_f64().unwrap_or(f64::NAN),
            r["fitted"]["bias_m_per_h"].as_f64().unwrap_or(f64::NAN),
            r["fitted"]["r2"].as_f64().unwrap_or(f64::NAN),
        );
    }
    eprintln!("fitted c1 = {c1:.4e}, c2 = {c2:.4e} m/s");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(c1: f64, c2: f64) -> Vec<Sample> {
        (0..20)
            .map(|i| {
                let x = 1e4 * (1.0 + i as f64);
                Sample {
                    depth_m: i as f64,
                    x,
                    rop_m_per_s: c1 * x + c2 + 1e-6 * ((i % 3) as f64 - 1.0),
                }
            })
            .collect()
    }

    #[test]
    fn the_fit_recovers_a_line_and_respects_its_box() {
        let s = line(2e-8, 1e-3);
        let (c1, c2) = fit(&s, [0.0, 1e-5], [-0.02, 0.02]);
        assert!((c1 - 2e-8).abs() < 1e-10, "{c1}");
        assert!((c2 - 1e-3).abs() < 1e-5, "{c2}");
        // c2 bounded below its best value: the best c1 with c2 at the bound.
        let (c1, c2) = fit(&s, [0.0, 1e-5], [-0.02, 0.0]);
        assert_eq!(c2, 0.0);
        assert!(c1 > 2e-8, "{c1}");
        let (_, r2) = score(&s, 2e-8, 1e-3);
        assert!(r2 > 0.999);
    }
}
