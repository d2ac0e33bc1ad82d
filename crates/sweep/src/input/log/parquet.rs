//! Parquet logs: numeric columns as numbers, text columns as text.

use std::path::Path;

use anyhow::{Context, Result};
use polars::prelude::*;

use crate::input::log::raw::{Raw, RawTable};

/// Reads a Parquet log.
pub fn read(path: &Path) -> Result<RawTable> {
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
        row_lines: None,
    })
}
