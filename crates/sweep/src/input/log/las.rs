//! LAS 2.0 logs: curves from ~C (mnemonic and unit), data from ~A, NULL
//! from ~W. Wrapped files (`WRAP. YES`, one depth step over several lines)
//! read the same as unwrapped ones: the data section is taken as one stream
//! of numbers, cut into rows of as many values as there are curves.
//!
//! The maintained crate `las_rs` 0.2.1 was tried on the shipped test log
//! and a wrapped copy of it, and read both correctly; but it turns a file
//! without its ~A section into empty curves, a short last row and a
//! non-number into NaN, all without a word, where this reader names the
//! file and the line (docs/sweeps.md, "Drilling logs"). So this reader stays.

use std::path::Path;

use anyhow::{Context, Result, bail};

use crate::input::csv::{Decoding, read_text};
use crate::input::log::raw::{Raw, RawTable};

/// One header line of a ~V, ~W or ~C section: `MNEM.UNIT DATA : DESCRIPTION`.
fn header_line(t: &str) -> Option<(String, String, String)> {
    let (mnem, rest) = t.split_once('.')?;
    let (unit, rest) = rest.split_once(char::is_whitespace).unwrap_or((rest, ""));
    let data = rest.split_once(':').map_or(rest, |x| x.0).trim();
    Some((
        mnem.trim().to_owned(),
        unit.trim().to_owned(),
        data.to_owned(),
    ))
}

/// Reads a LAS 2.0 file; returns the table, the file's NULL value and how
/// its bytes were decoded.
pub fn read(path: &Path) -> Result<(RawTable, Option<f64>, Decoding)> {
    let (text, decoding) = read_text(path)?;
    let mut section = ' ';
    let mut seen_data = false;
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
            seen_data |= section == 'A';
            continue;
        }
        match section {
            'V' => {
                if let Some((m, _, d)) = header_line(t) {
                    if m.eq_ignore_ascii_case("VERS") && !d.starts_with('2') {
                        bail!("{}: LAS version {d}: expected 2.0", path.display());
                    }
                }
            }
            'W' => {
                if let Some((m, _, d)) = header_line(t) {
                    if m.eq_ignore_ascii_case("NULL") {
                        null = d.parse::<f64>().ok();
                    }
                }
            }
            'C' => {
                let (m, u, _) = header_line(t).with_context(|| {
                    format!(
                        "{}: line {}: malformed curve line (expected MNEMONIC.UNIT : description)",
                        path.display(),
                        ln + 1
                    )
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
    if !seen_data {
        bail!(
            "{}: no ~A (data) section: the file has headers only",
            path.display()
        );
    }
    if values.is_empty() {
        bail!("{}: the ~A section holds no data", path.display());
    }
    if values.len() % n != 0 {
        bail!(
            "{}: ~A holds {} values, not a multiple of the {n} curves (a short or cut last row?)",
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
            row_lines: None,
        },
        null,
        decoding,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_str(text: &str) -> Result<(RawTable, Option<f64>, Decoding)> {
        let dir = std::env::temp_dir().join(format!("drillsweep-las-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(format!("t{}.las", text.len()));
        std::fs::write(&p, text).unwrap();
        let r = read(&p);
        std::fs::remove_file(&p).ok();
        r
    }

    const HEAD: &str = "~V\n VERS. 2.0 :\n WRAP. {wrap} :\n~W\n NULL. -999.25 :\n~C\n DEPT.M :\n WOB.KLBF :\n RPM.RPM :\n";

    #[test]
    fn wrapped_and_unwrapped_read_the_same() {
        let flat = HEAD.replace("{wrap}", "NO") + "~A\n1500 4.4 163\n1501 -999.25 164\n";
        let wrapped = HEAD.replace("{wrap}", "YES") + "~A\n1500\n 4.4 163\n1501\n -999.25\n 164\n";
        let (a, na, _) = read_str(&flat).unwrap();
        let (b, nb, _) = read_str(&wrapped).unwrap();
        assert_eq!((a.rows, na), (2, Some(-999.25)));
        assert_eq!((b.rows, nb), (2, Some(-999.25)));
        for (x, y) in a.columns.iter().zip(&b.columns) {
            match (x, y) {
                (Raw::Num(x), Raw::Num(y)) => assert_eq!(x, y),
                _ => panic!("LAS columns are numeric"),
            }
        }
        assert_eq!(a.units[1].as_deref(), Some("KLBF"));
    }

    #[test]
    fn missing_or_short_data_is_named() {
        let e = read_str(&HEAD.replace("{wrap}", "NO")).err().unwrap();
        assert!(e.to_string().contains("no ~A"), "{e}");
        let short = HEAD.replace("{wrap}", "NO") + "~A\n1500 4.4 163\n1501 4.4\n";
        let e = read_str(&short).err().unwrap();
        assert!(e.to_string().contains("not a multiple"), "{e}");
    }
}
