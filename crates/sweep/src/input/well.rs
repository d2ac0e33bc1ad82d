//! Well descriptions: where a depth sweep takes its operating point and
//! formation from. Either inline intervals, or a drilling log (CSV, LAS 2.0
//! or Parquet, see [`crate::input::log`]) with lithology intervals joined onto it.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use drillsweep_model::Regime;
use drillsweep_model::units::{kkgf_to_n, klbf_to_n, kn_to_n, rpm_to_rad_s};
use serde::{Deserialize, Serialize};

use crate::input::csv::CsvTable;
use crate::input::log::{LogData, LogSample, LogSpec};

/// The well of a depth sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct WellSpec {
    /// Depth intervals with the operating point and formation (used when no
    /// `log` is given), or the lithology intervals joined onto the log.
    #[serde(default)]
    pub intervals: Vec<IntervalSpec>,
    /// A CSV file of intervals (`from_m,to_m,lithology,k_c_n_per_m` and
    /// optionally `wob_klbf`, `rpm`, ...), instead of or after `intervals`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intervals_file: Option<PathBuf>,
    /// A drilling log for WOB and rotary speed against depth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log: Option<LogSpec>,
    /// Depth intervals with the regime the rig reported (labels beside the
    /// predictions).
    #[serde(default)]
    pub labels: Vec<LabelSpec>,
    /// A CSV file of labels (`from_m,to_m,regime`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels_file: Option<PathBuf>,
    /// Where k_c comes from when a log is used: the lithology intervals
    /// (default), or the Hareland-Rampersad estimate `F_b / delta_c` at each
    /// depth's operating point.
    #[serde(default)]
    pub k_c_source: KcSource,
}

/// Source of k_c along a logged well.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum KcSource {
    /// From the lithology intervals; depths outside them use the parameter
    /// set's `formation.k_c_n_per_m`.
    #[default]
    Intervals,
    /// The Hareland-Rampersad estimator `F_b / delta_c` (eqs. 8, 9).
    Estimate,
}

/// One depth interval of the well.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntervalSpec {
    /// Top of the interval, m.
    pub from_m: f64,
    /// Bottom of the interval, m.
    pub to_m: f64,
    /// Lithology.
    pub lithology: String,
    /// Rock stiffness, N/m.
    pub k_c_n_per_m: f64,
    /// Nominal weight on bit, N (give one WOB field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wob_n: Option<f64>,
    /// Nominal weight on bit, kN.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wob_kn: Option<f64>,
    /// Nominal weight on bit, klbf.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wob_klbf: Option<f64>,
    /// Nominal weight on bit, kkgf (tonne-force).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wob_kkgf: Option<f64>,
    /// Rotary speed, rpm (give one speed field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpm: Option<f64>,
    /// Rotary speed, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega_rad_s: Option<f64>,
}

impl IntervalSpec {
    /// Nominal WOB in N, if the interval gives one. Errors if it gives two.
    pub fn wob(&self) -> Result<Option<f64>> {
        let given: Vec<f64> = [
            self.wob_n,
            self.wob_kn.map(kn_to_n),
            self.wob_klbf.map(klbf_to_n),
            self.wob_kkgf.map(kkgf_to_n),
        ]
        .into_iter()
        .flatten()
        .collect();
        match given.as_slice() {
            [] => Ok(None),
            [w] => Ok(Some(*w)),
            _ => bail!("give one of wob_n, wob_kn, wob_klbf, wob_kkgf"),
        }
    }

    /// Rotary speed in rad/s, if given. Errors if given twice.
    pub fn omega(&self) -> Result<Option<f64>> {
        match (self.rpm, self.omega_rad_s) {
            (Some(_), Some(_)) => bail!("give one of rpm, omega_rad_s"),
            (Some(r), None) => Ok(Some(rpm_to_rad_s(r))),
            (None, w) => Ok(w),
        }
    }

    fn contains(&self, depth_m: f64) -> bool {
        depth_m >= self.from_m && depth_m <= self.to_m
    }
}

/// A reported regime over a depth interval.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelSpec {
    /// Top, m.
    pub from_m: f64,
    /// Bottom, m.
    pub to_m: f64,
    /// `normal`, `stick_slip`, `bit_bounce` or `stick_slip_and_bit_bounce`.
    pub regime: String,
}

/// What the well says at one depth of the sweep.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WellPoint {
    /// Lithology (`unknown` outside the intervals).
    pub lithology: String,
    /// Nominal WOB, N.
    pub f_b_n: f64,
    /// Rotary speed, rad/s.
    pub omega_rad_s: f64,
    /// Rock stiffness, N/m (None: take the parameter set's).
    pub k_c_n_per_m: Option<f64>,
    /// Measured ROP (median of the bin), m/h.
    pub measured_rop_m_per_h: Option<f64>,
    /// Measured surface torque (median of the bin), N m.
    pub measured_torque_n_m: Option<f64>,
    /// Log samples behind this depth (None for interval wells).
    pub log_samples: Option<u32>,
    /// Regime the rig reported here.
    pub label: Option<Regime>,
    /// Why this depth cannot be simulated (no samples in the bin, ...).
    pub problem: Option<String>,
}

/// A loaded well.
#[derive(Debug, Clone)]
pub struct Well {
    intervals: Vec<IntervalSpec>,
    labels: Vec<(f64, f64, Regime)>,
    log: Option<LogData>,
    k_c_source: KcSource,
}

impl WellSpec {
    pub(crate) fn resolve_paths(&mut self, base: &Path) {
        for p in [&mut self.intervals_file, &mut self.labels_file]
            .into_iter()
            .flatten()
        {
            *p = base.join(&*p);
        }
        if let Some(l) = &mut self.log {
            l.path = base.join(&l.path);
        }
    }

    /// Reads the files and checks the intervals.
    pub fn load(&self) -> Result<Well> {
        self.load_as(true)
    }

    /// The same without reading the log (it must be given): its rows are
    /// then given one depth at a time ([`Well::set_log_samples`]), as a
    /// log followed while it is written.
    pub fn load_without_log(&self) -> Result<Well> {
        if self.log.is_none() {
            bail!("well: no `log` to follow");
        }
        self.load_as(false)
    }

    fn load_as(&self, read_log: bool) -> Result<Well> {
        let mut intervals = self.intervals.clone();
        if let Some(f) = &self.intervals_file {
            intervals.extend(read_interval_csv(f)?);
        }
        for (i, iv) in intervals.iter().enumerate() {
            let ctx = || format!("well interval {} ({} to {} m)", i + 1, iv.from_m, iv.to_m);
            if !(iv.from_m.is_finite() && iv.to_m.is_finite() && iv.to_m > iv.from_m) {
                bail!("{}: expected from_m < to_m", ctx());
            }
            if !(iv.k_c_n_per_m.is_finite() && iv.k_c_n_per_m > 0.0) {
                bail!("{}: k_c_n_per_m = {}: expected > 0", ctx(), iv.k_c_n_per_m);
            }
            let (w, o) = (iv.wob().with_context(ctx)?, iv.omega().with_context(ctx)?);
            if self.log.is_none() && (w.is_none() || o.is_none()) {
                bail!(
                    "{}: without a log, each interval needs a WOB (wob_klbf, ...) and a speed (rpm or omega_rad_s)",
                    ctx()
                );
            }
        }
        check_no_overlap(&intervals)?;
        let mut labels = Vec::new();
        let mut label_specs = self.labels.clone();
        if let Some(f) = &self.labels_file {
            label_specs.extend(read_label_csv(f)?);
        }
        for l in &label_specs {
            let r = Regime::parse_reported(&l.regime)
                .with_context(|| {
                format!(
                    "label {} to {} m: regime {:?}: expected normal, stick_slip, bit_bounce or stick_slip_and_bit_bounce",
                    l.from_m, l.to_m, l.regime
                )
            })?;
            labels.push((l.from_m, l.to_m, r));
        }
        let log = match &self.log {
            Some(spec) if read_log => Some(LogData::load(spec)?),
            Some(spec) => Some(LogData {
                path: spec.path.clone(),
                samples: Vec::new(),
                report: Default::default(),
                decoding: crate::input::csv::Decoding::Utf8,
            }),
            None => None,
        };
        if log.is_none() && intervals.is_empty() {
            bail!("well: give a `log` or `intervals`");
        }
        Ok(Well {
            intervals,
            labels,
            log,
            k_c_source: self.k_c_source,
        })
    }
}

/// Refuses intervals that overlap (touching ends are fine): a depth inside
/// two would take the first one's formation without a word.
fn check_no_overlap(intervals: &[IntervalSpec]) -> Result<()> {
    let mut order: Vec<&IntervalSpec> = intervals.iter().collect();
    order.sort_by(|a, b| a.from_m.total_cmp(&b.from_m));
    if let Some(w) = order.windows(2).find(|w| w[1].from_m < w[0].to_m) {
        bail!(
            "well intervals overlap: {} to {} m ({}) and {} to {} m ({})",
            w[0].from_m,
            w[0].to_m,
            w[0].lithology,
            w[1].from_m,
            w[1].to_m,
            w[1].lithology
        );
    }
    Ok(())
}

impl Well {
    /// The log import report, if the well has a log.
    pub fn log(&self) -> Option<&LogData> {
        self.log.as_ref()
    }

    /// Replaces the log's rows (of a well with a log), for [`Well::at`]
    /// to take its medians from: a followed log's rows at one depth.
    pub fn set_log_samples(&mut self, samples: Vec<LogSample>) {
        if let Some(l) = &mut self.log {
            l.samples = samples;
        }
    }

    /// The depths where a lithology interval starts or ends, m.
    pub fn interval_bounds(&self) -> Vec<f64> {
        self.intervals
            .iter()
            .flat_map(|i| [i.from_m, i.to_m])
            .collect()
    }

    /// Label intervals.
    pub fn labels(&self) -> &[(f64, f64, Regime)] {
        &self.labels
    }

    /// What the well says at `depth_m`, the log resampled on the bin
    /// `[depth - half_bin, depth + half_bin)`.
    pub fn at(&self, depth_m: f64, half_bin_m: f64) -> WellPoint {
        let iv = self.intervals.iter().find(|iv| iv.contains(depth_m));
        let label = self
            .labels
            .iter()
            .find(|(a, b, _)| depth_m >= *a && depth_m <= *b)
            .map(|l| l.2);
        let mut pt = WellPoint {
            lithology: iv.map_or("unknown".to_owned(), |i| i.lithology.clone()),
            k_c_n_per_m: iv.map(|i| i.k_c_n_per_m),
            label,
            ..WellPoint::default()
        };
        match &self.log {
            None => match iv {
                Some(iv) => {
                    pt.f_b_n = iv.wob().ok().flatten().unwrap_or(f64::NAN);
                    pt.omega_rad_s = iv.omega().ok().flatten().unwrap_or(f64::NAN);
                }
                None => {
                    pt.problem = Some(format!("depth {depth_m} m is outside every well interval"))
                }
            },
            Some(log) => match if half_bin_m > 0.0 {
                log.bin(depth_m - half_bin_m, depth_m + half_bin_m)
            } else {
                log.bin_exact(depth_m)
            } {
                Some(b) => {
                    pt.f_b_n = b.wob_n;
                    pt.omega_rad_s = b.omega_rad_s;
                    pt.measured_rop_m_per_h = b.rop_m_per_h;
                    pt.measured_torque_n_m = b.torque_n_m;
                    pt.log_samples = Some(b.samples);
                    if let Some(l) = &b.lithology {
                        if iv.is_none() {
                            pt.lithology = l.clone();
                        }
                    }
                }
                None => {
                    pt.log_samples = Some(0);
                    pt.problem = Some(format!(
                        "no usable log samples between {} and {} m",
                        depth_m - half_bin_m,
                        depth_m + half_bin_m
                    ));
                }
            },
        }
        if self.k_c_source == KcSource::Estimate {
            pt.k_c_n_per_m = None; // filled by the planner, which has the parameters
        }
        pt
    }

    /// Whether k_c is estimated from the operating point.
    pub fn estimates_k_c(&self) -> bool {
        self.k_c_source == KcSource::Estimate
    }
}

fn read_interval_csv(path: &Path) -> Result<Vec<IntervalSpec>> {
    let t = CsvTable::read(path)?;
    let (a, b, l, k) = (
        t.column("from_m")?,
        t.column("to_m")?,
        t.column("lithology")?,
        t.column("k_c_n_per_m")?,
    );
    let (wk, wn, rp) = (
        t.optional_column("wob_klbf"),
        t.optional_column("wob_n"),
        t.optional_column("rpm"),
    );
    t.rows
        .iter()
        .map(|r| {
            Ok(IntervalSpec {
                from_m: t.number(r, a)?,
                to_m: t.number(r, b)?,
                lithology: r.fields[l].clone(),
                k_c_n_per_m: t.number(r, k)?,
                wob_n: t.optional_number(r, wn)?,
                wob_kn: None,
                wob_klbf: t.optional_number(r, wk)?,
                wob_kkgf: None,
                rpm: t.optional_number(r, rp)?,
                omega_rad_s: None,
            })
        })
        .collect()
}

fn read_label_csv(path: &Path) -> Result<Vec<LabelSpec>> {
    let t = CsvTable::read(path)?;
    let (a, b, r) = (t.column("from_m")?, t.column("to_m")?, t.column("regime")?);
    t.rows
        .iter()
        .map(|row| {
            Ok(LabelSpec {
                from_m: t.number(row, a)?,
                to_m: t.number(row, b)?,
                regime: row.fields[r].clone(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn interval(from_m: f64, to_m: f64) -> IntervalSpec {
        IntervalSpec {
            from_m,
            to_m,
            lithology: "shale".into(),
            k_c_n_per_m: 6e6,
            wob_n: Some(2e4),
            wob_kn: None,
            wob_klbf: None,
            wob_kkgf: None,
            rpm: Some(120.0),
            omega_rad_s: None,
        }
    }

    #[test]
    fn overlapping_intervals_are_refused() {
        let mut w = WellSpec {
            intervals: vec![interval(0.0, 10.0), interval(10.0, 20.0)],
            ..WellSpec::default()
        };
        assert!(w.load().is_ok(), "touching intervals are fine");
        w.intervals.push(interval(15.0, 30.0));
        let e = format!("{:#}", w.load().unwrap_err());
        assert!(e.contains("overlap") && e.contains("15"), "{e}");
    }
}
