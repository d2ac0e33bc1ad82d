//! The single-case view (the paper's Figures 3, 5, 7 and 8): axial and
//! torsional phase portraits, bit and table angle, their difference, and
//! bit speed and axial displacement against time, with stick intervals and
//! contact losses marked.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use drillsweep_model::units::rad_s_to_rpm;
use drillsweep_model::{Case, Sample, Summary};
use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::{SANS, Units, drawing_error, regime_label, render};

/// Writes a time history as Parquet.
pub fn write_trajectory(path: &Path, s: &[Sample]) -> Result<()> {
    let mut df = trajectory_frame(s)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    crate::output::table::write_parquet(path, &mut df)
}

/// The time history as a table (the columns of `simulate --trajectory`).
pub fn trajectory_frame(s: &[Sample]) -> Result<DataFrame> {
    let c = |n: &str, f: fn(&Sample) -> f64| {
        Column::new(n.into(), s.iter().map(f).collect::<Vec<f64>>())
    };
    let df = DataFrame::new(
        s.len(),
        vec![
            c("t_s", |x| x.t_s),
            c("x_m", |x| x.x_m),
            c("v_m_s", |x| x.v_m_s),
            c("phi_rad", |x| x.phi_rad),
            c("phi_dot_rad_s", |x| x.phi_dot_rad_s),
            c("phi_mr_rad", |x| x.phi_mr_rad),
            c("wob_n", |x| x.wob_n),
            c("tob_n_m", |x| x.tob_n_m),
        ],
    )?;
    Ok(df)
}

struct Panel<'a> {
    title: &'a str,
    xlab: String,
    ylab: String,
    pts: Vec<(f64, f64)>,
    /// Intervals of the x axis to shade (stick or contact loss).
    shade: Vec<(f64, f64)>,
    shade_color: RGBColor,
    second: Vec<(f64, f64)>,
}

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (a, b) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let pad = ((b - a) * 0.05).max(1e-9 * a.abs().max(1.0));
    (a - pad, b + pad)
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (x0, x1) = range(p.pts.iter().chain(&p.second).map(|q| q.0));
    let (y0, y1) = range(p.pts.iter().chain(&p.second).map(|q| q.1));
    let mut chart = ChartBuilder::on(area)
        .caption(p.title, (SANS, 16))
        .margin(8)
        .x_label_area_size(38)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .x_desc(p.xlab.as_str())
        .y_desc(p.ylab.as_str())
        .label_style((SANS, 12))
        .axis_desc_style((SANS, 13))
        .x_labels(6)
        .y_labels(6)
        .light_line_style(RGBColor(238, 238, 238))
        .draw()
        .map_err(drawing_error)?;
    chart
        .draw_series(
            p.shade.iter().map(|&(a, b)| {
                Rectangle::new([(a, y0), (b, y1)], p.shade_color.mix(0.25).filled())
            }),
        )
        .map_err(drawing_error)?;
    if !p.second.is_empty() {
        chart
            .draw_series(LineSeries::new(
                p.second.iter().copied(),
                RGBColor(230, 120, 0).stroke_width(1),
            ))
            .map_err(drawing_error)?;
    }
    chart
        .draw_series(LineSeries::new(
            p.pts.iter().copied(),
            RGBColor(20, 60, 160).stroke_width(1),
        ))
        .map_err(drawing_error)?;
    Ok(())
}

/// Runs of time where `pred` holds, from the samples.
fn intervals(s: &[Sample], pred: impl Fn(&Sample) -> bool) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut open: Option<f64> = None;
    for x in s {
        match (pred(x), open) {
            (true, None) => open = Some(x.t_s),
            (false, Some(a)) => {
                out.push((a, x.t_s));
                open = None;
            }
            _ => {}
        }
    }
    if let (Some(a), Some(l)) = (open, s.last()) {
        out.push((a, l.t_s));
    }
    out
}

/// Draws `case.png` and `case.svg` in `dir` from the steady-state samples.
pub fn single_case(
    dir: &Path,
    case: &Case,
    s: &Summary,
    samples: &[Sample],
    units: Units,
) -> Result<Vec<PathBuf>> {
    if samples.len() < 2 {
        bail!("too few recorded samples to draw");
    }
    let p = &case.params;
    let speed = |w: f64| match units {
        Units::Si => w,
        Units::Field => rad_s_to_rpm(w),
    };
    let sp_unit = match units {
        Units::Si => "rad/s",
        Units::Field => "rpm",
    };
    let stick = intervals(samples, |x| {
        x.phi_dot_rad_s <= case.criteria.stick_speed_rad_s
    });
    let n_b = f64::from(p.formation.n_b);
    let off = intervals(samples, |x| {
        x.x_m - p.formation.s0_m * (n_b * x.phi_rad).sin() <= case.criteria.bounce_gap_m
    });
    let t0 = samples[0].t_s;
    let twist: Vec<(f64, f64)> = samples
        .iter()
        .map(|x| (x.t_s, x.phi_mr_rad - x.phi_rad))
        .collect();
    let panels = [
        Panel {
            title: "(a) axial phase portrait",
            xlab: "x (mm)".into(),
            ylab: "x' (mm/s)".into(),
            pts: samples
                .iter()
                .map(|x| (x.x_m * 1e3, x.v_m_s * 1e3))
                .collect(),
            shade: vec![],
            shade_color: BLUE,
            second: vec![],
        },
        Panel {
            title: "(b) torsional phase portrait",
            xlab: "phi_mr - phi (rad)".into(),
            ylab: format!("phi' ({sp_unit})"),
            pts: samples
                .iter()
                .map(|x| (x.phi_mr_rad - x.phi_rad, speed(x.phi_dot_rad_s)))
                .collect(),
            shade: vec![],
            shade_color: BLUE,
            second: vec![],
        },
        Panel {
            title: "(c) bit phi (blue) and table phi_mr (orange)",
            xlab: "t (s)".into(),
            ylab: "angle (rad)".into(),
            pts: samples.iter().map(|x| (x.t_s, x.phi_rad)).collect(),
            shade: stick.clone(),
            shade_color: RGBColor(0, 150, 60),
            second: samples.iter().map(|x| (x.t_s, x.phi_mr_rad)).collect(),
        },
        Panel {
            title: "(d) table ahead of bit, phi_mr - phi",
            xlab: "t (s)".into(),
            ylab: "rad".into(),
            pts: twist,
            shade: stick.clone(),
            shade_color: RGBColor(0, 150, 60),
            second: vec![],
        },
        Panel {
            title: "(e) bit speed (green: stick)",
            xlab: "t (s)".into(),
            ylab: format!("phi' ({sp_unit})"),
            pts: samples
                .iter()
                .map(|x| (x.t_s, speed(x.phi_dot_rad_s)))
                .collect(),
            shade: stick,
            shade_color: RGBColor(0, 150, 60),
            second: vec![],
        },
        Panel {
            title: "(f) x (blue), rock s0 sin(n_b phi) (orange); blue band: off bottom",
            xlab: "t (s)".into(),
            ylab: "mm".into(),
            pts: samples.iter().map(|x| (x.t_s, x.x_m * 1e3)).collect(),
            shade: off,
            shade_color: RGBColor(30, 90, 220),
            second: samples
                .iter()
                .map(|x| (x.t_s, p.formation.s0_m * (n_b * x.phi_rad).sin() * 1e3))
                .collect(),
        },
    ];
    let title = format!(
        "{:.0} m {}, {:.1} rpm, WOB {:.1} kN, k_c {:.3e} N/m: {} (stick {:.3}, bounce {:.3}, from t = {t0:.0} s)",
        p.operating.depth_m,
        p.formation.lithology,
        rad_s_to_rpm(p.operating.omega_mr_rad_s),
        p.operating.f_b_n / 1e3,
        p.formation.k_c_n_per_m,
        regime_label(s.regime.as_str()),
        s.stick_fraction,
        s.bounce_fraction
    );
    fn draw_all<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        title: &str,
        panels: &[Panel],
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (head, body) = root.split_vertically(40);
        head.draw(&Text::new(
            title.to_owned(),
            (16, 10),
            (SANS, 18).into_font(),
        ))
        .map_err(drawing_error)?;
        for (a, p) in body.split_evenly((2, 3)).iter().zip(panels) {
            draw_panel(a, p)?;
        }
        Ok(())
    }
    render(
        &dir.join("case"),
        (1500, 900),
        |r| draw_all(r, &title, &panels),
        |r| draw_all(r, &title, &panels),
    )
}
