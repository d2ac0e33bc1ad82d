//! Pictures, drawn with plotters and an embedded font (DejaVu Sans), so no
//! system font is needed: the bifurcation diagram of a depth sweep, the
//! regime map of a grid, and the single-case view. Every picture is
//! written as PNG and SVG.

mod bifurcation;
mod branches;

pub use self::branches::check_overlay;
mod envelope;
mod regime_map;
mod single;

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{Context, Result, anyhow};
use plotters::prelude::*;
use plotters::style::FontStyle;

pub use branches::draw as continuation;
pub use single::{single_case, trajectory_frame, write_trajectory};

/// Units of the axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Units {
    /// m, rad/s, N.
    #[default]
    Si,
    /// ft, rpm, klbf.
    Field,
}

const FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
pub(crate) const SANS: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded font is valid; a failure here would be a build defect.
        plotters::style::register_font(SANS, FontStyle::Normal, FONT).ok();
    });
}

/// Drawing errors as anyhow errors.
pub(crate) fn drawing_error<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// Colour of a regime (the paper: bit-bounce blue, stick-slip green).
pub(crate) fn regime_color(regime: Option<&str>) -> RGBColor {
    match regime {
        Some("normal") => RGBColor(60, 60, 60),
        Some("stick_slip") => RGBColor(0, 150, 60),
        Some("bit_bounce") => RGBColor(30, 90, 220),
        Some("stick_slip_and_bit_bounce") => RGBColor(160, 40, 170),
        Some("unsettled") => RGBColor(240, 150, 0),
        Some(_) => RGBColor(200, 200, 200),
        None => RGBColor(220, 30, 30),
    }
}

/// Human name of a regime.
pub(crate) fn regime_label(regime: &str) -> &'static str {
    match regime {
        "normal" => "normal",
        "stick_slip" => "stick-slip",
        "bit_bounce" => "bit-bounce",
        "stick_slip_and_bit_bounce" => "stick-slip and bit-bounce",
        "unsettled" => "unsettled at the cap",
        _ => "failed",
    }
}

/// The regimes in legend order (`unsettled`: no attractor found by the
/// cap of the settled window).
pub(crate) const REGIMES: [&str; 5] = [
    "normal",
    "stick_slip",
    "bit_bounce",
    "stick_slip_and_bit_bounce",
    "unsettled",
];

/// The classes of an envelope or of a census cell, in legend order, with
/// their colours, names and short names.
pub(crate) const CLASSES: [(&str, RGBColor, &str, &str); 6] = [
    (
        "smooth_only",
        RGBColor(120, 190, 120),
        "smooth drilling only (safe)",
        "smooth only",
    ),
    (
        "bistable",
        RGBColor(250, 200, 80),
        "bistable: stick-slip coexists",
        "bistable",
    ),
    (
        "stick_slip_only",
        RGBColor(215, 60, 40),
        "stick-slip only",
        "stick-slip only",
    ),
    (
        "bit_bounce",
        RGBColor(30, 90, 220),
        "bit-bounce",
        "bit-bounce",
    ),
    (
        "stick_slip_and_bit_bounce",
        RGBColor(160, 40, 170),
        "stick-slip and bit-bounce",
        "both",
    ),
    (
        "unsettled",
        RGBColor(170, 170, 170),
        "undecided",
        "undecided",
    ),
];

/// The colour of a class (red: failed).
pub(crate) fn class_color(c: &str) -> RGBColor {
    CLASSES
        .iter()
        .find(|(n, _, _, _)| *n == c)
        .map_or(RGBColor(230, 30, 30), |(_, col, _, _)| *col)
}

/// The class of a census cell from its attractors' regimes: smooth only,
/// bistable (smooth drilling and stick-slip both attract), stick-slip
/// only, bit-bounce (and no stick-slip), both, or undecided (no settled
/// attractor).
pub(crate) fn census_class(regimes: &[String]) -> &'static str {
    let settled: Vec<&str> = regimes
        .iter()
        .map(String::as_str)
        .filter(|r| *r != "unsettled")
        .collect();
    let normal = settled.contains(&"normal");
    let stick = settled.iter().any(|r| r.contains("stick_slip"));
    let bounce = settled.iter().any(|r| r.contains("bounce"));
    match (normal, stick, bounce) {
        (_, _, _) if settled.is_empty() => "unsettled",
        (_, true, true) => "stick_slip_and_bit_bounce",
        (true, true, false) => "bistable",
        (false, true, false) => "stick_slip_only",
        (_, false, true) => "bit_bounce",
        (true, false, false) => "smooth_only",
        (false, false, false) => "unsettled",
    }
}

/// Renders `draw` into `stem.png` and `stem.svg`.
pub(crate) fn render(
    stem: &Path,
    size: (u32, u32),
    draw_png: impl FnOnce(&DrawingArea<BitMapBackend, plotters::coord::Shift>) -> Result<()>,
    draw_svg: impl FnOnce(&DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<()>,
) -> Result<Vec<PathBuf>> {
    register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        root.fill(&WHITE).map_err(drawing_error)?;
        draw_png(&root).with_context(|| format!("drawing {}", png.display()))?;
        root.present().map_err(drawing_error)?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(drawing_error)?;
        draw_svg(&root).with_context(|| format!("drawing {}", svg.display()))?;
        root.present().map_err(drawing_error)?;
    }
    Ok(vec![png, svg])
}

/// Draws the plots that fit the result folder: a bifurcation diagram for a
/// depth sweep, a regime map (and severity map) for a grid, the branches
/// (and curves) of a continuation.
pub fn plot_dir(dir: &Path, units: Units) -> Result<Vec<PathBuf>> {
    plot_dir_with(dir, units, None)
}

/// [`plot_dir`], with the two-parameter curves of a continuation folder
/// drawn over a grid's regime maps.
pub fn plot_dir_with(dir: &Path, units: Units, curves: Option<&Path>) -> Result<Vec<PathBuf>> {
    let mpath = dir.join("manifest.json");
    if !dir.is_dir() {
        return Err(anyhow!("{}: no such folder", dir.display()));
    }
    if !mpath.exists() {
        return Err(anyhow!(
            "{} is not a drillsweep result folder: one holds manifest.json beside its tables (cases.parquet and maxima.parquet of a sweep, branches.parquet and points.parquet of a continuation)",
            dir.display()
        ));
    }
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&mpath)
            .with_context(|| format!("cannot read {}", mpath.display()))?,
    )
    .with_context(|| format!("{}: not valid JSON", mpath.display()))?;
    let spec = &manifest["spec"]["spec"];
    let is_grid = manifest["kind"] != "continuation"
        && manifest["kind"] != "envelope"
        && !spec["depth"].is_object()
        && spec["grid"].is_object();
    if let (Some(c), false) = (curves, is_grid) {
        let what = match manifest["kind"].as_str() {
            Some("continuation") => "a continuation",
            Some("envelope") => "an envelope",
            _ if spec["depth"].is_object() => "a depth sweep",
            _ => "not a grid",
        };
        return Err(anyhow!(
            "--curves {}: curves are drawn over a grid's regime maps, and {} is {what}: give a grid's result folder",
            c.display(),
            dir.display()
        ));
    }
    if manifest["kind"] == "continuation" {
        branches::draw(dir, None, units)
    } else if manifest["kind"] == "envelope" {
        envelope::draw(dir)
    } else if spec["depth"].is_object() {
        let mut files = bifurcation::draw(dir, spec, units)?;
        if dir.join("envelope.parquet").exists() && dir.join("operating.parquet").exists() {
            files.extend(envelope::draw(dir)?);
        }
        Ok(files)
    } else if spec["grid"].is_object() {
        regime_map::draw(dir, spec, units, curves)
    } else {
        Err(anyhow!(
            "{}: neither a depth nor a grid sweep",
            mpath.display()
        ))
    }
}
