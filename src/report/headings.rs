//! Heading over time of an attitude estimate, the phone's rotation vector and the
//! reference, and the estimate's heading error (for `pdr eval attitude --plot`).

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};

/// Splits a wrapped angle series (degrees) where it jumps by more than 180°, so lines do
/// not cross the plot at ±180.
fn segments(points: impl Iterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    let mut last: Option<(f64, f64)> = None;
    for (t, a) in points {
        if let Some((t0, a0)) = last
            && ((a - a0).abs() > 180.0 || t - t0 > 0.5)
        {
            out.push(Vec::new());
        }
        if let Some(seg) = out.last_mut() {
            seg.push((t, a));
        }
        last = Some((t, a));
    }
    out.retain(|s| s.len() > 1);
    out
}

/// Draws headings (degrees, azimuth from north) and the estimate's heading error to SVG.
pub fn plot_headings(
    path: &Path,
    title: &str,
    estimate: (&[f64], &[f64]),
    rotation_vector: &[(f64, f64)],
    reference: &[(f64, f64)],
    error: (&[f64], &[f64]),
) -> Result<()> {
    let fail =
        |e: &dyn std::fmt::Display| Error::invalid(path, format!("cannot draw the plot: {e}"));
    let t0 = estimate.0.first().copied().unwrap_or(0.0);
    let t1 = estimate.0.last().copied().unwrap_or(1.0).max(t0 + 1.0);
    super::check_svg_path(path)?;
    let root = SVGBackend::new(path, (1400, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| fail(&e))?;
    let (top, bottom) = root.split_vertically(560);
    let mut c = ChartBuilder::on(&top)
        .margin(12)
        .x_label_area_size(30)
        .y_label_area_size(55)
        .build_cartesian_2d(t0..t1, -180.0..180.0)
        .map_err(|e| fail(&e))?;
    c.configure_mesh()
        .y_desc("heading (deg)")
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| fail(&e))?;
    type Series<'a> = (&'a str, RGBColor, u32, Vec<(f64, f64)>);
    let series: [Series; 3] = [
        (
            "reference (motion capture)",
            RGBColor(0, 0, 0),
            3,
            reference.to_vec(),
        ),
        (
            "rotation vector",
            RGBColor(255, 127, 14),
            1,
            rotation_vector.to_vec(),
        ),
        (
            "pdr",
            RGBColor(31, 119, 180),
            2,
            estimate
                .0
                .iter()
                .copied()
                .zip(estimate.1.iter().copied())
                .collect(),
        ),
    ];
    for (label, color, width, pts) in series {
        if pts.is_empty() {
            continue;
        }
        let mut first = true;
        for seg in segments(pts.into_iter()) {
            let s = c
                .draw_series(LineSeries::new(seg, color.stroke_width(width)))
                .map_err(|e| fail(&e))?;
            if first {
                s.label(label)
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color));
                first = false;
            }
        }
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;
    let emax = error.1.iter().copied().fold(5.0f64, f64::max).min(180.0);
    let mut c = ChartBuilder::on(&bottom)
        .margin(12)
        .caption("pdr heading error (deg)", ("sans-serif", 17))
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(t0..t1, 0.0..emax * 1.05)
        .map_err(|e| fail(&e))?;
    c.configure_mesh()
        .x_desc("time (s, the recording's clock)")
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| fail(&e))?;
    for seg in segments(error.0.iter().copied().zip(error.1.iter().copied())) {
        c.draw_series(LineSeries::new(seg, RGBColor(214, 39, 40).stroke_width(1)))
            .map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}
