//! Plots of the residuals before and after calibration, per posture (PNG and SVG,
//! with `plotters`): one bar pair per posture, calibration postures then held-out
//! ones (shaded), in mm (position / plane distance) or degrees (orientation).

use super::config::CalibrationConfig;
use super::results::{CalibrationResult, ErrorStats};
use crate::Error;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

struct Series<'a> {
    title: String,
    unit: &'a str,
    before: Vec<f64>,
    after: Vec<f64>,
    n_train: usize,
}

fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, s: &Series) -> Result<(), String> {
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let n = s.before.len();
    let ymax = s
        .before
        .iter()
        .chain(&s.after)
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max)
        .max(1e-9)
        * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(&s.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(0f64..n as f64, 0f64..ymax)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_desc("posture")
        .y_desc(s.unit)
        .draw()
        .map_err(|e| e.to_string())?;
    if s.n_train < n {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(s.n_train as f64, 0.0), (n as f64, ymax)],
                RGBColor(235, 235, 235).filled(),
            )))
            .map_err(|e| e.to_string())?;
    }
    let bars = |v: &[f64], off: f64, color: RGBColor| {
        v.iter()
            .enumerate()
            .filter(|(_, x)| x.is_finite())
            .map(move |(i, &x)| {
                Rectangle::new(
                    [(i as f64 + off, 0.0), (i as f64 + off + 0.4, x)],
                    color.filled(),
                )
            })
            .collect::<Vec<_>>()
    };
    chart
        .draw_series(bars(&s.before, 0.1, RGBColor(214, 96, 77)))
        .map_err(|e| e.to_string())?
        .label("before (nominal joints)")
        .legend(|(x, y)| {
            Rectangle::new(
                [(x, y - 5), (x + 10, y + 5)],
                RGBColor(214, 96, 77).filled(),
            )
        });
    chart
        .draw_series(bars(&s.after, 0.5, RGBColor(67, 147, 195)))
        .map_err(|e| e.to_string())?
        .label("after (calibrated)")
        .legend(|(x, y)| {
            Rectangle::new(
                [(x, y - 5), (x + 10, y + 5)],
                RGBColor(67, 147, 195).filled(),
            )
        });
    legend_and_present(&mut chart, area)
}

/// The legend (upper right), then the area presented.
fn legend_and_present<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    area.present().map_err(|e| e.to_string())
}

fn join(
    a: &ErrorStats,
    b: Option<&ErrorStats>,
    pick: fn(&ErrorStats) -> &Vec<f64>,
    scale: f64,
) -> Vec<f64> {
    let mut v: Vec<f64> = pick(a).iter().map(|x| x * scale).collect();
    if let Some(b) = b {
        v.extend(pick(b).iter().map(|x| x * scale));
    }
    v
}

/// The stems of the plots [`write_plots`] draws for `cfg` (each as `.png` and `.svg`):
/// the position (or, for plane contacts, distance) errors, and the orientation
/// errors when orientation is measured.
pub(crate) fn plot_stems(cfg: &CalibrationConfig) -> Vec<&'static str> {
    if cfg.measurement == super::config::MeasurementKind::Plane {
        vec!["plane_distances"]
    } else if cfg.measures_orientation() {
        vec!["position_errors", "orientation_errors"]
    } else {
        vec!["position_errors"]
    }
}

/// Writes the residual plots into `dir`; returns the files written.
pub(crate) fn write_plots(r: &CalibrationResult, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    crate::plot_font::register();
    let held = if r.heldout.is_empty() {
        ""
    } else {
        " (shaded: held out)"
    };
    let plane = r.config.measurement == super::config::MeasurementKind::Plane;
    let mut series = vec![Series {
        title: if plane {
            format!("distance to the contact plane per posture{held}")
        } else {
            format!("position error per posture{held}")
        },
        unit: "mm",
        before: join(
            &r.before_train,
            r.before_heldout.as_ref(),
            |s| &s.position,
            1e3,
        ),
        after: join(
            &r.after_train,
            r.after_heldout.as_ref(),
            |s| &s.position,
            1e3,
        ),
        n_train: r.train.len(),
    }];
    if r.config.measures_orientation() && !plane {
        series.push(Series {
            title: format!("orientation error per posture{held}"),
            unit: "deg",
            before: join(
                &r.before_train,
                r.before_heldout.as_ref(),
                |s| &s.orientation,
                180.0 / std::f64::consts::PI,
            ),
            after: join(
                &r.after_train,
                r.after_heldout.as_ref(),
                |s| &s.orientation,
                180.0 / std::f64::consts::PI,
            ),
            n_train: r.train.len(),
        });
    }
    let mut files = Vec::new();
    for (s, stem) in series.iter().zip(plot_stems(&r.config)) {
        let png = dir.join(format!("{stem}.png"));
        let svg = dir.join(format!("{stem}.svg"));
        crate::plot_font::write_png(&png, (1000, 480), |area| draw(area, s))
            .map_err(|e| Error::in_file(&png, format!("cannot draw: {e}")))?;
        {
            let area = SVGBackend::new(&svg, (1000, 480)).into_drawing_area();
            draw(&area, s).map_err(|e| Error::in_file(&svg, format!("cannot draw: {e}")))?;
        }
        files.push(png);
        files.push(svg);
    }
    Ok(files)
}

/// One bar series of [`draw_grouped`]: its label, colour and one value per category.
type BarSeries<'a> = (&'a str, RGBColor, Vec<f64>);

/// A grouped-bars plot: file stem, title, unit, categories, series.
type GroupedPlot<'a> = (&'a str, String, &'a str, &'a [String], &'a [BarSeries<'a>]);

/// Grouped bars: per category one bar per series.
fn draw_grouped<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    unit: &str,
    categories: &[String],
    series: &[BarSeries],
) -> Result<(), String> {
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    let n = categories.len();
    let ymax = series
        .iter()
        .flat_map(|s| s.2.iter())
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max)
        .max(1e-9)
        * 1.15;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(0f64..n as f64, 0f64..ymax)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(unit)
        .draw()
        .map_err(|e| e.to_string())?;
    // The category names under their groups (in pixels: the mesh places its labels
    // at round values, not at the groups' middles).
    let style =
        ("sans-serif", 14)
            .into_font()
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ));
    for (i, c) in categories.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(i as f64 + 0.5, 0.0));
        area.draw(&Text::new(c.clone(), (px, py + 8), style.clone()))
            .map_err(|e| e.to_string())?;
    }
    let w = 0.8 / series.len() as f64;
    for (k, (label, color, v)) in series.iter().enumerate() {
        let color = *color;
        chart
            .draw_series(
                v.iter()
                    .enumerate()
                    .filter(|(_, x)| x.is_finite())
                    .map(|(i, &x)| {
                        let x0 = i as f64 + 0.1 + k as f64 * w;
                        Rectangle::new([(x0, 0.0), (x0 + w * 0.9, x)], color.filled())
                    }),
            )
            .map_err(|e| e.to_string())?
            .label(*label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 10, y + 5)], color.filled()));
    }
    legend_and_present(&mut chart, area)
}

/// The stems of the plots [`write_tpose_plots`] draws.
pub(crate) fn tpose_plot_stems() -> Vec<&'static str> {
    vec!["tpose_residuals", "segment_lengths"]
}

/// The T-pose calibration's plots into `dir`: the RMS joint-centre and marker distances
/// per group on the held-out frames (else the fit ones) for the table's, the
/// lengths-only and the calibrated model; the segment lengths, table and calibrated.
pub(crate) fn write_tpose_plots(
    r: &super::tpose::TposeResult,
    dir: &Path,
) -> Result<Vec<PathBuf>, Error> {
    use super::tpose::GROUPS;
    crate::plot_font::register();
    let (which, ev) = match (&r.heldout, &r.lengths_only_heldout, &r.nominal_heldout) {
        (Some(h), Some(l), Some(n)) => ("held-out", [n, l, h]),
        _ => ("fit", [&r.nominal_fit, &r.lengths_only_fit, &r.fit]),
    };
    let mut cats = vec!["centres".to_string()];
    cats.extend(GROUPS.iter().map(|g| g.replace('_', " ")));
    let vals = |e: &super::tpose::Evaluation| -> Vec<f64> {
        std::iter::once(e.centre_rmse)
            .chain(e.group_rmse.iter().copied())
            .map(|x| 1e3 * x)
            .collect()
    };
    let residuals: Vec<BarSeries> = vec![
        ("table (URDF)", RGBColor(214, 96, 77), vals(ev[0])),
        ("lengths only", RGBColor(244, 165, 130), vals(ev[1])),
        ("calibrated", RGBColor(67, 147, 195), vals(ev[2])),
    ];
    let lengths: Vec<BarSeries> = vec![
        (
            "table (URDF)",
            RGBColor(214, 96, 77),
            r.segments.iter().map(|s| s.nominal).collect(),
        ),
        (
            "calibrated",
            RGBColor(67, 147, 195),
            r.segments.iter().map(|s| s.calibrated).collect(),
        ),
    ];
    let seg_names: Vec<String> = r
        .segments
        .iter()
        .map(|s| {
            s.name
                .replace("left_", "L ")
                .replace("right_", "R ")
                .replace('_', " ")
        })
        .collect();
    let plots: [GroupedPlot; 2] = [
        (
            "tpose_residuals",
            format!(
                "RMS distance per group, {which} frames ({} frames)",
                ev[2].frames
            ),
            "mm",
            &cats,
            &residuals,
        ),
        (
            "segment_lengths",
            "segment lengths".to_string(),
            "m",
            &seg_names,
            &lengths,
        ),
    ];
    let mut files = Vec::new();
    for (stem, title, unit, cats, series) in plots {
        let png = dir.join(format!("{stem}.png"));
        let svg = dir.join(format!("{stem}.svg"));
        crate::plot_font::write_png(&png, (1100, 480), |area| {
            draw_grouped(area, &title, unit, cats, series)
        })
        .map_err(|e| Error::in_file(&png, format!("cannot draw: {e}")))?;
        {
            let area = SVGBackend::new(&svg, (1100, 480)).into_drawing_area();
            draw_grouped(&area, &title, unit, cats, series)
                .map_err(|e| Error::in_file(&svg, format!("cannot draw: {e}")))?;
        }
        files.push(png);
        files.push(svg);
    }
    Ok(files)
}
