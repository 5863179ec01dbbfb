//! The cumulative distribution of position errors, one curve per method (for
//! `pdr eval track --plot-cdf`), with the median and p75 marked in the legend.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};

/// Draws error CDFs (metres) to SVG: `curves` are (label, errors).
pub fn plot_error_cdf(path: &Path, title: &str, curves: &[(&str, Vec<f64>)]) -> Result<()> {
    let fail =
        |e: &dyn std::fmt::Display| Error::invalid(path, format!("cannot draw the plot: {e}"));
    let mut sorted: Vec<(&str, Vec<f64>)> = curves
        .iter()
        .map(|(l, e)| {
            let mut e: Vec<f64> = e.iter().copied().filter(|v| v.is_finite()).collect();
            e.sort_by(f64::total_cmp);
            (*l, e)
        })
        .filter(|(_, e)| !e.is_empty())
        .collect();
    if sorted.is_empty() {
        return Err(Error::invalid(path, "no errors to plot"));
    }
    // The x range: up to the largest p98, so one wild trace does not squash the curves.
    let xmax = sorted
        .iter()
        .map(|(_, e)| e[((e.len() - 1) as f64 * 0.98) as usize])
        .fold(1.0f64, f64::max)
        * 1.1;
    super::check_svg_path(path)?;
    let root = SVGBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut c = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..xmax, 0.0..1.0)
        .map_err(|e| fail(&e))?;
    c.configure_mesh()
        .x_desc("position error at the waypoints (m)")
        .y_desc("fraction of waypoints")
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| fail(&e))?;
    let colours = [
        RGBColor(127, 127, 127),
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
    ];
    for (i, (label, e)) in sorted.iter_mut().enumerate() {
        let n = e.len() as f64;
        let q = |p: f64| e[((e.len() - 1) as f64 * p).round() as usize];
        let text = format!("{label}: median {:.2} m, p75 {:.2} m", q(0.5), q(0.75));
        let colour = colours[i % colours.len()];
        let pts: Vec<(f64, f64)> = std::iter::once((0.0, 0.0))
            .chain(
                e.iter()
                    .enumerate()
                    .flat_map(|(k, &v)| [(v, k as f64 / n), (v, (k + 1) as f64 / n)]),
            )
            .chain(std::iter::once((xmax, 1.0)))
            .collect();
        c.draw_series(LineSeries::new(pts, colour.stroke_width(2)))
            .map_err(|e| fail(&e))?
            .label(text)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2)));
    }
    for p in [0.5, 0.75] {
        c.draw_series(LineSeries::new(
            [(0.0, p), (xmax, p)],
            RGBColor(200, 200, 200).stroke_width(1),
        ))
        .map_err(|e| fail(&e))?;
    }
    c.configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}
