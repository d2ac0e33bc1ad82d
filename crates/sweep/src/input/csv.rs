//! The one CSV reader, for drilling logs, well intervals and labels: the
//! `csv` crate (quoted fields, quoted line breaks, `#` comment lines), a
//! byte-order mark dropped, and a file that is not UTF-8 read as Latin-1
//! (as rigs' spreadsheets write it), with what was done reported.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// How the bytes of a CSV file were decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decoding {
    /// UTF-8.
    Utf8,
    /// UTF-8 after a byte-order mark (dropped).
    Utf8WithBom,
    /// Not valid UTF-8: read as Latin-1 (ISO 8859-1), every byte one character.
    Latin1,
}

impl Decoding {
    /// A note for the import report, or None for plain UTF-8.
    pub fn note(self) -> Option<&'static str> {
        match self {
            Self::Utf8 => None,
            Self::Utf8WithBom => Some("UTF-8 byte-order mark dropped"),
            Self::Latin1 => Some("not valid UTF-8: read as Latin-1"),
        }
    }
}

/// One data row and the line of the file it starts on (1-based).
#[derive(Debug, Clone)]
pub struct CsvRow {
    /// Line of the file, 1-based.
    pub line: u64,
    /// Fields, trimmed.
    pub fields: Vec<String>,
}

/// A CSV file: header and rows.
#[derive(Debug, Clone)]
pub struct CsvTable {
    /// The file.
    pub path: PathBuf,
    /// Column names, trimmed.
    pub header: Vec<String>,
    /// Data rows.
    pub rows: Vec<CsvRow>,
    /// How the bytes were decoded.
    pub decoding: Decoding,
}

/// Decodes file bytes: UTF-8 (a byte-order mark dropped) or else Latin-1.
pub fn decode_text(bytes: Vec<u8>) -> (String, Decoding) {
    let (bytes, bom) = match bytes.strip_prefix(b"\xEF\xBB\xBF") {
        Some(rest) => (rest.to_vec(), true),
        None => (bytes, false),
    };
    match String::from_utf8(bytes) {
        Ok(s) if bom => (s, Decoding::Utf8WithBom),
        Ok(s) => (s, Decoding::Utf8),
        Err(e) => (
            e.into_bytes().iter().map(|&b| char::from(b)).collect(),
            Decoding::Latin1,
        ),
    }
}

/// Reads a text file as [`decode_text`] does.
pub fn read_text(path: &Path) -> Result<(String, Decoding)> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(decode_text(bytes))
}

impl CsvTable {
    /// Reads a CSV file with a header row. Rows must have the header's
    /// number of fields.
    pub fn read(path: &Path) -> Result<Self> {
        let (text, decoding) = read_text(path)?;
        let mut r = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .flexible(true)
            .from_reader(text.as_bytes());
        let header: Vec<String> = r
            .headers()
            .with_context(|| format!("{}: cannot read the header row", path.display()))?
            .iter()
            .map(str::to_owned)
            .collect();
        if header.iter().all(String::is_empty) {
            bail!("{}: empty file (no header row)", path.display());
        }
        let mut rows = Vec::new();
        for rec in r.records() {
            let rec = rec.with_context(|| format!("{}: not valid CSV", path.display()))?;
            let line = rec.position().map_or(0, |p| p.line());
            if rec.iter().all(str::is_empty) {
                continue;
            }
            if rec.len() != header.len() {
                bail!(
                    "{}: line {line} has {} fields, the header {}",
                    path.display(),
                    rec.len(),
                    header.len()
                );
            }
            rows.push(CsvRow {
                line,
                fields: rec.iter().map(str::to_owned).collect(),
            });
        }
        Ok(Self {
            path: path.to_owned(),
            header,
            rows,
            decoding,
        })
    }

    /// The index of a required column.
    pub fn column(&self, name: &str) -> Result<usize> {
        self.header.iter().position(|h| h == name).with_context(|| {
            format!(
                "{}: missing column `{name}` (columns: {})",
                self.path.display(),
                self.header.join(", ")
            )
        })
    }

    /// The index of an optional column.
    pub fn optional_column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The number in column `col` of `row`.
    pub fn number(&self, row: &CsvRow, col: usize) -> Result<f64> {
        let s = &row.fields[col];
        s.parse::<f64>().with_context(|| {
            format!(
                "{}: line {}, column `{}`: {s:?} is not a number",
                self.path.display(),
                row.line,
                self.header[col]
            )
        })
    }

    /// The number in an optional column; None where the column is absent
    /// or the field empty.
    pub fn optional_number(&self, row: &CsvRow, col: Option<usize>) -> Result<Option<f64>> {
        match col {
            Some(c) if !row.fields[c].is_empty() => Ok(Some(self.number(row, c)?)),
            _ => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(bytes: &[u8]) -> CsvTable {
        let dir = std::env::temp_dir().join(format!("drillsweep-csv-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(format!("t{}.csv", bytes.len()));
        std::fs::write(&p, bytes).unwrap();
        let t = CsvTable::read(&p).unwrap();
        std::fs::remove_file(&p).ok();
        t
    }

    #[test]
    fn bom_quotes_comments_and_latin1() {
        let t =
            table(b"\xEF\xBB\xBFdepth_m,name\n# a comment\n1,\"a, b\"\n2,\"two\nlines\"\n3,c\n");
        assert_eq!(t.decoding, Decoding::Utf8WithBom);
        assert_eq!(t.header, ["depth_m", "name"]);
        assert_eq!(t.rows.len(), 3);
        assert_eq!(t.rows[0].fields[1], "a, b");
        assert_eq!(t.rows[1].fields[1], "two\nlines");
        // The row after the two-line field starts on line 6.
        assert_eq!(t.rows[2].line, 6);
        let l = table(b"# caf\xE9\ndepth_m\n5\n");
        assert_eq!(l.decoding, Decoding::Latin1);
        assert_eq!(l.number(&l.rows[0], 0).unwrap(), 5.0);
    }
}
