//! The regime map of a grid: cells coloured by regime over two axes, one
//! panel per value of a third (with a census, a cell where attractors
//! coexist is split into one stripe per attractor, in its regime's colour);
//! the same grid shaded by stick-slip severity; with a census, by the
//! stick-slip basin fraction. Every map draws the stability boundary of
//! smooth drilling (where steady rotation turns linearly unstable between
//! neighbouring cells) as a black line.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use drillsweep_model::units::{m_to_ft, n_to_klbf};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    CLASSES, REGIMES, SANS, Units, census_class, class_color, drawing_error, regime_color,
    regime_label, render,
};
use crate::input::axis::AxisKind;
use crate::output::table::{REFINE_LEVEL, read_parquet, strings};

struct Axis {
    label: String,
    scale: fn(f64) -> f64,
    values: Vec<f64>,
}

struct Cell {
    x: f64,
    y: f64,
    panel: f64,
    regime: Option<String>,
    /// Where the case is `unsettled`: the regime it persisted in to the
    /// end of its run (drawn in that regime's colour, lighter).
    persistent: Option<String>,
    ssi: Option<f64>,
    /// The regimes of the census's attractors, in id order (empty without
    /// a census).
    attractors: Vec<String>,
    /// Share of the census's random starts that stick.
    stick_basin: Option<f64>,
    /// Whether steady rotation is linearly stable.
    rotation_stable: Option<bool>,
    /// Refinement level (0: a point of the grid): the cell is 1/2^level
    /// of a grid cell on each refined axis.
    level: u32,
}

/// What a map shades.
#[derive(Clone, Copy, PartialEq)]
enum Shade {
    Regime,
    Ssi,
    StickBasin,
}

struct Data {
    x: Axis,
    y: Option<Axis>,
    panel: Option<Axis>,
    cells: Vec<Cell>,
    title: String,
    /// Two-parameter curves of a continuation over the map's two axes.
    curves: Vec<Curve>,
}

/// A curve's name (`family:kind`) and its points in the map's plotted
/// units.
type Curve = (String, Vec<(f64, f64)>);

/// The curves of a continuation folder (`curves.parquet`) whose two
/// parameters are the map's two axes (in either order).
fn load_curves(cdir: &Path, d: &Data, x_col: &str, y_col: &str) -> Result<Vec<Curve>> {
    let c = read_parquet(&cdir.join("curves.parquet")).with_context(|| {
        format!(
            "--curves {}: not a two-parameter continuation (run `continue` with --second)",
            cdir.display()
        )
    })?;
    let param = strings(&c, "param")?
        .first()
        .cloned()
        .flatten()
        .unwrap_or_default();
    let second = strings(&c, "second_param")?
        .first()
        .cloned()
        .flatten()
        .unwrap_or_default();
    let swap = match (param.as_str(), second.as_str()) {
        (a, b) if a == x_col && b == y_col => false,
        (a, b) if a == y_col && b == x_col => true,
        _ => bail!(
            "--curves {}: its parameters ({param}, {second}) are not the map's axes ({x_col}, {y_col})",
            cdir.display()
        ),
    };
    let name = strings(&c, "curve")?;
    let px: Vec<f64> = c
        .column("param_value")?
        .f64()?
        .into_no_null_iter()
        .collect();
    let py: Vec<f64> = c
        .column("second_value")?
        .f64()?
        .into_no_null_iter()
        .collect();
    let id: fn(f64) -> f64 = |v| v;
    let ys = d.y.as_ref().map_or(id, |a| a.scale);
    let mut out: Vec<Curve> = Vec::new();
    for i in 0..name.len() {
        let n = name[i].clone().unwrap_or_default();
        let (x, y) = if swap { (py[i], px[i]) } else { (px[i], py[i]) };
        let pt = ((d.x.scale)(x), ys(y));
        match out.iter_mut().find(|(m, _)| *m == n) {
            Some((_, v)) => v.push(pt),
            None => out.push((n, vec![pt])),
        }
    }
    // Along the second parameter (the table's order), each curve a line.
    for (_, v) in &mut out {
        if swap {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
    }
    Ok(out)
}

fn curve_style(name: &str) -> (RGBColor, &'static str) {
    match name.split(':').nth(1).unwrap_or("") {
        "hopf" => (RGBColor(220, 30, 30), "Hopf"),
        "neimark_sacker" => (RGBColor(220, 30, 30), "Neimark-Sacker"),
        "fold" => (RGBColor(0, 0, 0), "fold of cycles"),
        "grazing" => (RGBColor(30, 90, 220), "grazing"),
        "stick_onset" => (RGBColor(240, 150, 0), "stick onset"),
        "period_doubling" => (RGBColor(150, 40, 170), "period doubling"),
        _ => (RGBColor(120, 120, 0), "branch point"),
    }
}

/// How an axis is drawn: its `cases.parquet` column, its label, and the
/// scale from the column's unit to the plotted one.
struct AxisColumn {
    column: String,
    label: String,
    scale: fn(f64) -> f64,
}

fn axis_column(name: &str, units: Units) -> Result<AxisColumn> {
    let id: fn(f64) -> f64 = |v| v;
    let kind = AxisKind::parse(name)?;
    let (label, scale): (&str, fn(f64) -> f64) = match (&kind, units) {
        (AxisKind::OmegaRpm, _) => ("rotary speed (rpm)", id),
        (AxisKind::OmegaRadS, _) => ("rotary speed (rad/s)", id),
        (AxisKind::FbN, Units::Si) => ("nominal WOB (kN)", |v| v / 1e3),
        (AxisKind::FbN, Units::Field) => ("nominal WOB (klbf)", n_to_klbf),
        (AxisKind::FbKn, _) => ("nominal WOB (kN)", id),
        (AxisKind::FbKlbf, _) => ("nominal WOB (klbf)", id),
        (AxisKind::FbKkgf, _) => ("nominal WOB (kkgf)", id),
        (AxisKind::KcNPerM, _) => ("rock stiffness k_c (N/m)", id),
        (AxisKind::DepthM, Units::Si) => ("depth (m)", id),
        (AxisKind::DepthM, Units::Field) => ("depth (ft)", m_to_ft),
        (AxisKind::DepthFt, _) => ("depth (ft)", id),
        (AxisKind::Param(p), _) => (p.as_str(), id),
    };
    Ok(AxisColumn {
        column: kind.column().to_owned(),
        label: label.to_owned(),
        scale,
    })
}

fn load(dir: &Path, spec: &serde_json::Value, units: Units, curves: Option<&Path>) -> Result<Data> {
    let df = read_parquet(&dir.join("cases.parquet"))?;
    let names: Vec<String> = spec["grid"]["axis"]
        .as_array()
        .context("manifest: grid without axes")?
        .iter()
        .filter_map(|a| a["name"].as_str().map(str::to_owned))
        .collect();
    let mut axes = Vec::new();
    let mut cols = Vec::new();
    let mut axis_cols = Vec::new();
    // A refined grid's axes are its grid points' values (level 0).
    let levels: Vec<u32> = match df.column(REFINE_LEVEL) {
        Ok(c) => c.u32()?.into_no_null_iter().collect(),
        Err(_) => vec![0; df.height()],
    };
    for n in &names {
        let AxisColumn {
            column,
            label,
            scale,
        } = axis_column(n, units)?;
        let v: Vec<f64> = df
            .column(&column)
            .with_context(|| format!("cases.parquet has no column {column}"))?
            .f64()?
            .into_no_null_iter()
            .collect();
        let mut u: Vec<f64> = v
            .iter()
            .zip(&levels)
            .filter(|(_, l)| **l == 0)
            .map(|(&x, _)| scale(x))
            .collect();
        u.sort_by(f64::total_cmp);
        u.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1e-300));
        if u.len() > 1 {
            axis_cols.push(column.clone());
            axes.push(Axis {
                label,
                scale,
                values: u,
            });
            cols.push(v);
        }
    }
    if axes.is_empty() {
        bail!("the grid has no axis with more than one value: nothing to map");
    }
    let regime = strings(&df, "regime")?;
    let ssi: Vec<Option<f64>> = df.column("ssi")?.f64()?.iter().collect();
    let n = regime.len();
    let ids: Vec<u64> = df.column("case_id")?.u64()?.into_no_null_iter().collect();
    let opt_f64 = |name: &str| -> Result<Vec<Option<f64>>> {
        Ok(match df.column(name) {
            Ok(c) => c.f64()?.iter().collect(),
            Err(_) => vec![None; n],
        })
    };
    let stick_basin = opt_f64("stick_slip_basin_fraction")?;
    let persistent = match df.column("persistent_regime") {
        Ok(_) => strings(&df, "persistent_regime")?,
        Err(_) => vec![None; n],
    };
    let rotation: Vec<Option<bool>> = match df.column("rotation_stable") {
        Ok(c) => c.bool()?.iter().collect(),
        Err(_) => vec![None; n],
    };
    let mut by_case: std::collections::HashMap<u64, Vec<String>> = Default::default();
    let apath = dir.join("attractors.parquet");
    if apath.exists() {
        let a = read_parquet(&apath)?;
        let aid: Vec<u64> = a.column("case_id")?.u64()?.into_no_null_iter().collect();
        for (id, r) in aid.iter().zip(strings(&a, "regime")?) {
            by_case.entry(*id).or_default().push(r.unwrap_or_default());
        }
    }
    let get = |k: usize, i: usize| -> f64 {
        if k < axes.len() {
            (axes[k].scale)(cols[k][i])
        } else {
            0.0
        }
    };
    let cells = (0..n)
        .map(|i| Cell {
            x: get(0, i),
            y: get(1, i),
            panel: get(2, i),
            persistent: persistent[i]
                .clone()
                .filter(|_| regime[i].as_deref() == Some("unsettled")),
            regime: regime[i].clone(),
            ssi: ssi[i],
            attractors: by_case.remove(&ids[i]).unwrap_or_default(),
            stick_basin: stick_basin[i],
            rotation_stable: rotation[i],
            level: levels[i],
        })
        .collect();
    let mut it = axes.into_iter();
    let x = it.next().expect("one axis");
    let y = it.next();
    let panel = it.next();
    let title = format!("Regime map: {}", spec["name"].as_str().unwrap_or(""));
    let mut d = Data {
        x,
        y,
        panel,
        cells,
        title,
        curves: vec![],
    };
    if let Some(cdir) = curves {
        if axis_cols.len() != 2 {
            bail!(
                "--curves: the map has {} axes; curves are drawn over a map of two",
                axis_cols.len()
            );
        }
        d.curves = load_curves(cdir, &d, &axis_cols[0], &axis_cols[1])?;
    }
    Ok(d)
}

/// Cell edges halfway between neighbouring values.
fn edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    if n == 1 {
        return vec![v[0] - 0.5, v[0] + 0.5];
    }
    let mut e = vec![v[0] - (v[1] - v[0]) / 2.0];
    for i in 0..n - 1 {
        e.push(0.5 * (v[i] + v[i + 1]));
    }
    e.push(v[n - 1] + (v[n - 1] - v[n - 2]) / 2.0);
    e
}

/// The extent of a refined point's cell on one axis: the grid step it lies
/// in, divided by 2^level, centred on it.
fn refined_span(v: &[f64], x: f64, level: u32) -> (f64, f64) {
    if v.len() < 2 {
        return (x - 0.5, x + 0.5);
    }
    let i = v.windows(2).position(|w| x <= w[1]).unwrap_or(v.len() - 2);
    let half = (v[i + 1] - v[i]) / f64::from(1u32 << level) / 2.0;
    (x - half, x + half)
}

fn find(v: &[f64], x: f64) -> usize {
    v.iter()
        .enumerate()
        .min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs()))
        .map_or(0, |p| p.0)
}

/// A colour halfway to white: a regime seen to the end of a run that
/// showed no attractor.
fn lighter(c: RGBColor) -> RGBColor {
    let l = |v: u8| ((u16::from(v) + 255) / 2) as u8;
    RGBColor(l(c.0), l(c.1), l(c.2))
}

fn ssi_color(s: f64, max: f64) -> RGBColor {
    // White to dark red.
    let t = if max > 0.0 {
        (s / max).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let l = |a: f64, b: f64| (a + (b - a) * t) as u8;
    RGBColor(l(255.0, 140.0), l(255.0, 0.0), l(255.0, 20.0))
}

fn basin_color(f: f64) -> RGBColor {
    // White to the stick-slip green.
    let t = f.clamp(0.0, 1.0);
    let l = |a: f64, b: f64| (a + (b - a) * t) as u8;
    RGBColor(l(255.0, 0.0), l(255.0, 150.0), l(255.0, 60.0))
}

fn draw_on<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &Data, shade: Shade) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let panels: Vec<f64> = d.panel.as_ref().map_or(vec![0.0], |p| p.values.clone());
    let (w, _) = root.dim_in_pixel();
    let (head, body) = root.split_vertically(90);
    let census = d.cells.iter().any(|c| !c.attractors.is_empty());
    let what = match shade {
        Shade::Ssi => "stick-slip severity (max - min bit speed) / (2 omega_mr)",
        Shade::StickBasin => "share of random starts that end in stick-slip",
        Shade::Regime if census => "which attractors coexist (census)",
        Shade::Regime => "regime",
    };
    head.draw(&Text::new(
        format!("{}: {what}", d.title),
        (20, 12),
        (SANS, 22).into_font(),
    ))
    .map_err(drawing_error)?;
    let max_ssi = d.cells.iter().filter_map(|c| c.ssi).fold(0.0, f64::max);
    // Legend line.
    let mut lx = 20;
    if shade == Shade::StickBasin {
        for k in 0..=4 {
            let f = k as f64 / 4.0;
            head.draw(&Rectangle::new(
                [(lx, 44), (lx + 16, 60)],
                basin_color(f).filled(),
            ))
            .map_err(drawing_error)?;
            head.draw(&Text::new(
                format!("{f:.2}"),
                (lx + 20, 44),
                (SANS, 14).into_font(),
            ))
            .map_err(drawing_error)?;
            lx += 80;
        }
    } else if shade == Shade::Ssi {
        for k in 0..=5 {
            let s = max_ssi * k as f64 / 5.0;
            head.draw(&Rectangle::new(
                [(lx, 44), (lx + 16, 60)],
                ssi_color(s, max_ssi).filled(),
            ))
            .map_err(drawing_error)?;
            head.draw(&Text::new(
                format!("{s:.2}"),
                (lx + 20, 44),
                (SANS, 14).into_font(),
            ))
            .map_err(drawing_error)?;
            lx += 80;
        }
    } else {
        // One swatch per class (census) or regime, then failed cases.
        let entries: Vec<(RGBColor, &str)> = if census {
            CLASSES.iter().map(|&(_, c, _, label)| (c, label)).collect()
        } else {
            REGIMES
                .iter()
                .map(|&r| (regime_color(Some(r)), regime_label(r)))
                .collect()
        };
        // Unsettled cases that persisted in one regime: its colour,
        // lighter (one swatch, in stick-slip's).
        let persisted = (!census && d.cells.iter().any(|c| c.persistent.is_some())).then(|| {
            (
                lighter(regime_color(Some("stick_slip"))),
                "persisted, no attractor",
            )
        });
        for (c, label) in entries
            .into_iter()
            .chain(persisted)
            .chain([(regime_color(None), "failed")])
        {
            head.draw(&Rectangle::new([(lx, 44), (lx + 16, 60)], c.filled()))
                .map_err(drawing_error)?;
            head.draw(&Text::new(label, (lx + 20, 44), (SANS, 14).into_font()))
                .map_err(drawing_error)?;
            lx += 30 + 8 * label.len() as i32;
        }
    }
    if d.cells.iter().any(|c| c.rotation_stable.is_some()) {
        let x0 = 20;
        head.draw(&PathElement::new(
            vec![(x0, 76), (x0 + 24, 76)],
            BLACK.stroke_width(3),
        ))
        .map_err(drawing_error)?;
        head.draw(&Text::new(
            "steady rotation turns linearly unstable (Floquet multipliers)",
            (x0 + 30, 68),
            (SANS, 14).into_font(),
        ))
        .map_err(drawing_error)?;
    }
    // The continuation's curves, named after the stability line.
    let mut cx = 20 + 30 + 8 * 62;
    for (name, _) in &d.curves {
        let (c, label) = curve_style(name);
        head.draw(&PathElement::new(
            vec![(cx, 76), (cx + 24, 76)],
            c.stroke_width(2),
        ))
        .map_err(drawing_error)?;
        head.draw(&Text::new(label, (cx + 30, 68), (SANS, 14).into_font()))
            .map_err(drawing_error)?;
        cx += 44 + 8 * label.len() as i32;
    }
    let areas = body.split_evenly((1, panels.len()));
    let xe = edges(&d.x.values);
    let yv = d.y.as_ref().map_or(vec![0.0], |a| a.values.clone());
    let ye = edges(&yv);
    for (pi, area) in areas.iter().enumerate() {
        let caption = match &d.panel {
            Some(p) => format!("{} = {:.4e}", p.label, panels[pi]),
            None => String::new(),
        };
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (SANS, 15))
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(if pi == 0 { 75 } else { 40 })
            .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
            .map_err(drawing_error)?;
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh()
            .x_desc(d.x.label.as_str())
            .label_style((SANS, 13))
            .axis_desc_style((SANS, 15))
            .x_labels((w as usize / panels.len() / 90).clamp(3, 10));
        if let Some(y) = &d.y {
            mesh.y_desc(y.label.as_str());
        } else {
            mesh.disable_y_axis();
        }
        mesh.draw().map_err(drawing_error)?;
        let mine: Vec<&Cell> = d
            .cells
            .iter()
            .filter(|c| d.panel.is_none() || find(&panels, c.panel) == pi)
            .collect();
        let mut rects = Vec::new();
        let mut finer = Vec::new();
        let mut stability = std::collections::HashMap::new();
        let mut mine = mine;
        mine.sort_by_key(|c| c.level);
        for c in &mine {
            let i = find(&d.x.values, c.x);
            let j = find(&yv, c.y);
            let (x0, x1, y0, y1) = if c.level == 0 {
                if let Some(st) = c.rotation_stable {
                    stability.insert((i, j), st);
                }
                (xe[i], xe[i + 1], ye[j], ye[j + 1])
            } else {
                // A refined point's cell: 1/2^level of the grid step
                // around it, drawn over the coarser ones.
                let (xa, xb) = refined_span(&d.x.values, c.x, c.level);
                let (ya, yb) = if d.y.is_some() {
                    refined_span(&yv, c.y, c.level)
                } else {
                    (ye[0], ye[1])
                };
                (xa, xb, ya, yb)
            };
            let rects = if c.level == 0 { &mut rects } else { &mut finer };
            match shade {
                Shade::Regime if !c.attractors.is_empty() => {
                    // One colour per class of coexisting attractors.
                    rects.push(Rectangle::new(
                        [(x0, y0), (x1, y1)],
                        class_color(census_class(&c.attractors)).filled(),
                    ));
                }
                _ => {
                    let color = match shade {
                        Shade::Ssi => c.ssi.map_or(regime_color(None), |s| ssi_color(s, max_ssi)),
                        Shade::StickBasin => c.stick_basin.map_or(regime_color(None), basin_color),
                        Shade::Regime => match &c.persistent {
                            Some(p) => lighter(regime_color(Some(p))),
                            None => regime_color(c.regime.as_deref()),
                        },
                    };
                    rects.push(Rectangle::new([(x0, y0), (x1, y1)], color.filled()));
                }
            }
        }
        chart.draw_series(rects).map_err(drawing_error)?;
        // Thin white cell edges, so that a split cell reads as one cell.
        // (None on a refined map: its cells have many sizes.)
        let edge = WHITE.stroke_width(1);
        if finer.is_empty() {
            chart
                .draw_series(
                    xe.iter()
                        .map(|&x| PathElement::new(vec![(x, ye[0]), (x, ye[ye.len() - 1])], edge))
                        .chain(ye.iter().map(|&y| {
                            PathElement::new(vec![(xe[0], y), (xe[xe.len() - 1], y)], edge)
                        })),
                )
                .map_err(drawing_error)?;
        }
        chart.draw_series(finer).map_err(drawing_error)?;
        // The stability boundary: the shared edges of neighbouring cells
        // where steady rotation is stable on one side only.
        let mut lines = Vec::new();
        for (&(i, j), &st) in &stability {
            if stability.get(&(i + 1, j)).is_some_and(|&o| o != st) {
                lines.push(vec![(xe[i + 1], ye[j]), (xe[i + 1], ye[j + 1])]);
            }
            if stability.get(&(i, j + 1)).is_some_and(|&o| o != st) {
                lines.push(vec![(xe[i], ye[j + 1]), (xe[i + 1], ye[j + 1])]);
            }
        }
        chart
            .draw_series(
                lines
                    .into_iter()
                    .map(|l| PathElement::new(l, BLACK.stroke_width(3))),
            )
            .map_err(drawing_error)?;
        // Two-parameter curves of a continuation, clipped to the map.
        let (xlo, xhi, ylo, yhi) = (xe[0], xe[xe.len() - 1], ye[0], ye[ye.len() - 1]);
        for (name, pts) in &d.curves {
            let (c, _) = curve_style(name);
            let inside: Vec<(f64, f64)> = pts
                .iter()
                .copied()
                .filter(|&(x, y)| x >= xlo && x <= xhi && y >= ylo && y <= yhi)
                .collect();
            chart
                .draw_series(DashedLineSeries::new(
                    inside.clone(),
                    8,
                    4,
                    c.stroke_width(2),
                ))
                .map_err(drawing_error)?;
            chart
                .draw_series(inside.iter().map(|&p| Circle::new(p, 3, c.filled())))
                .map_err(drawing_error)?;
        }
    }
    Ok(())
}

/// Draws `regime-map` and `ssi-map` (PNG and SVG) in `dir`, with the
/// two-parameter curves of the continuation folder `curves` over them.
pub fn draw(
    dir: &Path,
    spec: &serde_json::Value,
    units: Units,
    curves: Option<&Path>,
) -> Result<Vec<PathBuf>> {
    let d = load(dir, spec, units, curves)?;
    let panels = d.panel.as_ref().map_or(1, |p| p.values.len()) as u32;
    let size = ((420 * panels).clamp(900, 2400), 680);
    let mut files = render(
        &dir.join("regime-map"),
        size,
        |r| draw_on(r, &d, Shade::Regime),
        |r| draw_on(r, &d, Shade::Regime),
    )?;
    files.extend(render(
        &dir.join("ssi-map"),
        size,
        |r| draw_on(r, &d, Shade::Ssi),
        |r| draw_on(r, &d, Shade::Ssi),
    )?);
    if d.cells.iter().any(|c| c.stick_basin.is_some()) {
        files.extend(render(
            &dir.join("stick-slip-basin-map"),
            size,
            |r| draw_on(r, &d, Shade::StickBasin),
            |r| draw_on(r, &d, Shade::StickBasin),
        )?);
    }
    Ok(files)
}
