//! Drilling-log import: CSV, LAS 2.0 and Parquet, with a column mapping and
//! units given in the spec. Messy data is handled and reported, never
//! silently: null rows, off-bottom rows, depth that goes back, duplicated
//! depths. The log is then resampled onto the sweep's depths (median per
//! bin, the count of samples kept).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use drillsweep_model::units::{
    POUND_FORCE_N, ft_lbf_to_n_m, ft_per_h_to_m_per_s, ft_to_m, kkgf_to_n, klbf_to_n,
    m_per_s_to_m_per_h, rpm_to_rad_s,
};
use serde::{Deserialize, Serialize};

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
}

/// A raw column: numbers (None for null) or text.
enum Raw {
    Num(Vec<Option<f64>>),
    Text(Vec<Option<String>>),
}

struct RawTable {
    names: Vec<String>,
    units: Vec<Option<String>>,
    columns: Vec<Raw>,
    rows: usize,
}

impl RawTable {
    fn find(&self, path: &Path, field: &str, name: &str) -> Result<usize> {
        self.names.iter().position(|n| n == name).with_context(|| {
            format!(
                "{}: column `{name}` mapped as `columns.{field}` is not in the file (it has: {})",
                path.display(),
                self.names.join(", ")
            )
        })
    }

    fn numbers(
        &self,
        path: &Path,
        field: &str,
        name: &str,
    ) -> Result<(Vec<Option<f64>>, Option<String>)> {
        let i = self.find(path, field, name)?;
        match &self.columns[i] {
            Raw::Num(v) => Ok((v.clone(), self.units[i].clone())),
            Raw::Text(t) => {
                let mut out = Vec::with_capacity(t.len());
                for (row, s) in t.iter().enumerate() {
                    out.push(match s.as_deref().map(str::trim) {
                        None | Some("") => None,
                        Some(s) => Some(s.parse::<f64>().with_context(|| {
                            format!(
                                "{}: row {}, column `{name}`: {s:?} is not a number",
                                path.display(),
                                row + 1
                            )
                        })?),
                    });
                }
                Ok((out, self.units[i].clone()))
            }
        }
    }

    fn text(&self, path: &Path, field: &str, name: &str) -> Result<Vec<Option<String>>> {
        let i = self.find(path, field, name)?;
        Ok(match &self.columns[i] {
            Raw::Text(t) => t.clone(),
            Raw::Num(v) => v.iter().map(|x| x.map(|x| x.to_string())).collect(),
        })
    }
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

impl LogData {
    /// Reads, converts and cleans a log.
    pub fn load(spec: &LogSpec) -> Result<Self> {
        let path = &spec.path;
        let format = match spec.format {
            Some(f) => f,
            None => match path
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase)
                .as_deref()
            {
                Some("csv") => LogFormat::Csv,
                Some("las") => LogFormat::Las,
                Some("parquet") => LogFormat::Parquet,
                _ => bail!(
                    "{}: cannot tell the log format from the extension; set `format`",
                    path.display()
                ),
            },
        };
        let mut null = spec.null_value;
        let raw = match format {
            LogFormat::Csv => read_csv(path)?,
            LogFormat::Las => {
                let (t, las_null) = read_las(path)?;
                null = null.or(las_null);
                t
            }
            LogFormat::Parquet => read_parquet(path)?,
        };
        let c = &spec.columns;
        let unit_of =
            |field: &str, given: &Option<String>, file: Option<String>| -> Result<fn(f64) -> f64> {
                match given.clone().or(file.filter(|u| !u.is_empty())) {
                    Some(u) => to_si(path, field, &u),
                    None => bail!(
                        "{}: no unit for `columns.{field}`: set `units.{field}`",
                        path.display()
                    ),
                }
            };
        let (depth, du) = raw.numbers(path, "depth", &c.depth)?;
        let (wob, wu) = raw.numbers(path, "wob", &c.wob)?;
        let (rpm, ru) = raw.numbers(path, "rotary_speed", &c.rotary_speed)?;
        let fd = unit_of("depth", &spec.units.depth, du)?;
        let fw = unit_of("wob", &spec.units.wob, wu)?;
        let fr = unit_of("rotary_speed", &spec.units.rotary_speed, ru)?;
        let opt_col = |field: &str,
                       name: &Option<String>,
                       unit: &Option<String>|
         -> Result<Option<Converted>> {
            match name {
                None => Ok(None),
                Some(n) => {
                    let (v, u) = raw.numbers(path, field, n)?;
                    Ok(Some((v, unit_of(field, unit, u)?)))
                }
            }
        };
        let rop = opt_col("rop", &c.rop, &spec.units.rop)?;
        let torque = opt_col("torque", &c.torque, &spec.units.torque)?;
        let lith = match &c.lithology {
            Some(n) => Some(raw.text(path, "lithology", n)?),
            None => None,
        };
        let clean = |v: Option<f64>| v.filter(|x| x.is_finite() && Some(*x) != null);
        let mut report = ImportReport {
            rows: raw.rows,
            ..ImportReport::default()
        };
        let mut samples = Vec::new();
        let mut deepest = f64::NEG_INFINITY;
        for i in 0..raw.rows {
            let (Some(d), Some(w), Some(r)) = (clean(depth[i]), clean(wob[i]), clean(rpm[i]))
            else {
                report.null_rows += 1;
                continue;
            };
            let (d, w, r) = (fd(d), fw(w), fr(r));
            if w < spec.off_bottom_below_n {
                report.off_bottom_rows += 1;
                continue;
            }
            if d < deepest {
                report.depth_not_increasing_rows += 1;
                continue;
            }
            if d == deepest {
                report.duplicated_depth_rows += 1;
            }
            deepest = d;
            samples.push(LogSample {
                depth_m: d,
                wob_n: w,
                omega_rad_s: r,
                rop_m_per_h: rop.as_ref().and_then(|(v, f)| clean(v[i]).map(f)),
                torque_n_m: torque.as_ref().and_then(|(v, f)| clean(v[i]).map(f)),
                lithology: lith
                    .as_ref()
                    .and_then(|v| v[i].clone())
                    .filter(|s| !s.is_empty()),
            });
        }
        report.used_rows = samples.len();
        if samples.is_empty() {
            bail!("{}: no usable rows ({report})", path.display());
        }
        Ok(Self {
            path: path.clone(),
            samples,
            report,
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

fn read_csv(path: &Path) -> Result<RawTable> {
    let (names, rows) = crate::well::read_csv_table(path)?;
    let n = names.len();
    let mut cols: Vec<Vec<Option<String>>> = vec![Vec::with_capacity(rows.len()); n];
    for (i, r) in rows.iter().enumerate() {
        if r.len() != n {
            bail!(
                "{}: row {} has {} fields, the header {n}",
                path.display(),
                i + 2,
                r.len()
            );
        }
        for (c, v) in r.iter().enumerate() {
            let v = v.trim();
            cols[c].push(
                (!v.is_empty()
                    && !v.eq_ignore_ascii_case("nan")
                    && !v.eq_ignore_ascii_case("null"))
                .then(|| v.to_owned()),
            );
        }
    }
    Ok(RawTable {
        units: vec![None; n],
        names,
        rows: rows.len(),
        columns: cols.into_iter().map(Raw::Text).collect(),
    })
}

/// Reads LAS 2.0 (unwrapped): curves from ~C, data from ~A, NULL from ~W.
fn read_las(path: &Path) -> Result<(RawTable, Option<f64>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut section = ' ';
    let mut names = Vec::new();
    let mut units = Vec::new();
    let mut null = None;
    let mut values: Vec<f64> = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        if let Some(rest) = t.strip_prefix('~') {
            section = rest.chars().next().unwrap_or(' ').to_ascii_uppercase();
            continue;
        }
        let header_line = || -> Option<(String, String, String)> {
            let (mnem, rest) = t.split_once('.')?;
            let (unit, rest) = rest.split_once(char::is_whitespace).unwrap_or((rest, ""));
            let data = rest.split_once(':').map_or(rest, |x| x.0).trim();
            Some((
                mnem.trim().to_owned(),
                unit.trim().to_owned(),
                data.to_owned(),
            ))
        };
        match section {
            'V' => {
                if let Some((m, _, d)) = header_line() {
                    if m.eq_ignore_ascii_case("WRAP") && d.eq_ignore_ascii_case("YES") {
                        bail!(
                            "{}: wrapped LAS (WRAP YES) is not supported",
                            path.display()
                        );
                    }
                    if m.eq_ignore_ascii_case("VERS") && !d.starts_with('2') {
                        bail!("{}: LAS version {d}: expected 2.0", path.display());
                    }
                }
            }
            'W' => {
                if let Some((m, _, d)) = header_line() {
                    if m.eq_ignore_ascii_case("NULL") {
                        null = d.parse::<f64>().ok();
                    }
                }
            }
            'C' => {
                let (m, u, _) = header_line().with_context(|| {
                    format!("{}: line {}: malformed curve line", path.display(), ln + 1)
                })?;
                names.push(m);
                units.push(Some(u));
            }
            'A' => {
                for tok in t.split_whitespace() {
                    values.push(tok.parse::<f64>().with_context(|| {
                        format!(
                            "{}: line {}: {tok:?} is not a number",
                            path.display(),
                            ln + 1
                        )
                    })?);
                }
            }
            _ => {}
        }
    }
    let n = names.len();
    if n == 0 {
        bail!("{}: no curves in a ~C section", path.display());
    }
    if values.len() % n != 0 {
        bail!(
            "{}: ~A holds {} values, not a multiple of the {n} curves",
            path.display(),
            values.len()
        );
    }
    let rows = values.len() / n;
    let columns = (0..n)
        .map(|c| Raw::Num((0..rows).map(|r| Some(values[r * n + c])).collect()))
        .collect();
    Ok((
        RawTable {
            names,
            units,
            columns,
            rows,
        },
        null,
    ))
}

fn read_parquet(path: &Path) -> Result<RawTable> {
    use polars::prelude::*;
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let df = ParquetReader::new(file)
        .finish()
        .map_err(anyhow::Error::from)
        .with_context(|| format!("{}: not a readable Parquet file", path.display()))?;
    let mut names = Vec::new();
    let mut columns = Vec::new();
    for col in df.columns() {
        names.push(col.name().to_string());
        let s = col.as_materialized_series();
        if s.dtype().is_primitive_numeric() {
            let f = s.cast(&DataType::Float64)?;
            columns.push(Raw::Num(f.f64()?.iter().collect()));
        } else if s.dtype() == &DataType::String {
            columns.push(Raw::Text(
                s.str()?.iter().map(|v| v.map(str::to_owned)).collect(),
            ));
        } else {
            columns.push(Raw::Text(vec![None; s.len()]));
        }
    }
    Ok(RawTable {
        units: vec![None; names.len()],
        names,
        columns,
        rows: df.height(),
    })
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
