//! The criterion over the number of postures (PNG and SVG, with `plotters`): the
//! D-efficiency `O1_k / O1*` of the top-k candidates by optimal weight (equal
//! weights), the threshold of the plateau rule, and the chosen k after the exchange.

use super::PostureDesign;
use crate::Error;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const STEM: &str = "criterion_vs_postures";

/// The stems of the plots [`write_plots`] draws (each as `.png` and `.svg`).
pub(crate) fn plot_stems() -> Vec<&'static str> {
    vec![STEM]
}

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &PostureDesign,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    area.fill(&WHITE).map_err(e)?;
    let pts: Vec<(f64, f64)> = d
        .curve
        .iter()
        .filter(|p| p.efficiency.is_finite())
        .map(|p| (p.k as f64, p.efficiency))
        .collect();
    let (k0, k1) = (
        d.k_min as f64 - 0.5,
        d.curve.last().map_or(d.k_min, |p| p.k) as f64 + 0.5,
    );
    let ymin = pts
        .iter()
        .map(|p| p.1)
        .fold(1.0f64, f64::min)
        .clamp(0.0, 0.9)
        - 0.02;
    let n = d.n_params() as f64;
    let after = ((d.chosen.criteria.log_det - d.optimum.criteria.log_det) / n).exp();
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "D-efficiency of the top-k postures (k = {} chosen, {} candidates)",
                d.chosen.k,
                d.filtered.feasible.len()
            ),
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(k0..k1, ymin.max(0.0)..1.02f64)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("number of postures k")
        .y_desc("O1_k / O1* (weighted optimum)")
        .draw()
        .map_err(e)?;
    let blue = RGBColor(67, 147, 195);
    let red = RGBColor(214, 96, 77);
    chart
        .draw_series(LineSeries::new(pts.clone(), blue.stroke_width(2)))
        .map_err(e)?
        .label("top-k by optimal weight, equal weights")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], blue));
    let peak = pts.iter().map(|p| p.1).fold(0.0f64, f64::max);
    let threshold = peak * d.config.plateau;
    chart
        .draw_series(LineSeries::new(
            vec![(k0, threshold), (k1, threshold)],
            BLACK.mix(0.5),
        ))
        .map_err(e)?
        .label(format!("{} x the peak", d.config.plateau))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.mix(0.5)));
    let k = d.chosen.k as f64;
    chart
        .draw_series(LineSeries::new(
            vec![(k, ymin.max(0.0)), (k, 1.02)],
            red.mix(0.6),
        ))
        .map_err(e)?;
    chart
        .draw_series(std::iter::once(Circle::new((k, after), 5, red.filled())))
        .map_err(e)?
        .label(format!("chosen k = {} after the exchange", d.chosen.k))
        .legend(move |(x, y)| Circle::new((x + 8, y), 4, red.filled()));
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

/// Writes the plot into `dir`; returns the files written.
pub(crate) fn write_plots(d: &PostureDesign, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    crate::plot_font::register();
    let png = dir.join(format!("{STEM}.png"));
    let svg = dir.join(format!("{STEM}.svg"));
    crate::plot_font::write_png(&png, (1000, 520), |area| draw(area, d))
        .map_err(|e| Error::in_file(&png, format!("cannot draw: {e}")))?;
    {
        let area = SVGBackend::new(&svg, (1000, 520)).into_drawing_area();
        draw(&area, d).map_err(|e| Error::in_file(&svg, format!("cannot draw: {e}")))?;
    }
    Ok(vec![png, svg])
}
