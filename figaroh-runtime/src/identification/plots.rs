//! Plots (PNG and SVG, with `plotters`): measured vs estimated torque per joint, the
//! residuals per joint, and the `sigma%` of every base parameter (essential ones
//! highlighted).

use super::pipeline::{residual, IdentificationResult};
use crate::Error;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const STEMS: [&str; 3] = ["torques", "residuals", "sigma"];

/// The plot files `write_plots` writes.
pub(crate) fn plot_files() -> Vec<String> {
    STEMS
        .iter()
        .flat_map(|s| [format!("{s}.png"), format!("{s}.svg")])
        .collect()
}

/// One joint's curves: time, then the series.
struct Panel {
    title: String,
    t: Vec<f64>,
    /// `(label, values, colour)`.
    series: Vec<(&'static str, Vec<f64>, RGBColor)>,
    /// Indices where the time series has a gap (rows removed): start of a segment.
    breaks: Vec<usize>,
}

fn e(x: impl std::fmt::Display) -> String {
    x.to_string()
}

fn draw_panels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    unit: &str,
    panels: &[Panel],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(e)?;
    let cols = if panels.len() > 1 { 2 } else { 1 };
    let rows = panels.len().div_ceil(cols);
    let areas = root.split_evenly((rows, cols));
    for (area, p) in areas.iter().zip(panels) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (_, v, _) in &p.series {
            for &x in v {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            continue;
        }
        let pad = ((hi - lo) * 0.05).max(1e-9);
        let (t0, t1) = (
            p.t.first().copied().unwrap_or(0.0),
            p.t.last()
                .copied()
                .unwrap_or(1.0)
                .max(p.t.first().copied().unwrap_or(0.0) + 1e-9),
        );
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(56)
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc(unit)
            .x_labels(6)
            .y_labels(5)
            .draw()
            .map_err(e)?;
        for (label, v, colour) in &p.series {
            let mut first = true;
            let mut bounds = p.breaks.clone();
            bounds.push(v.len());
            let mut start = 0;
            for &end in &bounds {
                if end <= start {
                    continue;
                }
                let pts: Vec<(f64, f64)> = (start..end).map(|i| (p.t[i], v[i])).collect();
                let s = chart
                    .draw_series(LineSeries::new(pts, colour.stroke_width(1)))
                    .map_err(e)?;
                if first {
                    let c = *colour;
                    s.label(*label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c));
                    first = false;
                }
                start = end;
            }
        }
        if p.series.len() > 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 12))
                .draw()
                .map_err(e)?;
        }
    }
    root.present().map_err(e)?;
    Ok(())
}

fn draw_sigma<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    names: &[String],
    sigma: &[f64],
    essential: &[bool],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e)?;
    let n = names.len();
    let finite: Vec<f64> = sigma
        .iter()
        .copied()
        .filter(|x| x.is_finite() && *x > 0.0)
        .collect();
    let lo = finite
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .max(1e-3)
        / 2.0;
    let hi = finite.iter().copied().fold(0.0f64, f64::max).max(lo * 10.0) * 2.0;
    let mut chart = ChartBuilder::on(root)
        .caption(
            "relative standard deviation of the base parameters (dark: essential)",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(90)
        .y_label_area_size(64)
        .build_cartesian_2d((0..n).into_segmented(), (lo..hi).log_scale())
        .map_err(e)?;
    let names_c = names.to_vec();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n.max(1))
        .x_label_formatter(&move |x| match x {
            SegmentValue::CenterOf(i) => names_c.get(*i).cloned().unwrap_or_default(),
            _ => String::new(),
        })
        .x_label_style(
            ("sans-serif", 11)
                .into_font()
                .transform(FontTransform::Rotate90),
        )
        .y_desc("sigma [%]")
        .draw()
        .map_err(e)?;
    chart
        .draw_series(
            sigma
                .iter()
                .enumerate()
                .filter(|(_, s)| s.is_finite() && **s > 0.0)
                .map(|(i, &s)| {
                    let c = if essential[i] {
                        RGBColor(33, 102, 172)
                    } else {
                        RGBColor(171, 205, 230)
                    };
                    let mut r = Rectangle::new(
                        [
                            (SegmentValue::Exact(i), lo),
                            (SegmentValue::Exact(i + 1), s),
                        ],
                        c.filled(),
                    );
                    r.set_margin(0, 0, 2, 2);
                    r
                }),
        )
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Writes the plots of `r` into `dir`; returns the file names.
pub(crate) fn write_plots(r: &IdentificationResult, dir: &Path) -> Result<Vec<String>, Error> {
    crate::plot_font::register();
    std::fs::create_dir_all(dir)
        .map_err(|err| Error::in_file(dir, format!("cannot create the folder: {err}")))?;
    let fit = r.fit();
    let eqs = &r.equations;
    let res = residual(fit, eqs);
    let m = &r.model;
    let step = r.config.ts * r.config.processing.decimation.iter().product::<usize>() as f64;
    let t_of = |j: usize| -> Vec<f64> {
        eqs.kept[j]
            .iter()
            .map(|&s| (r.config.processing.trim as f64) * r.config.ts + s as f64 * step)
            .collect()
    };
    let breaks = |j: usize| -> Vec<usize> {
        (1..eqs.kept[j].len())
            .filter(|&i| eqs.kept[j][i] != eqs.kept[j][i - 1] + 1)
            .collect()
    };
    let mut torque_panels = Vec::new();
    let mut resid_panels = Vec::new();
    for (j, &jt) in m.active.iter().enumerate() {
        let rg = eqs.range(j);
        let meas: Vec<f64> = eqs.tau.rows_range(rg.clone()).iter().copied().collect();
        let rj: Vec<f64> = res.rows_range(rg).iter().copied().collect();
        let est: Vec<f64> = meas.iter().zip(&rj).map(|(a, b)| a - b).collect();
        let name = &m.model.joints[jt].name;
        torque_panels.push(Panel {
            title: format!("{name} (RMSE {:.3})", fit.rmse_per_joint[j]),
            t: t_of(j),
            series: vec![
                ("measured", meas, RGBColor(120, 120, 120)),
                ("estimated", est, RGBColor(214, 39, 40)),
            ],
            breaks: breaks(j),
        });
        resid_panels.push(Panel {
            title: name.to_string(),
            t: t_of(j),
            series: vec![("residual", rj, RGBColor(31, 119, 180))],
            breaks: breaks(j),
        });
    }
    let names: Vec<String> = (0..m.n_base())
        .map(|i| m.base_name(i).to_string())
        .collect();
    let sigma: Vec<f64> = fit.rel_std.iter().copied().collect();
    let essential: Vec<bool> = (0..m.n_base())
        .map(|i| r.essential.as_ref().is_some_and(|e| e.kept.contains(&i)))
        .collect();
    let h = 260 * torque_panels.len().div_ceil(2) as u32 + 40;
    let mut out = Vec::new();
    for stem in STEMS {
        for ext in ["png", "svg"] {
            let file = format!("{stem}.{ext}");
            let path = dir.join(&file);
            let size = if stem == "sigma" {
                (1400, 560)
            } else {
                (1400, h)
            };
            let res = match ext {
                "png" => crate::plot_font::write_png(&path, size, |area| {
                    draw_one(
                        stem,
                        area,
                        &torque_panels,
                        &resid_panels,
                        &names,
                        &sigma,
                        &essential,
                    )
                }),
                _ => {
                    let area = SVGBackend::new(&path, size).into_drawing_area();
                    draw_one(
                        stem,
                        &area,
                        &torque_panels,
                        &resid_panels,
                        &names,
                        &sigma,
                        &essential,
                    )
                }
            };
            res.map_err(|err| Error::in_file(&path, format!("cannot draw: {err}")))?;
            out.push(file);
        }
    }
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn draw_one<DB: DrawingBackend>(
    stem: &str,
    area: &DrawingArea<DB, Shift>,
    torque: &[Panel],
    resid: &[Panel],
    names: &[String],
    sigma: &[f64],
    essential: &[bool],
) -> Result<(), String> {
    match stem {
        "torques" => draw_panels(area, "measured and estimated joint torques", "N·m", torque),
        "residuals" => draw_panels(
            area,
            "torque residuals (measured - estimated)",
            "N·m",
            resid,
        ),
        _ => draw_sigma(area, names, sigma, essential),
    }
}

/// The force-plate plot (`wrench.png`, `wrench.svg`): per axis the measured wrench, the
/// anthropometric table's and the identified segments' over time `t` (every kept
/// sample, training and held-out); returns the file names.
pub(crate) fn write_wrench_plots(
    dir: &Path,
    t: &[f64],
    measured: &[Vec<f64>; 6],
    table: &[Vec<f64>; 6],
    identified: &[Vec<f64>; 6],
) -> Result<Vec<String>, Error> {
    crate::plot_font::register();
    const AXES: [&str; 6] = [
        "Fx [N]", "Fy [N]", "Fz [N]", "Mx [N m]", "My [N m]", "Mz [N m]",
    ];
    let panels: Vec<Panel> = (0..6)
        .map(|a| Panel {
            title: AXES[a].to_string(),
            t: t.to_vec(),
            series: vec![
                ("measured", measured[a].clone(), RGBColor(120, 120, 120)),
                ("table", table[a].clone(), RGBColor(31, 119, 180)),
                ("identified", identified[a].clone(), RGBColor(214, 39, 40)),
            ],
            breaks: Vec::new(),
        })
        .collect();
    let title = "force-plate wrench: measured, anthropometric table, identified";
    let size = (1400, 260 * 3 + 40);
    let mut out = Vec::new();
    for ext in ["png", "svg"] {
        let file = format!("wrench.{ext}");
        let path = dir.join(&file);
        let res = match ext {
            "png" => crate::plot_font::write_png(&path, size, |area| {
                draw_panels(area, title, "", &panels)
            }),
            _ => {
                let area = SVGBackend::new(&path, size).into_drawing_area();
                draw_panels(&area, title, "", &panels)
            }
        };
        res.map_err(|err| Error::in_file(&path, format!("cannot draw: {err}")))?;
        out.push(file);
    }
    Ok(out)
}
