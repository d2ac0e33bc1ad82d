//! The tables: rows of `cases.parquet` and `maxima.parquet`, and their
//! Parquet files (zstd for the results, uncompressed for a run's
//! intermediate chunks). Every file is written to a temporary name and
//! renamed when complete, so a partial file never looks whole.

use std::fs::File;
use std::io::{BufWriter, Write};

use rayon::prelude::*;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use drillsweep_model::census::{Attractor, Census, StartKind};
use drillsweep_model::units::rad_s_to_rpm;
use drillsweep_model::{AttractorKind, Regime, Summary};
use polars::prelude::*;

use crate::case::CaseRow;

/// One row of `maxima.parquet`.
#[derive(Debug, Clone, Copy)]
pub struct MaxRow {
    /// Case id.
    pub case_id: u64,
    /// Depth, m.
    pub depth_m: f64,
    /// Direction.
    pub direction: &'static str,
    /// Value of the maximum, m.
    pub x_max_m: f64,
    /// Its time, s.
    pub t_s: f64,
}

fn col<T>(name: &str, v: Vec<T>) -> Column
where
    Series: NamedFrom<Vec<T>, [T]>,
{
    Column::new(name.into(), v)
}

/// A column of `f` of each item.
pub fn column_of<I, T>(
    name: &str,
    items: impl IntoIterator<Item = I>,
    f: impl FnMut(I) -> T,
) -> Column
where
    Series: NamedFrom<Vec<T>, [T]>,
{
    col(name, items.into_iter().map(f).collect())
}

/// One value per row.
fn per_row<T>(rows: &[CaseRow], f: impl Fn(&CaseRow) -> T) -> Vec<T> {
    rows.iter().map(f).collect()
}

/// One value per row where `f` gives one: null on error rows and wherever
/// `f` gives none.
fn per_summary<T>(rows: &[CaseRow], f: impl Fn(&Summary) -> Option<T>) -> Vec<Option<T>> {
    rows.iter()
        .map(|r| r.result.as_ref().ok().and_then(&f))
        .collect()
}

/// The column of the cases table with each row's refinement level (0: the
/// grid's own points; `[grid] refine`).
pub const REFINE_LEVEL: &str = "refine_level";

/// The column of an envelope shard's tables with each row's pair (its
/// stretch, along a well) in the whole job; `drillsweep merge` sorts by it
/// and drops it.
pub const PAIR_INDEX: &str = "pair_index";

/// Builds the cases frame. `extra` names the extra axis columns; `well`
/// adds the measured columns of a depth sweep.
pub fn cases_frame(
    rows: &[CaseRow],
    extra: &[String],
    well: bool,
    census: bool,
) -> Result<DataFrame> {
    let ok = |f: fn(&Summary) -> f64| per_summary(rows, move |s| Some(f(s)));
    let oku = |f: fn(&Summary) -> u64| per_summary(rows, move |s| Some(f(s)));
    let okb = |f: fn(&Summary) -> bool| per_summary(rows, move |s| Some(f(s)));
    let input = |f: fn(&CaseRow) -> f64| per_row(rows, f);
    let mut cols = vec![
        col("case_id", per_row(rows, |r| r.input.id)),
        col("depth_m", input(|r| r.input.params.operating.depth_m)),
        col(
            "lithology",
            per_row(rows, |r| r.input.params.formation.lithology.clone()),
        ),
        col(
            "omega_mr_rpm",
            input(|r| rad_s_to_rpm(r.input.params.operating.omega_mr_rad_s)),
        ),
        col("f_b_n", input(|r| r.input.params.operating.f_b_n)),
        col(
            "k_c_n_per_m",
            input(|r| r.input.params.formation.k_c_n_per_m),
        ),
    ];
    for (k, name) in extra.iter().enumerate() {
        if name == REFINE_LEVEL {
            cols.push(col(name, per_row(rows, |r| r.input.extra[k] as u32)));
        } else {
            cols.push(col(name, per_row(rows, |r| r.input.extra[k])));
        }
    }
    if well {
        fn at(r: &CaseRow) -> Option<&crate::input::well::WellPoint> {
            r.input.well.as_ref()
        }
        cols.push(col(
            "measured_rop_m_per_h",
            per_row(rows, |r| at(r).and_then(|p| p.measured_rop_m_per_h)),
        ));
        cols.push(col(
            "measured_torque_n_m",
            per_row(rows, |r| at(r).and_then(|p| p.measured_torque_n_m)),
        ));
        cols.push(col(
            "log_samples",
            per_row(rows, |r| at(r).and_then(|p| p.log_samples)),
        ));
        cols.push(col(
            "label",
            per_row(rows, |r| {
                at(r).and_then(|p| p.label).map(|l| l.as_str().to_owned())
            }),
        ));
    }
    cols.extend([
        col(
            "direction",
            per_row(rows, |r| r.input.direction.as_str().to_owned()),
        ),
        col(
            "status",
            per_row(rows, |r| {
                if r.result.is_ok() { "ok" } else { "error" }.to_owned()
            }),
        ),
        col("error", per_row(rows, |r| r.result.as_ref().err().cloned())),
        col(
            "regime",
            per_summary(rows, |s| Some(s.regime.as_str().to_owned())),
        ),
        col(
            "settled",
            per_summary(rows, |s| {
                (s.settling.kind != AttractorKind::NotJudged).then(|| s.settling.kind.is_settled())
            }),
        ),
        col(
            "attractor_kind",
            per_summary(rows, |s| Some(s.settling.kind.name())),
        ),
        col(
            "settle_time_s",
            per_summary(rows, |s| s.settling.settle_time_s),
        ),
        col("period_s", per_summary(rows, |s| s.settling.period_s)),
        col(
            "section_returns",
            per_summary(rows, |s| Some(s.settling.returns)),
        ),
        col(
            "lyapunov_per_s",
            per_summary(rows, |s| s.settling.lyapunov_per_s),
        ),
        col(
            "persistent_regime",
            per_summary(rows, |s| s.settling.persistent.map(|p| p.regime.as_str())),
        ),
        col(
            "persistent_s",
            per_summary(rows, |s| s.settling.persistent.map(|p| p.seen_s)),
        ),
        col("window_from_s", ok(|s| s.settling.window_from_s)),
        col("window_to_s", ok(|s| s.settling.window_to_s)),
        col(
            "rotation_stable",
            per_summary(rows, |s| s.rotation.map(|r| r.stable)),
        ),
        col(
            "rotation_max_multiplier",
            per_summary(rows, |s| s.rotation.map(|r| r.max_multiplier)),
        ),
        col("stick", okb(|s| s.stick)),
        col("bounce", okb(|s| s.bounce)),
        col("stick_fraction", ok(|s| s.stick_fraction)),
        col("bounce_fraction", ok(|s| s.bounce_fraction)),
        col("ssi", ok(|s| s.ssi)),
        col("bit_speed_min_rad_s", ok(|s| s.bit_speed_min_rad_s)),
        col("bit_speed_max_rad_s", ok(|s| s.bit_speed_max_rad_s)),
        col("bit_speed_mean_rad_s", ok(|s| s.bit_speed_mean_rad_s)),
        col(
            "x_max_min_m",
            per_summary(rows, |s| s.x_max_m.iter().copied().reduce(f64::min)),
        ),
        col(
            "x_max_max_m",
            per_summary(rows, |s| s.x_max_m.iter().copied().reduce(f64::max)),
        ),
        col(
            "n_x_max",
            per_summary(rows, |s| Some(s.x_max_m.len() as u32)),
        ),
        col("min_gap_m", ok(|s| s.min_gap_m)),
        col("wob_mean_n", ok(|s| s.wob_mean_n)),
        col("tob_mean_n_m", ok(|s| s.tob_mean_n_m)),
        col("rop_m_per_h", ok(|s| s.rop_m_per_h)),
        col("rop_nominal_m_per_h", ok(|s| s.rop_nominal_m_per_h)),
        col("mse_pa", per_summary(rows, |s| s.mse_pa)),
        col("stick_events", oku(|s| s.stick_events)),
        col("contact_losses", oku(|s| s.contact_losses)),
        col("steps", oku(|s| s.stats.steps)),
        col("rejected_steps", oku(|s| s.stats.rejected)),
        col("rhs_evals", oku(|s| s.stats.rhs_evals)),
        col("jac_evals", oku(|s| s.stats.jac_evals)),
        col("final_x_m", ok(|s| s.final_state.x_m)),
        col("final_v_m_s", ok(|s| s.final_state.v_m_s)),
        col("final_twist_rad", ok(|s| s.final_state.twist_rad)),
        col("final_phi_dot_rad_s", ok(|s| s.final_state.phi_dot_rad_s)),
        col("final_phi_mr_rad", ok(|s| s.final_state.phi_mr_rad)),
    ]);
    if census {
        cols.extend(census_columns(rows));
    }
    cols.push(col("wall_ms", input(|r| r.wall_ms)));
    Ok(DataFrame::new(rows.len(), cols)?)
}

/// The census columns of `cases.parquet` (null where the case failed).
fn census_columns(rows: &[CaseRow]) -> Vec<Column> {
    let of = |f: &dyn Fn(&Census) -> Option<String>| -> Vec<Option<String>> {
        rows.iter().map(|r| r.census.as_ref().and_then(f)).collect()
    };
    let regime = |r: Option<Regime>| r.map(|r| r.as_str().to_owned());
    vec![
        col(
            "n_attractors",
            per_row(rows, |r| {
                r.census.as_ref().map(|c| c.attractors.len() as u32)
            }),
        ),
        col(
            "multistable",
            per_row(rows, |r| r.census.as_ref().map(Census::multistable)),
        ),
        col(
            "stick_slip_basin_fraction",
            per_row(rows, |r| {
                r.census
                    .as_ref()
                    .and_then(Census::stick_slip_basin_fraction)
            }),
        ),
        col(
            "bit_bounce_basin_fraction",
            per_row(rows, |r| {
                r.census
                    .as_ref()
                    .and_then(Census::bit_bounce_basin_fraction)
            }),
        ),
        col(
            "regime_from_rest",
            of(&|c| regime(c.regime_from(StartKind::Rest))),
        ),
        col(
            "regime_from_rotating",
            of(&|c| regime(c.regime_from(StartKind::Rotating))),
        ),
        col("worst_regime", of(&|c| regime(c.worst_regime()))),
        col(
            "persistent_from_rest",
            of(&|c| regime(c.persistent_from(StartKind::Rest).map(|p| p.regime))),
        ),
        col(
            "persistent_from_rest_s",
            per_row(rows, |r| {
                r.census
                    .as_ref()
                    .and_then(|c| c.persistent_from(StartKind::Rest))
                    .map(|p| p.seen_s)
            }),
        ),
        col(
            "persistent_starts",
            per_row(rows, |r| {
                r.census
                    .as_ref()
                    .map(|c| c.starts.iter().filter(|s| s.persistent.is_some()).count() as u32)
            }),
        ),
        col(
            "census_starts_stopped_early",
            per_row(rows, |r| {
                r.census
                    .as_ref()
                    .map(|c| c.starts.iter().filter(|s| s.early).count() as u32)
            }),
        ),
    ]
}

/// One row per attractor of every census: `attractors.parquet`.
pub fn attractors_frame(rows: &[CaseRow]) -> Result<DataFrame> {
    let all: Vec<(u64, &Census, usize)> = rows
        .iter()
        .filter_map(|r| r.census.as_ref().map(|c| (r.input.id, c)))
        .flat_map(|(id, c)| (0..c.attractors.len()).map(move |i| (id, c, i)))
        .collect();
    let branch: Vec<Option<u64>> = rows
        .iter()
        .filter(|r| r.census.is_some())
        .flat_map(|r| {
            let n = r.census.as_ref().map_or(0, |c| c.attractors.len());
            (0..n).map(move |i| r.branches.as_ref().map(|b| b[i]))
        })
        .collect();
    let a = |f: &dyn Fn(&Attractor) -> f64| -> Vec<f64> {
        all.iter().map(|(_, c, i)| f(&c.attractors[*i])).collect()
    };
    let x_range = |s: &Summary, hi: bool| {
        let it = s.x_max_m.iter().copied();
        if hi {
            it.reduce(f64::max)
        } else {
            it.reduce(f64::min)
        }
    };
    Ok(DataFrame::new(
        all.len(),
        vec![
            column_of("case_id", &all, |(id, _, _)| *id),
            column_of("attractor_id", &all, |(_, c, i)| c.attractors[*i].id),
            col("branch_id", branch),
            column_of("reached_from_previous_depth", &all, |(_, c, i)| {
                c.attractors[*i].from_seed.is_some()
            }),
            column_of("regime", &all, |(_, c, i)| {
                c.attractors[*i].summary.regime.as_str().to_owned()
            }),
            column_of("kind", &all, |(_, c, i)| {
                c.attractors[*i].summary.settling.kind.name()
            }),
            column_of("period_s", &all, |(_, c, i)| {
                c.attractors[*i].summary.settling.period_s
            }),
            column_of("basin_fraction", &all, |(_, c, i)| c.basin_fraction(*i)),
            column_of("random_starts", &all, |(_, c, _)| c.random_starts),
            column_of("reached_from_rest", &all, |(_, c, i)| {
                c.attractors[*i].from_rest
            }),
            column_of("reached_from_rotating", &all, |(_, c, i)| {
                c.attractors[*i].from_rotating
            }),
            column_of("reached_from_pick_up", &all, |(_, c, i)| {
                c.attractors[*i].from_pick_up
            }),
            column_of("x_max_min_m", &all, |(_, c, i)| {
                x_range(&c.attractors[*i].summary, false)
            }),
            column_of("x_max_max_m", &all, |(_, c, i)| {
                x_range(&c.attractors[*i].summary, true)
            }),
            col("bit_speed_min_rad_s", a(&|x| x.summary.bit_speed_min_rad_s)),
            col("bit_speed_max_rad_s", a(&|x| x.summary.bit_speed_max_rad_s)),
            col("ssi", a(&|x| x.summary.ssi)),
            col("stick_fraction", a(&|x| x.summary.stick_fraction)),
            col("bounce_fraction", a(&|x| x.summary.bounce_fraction)),
            col("start_x_m", a(&|x| x.example_start.x_m)),
            col("start_v_m_s", a(&|x| x.example_start.v_m_s)),
            col("start_twist_rad", a(&|x| x.example_start.twist_rad)),
            col("start_phi_dot_rad_s", a(&|x| x.example_start.phi_dot_rad_s)),
            col("start_phi_mr_rad", a(&|x| x.example_start.phi_mr_rad)),
        ],
    )?)
}

/// The maxima rows of some cases.
pub fn maxima_rows(rows: &[CaseRow]) -> Vec<MaxRow> {
    let mut out = Vec::new();
    for r in rows {
        if let Ok(s) = &r.result {
            for (&x, &t) in s.x_max_m.iter().zip(&s.x_max_t_s) {
                out.push(MaxRow {
                    case_id: r.input.id,
                    depth_m: r.input.params.operating.depth_m,
                    direction: r.input.direction.as_str(),
                    x_max_m: x,
                    t_s: t,
                });
            }
        }
    }
    out
}

/// Builds the maxima frame.
pub fn maxima_frame(rows: &[MaxRow]) -> Result<DataFrame> {
    Ok(DataFrame::new(
        rows.len(),
        vec![
            col(
                "case_id",
                rows.iter().map(|r| r.case_id).collect::<Vec<u64>>(),
            ),
            col(
                "depth_m",
                rows.iter().map(|r| r.depth_m).collect::<Vec<f64>>(),
            ),
            col(
                "direction",
                rows.iter()
                    .map(|r| r.direction.to_owned())
                    .collect::<Vec<String>>(),
            ),
            col(
                "x_max_m",
                rows.iter().map(|r| r.x_max_m).collect::<Vec<f64>>(),
            ),
            col("t_s", rows.iter().map(|r| r.t_s).collect::<Vec<f64>>()),
        ],
    )?)
}

/// A text column as owned strings (None for null).
pub fn strings(df: &DataFrame, name: &str) -> Result<Vec<Option<String>>> {
    Ok(df
        .column(name)?
        .str()?
        .iter()
        .map(|s| s.map(str::to_owned))
        .collect())
}

/// A text column with nulls as empty strings.
pub fn strings_or_empty(df: &DataFrame, name: &str) -> Result<Vec<String>> {
    Ok(strings(df, name)?
        .into_iter()
        .map(Option::unwrap_or_default)
        .collect())
}

/// The temporary name a file is written under before it is renamed.
pub fn tmp_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(format!(".tmp{}", std::process::id()));
    PathBuf::from(s)
}

/// Whether a file name is one [`tmp_path`] makes (`NAME.tmpPID`): what a
/// write killed before its rename leaves.
pub fn is_tmp_name(name: &str) -> bool {
    name.rsplit_once(".tmp")
        .is_some_and(|(_, pid)| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
}

fn writer<W: Write>(w: W) -> ParquetWriter<W> {
    ParquetWriter::new(w)
        .with_compression(ParquetCompression::Zstd(None))
        .set_parallel(false)
}

/// Writes a frame to `path` atomically (temporary name, fsync, rename).
pub fn write_parquet(path: &Path, df: &mut DataFrame) -> Result<()> {
    write_parquet_as(path, df, FileKind::Output)
}

/// Writes a sweep's chunk file atomically (temporary name, rename),
/// uncompressed and without the fsync: a killed or crashed process loses
/// nothing (the kernel holds the written data and the rename is atomic),
/// and a chunk damaged by a power loss is found unreadable on `--resume`
/// ([`parquet_readable`]) and computed again. The fsync cost a millisecond
/// per chunk (`scripts/bench-sweeps.sh`); a chunk is read once, by the
/// merge, so compressing it is not worth its time.
pub fn write_chunk(path: &Path, df: &mut DataFrame) -> Result<()> {
    write_parquet_as(path, df, FileKind::Chunk)
}

/// What a Parquet file is for, which decides its compression and fsync.
#[derive(Clone, Copy, PartialEq, Eq)]
enum FileKind {
    /// A result a user reads: zstd, fsynced.
    Output,
    /// A sweep's intermediate chunk: see [`write_chunk`].
    Chunk,
}

fn write_parquet_as(path: &Path, df: &mut DataFrame, kind: FileKind) -> Result<()> {
    let tmp = tmp_path(path);
    atomically(&tmp, path, || {
        let f = File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        // Buffered: the encoder writes in many small pieces.
        let mut bw = BufWriter::new(Remember {
            inner: f
                .try_clone()
                .with_context(|| format!("cannot write {}", tmp.display()))?,
            first: None,
        });
        let w = match kind {
            FileKind::Output => writer(&mut bw),
            FileKind::Chunk => writer(&mut bw).with_compression(ParquetCompression::Uncompressed),
        };
        if let Err(e) = w.finish(df) {
            // The system's own reason (a full disk) where a write failed.
            let err = match bw.get_mut().first.take() {
                Some(io) => anyhow::Error::from(io),
                None => encoder_error(e),
            };
            return Err(err.context(format!("cannot write {}", tmp.display())));
        }
        bw.flush()
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        if kind == FileKind::Output {
            f.sync_all()
                .with_context(|| format!("cannot write {}", tmp.display()))?;
        }
        Ok(())
    })
}

/// A writer that keeps the first error of its writes: the Parquet encoder
/// reports a failed write as a thrift transport error, without the
/// system's reason ("No space left on device").
struct Remember<W> {
    inner: W,
    first: Option<std::io::Error>,
}

impl<W: Write> Write for Remember<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.inner.write(buf).inspect_err(|e| {
            self.first
                .get_or_insert_with(|| std::io::Error::new(e.kind(), e.to_string()));
        })
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Runs `write` (which writes `tmp`) and renames `tmp` to `path`; on any
/// error the temporary file is removed, so that a full disk or a failed
/// encoder leaves nothing behind.
pub fn atomically<T>(tmp: &Path, path: &Path, write: impl FnOnce() -> Result<T>) -> Result<T> {
    let r = write().and_then(|v| {
        std::fs::rename(tmp, path)
            .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))?;
        Ok(v)
    });
    if r.is_err() {
        std::fs::remove_file(tmp).ok();
    }
    r
}

/// A Parquet encoder error: the encoder reports a failed write (a full
/// disk among them) as a thrift transport error, so say what it means.
fn encoder_error(e: PolarsError) -> anyhow::Error {
    let text = e.to_string();
    let err = anyhow::Error::from(e);
    if text.contains("thrift") || text.contains("transport") {
        err.context("the Parquet encoder could not write the file (a full disk or a lost file system shows this way)")
    } else {
        err
    }
}

/// Whether `path` is a complete Parquet file (its footer reads).
pub fn parquet_readable(path: &Path) -> bool {
    File::open(path)
        .ok()
        .and_then(|f| ParquetReader::new(f).num_rows().ok())
        .is_some()
}

/// Reads a Parquet file.
pub fn read_parquet(path: &Path) -> Result<DataFrame> {
    let f = File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    ParquetReader::new(f)
        .finish()
        .map_err(anyhow::Error::from)
        .with_context(|| format!("{}: not a readable Parquet file", path.display()))
}

/// Inputs [`concat_parquet`] reads at once, in parallel.
const CONCAT_READ_AHEAD: usize = 8;

/// Rows gathered before a row group is written by [`concat_parquet`].
const ROW_GROUP_ROWS: usize = 4_096;

/// Concatenates Parquet files (same schema, in order) into `out`, holding
/// at most about [`ROW_GROUP_ROWS`] rows (one row group) in memory. Returns
/// the rows written; `inspect` sees every input frame.
pub fn concat_parquet(
    inputs: &[PathBuf],
    out: &Path,
    empty: DataFrame,
    mut inspect: impl FnMut(&DataFrame) -> Result<()>,
) -> Result<usize> {
    let tmp = tmp_path(out);
    atomically(&tmp, out, || {
        let f = File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut bw = BufWriter::new(
            f.try_clone()
                .with_context(|| format!("cannot write {}", tmp.display()))?,
        );
        let mut rows = 0;
        {
            // The inputs have the schema of `empty` (the same frame builder).
            let mut batched = writer(&mut bw)
                .batched(empty.schema())
                .map_err(encoder_error)
                .with_context(|| format!("cannot write {}", tmp.display()))?;
            let mut buf: Option<DataFrame> = None;
            let mut flush = |buf: &mut Option<DataFrame>| -> Result<()> {
                if let Some(mut b) = buf.take() {
                    b.rechunk_mut();
                    batched
                        .write_batch(&b)
                        .map_err(encoder_error)
                        .with_context(|| format!("cannot write {}", tmp.display()))?;
                }
                Ok(())
            };
            // Read (and decompress) a few inputs at a time on the worker
            // threads; append them in order. Memory stays a few chunks deep.
            let frames = inputs.chunks(CONCAT_READ_AHEAD).flat_map(|group| {
                let read: Vec<Result<DataFrame>> =
                    group.par_iter().map(|p| read_parquet(p)).collect();
                read
            });
            for df in frames {
                let df = df?;
                inspect(&df)?;
                rows += df.height();
                match buf.as_mut() {
                    None => buf = Some(df),
                    Some(b) => {
                        b.vstack_mut_owned(df)?;
                    }
                }
                if buf.as_ref().is_some_and(|b| b.height() >= ROW_GROUP_ROWS) {
                    flush(&mut buf)?;
                }
            }
            flush(&mut buf)?;
            batched
                .finish()
                .map_err(encoder_error)
                .with_context(|| format!("cannot write {}", tmp.display()))?;
        }
        bw.flush()
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        f.sync_all()
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        Ok(rows)
    })
}
