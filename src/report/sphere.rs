//! Raw versus calibrated samples on the unit sphere (thesis Fig. 3-2), as three
//! projections (x–y, x–z, y–z) with the unit circle.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::recording::Stream;

pub fn plot_sphere(path: &Path, title: &str, raw: &Stream, calibrated: &Stream) -> Result<()> {
    let fail =
        |e: &dyn std::fmt::Display| Error::invalid(path, format!("cannot draw the plot: {e}"));
    // Both normalised by their mean magnitude, so a good calibration sits on the circle.
    let scale = |s: &Stream| {
        let n = s.len().max(1) as f64;
        let r = (0..s.len()).map(|i| s.vec3(i).norm()).sum::<f64>() / n;
        let every = (s.len() / 3000).max(1);
        (0..s.len())
            .step_by(every)
            .map(|i| s.vec3(i) / r.max(1e-12))
            .collect::<Vec<_>>()
    };
    let raw_pts = scale(raw);
    let cal_pts = scale(calibrated);
    let lim = raw_pts
        .iter()
        .chain(&cal_pts)
        .flat_map(|v| [v[0].abs(), v[1].abs(), v[2].abs()])
        .fold(1.2f64, f64::max)
        .min(20.0);
    super::check_svg_path(path)?;
    let root = SVGBackend::new(path, (1500, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let root = root
        .titled(title, ("sans-serif", 20))
        .map_err(|e| fail(&e))?;
    let panels = root.split_evenly((1, 3));
    let raw_color = RGBColor(200, 200, 200);
    let cal_color = RGBColor(31, 119, 180);
    for (k, (a, b, name)) in [(0, 1, "x–y"), (0, 2, "x–z"), (1, 2, "y–z")]
        .into_iter()
        .enumerate()
    {
        let mut c = ChartBuilder::on(&panels[k])
            .margin(12)
            .caption(
                format!("{name} (grey: raw, blue: calibrated; / mean norm)"),
                ("sans-serif", 15),
            )
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(-lim..lim, -lim..lim)
            .map_err(|e| fail(&e))?;
        c.configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| fail(&e))?;
        c.draw_series(
            raw_pts
                .iter()
                .map(|v| Circle::new((v[a], v[b]), 1, raw_color.filled())),
        )
        .map_err(|e| fail(&e))?;
        c.draw_series(
            cal_pts
                .iter()
                .map(|v| Circle::new((v[a], v[b]), 1, cal_color.filled())),
        )
        .map_err(|e| fail(&e))?;
        c.draw_series(LineSeries::new(
            (0..=200).map(|i| {
                let t = i as f64 / 200.0 * std::f64::consts::TAU;
                (t.cos(), t.sin())
            }),
            BLACK.stroke_width(1),
        ))
        .map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}
