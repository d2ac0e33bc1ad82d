//! The pictures of a continuation: the bifurcation diagram of its branches
//! (the bit-speed range of each solution against the parameter, stable
//! solid, unstable dashed, special points marked and named, the settled
//! attractors of another result folder overlaid when given) and, with a
//! second parameter, the two-parameter curves of the special points.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{SANS, Units, drawing_error, regime_color, render};
use crate::output::table::{read_parquet, strings, strings_or_empty};

/// One branch point.
struct Pt {
    branch: u64,
    family: String,
    x: f64,
    w_min: f64,
    w_max: f64,
    stable: bool,
}

/// One special point.
struct Sp {
    kind: String,
    x: f64,
    w_min: f64,
    w_max: f64,
}

/// A settled attractor of an overlaid result folder.
struct Att {
    x: f64,
    w_min: f64,
    w_max: f64,
    regime: Option<String>,
}

struct Data {
    points: Vec<Pt>,
    specials: Vec<Sp>,
    overlay: Vec<Att>,
    param: String,
    title: String,
    /// Bit speed in rpm (field units) instead of rad/s.
    rpm: bool,
    /// Along depth: the orbit's x range (mm) instead of its bit speed, as
    /// the depth sweep's diagram draws x maxima.
    depth: bool,
}

fn f64s(df: &polars::prelude::DataFrame, name: &str) -> Result<Vec<f64>> {
    Ok(df
        .column(name)?
        .f64()?
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect())
}

fn kind_style(kind: &str) -> (RGBColor, &'static str) {
    match kind {
        "hopf" => (RGBColor(220, 30, 30), "Hopf"),
        "neimark_sacker" => (RGBColor(220, 30, 30), "Neimark-Sacker"),
        "fold" => (RGBColor(0, 0, 0), "fold"),
        "period_doubling" => (RGBColor(150, 40, 170), "period doubling"),
        "branch_point" => (RGBColor(120, 120, 0), "branch point"),
        "grazing" => (RGBColor(30, 90, 220), "grazing"),
        "stick_onset" => (RGBColor(240, 150, 0), "stick onset"),
        "normal_stability" => (RGBColor(120, 120, 0), "normal stability lost"),
        _ => (RGBColor(100, 100, 100), "special"),
    }
}

/// A parameter's name for people.
fn describe(param: &str) -> String {
    match param {
        "omega_mr_rpm" => "rotary speed (rpm)".to_owned(),
        "omega_mr_rad_s" => "rotary speed (rad/s)".to_owned(),
        "f_b_klbf" => "weight on bit (klbf)".to_owned(),
        "f_b_n" => "weight on bit (N)".to_owned(),
        "f_b_kn" => "weight on bit (kN)".to_owned(),
        "f_b_kkgf" => "weight on bit (tonne-force)".to_owned(),
        "depth_m" => "depth (m)".to_owned(),
        "depth_ft" => "depth (ft)".to_owned(),
        "k_c_n_per_m" => "rock stiffness k_c (N/m)".to_owned(),
        other => other.to_owned(),
    }
}

fn family_color(f: &str) -> RGBColor {
    match f {
        "cycle" => RGBColor(0, 150, 60),
        "period_2" => RGBColor(150, 60, 170),
        "torus" => RGBColor(200, 110, 0),
        _ => RGBColor(60, 60, 60),
    }
}

fn load(dir: &Path, overlay: Option<&Path>, units: Units) -> Result<Data> {
    let b = read_parquet(&dir.join("branches.parquet"))?;
    let ids: Vec<u64> = b.column("branch_id")?.u64()?.into_no_null_iter().collect();
    let fam = strings_or_empty(&b, "family")?;
    let x = f64s(&b, "param_value")?;
    let params = strings_or_empty(&b, "param")?;
    let param = params.first().cloned().unwrap_or_default();
    // Only the branches in the run's own parameter are drawn (a torus's
    // first branch runs in s0).
    let own = |ps: &[String], i: usize| ps.get(i).is_none_or(|q| *q == param);
    let depth = param == "depth_m";
    let (lo_col, hi_col) = if depth {
        ("x_min_m", "x_max_m")
    } else {
        ("bit_speed_min_rad_s", "bit_speed_max_rad_s")
    };
    let mm = |v: Vec<f64>| -> Vec<f64> {
        if depth {
            v.into_iter().map(|x| x * 1e3).collect()
        } else {
            v
        }
    };
    let lo = mm(f64s(&b, lo_col)?);
    let hi = mm(f64s(&b, hi_col)?);
    let st: Vec<bool> = b
        .column("stable")?
        .bool()?
        .iter()
        .map(|v| v.unwrap_or(false))
        .collect();
    let points = (0..ids.len())
        .filter(|&i| own(&params, i))
        .map(|i| Pt {
            branch: ids[i],
            family: fam[i].clone(),
            x: x[i],
            w_min: lo[i],
            w_max: hi[i],
            stable: st[i],
        })
        .collect();
    let p = read_parquet(&dir.join("points.parquet"))?;
    let kinds = strings_or_empty(&p, "kind")?;
    let (px, plo, phi) = (
        f64s(&p, "param_value")?,
        mm(f64s(&p, lo_col)?),
        mm(f64s(&p, hi_col)?),
    );
    let special_params = strings_or_empty(&p, "param")?;
    let specials = (0..kinds.len())
        .filter(|&i| own(&special_params, i))
        .map(|i| Sp {
            kind: kinds[i].clone(),
            x: px[i],
            w_min: plo[i],
            w_max: phi[i],
        })
        .collect();
    let overlay = match overlay {
        Some(o) if depth => load_depth_overlay(o)?,
        Some(o) => load_overlay(o, &param)?,
        None => vec![],
    };
    Ok(Data {
        points,
        specials,
        overlay,
        title: format!("Continuation in {}", describe(&param)),
        param,
        rpm: units == Units::Field && !depth,
        depth,
    })
}

/// Reads an overlay folder as the picture of a continuation in `param`
/// (its column name) would, so that one it cannot be drawn on is refused
/// before the continuation runs.
pub fn check_overlay(dir: &Path, param: &str) -> Result<()> {
    if param == "depth_m" {
        load_depth_overlay(dir).map(|_| ())
    } else {
        load_overlay(dir, param).map(|_| ())
    }
}

/// The steady-state x maxima (mm) of a depth sweep folder, each a point.
fn load_depth_overlay(dir: &Path) -> Result<Vec<Att>> {
    let c = read_parquet(&dir.join("cases.parquet"))
        .with_context(|| format!("--overlay {}", dir.display()))?;
    let ids: Vec<u64> = c.column("case_id")?.u64()?.into_no_null_iter().collect();
    let depth = f64s(&c, "depth_m")?;
    let reg = strings(&c, "regime")?;
    let index: std::collections::HashMap<u64, usize> =
        ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
    let m = read_parquet(&dir.join("maxima.parquet"))
        .with_context(|| format!("--overlay {}: a depth sweep's maxima", dir.display()))?;
    let mid: Vec<u64> = m.column("case_id")?.u64()?.into_no_null_iter().collect();
    let mx = f64s(&m, "x_max_m")?;
    Ok(mid
        .iter()
        .zip(mx)
        .filter_map(|(id, x)| {
            index.get(id).map(|&i| Att {
                x: depth[i],
                w_min: x * 1e3,
                w_max: x * 1e3,
                regime: reg[i].clone(),
            })
        })
        .collect())
}

/// The attractors of a sweep or census folder over the same parameter.
fn load_overlay(dir: &Path, param: &str) -> Result<Vec<Att>> {
    let c = read_parquet(&dir.join("cases.parquet"))
        .with_context(|| format!("--overlay {}", dir.display()))?;
    let col = c.column(param).with_context(|| {
        format!(
            "--overlay {}: cases.parquet has no column `{param}` (the continued parameter)",
            dir.display()
        )
    })?;
    let xs: Vec<f64> = col
        .cast(&polars::prelude::DataType::Float64)?
        .f64()?
        .iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect();
    let ids: Vec<u64> = c.column("case_id")?.u64()?.into_no_null_iter().collect();
    let apath = dir.join("attractors.parquet");
    if apath.exists() {
        let a = read_parquet(&apath)?;
        let aid: Vec<u64> = a.column("case_id")?.u64()?.into_no_null_iter().collect();
        let reg = strings(&a, "regime")?;
        let (lo, hi) = (
            f64s(&a, "bit_speed_min_rad_s")?,
            f64s(&a, "bit_speed_max_rad_s")?,
        );
        let index: std::collections::HashMap<u64, usize> =
            ids.iter().enumerate().map(|(i, id)| (*id, i)).collect();
        return Ok((0..aid.len())
            .filter_map(|k| {
                index.get(&aid[k]).map(|&i| Att {
                    x: xs[i],
                    w_min: lo[k],
                    w_max: hi[k],
                    regime: reg[k].clone(),
                })
            })
            .collect());
    }
    let reg = strings(&c, "regime")?;
    let (lo, hi) = (
        f64s(&c, "bit_speed_min_rad_s")?,
        f64s(&c, "bit_speed_max_rad_s")?,
    );
    Ok((0..ids.len())
        .map(|i| Att {
            x: xs[i],
            w_min: lo[i],
            w_max: hi[i],
            regime: reg[i].clone(),
        })
        .collect())
}

fn draw_on<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, d: &Data) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (w, _) = root.dim_in_pixel();
    let (left, right) = root.split_horizontally(w - 250);
    let conv = |v: f64| {
        if d.rpm {
            v * 60.0 / (2.0 * std::f64::consts::PI)
        } else {
            v
        }
    };
    let finite = |v: &f64| v.is_finite();
    let xs = d
        .points
        .iter()
        .map(|p| p.x)
        .chain(d.overlay.iter().map(|a| a.x));
    let (x0, x1) = xs
        .filter(finite)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let ys = d
        .points
        .iter()
        .flat_map(|p| [p.w_min, p.w_max])
        .chain(d.overlay.iter().flat_map(|a| [a.w_min, a.w_max]))
        .map(conv);
    let (y0, y1) = ys
        .filter(finite)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let (x0, x1) = if x0.is_finite() && x1 > x0 {
        (x0, x1)
    } else {
        (0.0, 1.0)
    };
    let (y0, y1) = if y0.is_finite() && y1 > y0 {
        (y0, y1)
    } else {
        (0.0, 1.0)
    };
    let (px, py) = ((x1 - x0) * 0.03, (y1 - y0) * 0.05);
    let mut chart = ChartBuilder::on(&left)
        .caption(&d.title, (SANS, 24))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .x_desc(describe(&d.param))
        .y_desc(if d.depth {
            "x, smallest and largest over the orbit (mm)"
        } else if d.rpm {
            "bit speed, smallest and largest over the orbit (rpm)"
        } else {
            "bit speed, smallest and largest over the orbit (rad/s)"
        })
        .label_style((SANS, 15))
        .axis_desc_style((SANS, 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(drawing_error)?;
    // The overlaid attractors: their bit-speed range, behind the branches.
    for a in &d.overlay {
        let c = regime_color(a.regime.as_deref()).mix(0.45);
        if a.w_min == a.w_max {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (a.x, conv(a.w_min)),
                    2,
                    c.filled(),
                )))
                .map_err(drawing_error)?;
        } else {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(a.x, conv(a.w_min)), (a.x, conv(a.w_max))],
                    c.stroke_width(4),
                )))
                .map_err(drawing_error)?;
        }
    }
    // Each branch's min and max curves, cut into runs of one stability.
    let mut start = 0;
    while start < d.points.len() {
        let mut end = start;
        while end + 1 < d.points.len() && d.points[end + 1].branch == d.points[start].branch {
            end += 1;
        }
        let pts = &d.points[start..=end];
        for pick in [0, 1] {
            let y = |p: &Pt| conv(if pick == 0 { p.w_min } else { p.w_max });
            let mut i = 0;
            while i + 1 < pts.len() {
                let mut j = i + 1;
                while j + 1 < pts.len() && pts[j].stable == pts[i].stable {
                    j += 1;
                }
                let line: Vec<(f64, f64)> = pts[i..=j].iter().map(|p| (p.x, y(p))).collect();
                let color = family_color(&pts[i].family);
                if pts[i].stable {
                    chart
                        .draw_series(LineSeries::new(line, color.stroke_width(2)))
                        .map_err(drawing_error)?;
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(line, 6, 5, color.stroke_width(2)))
                        .map_err(drawing_error)?;
                }
                i = j;
            }
        }
        start = end + 1;
    }
    // Special points, each named beside its marker; labels that would
    // overlap an earlier one move down a line.
    let mut placed: Vec<(i32, i32)> = Vec::new();
    let mut specials: Vec<&Sp> = d.specials.iter().collect();
    specials.sort_by(|a, b| a.x.partial_cmp(&b.x).unwrap_or(std::cmp::Ordering::Equal));
    for s in specials {
        let (c, name) = kind_style(&s.kind);
        let (a, b) = ((s.x, conv(s.w_min)), (s.x, conv(s.w_max)));
        chart
            .draw_series([a, b].into_iter().map(|p| Circle::new(p, 5, c.filled())))
            .map_err(drawing_error)?;
        let (px, mut py) = chart.backend_coord(&b);
        py -= 22;
        while placed
            .iter()
            .any(|&(x, y)| (x - px).abs() < 150 && (y - py).abs() < 18)
        {
            py += 18;
        }
        placed.push((px, py));
        let (_, by) = chart.backend_coord(&b);
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(b)
                    + Text::new(
                        format!("{name} {:.4}", s.x),
                        (8, py - by),
                        (SANS, 14).into_font().color(&c),
                    ),
            ))
            .map_err(drawing_error)?;
    }
    // The legend, beside the chart (it covers no data).
    let right = right.margin(60, 10, 10, 10);
    let mut y = 0i32;
    let line = |area: &DrawingArea<DB, Shift>,
                y: i32,
                c: RGBColor,
                dashed: bool,
                text: &str|
     -> Result<()> {
        if dashed {
            for k in 0..4 {
                area.draw(&PathElement::new(
                    vec![(k * 10, y + 8), (k * 10 + 6, y + 8)],
                    c.stroke_width(2),
                ))
                .map_err(drawing_error)?;
            }
        } else {
            area.draw(&PathElement::new(
                vec![(0, y + 8), (36, y + 8)],
                c.stroke_width(2),
            ))
            .map_err(drawing_error)?;
        }
        area.draw(&Text::new(text.to_owned(), (44, y), (SANS, 15)))
            .map_err(drawing_error)?;
        Ok(())
    };
    for (fam, name) in [
        ("steady_rotation", "steady rotation"),
        ("cycle", "cycle"),
        ("period_2", "period-2 orbit"),
        ("torus", "lobed torus"),
    ] {
        if d.points.iter().any(|p| p.family == fam) {
            line(
                &right,
                y,
                family_color(fam),
                false,
                &format!("{name}, stable"),
            )?;
            y += 22;
            line(
                &right,
                y,
                family_color(fam),
                true,
                &format!("{name}, unstable"),
            )?;
            y += 22;
        }
    }
    let mut kinds: Vec<&str> = d.specials.iter().map(|s| s.kind.as_str()).collect();
    kinds.dedup();
    kinds.sort_unstable();
    kinds.dedup();
    for k in kinds {
        let (c, name) = kind_style(k);
        right
            .draw(&Circle::new((18, y + 8), 5, c.filled()))
            .map_err(drawing_error)?;
        right
            .draw(&Text::new(name.to_owned(), (44, y), (SANS, 15)))
            .map_err(drawing_error)?;
        y += 22;
    }
    if !d.overlay.is_empty() {
        line(
            &right,
            y,
            RGBColor(130, 200, 150),
            false,
            "settled attractors (overlay)",
        )?;
    }
    Ok(())
}

/// The two-parameter curves: each special kind's parameter value against
/// the second parameter.
fn draw_curves<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, dir: &Path) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let c = read_parquet(&dir.join("curves.parquet"))?;
    let curve = strings_or_empty(&c, "curve")?;
    let kind = strings_or_empty(&c, "kind")?;
    let (x, y) = (f64s(&c, "param_value")?, f64s(&c, "second_value")?);
    let param = strings_or_empty(&c, "param")?
        .first()
        .cloned()
        .unwrap_or_default();
    let second = strings_or_empty(&c, "second_param")?
        .first()
        .cloned()
        .unwrap_or_default();
    let fold = |v: &[f64]| {
        v.iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            })
    };
    let ((x0, x1), (y0, y1)) = (fold(&x), fold(&y));
    let pad = |a: f64, b: f64| if b > a { (b - a) * 0.05 } else { 1.0 };
    let (w, _) = root.dim_in_pixel();
    let (left, right) = root.split_horizontally(w - 250);
    let mut chart = ChartBuilder::on(&left)
        .caption(
            format!(
                "Special points in ({}, {})",
                describe(&param),
                describe(&second)
            ),
            (SANS, 24),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(
            (x0 - pad(x0, x1))..(x1 + pad(x0, x1)),
            (y0 - pad(y0, y1))..(y1 + pad(y0, y1)),
        )
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .x_desc(describe(&param))
        .y_desc(describe(&second))
        .label_style((SANS, 15))
        .axis_desc_style((SANS, 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(drawing_error)?;
    let mut names: Vec<&String> = curve.iter().collect();
    names.sort();
    names.dedup();
    let right = right.margin(60, 10, 10, 10);
    for (n, name) in names.iter().enumerate() {
        let idx: Vec<usize> = (0..curve.len()).filter(|&i| &curve[i] == *name).collect();
        let (col, _) = kind_style(&kind[idx[0]]);
        // The cycle family's points lighter than steady rotation's.
        let col = if name.starts_with("cycle") && kind[idx[0]] != "fold" {
            RGBColor(col.0 / 2 + 100, col.1 / 2 + 100, col.2 / 2 + 100)
        } else {
            col
        };
        let pts: Vec<(f64, f64)> = idx.iter().map(|&i| (x[i], y[i])).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
            .map_err(drawing_error)?;
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, col.filled())))
            .map_err(drawing_error)?;
        let yy = 22 * n as i32;
        right
            .draw(&PathElement::new(
                vec![(0, yy + 8), (36, yy + 8)],
                col.stroke_width(2),
            ))
            .map_err(drawing_error)?;
        right
            .draw(&Text::new(name.replace(':', ", "), (44, yy), (SANS, 15)))
            .map_err(drawing_error)?;
    }
    Ok(())
}

/// Draws `continuation.{png,svg}` (and `curves.{png,svg}` where there is a
/// second parameter) into `dir`.
pub fn draw(dir: &Path, overlay: Option<&Path>, units: Units) -> Result<Vec<PathBuf>> {
    let d = load(dir, overlay, units)?;
    let mut files = render(
        &dir.join("continuation"),
        (1250, 760),
        |r| draw_on(r, &d),
        |r| draw_on(r, &d),
    )?;
    if dir.join("curves.parquet").exists() {
        files.extend(render(
            &dir.join("curves"),
            (1150, 760),
            |r| draw_curves(r, dir),
            |r| draw_curves(r, dir),
        )?);
    }
    Ok(files)
}
