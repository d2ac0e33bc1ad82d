//! A Parquet table as the page's JSON: column by column, text columns as a
//! dictionary and codes, numbers to single precision (about 7 significant
//! digits; the linked Parquet file has them all), so a 17,883-sample
//! envelope stays a few megabytes.

use std::fmt::Write as _;

use anyhow::Result;
use polars::prelude::{Column, DataFrame, DataType};

/// Appends `v` as the shortest JSON number that reads back to the same
/// single-precision value (`null` for NaN and infinities).
fn push_number(out: &mut String, v: f64) {
    if !v.is_finite() {
        out.push_str("null");
        return;
    }
    if v.fract() == 0.0 && v.abs() < 1e15 {
        // Whole numbers (depths, counts, ids) exactly, without a point.
        let _ = write!(out, "{v:.0}");
        return;
    }
    let x = v as f32;
    let plain = format!("{x}");
    let exp = format!("{x:e}");
    out.push_str(if exp.len() < plain.len() {
        &exp
    } else {
        &plain
    });
}

/// A JSON string literal.
fn push_string(out: &mut String, s: &str) {
    // serde_json's escaping; a string always serialises.
    out.push_str(&serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into()));
}

/// Appends a comma-separated list of `items`, each written by `each`.
fn push_list<T>(
    out: &mut String,
    items: impl Iterator<Item = T>,
    mut each: impl FnMut(&mut String, T),
) {
    out.push('[');
    for (i, item) in items.enumerate() {
        if i > 0 {
            out.push(',');
        }
        each(out, item);
    }
    out.push(']');
}

/// One column: `{"name", "type": "f"|"b"|"s", "v": [...]}`, or for text
/// `"dict"` (the distinct values, in order of first appearance) and `"v"`
/// the codes into it.
fn push_column(out: &mut String, c: &Column) -> Result<()> {
    out.push_str("{\"name\":");
    push_string(out, c.name().as_str());
    match c.dtype() {
        DataType::Boolean => {
            out.push_str(",\"type\":\"b\",\"v\":");
            push_list(out, c.bool()?.iter(), |o, b| {
                o.push_str(match b {
                    Some(true) => "1",
                    Some(false) => "0",
                    None => "null",
                });
            });
        }
        DataType::String => push_text(out, c)?,
        t if t.is_primitive_numeric() => {
            out.push_str(",\"type\":\"f\",\"v\":");
            let f = c.cast(&DataType::Float64)?;
            push_list(out, f.f64()?.iter(), |o, v| match v {
                Some(v) => push_number(o, v),
                None => o.push_str("null"),
            });
        }
        _ => push_text(out, &c.cast(&DataType::String)?)?,
    }
    out.push('}');
    Ok(())
}

fn push_text(out: &mut String, c: &Column) -> Result<()> {
    let mut dict: Vec<&str> = Vec::new();
    let mut index = std::collections::HashMap::new();
    let codes: Vec<Option<usize>> = c
        .str()?
        .iter()
        .map(|s| {
            s.map(|s| {
                *index.entry(s).or_insert_with(|| {
                    dict.push(s);
                    dict.len() - 1
                })
            })
        })
        .collect();
    out.push_str(",\"type\":\"s\",\"dict\":");
    push_list(out, dict.iter(), |o, s| push_string(o, s));
    out.push_str(",\"v\":");
    push_list(out, codes.into_iter(), |o, c| match c {
        Some(c) => {
            let _ = write!(o, "{c}");
        }
        None => o.push_str("null"),
    });
    Ok(())
}

/// A table: `{"file", "rows", "of", "columns": [...]}`, `of` the rows of
/// the file (more than `rows` where the page holds a thinned table).
pub(super) fn table_json(file: &str, df: &DataFrame, of: usize) -> Result<String> {
    let mut out = String::with_capacity(df.height() * df.width() * 8 + 64);
    out.push_str("{\"file\":");
    push_string(&mut out, file);
    let _ = write!(out, ",\"rows\":{},\"of\":{of},\"columns\":[", df.height());
    for (i, c) in df.columns().iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        push_column(&mut out, c)?;
    }
    out.push_str("]}");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use polars::prelude::*;

    fn number(v: f64) -> String {
        let mut s = String::new();
        push_number(&mut s, v);
        s
    }

    #[test]
    fn numbers_keep_seven_significant_digits_in_few_characters() {
        assert_eq!(number(1800.0), "1800");
        assert_eq!(number(f64::NAN), "null");
        for v in [132.211_734_5, 4.443_565e-3, 1.09e7 + 0.5, -2.5e-12, 0.1] {
            let back: f64 = number(v).parse().unwrap();
            assert!((back - v).abs() <= 1e-7 * v.abs(), "{v} -> {back}");
            assert!(number(v).len() <= 14, "{}", number(v));
        }
    }

    #[test]
    fn a_table_reads_back_as_json_with_its_text_as_a_dictionary() {
        let df = df!(
            "case_id" => [0u64, 1, 2],
            "regime" => [Some("normal"), None, Some("normal")],
            "stable" => [Some(true), Some(false), None],
            "x_m" => [1.5f64, f64::INFINITY, 2.0e-3],
        )
        .unwrap();
        let v: serde_json::Value =
            serde_json::from_str(&table_json("t.parquet", &df, 3).unwrap()).unwrap();
        assert_eq!(v["rows"], 3);
        assert_eq!(v["columns"][0]["v"], serde_json::json!([0, 1, 2]));
        assert_eq!(v["columns"][1]["dict"], serde_json::json!(["normal"]));
        assert_eq!(v["columns"][1]["v"], serde_json::json!([0, null, 0]));
        assert_eq!(v["columns"][2]["v"], serde_json::json!([1, 0, null]));
        assert_eq!(v["columns"][3]["v"], serde_json::json!([1.5, null, 0.002]));
    }
}
