//! The table every log format is read into before the mapped columns are
//! taken from it.

use std::path::Path;

use anyhow::{Context, Result};

/// A raw column: numbers (None for null) or text.
pub enum Raw {
    /// Numbers (None for null).
    Num(Vec<Option<f64>>),
    /// Text (None for null).
    Text(Vec<Option<String>>),
}

pub struct RawTable {
    /// Column names (CSV header, LAS mnemonics, Parquet columns).
    pub names: Vec<String>,
    /// Units the file gives (LAS ~C), per column.
    pub units: Vec<Option<String>>,
    /// The columns.
    pub columns: Vec<Raw>,
    /// Data rows.
    pub rows: usize,
    /// The line of the file each row starts on, where the format has lines
    /// of its own (CSV); messages name data rows otherwise.
    pub row_lines: Option<Vec<u64>>,
}

impl RawTable {
    /// Where row `row` (0-based) is, for messages: its line, or its place
    /// among the data rows.
    pub fn where_is(&self, row: usize) -> String {
        match &self.row_lines {
            Some(l) => format!("line {}", l[row]),
            None => format!("data row {}", row + 1),
        }
    }

    /// The index of the column `name`, mapped as `columns.<field>`.
    pub fn find(&self, path: &Path, field: &str, name: &str) -> Result<usize> {
        self.names.iter().position(|n| n == name).with_context(|| {
            format!(
                "{}: column `{name}` mapped as `columns.{field}` is not in the file (it has: {})",
                path.display(),
                self.names.join(", ")
            )
        })
    }

    /// A numeric column (text parsed) and the unit the file gives it.
    pub fn numbers(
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
                                "{}: {}, column `{name}`: {s:?} is not a number",
                                path.display(),
                                self.where_is(row)
                            )
                        })?),
                    });
                }
                Ok((out, self.units[i].clone()))
            }
        }
    }

    /// A text column.
    pub fn text(&self, path: &Path, field: &str, name: &str) -> Result<Vec<Option<String>>> {
        let i = self.find(path, field, name)?;
        Ok(match &self.columns[i] {
            Raw::Text(t) => t.clone(),
            Raw::Num(v) => v.iter().map(|x| x.map(|x| x.to_string())).collect(),
        })
    }
}
