//! A CSV log read as it is written (`envelope --follow`): the rows
//! appended since the last look, each cleaned by the same rules as a
//! whole file ([`Cleaner`]) and converted by the same mapping.
//!
//! What a live feed does, and what is done about it:
//!
//! - a half-written last line: kept back until its line ends (a row is
//!   read once its newline is written);
//! - a pause of the writer: nothing new, nothing said;
//! - a row with a null, unparsable or off-bottom value, or a depth that
//!   goes back: [`LiveRow::Skipped`], with the reason;
//! - the file replaced (another file renamed over it) or truncated:
//!   [`LiveRow::Replaced`], and it is read again from its head (its header
//!   first);
//! - the file missing for a moment (between a removal and a new file):
//!   waited for.
//!
//! A live CSV has one row per line (a quoted field holding a line break
//! would be cut at it) and the header as its first line that is neither
//! empty nor a `#` comment. LAS and Parquet logs are refused: a LAS file's
//! ~A section could be appended, but its ~W header's STOP depth would then
//! lie; Parquet files are written whole.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::os::unix::fs::MetadataExt;

use anyhow::{Context, Result, bail};

use super::raw::{Raw, RawTable};
use super::{Cleaner, Kept, LogFormat, LogSample, LogSpec, Mapped};

/// One row of a live log, or what happened to the file.
#[derive(Debug, Clone, PartialEq)]
pub enum LiveRow {
    /// A used row: its line (1-based) and its values in SI; whether it
    /// repeats the previous row's depth (the depth's sample is then the
    /// median of its rows, as in a whole file).
    Sample {
        /// Line of the file, 1-based.
        line: u64,
        /// The row in SI.
        sample: LogSample,
        /// Whether it repeats the previous row's depth.
        duplicated: bool,
    },
    /// A row dropped, and why.
    Skipped {
        /// Line of the file, 1-based.
        line: u64,
        /// Why, in words.
        reason: String,
    },
    /// The file was replaced or truncated: what follows is read from its
    /// head.
    Replaced {
        /// What was seen.
        reason: String,
    },
}

/// A CSV log followed as it grows.
pub struct LiveCsv {
    spec: LogSpec,
    file: Option<(File, (u64, u64))>,
    offset: u64,
    pending: Vec<u8>,
    header: Option<Vec<String>>,
    line: u64,
    cleaner: Cleaner,
}

impl LiveCsv {
    /// A follower of the log `spec` from its head (the file need not
    /// exist yet); refused for a format that cannot be followed.
    pub fn new(spec: &LogSpec) -> Result<Self> {
        let format = LogFormat::of(spec)?;
        if format != LogFormat::Csv {
            bail!(
                "{}: --follow reads a CSV log as it is written; a {} log cannot be followed (a LAS file's header gives its last depth, a Parquet file is written whole)",
                spec.path.display(),
                match format {
                    LogFormat::Las => "LAS",
                    _ => "Parquet",
                }
            );
        }
        Ok(Self {
            spec: spec.clone(),
            file: None,
            offset: 0,
            pending: Vec::new(),
            header: None,
            line: 0,
            cleaner: Cleaner::new(spec.null_value, spec.off_bottom_below_n),
        })
    }

    /// The log's off-bottom threshold, N.
    pub fn off_bottom_below_n(&self) -> f64 {
        self.spec.off_bottom_below_n
    }

    /// The log's file.
    pub fn path(&self) -> &std::path::Path {
        &self.spec.path
    }

    fn restart(&mut self) {
        self.file = None;
        self.offset = 0;
        self.pending.clear();
        self.header = None;
        self.line = 0;
        self.cleaner = Cleaner::new(self.spec.null_value, self.spec.off_bottom_below_n);
    }

    /// The rows whose lines were completed since the last call. Fails only
    /// on what following cannot go past: a header without the mapped
    /// columns, an unknown unit, a read error.
    pub fn poll(&mut self) -> Result<Vec<LiveRow>> {
        let path = self.spec.path.clone();
        let mut out = Vec::new();
        let Ok(meta) = std::fs::metadata(&path) else {
            // Removed, perhaps to be replaced: wait for it.
            return Ok(out);
        };
        let id = (meta.dev(), meta.ino());
        if let Some((_, old)) = &self.file {
            let reason = if *old != id {
                Some("the file was replaced")
            } else if meta.len() < self.offset {
                Some("the file was truncated")
            } else {
                None
            };
            if let Some(r) = reason {
                self.restart();
                out.push(LiveRow::Replaced {
                    reason: format!("{}: {r}; reading it again from its head", path.display()),
                });
            }
        }
        if self.file.is_none() {
            let f = File::open(&path).with_context(|| format!("cannot open {}", path.display()))?;
            self.file = Some((f, id));
        }
        let (f, _) = self.file.as_mut().expect("opened above");
        f.seek(SeekFrom::Start(self.offset))?;
        let n = f
            .read_to_end(&mut self.pending)
            .with_context(|| format!("cannot read {}", path.display()))?;
        self.offset += n as u64;
        let Some(end) = self.pending.iter().rposition(|&b| b == b'\n') else {
            return Ok(out);
        };
        let complete: Vec<u8> = self.pending.drain(..=end).collect();
        // Every piece before the last newline is a whole line.
        for raw in complete[..end].split(|&b| b == b'\n') {
            self.line += 1;
            self.take_line(raw, &mut out)?;
        }
        Ok(out)
    }

    fn take_line(&mut self, raw: &[u8], out: &mut Vec<LiveRow>) -> Result<()> {
        let path = self.spec.path.clone();
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let raw = if self.line == 1 {
            raw.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(raw)
        } else {
            raw
        };
        let (text, _) = crate::input::csv::decode_text(raw.to_vec());
        if text.trim().is_empty() || text.trim_start().starts_with('#') {
            return Ok(());
        }
        let fields: Vec<String> = match csv::ReaderBuilder::new()
            .has_headers(false)
            .from_reader(text.as_bytes())
            .records()
            .next()
        {
            Some(Ok(r)) => r.iter().map(|f| f.trim().to_owned()).collect(),
            Some(Err(e)) => {
                out.push(LiveRow::Skipped {
                    line: self.line,
                    reason: format!("not a CSV row: {e}"),
                });
                return Ok(());
            }
            None => return Ok(()),
        };
        let Some(header) = &self.header else {
            // The header: the mapped columns must be in it.
            let empty = self.table(&fields, None);
            Mapped::from_raw(&self.spec, &empty)
                .with_context(|| format!("{}: line {}, the header", path.display(), self.line))?;
            self.header = Some(fields);
            return Ok(());
        };
        if fields.len() != header.len() {
            out.push(LiveRow::Skipped {
                line: self.line,
                reason: format!("{} fields, the header has {}", fields.len(), header.len()),
            });
            return Ok(());
        }
        let table = self.table(header, Some(fields));
        let mapped = match Mapped::from_raw(&self.spec, &table) {
            Ok(m) => m,
            Err(e) => {
                out.push(LiveRow::Skipped {
                    line: self.line,
                    reason: format!("{e:#}"),
                });
                return Ok(());
            }
        };
        let kept = self.cleaner.take(&mapped, 0);
        out.push(match kept {
            Kept::Used(sample, duplicated) => LiveRow::Sample {
                line: self.line,
                sample,
                duplicated,
            },
            other => LiveRow::Skipped {
                line: self.line,
                reason: other
                    .reason(self.spec.off_bottom_below_n)
                    .unwrap_or_default(),
            },
        });
        Ok(())
    }

    /// A raw table of the header and at most one row.
    fn table(&self, names: &[String], row: Option<Vec<String>>) -> RawTable {
        let n = names.len();
        let rows = usize::from(row.is_some());
        let columns = match row {
            Some(r) => r
                .into_iter()
                .map(|v| {
                    let null = v.is_empty()
                        || v.eq_ignore_ascii_case("nan")
                        || v.eq_ignore_ascii_case("null");
                    Raw::Text(vec![(!null).then_some(v)])
                })
                .collect(),
            None => (0..n).map(|_| Raw::Text(vec![])).collect(),
        };
        RawTable {
            names: names.to_vec(),
            units: vec![None; n],
            columns,
            rows,
            row_lines: Some(vec![self.line; rows]),
        }
    }
}
