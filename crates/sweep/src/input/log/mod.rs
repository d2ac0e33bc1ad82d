//! Drilling-log import: CSV, LAS 2.0 and Parquet, with a column mapping and
//! units given in the spec. Messy data is handled and reported, never
//! silently: null rows, off-bottom rows, depth that goes back, duplicated
//! depths. The log is then resampled onto the sweep's depths (median per
//! bin, the count of samples kept).

mod csv;
mod las;
pub mod live;
mod parquet;
mod raw;

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use drillsweep_model::units::{
    POUND_FORCE_N, ft_lbf_to_n_m, ft_per_h_to_m_per_s, ft_to_m, kkgf_to_n, klbf_to_n,
    m_per_s_to_m_per_h, rpm_to_rad_s,
};
use serde::{Deserialize, Serialize};

use crate::input::csv::Decoding;
use crate::input::log::raw::RawTable;

/// How to read a log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogSpec {
    /// The file (relative to the spec).
    pub path: PathBuf,
    /// `csv`, `las` or `parquet` (default: from the file extension).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<LogFormat>,
    /// Which column (CSV header, LAS mnemonic, Parquet column) holds what.
    pub columns: ColumnMap,
    /// Units of the mapped columns. For LAS, a missing unit is taken from
    /// the ~C section.
    #[serde(default)]
    pub units: UnitMap,
    /// Rows with WOB below this are off bottom and dropped, N.
    #[serde(default = "default_off_bottom")]
    pub off_bottom_below_n: f64,
    /// A value that means "no data" (LAS files give theirs in ~W NULL).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub null_value: Option<f64>,
}

fn default_off_bottom() -> f64 {
    1000.0
}

/// Log file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LogFormat {
    /// Comma-separated values with a header row.
    Csv,
    /// Log ASCII Standard 2.0.
    Las,
    /// Apache Parquet.
    Parquet,
}

/// Column names of the mapped quantities.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnMap {
    /// Measured depth.
    pub depth: String,
    /// Weight on bit.
    pub wob: String,
    /// Rotary speed.
    pub rotary_speed: String,
    /// Rate of penetration (optional, carried into the tables).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rop: Option<String>,
    /// Surface torque (optional, carried into the tables).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque: Option<String>,
    /// Lithology name (optional; intervals in the spec take precedence).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lithology: Option<String>,
}

/// Units of the mapped columns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct UnitMap {
    /// `m` or `ft`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth: Option<String>,
    /// `N`, `kN`, `lbf`, `klbf`, `kkgf` or `tf`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wob: Option<String>,
    /// `rpm` or `rad/s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotary_speed: Option<String>,
    /// `m/h`, `ft/h` or `m/s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rop: Option<String>,
    /// `N.m`, `kN.m`, `ft.lbf` or `kft.lbf`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque: Option<String>,
}

/// What an import did with the rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ImportReport {
    /// Data rows in the file.
    pub rows: usize,
    /// Rows with a null, NaN or empty depth, WOB or rotary speed (dropped).
    pub null_rows: usize,
    /// Rows with WOB below the off-bottom threshold (dropped).
    pub off_bottom_rows: usize,
    /// Rows whose depth is below the deepest depth seen before (dropped).
    pub depth_not_increasing_rows: usize,
    /// Rows repeating the previous depth (kept; they share a bin).
    pub duplicated_depth_rows: usize,
    /// Rows used.
    pub used_rows: usize,
}

impl std::fmt::Display for ImportReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} rows: {} used, {} null, {} off bottom, {} with depth going back, {} duplicated depths (kept)",
            self.rows,
            self.used_rows,
            self.null_rows,
            self.off_bottom_rows,
            self.depth_not_increasing_rows,
            self.duplicated_depth_rows
        )
    }
}

/// One used log row, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct LogSample {
    /// Measured depth, m.
    pub depth_m: f64,
    /// WOB, N.
    pub wob_n: f64,
    /// Rotary speed, rad/s.
    pub omega_rad_s: f64,
    /// ROP, m/h.
    pub rop_m_per_h: Option<f64>,
    /// Surface torque, N m.
    pub torque_n_m: Option<f64>,
    /// Lithology.
    pub lithology: Option<String>,
}

/// The medians of one depth bin.
#[derive(Debug, Clone, PartialEq)]
pub struct Bin {
    /// Samples in the bin.
    pub samples: u32,
    /// Median WOB, N.
    pub wob_n: f64,
    /// Median rotary speed, rad/s.
    pub omega_rad_s: f64,
    /// Median ROP, m/h.
    pub rop_m_per_h: Option<f64>,
    /// Median torque, N m.
    pub torque_n_m: Option<f64>,
    /// Most frequent lithology.
    pub lithology: Option<String>,
}

/// An imported log.
#[derive(Debug, Clone)]
pub struct LogData {
    /// The file it came from.
    pub path: PathBuf,
    /// Used rows, depth non-decreasing.
    pub samples: Vec<LogSample>,
    /// What happened to the rows.
    pub report: ImportReport,
    /// How the file's bytes were decoded (CSV and LAS).
    pub decoding: Decoding,
}

/// A column of numbers and its conversion to SI.
type Converted = (Vec<Option<f64>>, fn(f64) -> f64);

/// Converts `v` in `unit` to SI for the quantity `field`.
fn to_si(path: &Path, field: &str, unit: &str) -> Result<fn(f64) -> f64> {
    let u = unit
        .trim()
        .to_ascii_lowercase()
        .replace([' ', '-', '*', '·'], ".");
    let f: fn(f64) -> f64 = match (field, u.as_str()) {
        ("depth", "m") => |v| v,
        ("depth", "ft" | "f" | "feet") => ft_to_m,
        ("wob", "n") => |v| v,
        ("wob", "kn") => |v| v * 1e3,
        ("wob", "lbf") => |v| v * POUND_FORCE_N,
        ("wob", "klbf" | "klb") => klbf_to_n,
        ("wob", "kkgf" | "tf" | "tonf.metric" | "t") => kkgf_to_n,
        ("rotary_speed", "rpm" | "rev/min" | "c/min") => rpm_to_rad_s,
        ("rotary_speed", "rad/s") => |v| v,
        ("rop", "m/h" | "m/hr") => |v| v,
        ("rop", "ft/h" | "ft/hr") => |v| m_per_s_to_m_per_h(ft_per_h_to_m_per_s(v)),
        ("rop", "m/s") => m_per_s_to_m_per_h,
        ("torque", "n.m" | "nm") => |v| v,
        ("torque", "kn.m" | "knm") => |v| v * 1e3,
        ("torque", "ft.lbf" | "lbf.ft") => ft_lbf_to_n_m,
        ("torque", "kft.lbf" | "klbf.ft") => |v| ft_lbf_to_n_m(v * 1e3),
        _ => bail!(
            "{}: unknown unit {unit:?} for `units.{field}` (expected {})",
            path.display(),
            match field {
                "depth" => "m or ft",
                "wob" => "N, kN, lbf, klbf, kkgf or tf",
                "rotary_speed" => "rpm or rad/s",
                "rop" => "m/h, ft/h or m/s",
                _ => "N.m, kN.m, ft.lbf or kft.lbf",
            }
        ),
    };
    Ok(f)
}

impl LogFormat {
    /// The format the spec gives, or the one the file extension says.
    pub(crate) fn of(spec: &LogSpec) -> Result<Self> {
        if let Some(f) = spec.format {
            return Ok(f);
        }
        match spec
            .path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("csv") => Ok(Self::Csv),
            Some("las") => Ok(Self::Las),
            Some("parquet") => Ok(Self::Parquet),
            _ => bail!(
                "{}: cannot tell the log format from the extension; set `format`",
                spec.path.display()
            ),
        }
    }

    /// Reads a file of this format; with the file's own NULL value (LAS)
    /// and how its bytes were decoded.
    fn read(self, path: &Path) -> Result<(RawTable, Option<f64>, Decoding)> {
        Ok(match self {
            Self::Csv => {
                let (t, d) = csv::read(path)?;
                (t, None, d)
            }
            Self::Las => las::read(path)?,
            Self::Parquet => (parquet::read(path)?, None, Decoding::Utf8),
        })
    }
}

/// The mapped columns of a log, each with its conversion to SI.
struct Mapped {
    depth: Converted,
    wob: Converted,
    rotary_speed: Converted,
    rop: Option<Converted>,
    torque: Option<Converted>,
    lithology: Option<Vec<Option<String>>>,
}

impl Mapped {
    /// Takes the mapped columns from the file, with the spec's units or
    /// else the file's.
    fn from_raw(spec: &LogSpec, raw: &RawTable) -> Result<Self> {
        let path = &spec.path;
        let (c, u) = (&spec.columns, &spec.units);
        let column = |field: &str, name: &str, unit: &Option<String>| -> Result<Converted> {
            let (v, file_unit) = raw.numbers(path, field, name)?;
            match unit.clone().or(file_unit.filter(|u| !u.is_empty())) {
                Some(unit) => Ok((v, to_si(path, field, &unit)?)),
                None => bail!(
                    "{}: no unit for `columns.{field}`: set `units.{field}`",
                    path.display()
                ),
            }
        };
        let optional = |field: &str, name: &Option<String>, unit: &Option<String>| {
            name.as_ref().map(|n| column(field, n, unit)).transpose()
        };
        Ok(Self {
            depth: column("depth", &c.depth, &u.depth)?,
            wob: column("wob", &c.wob, &u.wob)?,
            rotary_speed: column("rotary_speed", &c.rotary_speed, &u.rotary_speed)?,
            rop: optional("rop", &c.rop, &u.rop)?,
            torque: optional("torque", &c.torque, &u.torque)?,
            lithology: c
                .lithology
                .as_ref()
                .map(|n| raw.text(path, "lithology", n))
                .transpose()?,
        })
    }

    /// Drops null, off-bottom and depth-going-back rows, converts the rest
    /// to SI, and reports what happened.
    fn clean(
        &self,
        rows: usize,
        null: Option<f64>,
        off_bottom_below_n: f64,
    ) -> (Vec<LogSample>, ImportReport) {
        let mut report = ImportReport {
            rows,
            ..ImportReport::default()
        };
        let mut samples = Vec::new();
        let mut cleaner = Cleaner::new(null, off_bottom_below_n);
        for i in 0..rows {
            match cleaner.take(self, i) {
                Kept::Used(s, duplicated) => {
                    report.duplicated_depth_rows += usize::from(duplicated);
                    samples.push(s);
                }
                Kept::Null => report.null_rows += 1,
                Kept::OffBottom(_) => report.off_bottom_rows += 1,
                Kept::DepthBack(..) => report.depth_not_increasing_rows += 1,
            }
        }
        report.used_rows = samples.len();
        (samples, report)
    }
}

/// What became of one row.
#[derive(Debug, Clone, PartialEq)]
pub enum Kept {
    /// Used; and whether it repeats the previous depth.
    Used(LogSample, bool),
    /// A null, NaN or empty depth, WOB or rotary speed.
    Null,
    /// WOB below the off-bottom threshold (the row's WOB, N).
    OffBottom(f64),
    /// Depth below the deepest seen before (the row's, the deepest, m).
    DepthBack(f64, f64),
}

impl Kept {
    /// Why a row was dropped, in words (None: used).
    pub fn reason(&self, off_bottom_below_n: f64) -> Option<String> {
        match self {
            Self::Used(..) => None,
            Self::Null => Some("null, NaN or empty depth, WOB or rotary speed".into()),
            Self::OffBottom(w) => Some(format!(
                "off bottom: WOB {w:.0} N below the log's off_bottom_below_n {off_bottom_below_n} N"
            )),
            Self::DepthBack(d, deepest) => Some(format!(
                "depth {d} m goes back (the deepest row so far is at {deepest} m)"
            )),
        }
    }
}

/// The rules that drop a log's rows, row by row in file order (the whole
/// file at once, or a live log as it is written): one meaning for both.
#[derive(Debug, Clone)]
pub struct Cleaner {
    null: Option<f64>,
    off_bottom_below_n: f64,
    deepest: f64,
}

impl Cleaner {
    /// No row seen yet.
    pub fn new(null: Option<f64>, off_bottom_below_n: f64) -> Self {
        Self {
            null,
            off_bottom_below_n,
            deepest: f64::NEG_INFINITY,
        }
    }

    /// Row `i` of `m`, converted to SI, or why it is dropped.
    fn take(&mut self, m: &Mapped, i: usize) -> Kept {
        let null = self.null;
        let clean = |v: Option<f64>| v.filter(|x| x.is_finite() && Some(*x) != null);
        let si = |(v, f): &Converted| clean(v[i]).map(f);
        let (Some(d), Some(w), Some(r)) = (si(&m.depth), si(&m.wob), si(&m.rotary_speed)) else {
            return Kept::Null;
        };
        if w < self.off_bottom_below_n {
            return Kept::OffBottom(w);
        }
        if d < self.deepest {
            return Kept::DepthBack(d, self.deepest);
        }
        let duplicated = d == self.deepest;
        self.deepest = d;
        Kept::Used(
            LogSample {
                depth_m: d,
                wob_n: w,
                omega_rad_s: r,
                rop_m_per_h: m.rop.as_ref().and_then(si),
                torque_n_m: m.torque.as_ref().and_then(si),
                lithology: m
                    .lithology
                    .as_ref()
                    .and_then(|v| v[i].clone())
                    .filter(|s| !s.is_empty()),
            },
            duplicated,
        )
    }
}

impl LogData {
    /// Reads, converts and cleans a log.
    pub fn load(spec: &LogSpec) -> Result<Self> {
        let path = &spec.path;
        let (raw, file_null, decoding) = LogFormat::of(spec)?.read(path)?;
        let mapped = Mapped::from_raw(spec, &raw)?;
        let null = spec.null_value.or(file_null);
        let (samples, report) = mapped.clean(raw.rows, null, spec.off_bottom_below_n);
        if samples.is_empty() {
            bail!("{}: no usable rows ({report})", path.display());
        }
        Ok(Self {
            path: path.clone(),
            samples,
            report,
            decoding,
        })
    }

    /// Medians over `[from, to)`; None without samples.
    pub fn bin(&self, from_m: f64, to_m: f64) -> Option<Bin> {
        let a = self.samples.partition_point(|s| s.depth_m < from_m);
        let b = self.samples.partition_point(|s| s.depth_m < to_m);
        self.bin_of(a, b)
    }

    /// Medians over the samples at exactly `depth_m` (duplicated depths).
    pub fn bin_exact(&self, depth_m: f64) -> Option<Bin> {
        let a = self.samples.partition_point(|s| s.depth_m < depth_m);
        let b = self.samples.partition_point(|s| s.depth_m <= depth_m);
        self.bin_of(a, b)
    }

    fn bin_of(&self, a: usize, b: usize) -> Option<Bin> {
        let s = &self.samples[a..b];
        if s.is_empty() {
            return None;
        }
        let opt_median = |f: &dyn Fn(&LogSample) -> Option<f64>| {
            let v: Vec<f64> = s.iter().filter_map(f).collect();
            (!v.is_empty()).then(|| median(v))
        };
        let mut liths: Vec<&str> = s.iter().filter_map(|x| x.lithology.as_deref()).collect();
        liths.sort_unstable();
        let lithology = mode(&liths).map(str::to_owned);
        Some(Bin {
            samples: s.len() as u32,
            wob_n: median(s.iter().map(|x| x.wob_n).collect()),
            omega_rad_s: median(s.iter().map(|x| x.omega_rad_s).collect()),
            rop_m_per_h: opt_median(&|x| x.rop_m_per_h),
            torque_n_m: opt_median(&|x| x.torque_n_m),
            lithology,
        })
    }
}

/// Median (mean of the middle two for an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn mode<'a>(sorted: &[&'a str]) -> Option<&'a str> {
    let mut best: Option<(&str, usize)> = None;
    let mut i = 0;
    while i < sorted.len() {
        let j = sorted[i..].iter().take_while(|s| **s == sorted[i]).count();
        if best.is_none_or(|b| j > b.1) {
            best = Some((sorted[i], j));
        }
        i += j;
    }
    best.map(|b| b.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_modes() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(mode(&["a", "b", "b", "c"]), Some("b"));
    }

    #[test]
    fn unit_conversions_are_right() {
        let p = Path::new("x.csv");
        assert!((to_si(p, "wob", "kkgf").unwrap()(1.0) - 9806.65).abs() < 1e-9);
        assert!((to_si(p, "wob", "klbf").unwrap()(1.0) - 4_448.221_615_260_5).abs() < 1e-9);
        assert!((to_si(p, "depth", "ft").unwrap()(1000.0) - 304.8).abs() < 1e-12);
        assert!((to_si(p, "torque", "kN.m").unwrap()(2.5) - 2500.0).abs() < 1e-12);
        assert!((to_si(p, "torque", "ft.lbf").unwrap()(1.0) - 1.355_817_948_3).abs() < 1e-9);
        assert!((to_si(p, "rop", "ft/h").unwrap()(100.0) - 30.48).abs() < 1e-12);
        assert!(
            (to_si(p, "rotary_speed", "rpm").unwrap()(60.0) - 2.0 * std::f64::consts::PI).abs()
                < 1e-12
        );
        let e = to_si(p, "wob", "stone").err().unwrap().to_string();
        assert!(
            e.contains("x.csv") && e.contains("units.wob") && e.contains("stone"),
            "{e}"
        );
    }
}
