//! One walk's error taken apart (`pdr eval track --explain`): along- and cross-track error
//! at each waypoint, the total, the heading error of the steps, and the flagged events.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::eval::explain::{WalkWhy, WaypointWhy};

/// One part of a waypoint's error.
type Part = Box<dyn Fn(&WaypointWhy) -> f64>;

/// Draws `walk` to SVG: errors (m) over time on top, heading error (degrees) below.
pub fn plot_explain(path: &Path, walk: &WalkWhy) -> Result<()> {
    let fail =
        |e: &dyn std::fmt::Display| Error::invalid(path, format!("cannot draw the plot: {e}"));
    super::check_svg_path(path)?;
    let w = &walk.waypoints;
    if w.is_empty() {
        return Err(Error::invalid(path, "no waypoints to explain"));
    }
    let t0 = w[0].t;
    let t1 = w.last().map_or(t0 + 1.0, |p| p.t).max(t0 + 1.0);
    let span = |f: &dyn Fn(&WaypointWhy) -> f64| {
        w.iter()
            .map(|p| f(p).abs())
            .filter(|v| v.is_finite())
            .fold(1.0f64, f64::max)
    };
    let emax = span(&|p| p.error_m) * 1.15;
    let hmax = span(&|p| p.heading_error_deg.unwrap_or(0.0)).min(180.0) * 1.15;
    let root = SVGBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let (top, bottom) = root.split_vertically(440);
    let title = format!(
        "{} ({}): scale {}, heading bias {}",
        walk.name,
        walk.method,
        walk.scale_error
            .map_or("-".into(), |s| format!("{:+.1} %", 100.0 * s)),
        walk.heading_bias_deg
            .map_or("-".into(), |h| format!("{h:+.1}°")),
    );
    let mut c = ChartBuilder::on(&top)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(30)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..(t1 - t0), -emax..emax)
        .map_err(|e| fail(&e))?;
    c.configure_mesh()
        .y_desc("error at the waypoint (m)")
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| fail(&e))?;
    let series: [(&str, RGBColor, Part); 3] = [
        ("total", RGBColor(60, 60, 60), Box::new(|p| p.error_m)),
        (
            "along-track (+ ahead)",
            RGBColor(31, 119, 180),
            Box::new(|p| p.along_m),
        ),
        (
            "cross-track (+ right)",
            RGBColor(214, 39, 40),
            Box::new(|p| p.cross_m),
        ),
    ];
    for (label, colour, f) in &series {
        let pts: Vec<(f64, f64)> = w
            .iter()
            .map(|p| (p.t - t0, f(p)))
            .filter(|(_, v)| v.is_finite())
            .collect();
        let colour = *colour;
        c.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
            .map_err(|e| fail(&e))?
            .label(*label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2)));
        c.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
            .map_err(|e| fail(&e))?;
    }
    // The flags, written above their waypoints.
    c.draw_series(w.iter().filter(|p| !p.flags.is_empty()).map(|p| {
        Text::new(
            p.flags.join(","),
            (p.t - t0, p.error_m.min(emax * 0.9)),
            ("sans-serif", 12).into_font().color(&RGBColor(120, 60, 0)),
        )
    }))
    .map_err(|e| fail(&e))?;
    c.configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(|e| fail(&e))?;
    let mut h = ChartBuilder::on(&bottom)
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..(t1 - t0), -hmax..hmax)
        .map_err(|e| fail(&e))?;
    h.configure_mesh()
        .x_desc("time since the first waypoint (s)")
        .y_desc("heading error (°)")
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| fail(&e))?;
    let pts: Vec<(f64, f64)> = w
        .iter()
        .filter_map(|p| p.heading_error_deg.map(|e| (p.t - t0, e)))
        .collect();
    let colour = RGBColor(44, 160, 44);
    h.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
        .map_err(|e| fail(&e))?;
    h.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}
