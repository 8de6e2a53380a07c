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
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    area.present().map_err(|e| e.to_string())?;
    Ok(())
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
