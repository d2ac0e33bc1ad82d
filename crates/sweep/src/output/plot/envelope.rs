//! The envelope picture: at each depth a panel of rotary speed against
//! weight on bit, each interval a bar in its class's colour, the census
//! check points on top (a dot where they agree, a cross where they do not),
//! the legend beside the panels.

use std::path::{Path, PathBuf};

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{CLASSES, SANS, class_color, drawing_error, render};
use crate::output::table::{read_parquet, strings};

struct Bar {
    depth: f64,
    wob: f64,
    from: f64,
    to: f64,
    class: String,
    check: Option<(f64, bool)>,
}

/// The classes' legend down an area; returns the height used, px.
fn class_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> Result<i32>
where
    DB::ErrorType: 'static,
{
    let mut y = 0;
    for (_, c, name, _) in CLASSES {
        area.draw(&Rectangle::new([(0, y), (28, y + 16)], c.filled()))
            .map_err(drawing_error)?;
        area.draw(&Text::new(name, (36, y), (SANS, 14)))
            .map_err(drawing_error)?;
        y += 24;
    }
    Ok(y)
}

fn load(dir: &Path) -> Result<Vec<Bar>> {
    let df = read_parquet(&dir.join("envelope.parquet"))?;
    let f = |n: &str| -> Result<Vec<Option<f64>>> { Ok(df.column(n)?.f64()?.iter().collect()) };
    let (depth, wob, from, to, crpm) = (
        f("depth_m")?,
        f("f_b_klbf")?,
        f("rpm_from")?,
        f("rpm_to")?,
        f("check_rpm")?,
    );
    let class = strings(&df, "class")?;
    let agree: Vec<Option<bool>> = df.column("check_agrees")?.bool()?.iter().collect();
    Ok((0..df.height())
        .filter_map(|i| {
            Some(Bar {
                depth: depth[i]?,
                wob: wob[i]?,
                from: from[i]?,
                to: to[i]?,
                class: class[i].clone()?,
                check: crpm[i].zip(agree[i]),
            })
        })
        .collect())
}

fn draw_on<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, bars: &[Bar]) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let mut depths: Vec<f64> = bars.iter().map(|b| b.depth).collect();
    depths.sort_by(f64::total_cmp);
    depths.dedup();
    let mut wobs: Vec<f64> = bars.iter().map(|b| b.wob).collect();
    wobs.sort_by(f64::total_cmp);
    wobs.dedup();
    let half = if wobs.len() > 1 {
        0.5 * (wobs[1] - wobs[0])
    } else {
        0.5
    };
    let (x0, x1) = bars
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.from), b.max(r.to))
        });
    let (x0, x1) = if x1 > x0 { (x0, x1) } else { (0.0, 1.0) };
    let (y0, y1) = (
        wobs.first().copied().unwrap_or(0.0) - half,
        wobs.last().copied().unwrap_or(1.0) + half,
    );
    let (w, _) = root.dim_in_pixel();
    let (left, right) = root.split_horizontally(w - 290);
    let (head, body) = left.split_vertically(40);
    head.draw(&Text::new(
        "Operating envelope: rotary speed against WOB at each depth",
        (20, 10),
        (SANS, 22).into_font(),
    ))
    .map_err(drawing_error)?;
    let panels = body.split_evenly((1, depths.len().max(1)));
    for (k, area) in panels.iter().enumerate() {
        let Some(&depth) = depths.get(k) else { break };
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{depth:.0} m"), (SANS, 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(if k == 0 { 60 } else { 30 })
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(drawing_error)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("rotary speed (rpm)")
            .y_desc("weight on bit (klbf)")
            .label_style((SANS, 13))
            .axis_desc_style((SANS, 15))
            .draw()
            .map_err(drawing_error)?;
        let mine: Vec<&Bar> = bars.iter().filter(|b| b.depth == depth).collect();
        chart
            .draw_series(mine.iter().map(|b| {
                Rectangle::new(
                    [(b.from, b.wob - 0.9 * half), (b.to, b.wob + 0.9 * half)],
                    class_color(&b.class).filled(),
                )
            }))
            .map_err(drawing_error)?;
        for b in &mine {
            if let Some((x, ok)) = b.check {
                if ok {
                    chart
                        .draw_series(std::iter::once(Circle::new((x, b.wob), 4, BLACK.filled())))
                        .map_err(drawing_error)?;
                } else {
                    chart
                        .draw_series(std::iter::once(Cross::new(
                            (x, b.wob),
                            6,
                            BLACK.stroke_width(2),
                        )))
                        .map_err(drawing_error)?;
                }
            }
        }
    }
    let right = right.margin(70, 10, 10, 10);
    let mut y = class_legend(&right)?;
    y += 8;
    right
        .draw(&Circle::new((14, y + 8), 4, BLACK.filled()))
        .map_err(drawing_error)?;
    right
        .draw(&Text::new("census check agrees", (36, y), (SANS, 14)))
        .map_err(drawing_error)?;
    y += 24;
    right
        .draw(&Cross::new((14, y + 8), 6, BLACK.stroke_width(2)))
        .map_err(drawing_error)?;
    right
        .draw(&Text::new("census check disagrees", (36, y), (SANS, 14)))
        .map_err(drawing_error)?;
    Ok(())
}

/// One stretch of a well: its depths, the rig's speed and its bars.
struct WellBand {
    from: f64,
    to: f64,
    rig_rpm: f64,
    depth: f64,
}

fn load_well(dir: &Path) -> Result<Vec<WellBand>> {
    let df = read_parquet(&dir.join("operating.parquet"))?;
    let f =
        |n: &str| -> Result<Vec<f64>> { Ok(df.column(n)?.f64()?.into_no_null_iter().collect()) };
    let (from, to, rpm, depth) = (f("from_m")?, f("to_m")?, f("rig_rpm")?, f("depth_m")?);
    Ok((0..from.len())
        .map(|i| WellBand {
            from: from[i],
            to: to[i],
            rig_rpm: rpm[i],
            depth: depth[i],
        })
        .collect())
}

/// Along a well: depth down the page as logs are drawn, rotary speed
/// across; each stretch's intervals in their classes' colours, the rig's
/// logged speed as a black line.
fn draw_well<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    bars: &[Bar],
    bands: &[WellBand],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = root.dim_in_pixel();
    let (left, right) = root.split_horizontally(w - 290);
    let (x0, x1) = bars
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.from), b.max(r.to))
        });
    let (x0, x1) = if x1 > x0 { (x0, x1) } else { (0.0, 1.0) };
    let (z0, z1) = bands
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(s.from), b.max(s.to))
        });
    let (z0, z1) = if z1 > z0 {
        (z0 - 0.5, z1 + 0.5)
    } else {
        (0.0, 1.0)
    };
    let mut chart = ChartBuilder::on(&left)
        .caption(
            "Operating envelope along the well, and the rig's rotary speed",
            (SANS, 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, z1..z0)
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("rotary speed (rpm)")
        .y_desc("depth (m)")
        .label_style((SANS, 13))
        .axis_desc_style((SANS, 15))
        .draw()
        .map_err(drawing_error)?;
    // Each band's bars looked up by its depth, not searched for: a log's
    // every sample (F-5: 17,883 bands, 88,157 bars) took seconds so.
    let mut at_depth: std::collections::HashMap<u64, Vec<&Bar>> = std::collections::HashMap::new();
    for b in bars {
        at_depth.entry(b.depth.to_bits()).or_default().push(b);
    }
    for band in bands {
        let (top, bottom) = (band.from - 0.5, band.to + 0.5);
        let mine = at_depth
            .get(&band.depth.to_bits())
            .map_or(&[][..], Vec::as_slice);
        chart
            .draw_series(mine.iter().map(|b| {
                Rectangle::new(
                    [(b.from, top), (b.to, bottom)],
                    class_color(&b.class).filled(),
                )
            }))
            .map_err(drawing_error)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(band.rig_rpm, top), (band.rig_rpm, bottom)],
                BLACK.stroke_width(3),
            )))
            .map_err(drawing_error)?;
    }
    let right = right.margin(70, 10, 10, 10);
    let y = class_legend(&right)?;
    right
        .draw(&PathElement::new(
            vec![(14, y + 2), (14, y + 18)],
            BLACK.stroke_width(3),
        ))
        .map_err(drawing_error)?;
    right
        .draw(&Text::new(
            "the rig's logged rotary speed",
            (36, y),
            (SANS, 14),
        ))
        .map_err(drawing_error)?;
    Ok(())
}

/// Draws `envelope.{png,svg}` into `dir` (along a well: the envelope down
/// the well with the rig's speed).
pub fn draw(dir: &Path) -> Result<Vec<PathBuf>> {
    if dir.join("operating.parquet").exists() {
        let bars = load(dir)?;
        let bands = load_well(dir)?;
        return render(
            &dir.join("envelope"),
            (1150, 820),
            |r| draw_well(r, &bars, &bands),
            |r| draw_well(r, &bars, &bands),
        );
    }
    let bars = load(dir)?;
    let mut depths: Vec<f64> = bars.iter().map(|b| b.depth).collect();
    depths.sort_by(f64::total_cmp);
    depths.dedup();
    let width = (300 + 420 * depths.len().max(1) as u32).clamp(900, 2600);
    render(
        &dir.join("envelope"),
        (width, 640),
        |r| draw_on(r, &bars),
        |r| draw_on(r, &bars),
    )
}
