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

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use drillsweep_model::params::FrictionLaw;
use drillsweep_model::reference::{PAPER_POINTS, with_operating_point};
use drillsweep_model::units::{klbf_to_n, rpm_to_rad_s};
use drillsweep_model::{Case, Criteria, Params, Regime, SolverOptions, Summary, simulate};
use polars::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::params_io::{build_params, default_at, from_table, set_path};
use crate::spec::{StartSpec, WindowSpec};
use crate::table::column_of;

/// A calibration spec.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSpec {
    /// Name; output in `results/<name>`.
    pub name: String,
    /// Seed of the sample.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Random draws per friction law.
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Nelder-Mead runs, from the best draws.
    #[serde(default = "default_refine")]
    pub refine_best: usize,
    /// Objective evaluations per Nelder-Mead run.
    #[serde(default = "default_iters")]
    pub refine_evaluations: usize,
    /// Friction laws to try.
    #[serde(default = "default_laws")]
    pub friction_laws: Vec<FrictionLaw>,
    /// Initial state of every labelled case.
    #[serde(default)]
    pub start: StartSpec,
    /// Simulated window of every labelled case.
    #[serde(default)]
    pub window: WindowSpec,
    /// Solver options.
    #[serde(default)]
    pub solver: SolverOptions,
    /// Classification thresholds (the paper's; not to be bent to fit).
    #[serde(default)]
    pub criteria: Criteria,
    /// Base parameter overrides (as in a sweep spec).
    #[serde(default)]
    pub params: toml::Table,
    /// The searched parameters and their plausible bounds.
    pub bound: Vec<Bound>,
    /// Labelled cases (default: the paper's four operating points, unless
    /// `labels_from_well` gives others).
    #[serde(default)]
    pub label: Vec<Label>,
    /// Labelled cases from the depth intervals of a depth sweep's well,
    /// with the regime the rig reported there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels_from_well: Option<WellLabels>,
}

fn default_seed() -> u64 {
    1
}
fn default_samples() -> usize {
    256
}
fn default_refine() -> usize {
    3
}
fn default_iters() -> usize {
    80
}
fn default_laws() -> Vec<FrictionLaw> {
    vec![FrictionLaw::StribeckFloor, FrictionLaw::Printed]
}

/// Bounds of one searched parameter.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bound {
    /// Dotted parameter path, or `mu_d_ratio` for `mu_d / mu_e` (keeps
    /// `mu_d <= mu_e` inside the box).
    pub param: String,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// Search in log10.
    #[serde(default)]
    pub log: bool,
    /// Why these bounds are plausible.
    #[serde(default)]
    pub why: String,
}

/// Labels taken from a well: every `step_m` inside each labelled interval
/// of the well of `spec` (a depth-sweep spec), with the operating point and
/// formation the well gives there.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WellLabels {
    /// A depth-sweep spec (relative to the calibration spec).
    pub spec: PathBuf,
    /// Spacing of the labelled depths inside each interval, m.
    #[serde(default = "default_label_step")]
    pub step_m: f64,
}

fn default_label_step() -> f64 {
    5.0
}

/// Labelled cases from the label intervals of a depth sweep's well.
fn well_labels(w: &WellLabels, base: &Path) -> Result<Vec<Label>> {
    let path = base.join(&w.spec);
    let spec = crate::spec::SweepSpec::load(&path)?;
    let d = spec
        .depth
        .as_ref()
        .with_context(|| format!("{}: not a depth sweep", path.display()))?;
    if !(w.step_m.is_finite() && w.step_m > 0.0) {
        bail!("labels_from_well.step_m = {}: expected > 0", w.step_m);
    }
    let well = d.well.load()?;
    let mut out = Vec::new();
    for (a, b, regime) in well.labels() {
        let n = ((b - a) / w.step_m + 1e-9).floor() as usize;
        for i in 0..=n {
            let z = a + i as f64 * w.step_m;
            let pt = well.at(z, d.step_m / 2.0);
            if pt.problem.is_some() || pt.k_c_n_per_m.is_none() {
                continue;
            }
            out.push(Label {
                name: format!("{z:.1}m"),
                depth_m: z,
                rpm: drillsweep_model::units::rad_s_to_rpm(pt.omega_rad_s),
                wob_klbf: drillsweep_model::units::n_to_klbf(pt.f_b_n),
                k_c_n_per_m: pt.k_c_n_per_m.unwrap_or(f64::NAN),
                lithology: pt.lithology.clone(),
                regime: regime.as_str().to_owned(),
            });
        }
    }
    if out.is_empty() {
        bail!(
            "{}: the well has no labelled depths with data",
            path.display()
        );
    }
    Ok(out)
}

/// A labelled case.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Label {
    /// Name.
    pub name: String,
    /// Depth, m.
    pub depth_m: f64,
    /// Rotary speed, rpm.
    pub rpm: f64,
    /// WOB, klbf.
    pub wob_klbf: f64,
    /// Rock stiffness, N/m.
    pub k_c_n_per_m: f64,
    /// Lithology.
    #[serde(default)]
    pub lithology: String,
    /// Reported regime.
    pub regime: String,
}

fn paper_labels() -> Vec<Label> {
    PAPER_POINTS
        .iter()
        .map(|p| Label {
            name: p.name.to_owned(),
            depth_m: p.depth_m,
            rpm: p.omega_rpm,
            wob_klbf: p.f_b_klbf,
            k_c_n_per_m: p.k_c_n_per_m,
            lithology: p.lithology.to_owned(),
            regime: p.published.as_str().to_owned(),
        })
        .collect()
}

struct Problem {
    spec: CalibrationSpec,
    base: toml::Table,
    labels: Vec<(Label, Regime)>,
}

/// The outcome of one labelled case.
#[derive(Debug, Clone)]
struct LabelResult {
    summary: std::result::Result<Summary, String>,
    want: Regime,
}

#[derive(Debug, Clone)]
struct Eval {
    mismatches: usize,
    objective: f64,
    results: Vec<LabelResult>,
}

impl Problem {
    fn value(&self, k: usize, u: f64) -> f64 {
        let b = &self.spec.bound[k];
        let u = u.clamp(0.0, 1.0);
        if b.log {
            10f64.powf(b.min.log10() + u * (b.max.log10() - b.min.log10()))
        } else {
            b.min + u * (b.max - b.min)
        }
    }

    fn params(&self, law: FrictionLaw, u: &[f64]) -> Result<Params> {
        let mut t = self.base.clone();
        let mut ratio = None;
        for (k, b) in self.spec.bound.iter().enumerate() {
            let v = self.value(k, u[k]);
            if b.param == "mu_d_ratio" {
                ratio = Some(v);
            } else {
                set_path(&mut t, &b.param, toml::Value::Float(v));
            }
        }
        let mut p = from_table(t)?;
        p.laws.friction = law;
        if let Some(r) = ratio {
            p.bit_rock.mu_d = r * p.bit_rock.mu_e;
        }
        Ok(p)
    }

    fn evaluate(&self, law: FrictionLaw, u: &[f64]) -> Eval {
        let p = match self.params(law, u) {
            Ok(p) => p,
            Err(_) => {
                return Eval {
                    mismatches: self.labels.len(),
                    objective: 2.0 * self.labels.len() as f64,
                    results: vec![],
                };
            }
        };
        let results: Vec<LabelResult> = self
            .labels
            .iter()
            .map(|(l, want)| {
                let q = with_operating_point(
                    &p,
                    l.depth_m,
                    l.rpm,
                    l.wob_klbf,
                    l.k_c_n_per_m,
                    &l.lithology,
                );
                let case = Case {
                    params: q,
                    start: self.spec.start.initial(),
                    window: self.spec.window.first(),
                    solver: self.spec.solver.clone(),
                    criteria: self.spec.criteria.clone(),
                };
                LabelResult {
                    summary: simulate(&case, None).map_err(|e| e.to_string()),
                    want: *want,
                }
            })
            .collect();
        let mut mismatches = 0;
        let mut soft = 0.0;
        for (r, (l, _)) in results.iter().zip(&self.labels) {
            match &r.summary {
                Err(_) => {
                    mismatches += 1;
                    soft += 1.0;
                }
                Ok(s) => {
                    if s.regime != r.want {
                        mismatches += 1;
                    }
                    let omega = rpm_to_rad_s(l.rpm);
                    let x_s = klbf_to_n(l.wob_klbf) / l.k_c_n_per_m;
                    let st = margin(
                        r.want.has_stick(),
                        s.stick,
                        s.stick_fraction,
                        s.bit_speed_min_rad_s / omega,
                    );
                    let bo = margin(
                        r.want.has_bounce(),
                        s.bounce,
                        s.bounce_fraction,
                        s.min_gap_m / x_s,
                    );
                    soft += 0.5 * (st + bo);
                }
            }
        }
        let n = self.labels.len() as f64;
        Eval {
            mismatches,
            objective: mismatches as f64 + soft / n * 0.999,
            results,
        }
    }
}

/// The soft term of one phenomenon (stick or bounce) of one label, in
/// [0, 1]: zero when the label is met; where the phenomenon is wanted and
/// missing, how far the case stays from it (`distance`, already relative);
/// where it is unwanted and present, 0.2 plus 0.8 of its time fraction.
fn margin(wanted: bool, seen: bool, fraction: f64, distance: f64) -> f64 {
    match (wanted, seen) {
        (true, false) => distance.clamp(0.0, 1.0),
        (false, true) => 0.2 + 0.8 * fraction,
        _ => 0.0,
    }
}

/// SplitMix64: a small, seeded generator (reproducible samples).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A Latin hypercube of `n` points in `[0, 1]^d`.
fn latin_hypercube(n: usize, d: usize, rng: &mut Rng) -> Vec<Vec<f64>> {
    let mut pts = vec![vec![0.0; d]; n];
    for k in 0..d {
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = (rng.next() * (i + 1) as f64) as usize;
            perm.swap(i, j.min(i));
        }
        for (i, p) in pts.iter_mut().enumerate() {
            p[k] = (perm[i] as f64 + rng.next()) / n as f64;
        }
    }
    pts
}

/// Nelder-Mead on the unit cube (points clamped), `max_evals` evaluations.
fn nelder_mead(
    f: &(dyn Fn(&[f64]) -> f64 + Sync),
    x0: &[f64],
    step: f64,
    max_evals: usize,
) -> (Vec<f64>, f64) {
    let d = x0.len();
    let clamp = |x: Vec<f64>| {
        x.into_iter()
            .map(|v| v.clamp(0.0, 1.0))
            .collect::<Vec<f64>>()
    };
    let mut simplex: Vec<Vec<f64>> = vec![x0.to_vec()];
    for k in 0..d {
        let mut x = x0.to_vec();
        x[k] = if x[k] + step <= 1.0 {
            x[k] + step
        } else {
            x[k] - step
        };
        simplex.push(x);
    }
    let mut vals: Vec<f64> = simplex.par_iter().map(|x| f(x)).collect();
    let mut evals = d + 1;
    while evals < max_evals {
        let mut order: Vec<usize> = (0..=d).collect();
        order.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
        simplex = order.iter().map(|&i| simplex[i].clone()).collect();
        vals = order.iter().map(|&i| vals[i]).collect();
        if vals[d] - vals[0] < 1e-6 {
            break;
        }
        let centroid: Vec<f64> = (0..d)
            .map(|k| simplex[..d].iter().map(|x| x[k]).sum::<f64>() / d as f64)
            .collect();
        let along = |t: f64| {
            clamp(
                (0..d)
                    .map(|k| centroid[k] + t * (simplex[d][k] - centroid[k]))
                    .collect(),
            )
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        evals += 1;
        if fr < vals[0] {
            let xe = along(-2.0);
            let fe = f(&xe);
            evals += 1;
            if fe < fr {
                simplex[d] = xe;
                vals[d] = fe;
            } else {
                simplex[d] = xr;
                vals[d] = fr;
            }
        } else if fr < vals[d - 1] {
            simplex[d] = xr;
            vals[d] = fr;
        } else {
            let xc = if fr < vals[d] {
                along(-0.5)
            } else {
                along(0.5)
            };
            let fc = f(&xc);
            evals += 1;
            if fc < vals[d].min(fr) {
                simplex[d] = xc;
                vals[d] = fc;
            } else {
                // Shrink towards the best point.
                let best = simplex[0].clone();
                let shrunk: Vec<Vec<f64>> = simplex[1..]
                    .iter()
                    .map(|x| (0..d).map(|k| best[k] + 0.5 * (x[k] - best[k])).collect())
                    .collect();
                let fs: Vec<f64> = shrunk.par_iter().map(|x| f(x)).collect();
                evals += d;
                for (i, (x, v)) in shrunk.into_iter().zip(fs).enumerate() {
                    simplex[i + 1] = x;
                    vals[i + 1] = v;
                }
            }
        }
    }
    let i = (0..=d)
        .min_by(|&a, &b| vals[a].total_cmp(&vals[b]))
        .expect("simplex");
    (simplex[i].clone(), vals[i])
}

fn law_name(l: FrictionLaw) -> &'static str {
    match l {
        FrictionLaw::StribeckFloor => "stribeck_floor",
        FrictionLaw::Printed => "printed",
    }
}

/// Runs a calibration spec. Returns the output folder.
pub fn calibrate(
    spec_path: &Path,
    out: Option<PathBuf>,
    threads: Option<usize>,
) -> Result<PathBuf> {
    let text = std::fs::read_to_string(spec_path)
        .with_context(|| format!("cannot read calibration spec {}", spec_path.display()))?;
    let mut spec: CalibrationSpec = toml::from_str(&text)
        .map_err(|e| anyhow::anyhow!("{}: {}", spec_path.display(), e.to_string().trim_end()))?;
    if let Some(w) = &spec.labels_from_well {
        let base = spec_path.parent().unwrap_or(Path::new("."));
        spec.label.extend(well_labels(w, base)?);
    }
    if spec.label.is_empty() {
        spec.label = paper_labels();
    }
    if spec.bound.is_empty() {
        bail!("{}: at least one [[bound]] is needed", spec_path.display());
    }
    for b in &spec.bound {
        if !(b.min.is_finite() && b.max.is_finite() && b.min < b.max) || (b.log && b.min <= 0.0) {
            bail!(
                "{}: bound `{}`: expected finite min < max (and min > 0 for log)",
                spec_path.display(),
                b.param
            );
        }
        if b.param != "mu_d_ratio" && !matches!(default_at(&b.param), Some(toml::Value::Float(_))) {
            bail!(
                "{}: bound `{}`: not a numeric parameter",
                spec_path.display(),
                b.param
            );
        }
    }
    let base_params = build_params(None, &spec.params, &[])?;
    let base = toml::Table::try_from(&base_params)?;
    let mut labels = Vec::new();
    for l in &spec.label {
        let r = Regime::parse(&l.regime).with_context(|| {
            format!(
                "{}: label `{}`: unknown regime {:?}",
                spec_path.display(),
                l.name,
                l.regime
            )
        })?;
        labels.push((l.clone(), r));
    }
    let out = out.unwrap_or_else(|| Path::new("results").join(&spec.name));
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    let problem = Problem {
        spec: spec.clone(),
        base,
        labels,
    };
    let t0 = Instant::now();
    let d = spec.bound.len();
    let mut rng = Rng(spec.seed);
    let mut sample_rows: Vec<(usize, FrictionLaw, Vec<f64>, Eval)> = Vec::new();
    let mut box_fraction = serde_json::Map::new();
    pool.install(|| {
        for &law in &spec.friction_laws {
            let pts = latin_hypercube(spec.samples, d, &mut rng);
            let evals: Vec<Eval> = pts.par_iter().map(|u| problem.evaluate(law, u)).collect();
            let all = evals.iter().filter(|e| e.mismatches == 0).count();
            box_fraction.insert(
                law_name(law).to_owned(),
                json!({ "draws": spec.samples, "reproduce_all_labels": all, "fraction": all as f64 / spec.samples as f64 }),
            );
            for (u, e) in pts.into_iter().zip(evals) {
                sample_rows.push((sample_rows.len(), law, u, e));
            }
        }
    });
    // Refine from the best draws.
    let mut order: Vec<usize> = (0..sample_rows.len()).collect();
    order.sort_by(|&a, &b| {
        sample_rows[a]
            .3
            .objective
            .total_cmp(&sample_rows[b].3.objective)
    });
    let mut best: Option<(FrictionLaw, Vec<f64>, f64)> = None;
    for &i in order.iter().take(spec.refine_best) {
        let (_, law, u0, e0) = &sample_rows[i];
        let f = |u: &[f64]| problem.evaluate(*law, u).objective;
        let (u, v) = pool.install(|| nelder_mead(&f, u0, 0.08, spec.refine_evaluations));
        let (u, v) = if v <= e0.objective {
            (u, v)
        } else {
            (u0.clone(), e0.objective)
        };
        if best.as_ref().is_none_or(|b| v < b.2) {
            best = Some((*law, u, v));
        }
    }
    let (law, u_best, _) = best.context("no samples")?;
    let best_eval = problem.evaluate(law, &u_best);
    let best_params = problem.params(law, &u_best)?;

    // How far each parameter can move (others fixed) before a label flips.
    let scan = |k: usize, dir: f64| -> f64 {
        let holds = |t: f64| {
            let mut u = u_best.clone();
            u[k] = (u_best[k] + dir * t).clamp(0.0, 1.0);
            let e = problem.evaluate(law, &u);
            e.results.iter().zip(&best_eval.results).all(|(a, b)| {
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
    let tasks: Vec<(usize, f64)> = (0..d).flat_map(|k| [(k, -1.0), (k, 1.0)]).collect();
    let edges: Vec<f64> = pool.install(|| tasks.par_iter().map(|&(k, dir)| scan(k, dir)).collect());
    let mut robustness = Vec::new();
    for (k, b) in spec.bound.iter().enumerate() {
        let (lo, hi) = (
            problem.value(k, edges[2 * k]),
            problem.value(k, edges[2 * k + 1]),
        );
        robustness.push(json!({
            "param": b.param,
            "best": problem.value(k, u_best[k]),
            "labels_hold_from": lo,
            "labels_hold_to": hi,
            "at_lower_bound": edges[2 * k] <= 0.0,
            "at_upper_bound": edges[2 * k + 1] >= 1.0,
            "bounds": [b.min, b.max],
            "log": b.log,
            "why": b.why,
        }));
    }

    // Outputs.
    let toml_text = format!(
        "# Best parameters of calibration `{}` ({} of {} labels reproduced).\n# Written by drillsweep calibrate; use with --params.\n{}",
        spec.name,
        problem.labels.len() - best_eval.mismatches,
        problem.labels.len(),
        toml::to_string(&best_params)?
    );
    std::fs::write(out.join("best-params.toml"), toml_text)?;
    let mut lab = labels_frame(&problem, &best_eval)?;
    crate::table::write_parquet(&out.join("labels.parquet"), &mut lab)?;
    let mut samp = samples_frame(&problem, &sample_rows)?;
    crate::table::write_parquet(&out.join("samples.parquet"), &mut samp)?;
    let best_json: serde_json::Map<String, serde_json::Value> = spec
        .bound
        .iter()
        .enumerate()
        .map(|(k, b)| (b.param.clone(), json!(problem.value(k, u_best[k]))))
        .collect();
    let report = json!({
        "version": crate::exec::version_info(),
        "spec": spec,
        "best": { "friction_law": law_name(law), "values": best_json, "mismatches": best_eval.mismatches, "objective": best_eval.objective },
        "box_fraction_reproducing_all_labels": box_fraction,
        "one_at_a_time_ranges": robustness,
        "wall_s": t0.elapsed().as_secs_f64(),
    });
    crate::exec::write_json(&out.join("calibration.json"), &report)?;
    println!(
        "calibration `{}`: best {} ({} of {} labels), objective {:.4}",
        spec.name,
        law_name(law),
        problem.labels.len() - best_eval.mismatches,
        problem.labels.len(),
        best_eval.objective
    );
    for (r, (l, _)) in best_eval.results.iter().zip(&problem.labels) {
        match &r.summary {
            Ok(s) => println!(
                "  {:<20} want {:<26} got {:<26} stick {:.3} bounce {:.3} min speed {:.2e} rad/s min gap {:.2e} m",
                l.name,
                r.want.as_str(),
                s.regime.as_str(),
                s.stick_fraction,
                s.bounce_fraction,
                s.bit_speed_min_rad_s,
                s.min_gap_m
            ),
            Err(e) => println!("  {:<20} want {:<26} failed: {e}", l.name, r.want.as_str()),
        }
    }
    for (k, b) in spec.bound.iter().enumerate() {
        println!("  {:<28} {:.4e}", b.param, problem.value(k, u_best[k]));
    }
    for (law, f) in &box_fraction {
        println!(
            "  box fraction reproducing all labels ({law}): {}",
            f["fraction"]
        );
    }
    Ok(out)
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
            column_of("predicted", summaries(), |x| {
                x.map(|s| s.regime.as_str().to_owned())
            }),
            column_of("match", &e.results, |r| {
                r.summary.as_ref().is_ok_and(|s| s.regime == r.want)
            }),
            Column::new("stick_fraction".into(), s(&|s| s.stick_fraction)),
            Column::new("bounce_fraction".into(), s(&|s| s.bounce_fraction)),
            Column::new("bit_speed_min_rad_s".into(), s(&|s| s.bit_speed_min_rad_s)),
            Column::new("min_gap_m".into(), s(&|s| s.min_gap_m)),
            Column::new("ssi".into(), s(&|s| s.ssi)),
        ],
    )?)
}

fn samples_frame(p: &Problem, rows: &[(usize, FrictionLaw, Vec<f64>, Eval)]) -> Result<DataFrame> {
    let mut cols = vec![
        column_of("sample", rows, |r| r.0 as u64),
        column_of("friction_law", rows, |r| law_name(r.1).to_owned()),
    ];
    for (k, b) in p.spec.bound.iter().enumerate() {
        cols.push(column_of(b.param.as_str(), rows, |r| p.value(k, r.2[k])));
    }
    cols.push(column_of("mismatches", rows, |r| r.3.mismatches as u32));
    cols.push(column_of("objective", rows, |r| r.3.objective));
    for (i, (l, _)) in p.labels.iter().enumerate() {
        cols.push(column_of(&format!("predicted_{}", l.name), rows, |r| {
            r.3.results
                .get(i)
                .and_then(|x| x.summary.as_ref().ok())
                .map(|s| s.regime.as_str().to_owned())
        }));
    }
    Ok(DataFrame::new(rows.len(), cols)?)
}
