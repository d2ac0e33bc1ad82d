//! CSV logs, through the one CSV reader ([`crate::input::csv`]).

use std::path::Path;

use anyhow::Result;

use crate::input::csv::{CsvTable, Decoding};
use crate::input::log::raw::{Raw, RawTable};

/// Reads a CSV log: every column as text, `nan`, `null` and empty fields
/// as nulls.
pub fn read(path: &Path) -> Result<(RawTable, Decoding)> {
    let t = CsvTable::read(path)?;
    let n = t.header.len();
    let mut cols: Vec<Vec<Option<String>>> = vec![Vec::with_capacity(t.rows.len()); n];
    for r in &t.rows {
        for (c, v) in r.fields.iter().enumerate() {
            let null =
                v.is_empty() || v.eq_ignore_ascii_case("nan") || v.eq_ignore_ascii_case("null");
            cols[c].push((!null).then(|| v.clone()));
        }
    }
    Ok((
        RawTable {
            units: vec![None; n],
            rows: t.rows.len(),
            row_lines: Some(t.rows.iter().map(|r| r.line).collect()),
            names: t.header,
            columns: cols.into_iter().map(Raw::Text).collect(),
        },
        t.decoding,
    ))
}
