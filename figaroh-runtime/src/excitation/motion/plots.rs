//! The designed motion's plots (PNG and SVG, with `plotters`): every joint's position
//! over time with its softened limits and the waypoints, and the criterion per SQP
//! iteration of every posture and segment.

use super::MotionDesign;
use crate::Error;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const TRAJ: &str = "joint_trajectories";
const CRIT: &str = "criterion_per_iteration";

/// The stems of the plots [`write_plots`] draws (each as `.png` and `.svg`).
pub(crate) fn plot_stems() -> Vec<&'static str> {
    vec![TRAJ, CRIT]
}

const BLUE: RGBColor = RGBColor(67, 147, 195);
const RED: RGBColor = RGBColor(214, 96, 77);

fn draw_trajectories<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &MotionDesign,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    area.fill(&WHITE).map_err(e)?;
    let nj = d.joints.len();
    let cols = if nj > 4 { 2 } else { 1 };
    let rows = nj.div_ceil(cols);
    let panels = area.split_evenly((rows, cols));
    let t1 = d.trajectory.last().map_or(1.0, |t| t.0).max(d.ts);
    let seg = d.spacing * d.segments.first().map_or(1, |s| s.waypoints.len() - 1) as f64;
    for (j, panel) in panels.iter().enumerate().take(nj) {
        let (lo, hi) = (d.limits.lower[j], d.limits.upper[j]);
        let pad = 0.15 * (hi - lo);
        let mut chart = ChartBuilder::on(panel)
            .caption(&d.joints[j], ("sans-serif", 16))
            .margin(6)
            .x_label_area_size(28)
            .y_label_area_size(48)
            .build_cartesian_2d(0.0..t1, (lo - pad)..(hi + pad))
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc("q")
            .light_line_style(WHITE)
            .draw()
            .map_err(e)?;
        for l in [lo, hi] {
            chart
                .draw_series(LineSeries::new(vec![(0.0, l), (t1, l)], RED.mix(0.7)))
                .map_err(e)?;
        }
        chart
            .draw_series(LineSeries::new(
                d.trajectory.iter().map(|(t, q, ..)| (*t, q[j])),
                BLUE.stroke_width(2),
            ))
            .map_err(e)?;
        let pts: Vec<(f64, f64)> = d
            .segments
            .iter()
            .enumerate()
            .flat_map(|(k, s)| {
                s.waypoints
                    .iter()
                    .enumerate()
                    .map(move |(i, w)| (k as f64 * seg + i as f64 * d.spacing, w[j]))
            })
            .collect();
        chart
            .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, BLACK.filled())))
            .map_err(e)?;
    }
    area.present().map_err(e)?;
    Ok(())
}

fn draw_criterion<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &MotionDesign,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    area.fill(&WHITE).map_err(e)?;
    let series: Vec<(String, &Vec<f64>)> = d
        .postures
        .iter()
        .enumerate()
        .map(|(i, p)| (format!("posture {} (static)", i + 1), &p.solve.history))
        .chain(
            d.segments
                .iter()
                .enumerate()
                .map(|(i, s)| (format!("segment {}", i + 1), &s.solve.history)),
        )
        .filter(|(_, h)| !h.is_empty())
        .collect();
    let n = series.iter().map(|(_, h)| h.len()).max().unwrap_or(1) as f64;
    let vals = series
        .iter()
        .flat_map(|(_, h)| h.iter())
        .filter(|x| x.is_finite());
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
        (a.min(x), b.max(x))
    });
    let (lo, hi) = if lo.is_finite() {
        (lo, hi.max(lo + 1.0))
    } else {
        (0.0, 1.0)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(
            "criterion log det per SQP iteration (kept start)",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..n, (lo - 0.05 * (hi - lo))..(hi + 0.05 * (hi - lo)))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("iteration")
        .y_desc("log det (stacked)")
        .draw()
        .map_err(e)?;
    for (i, (name, h)) in series.iter().enumerate() {
        let c = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(
                h.iter()
                    .enumerate()
                    .filter(|(_, y)| y.is_finite())
                    .map(|(k, y)| (k as f64, *y)),
                c.stroke_width(2),
            ))
            .map_err(e)?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(e)?;
    area.present().map_err(e)?;
    Ok(())
}

/// Writes the plots into `dir`; returns the files written.
pub(crate) fn write_plots(d: &MotionDesign, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    crate::plot_font::register();
    let mut files = Vec::new();
    let (png, svg) = (
        dir.join(format!("{TRAJ}.png")),
        dir.join(format!("{TRAJ}.svg")),
    );
    let size = (1100, 900);
    crate::plot_font::write_png(&png, size, |area| draw_trajectories(area, d))
        .map_err(|e| Error::in_file(&png, format!("cannot draw: {e}")))?;
    draw_trajectories(&SVGBackend::new(&svg, size).into_drawing_area(), d)
        .map_err(|e| Error::in_file(&svg, format!("cannot draw: {e}")))?;
    files.extend([png, svg]);
    let (png, svg) = (
        dir.join(format!("{CRIT}.png")),
        dir.join(format!("{CRIT}.svg")),
    );
    let size = (1000, 520);
    crate::plot_font::write_png(&png, size, |area| draw_criterion(area, d))
        .map_err(|e| Error::in_file(&png, format!("cannot draw: {e}")))?;
    draw_criterion(&SVGBackend::new(&svg, size).into_drawing_area(), d)
        .map_err(|e| Error::in_file(&svg, format!("cannot draw: {e}")))?;
    files.extend([png, svg]);
    Ok(files)
}
