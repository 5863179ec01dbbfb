//! A floor plan as pdr understood it (free space, obstacles, outside), with metre axes,
//! optionally with points on it (waypoints, trajectories).

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::map::{Cell, FloorMap};

/// A polyline or point set to draw on the plan.
pub struct Overlay<'a> {
    pub label: &'a str,
    pub points: &'a [[f64; 2]],
    pub color: RGBColor,
    /// Draw as a line (else as dots).
    pub line: bool,
}

pub fn plot_floor(path: &Path, map: &FloorMap, overlays: &[Overlay]) -> Result<()> {
    let g = &map.grid;
    let (w, h) = g.size_m();
    draw(
        path,
        map,
        overlays,
        [g.origin[0], g.origin[1], g.origin[0] + w, g.origin[1] + h],
    )
}

/// The plan cropped to the overlays' extent plus `margin_m`.
pub fn plot_floor_zoomed(
    path: &Path,
    map: &FloorMap,
    overlays: &[Overlay],
    margin_m: f64,
) -> Result<()> {
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for p in overlays.iter().flat_map(|o| o.points.iter()) {
        x0 = x0.min(p[0]);
        y0 = y0.min(p[1]);
        x1 = x1.max(p[0]);
        y1 = y1.max(p[1]);
    }
    if !(x0.is_finite() && y0.is_finite() && x1.is_finite() && y1.is_finite()) {
        return plot_floor(path, map, overlays);
    }
    draw(
        path,
        map,
        overlays,
        [x0 - margin_m, y0 - margin_m, x1 + margin_m, y1 + margin_m],
    )
}

fn draw(path: &Path, map: &FloorMap, overlays: &[Overlay], view: [f64; 4]) -> Result<()> {
    let fail =
        |e: &dyn std::fmt::Display| Error::invalid(path, format!("cannot draw the plot: {e}"));
    let g = &map.grid;
    let (w, h) = (view[2] - view[0], view[3] - view[1]);
    let px_w = 1400u32;
    let px_h = ((px_w as f64 - 80.0) * h / w + 110.0).clamp(300.0, 2400.0) as u32;
    super::check_svg_path(path)?;
    let root = SVGBackend::new(path, (px_w, px_h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut c = ChartBuilder::on(&root)
        .margin(12)
        .caption(
            format!(
                "{}: {:.1} m × {:.1} m, cells {:.2} × {:.2} m, {:.0} % free (white: walkable, blue: obstacle, grey: outside)",
                map.name,
                g.size_m().0,
                g.size_m().1,
                g.cell_x,
                g.cell_y,
                100.0 * g.free_fraction()
            ),
            ("sans-serif", 18),
        )
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(view[0]..view[2], view[1]..view[3])
        .map_err(|e| fail(&e))?;
    c.configure_mesh()
        .x_desc("x (m, east)")
        .y_desc("y (m, north)")
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| fail(&e))?;
    let obstacle = RGBColor(120, 170, 200);
    let outside = RGBColor(225, 225, 225);
    c.draw_series(
        g.runs()
            .into_iter()
            .filter(|r| r.3 != Cell::Free)
            .map(|(r, c0, c1, cell)| {
                let x0 = g.origin[0] + c0 as f64 * g.cell_x;
                let x1 = g.origin[0] + c1 as f64 * g.cell_x;
                let y0 = g.origin[1] + r as f64 * g.cell_y;
                let color = if cell == Cell::Obstacle {
                    obstacle
                } else {
                    outside
                };
                Rectangle::new([(x0, y0), (x1, y0 + g.cell_y)], color.filled())
            }),
    )
    .map_err(|e| fail(&e))?;
    for o in overlays {
        let color = o.color;
        if o.line {
            c.draw_series(LineSeries::new(
                o.points.iter().map(|p| (p[0], p[1])),
                color.stroke_width(2),
            ))
            .map_err(|e| fail(&e))?
            .label(o.label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], color));
        } else {
            c.draw_series(
                o.points
                    .iter()
                    .map(|p| Circle::new((p[0], p[1]), 3, color.filled())),
            )
            .map_err(|e| fail(&e))?
            .label(o.label)
            .legend(move |(x, y)| Circle::new((x + 9, y), 3, color.filled()));
        }
    }
    if !overlays.is_empty() {
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

/// The filter's and the step-and-heading trajectories with the ground-truth waypoints on the
/// plan, cropped to the walk (`pdr track --plot`, `pdr demo`).
pub fn plot_trajectories(
    path: &Path,
    map: &FloorMap,
    shs: &[crate::filter::TrackPoint],
    filter: &[crate::filter::TrackPoint],
    waypoints: &[crate::recording::Waypoint],
) -> Result<()> {
    let xy = |t: &[crate::filter::TrackPoint]| t.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let (shs, filter) = (xy(shs), xy(filter));
    let wps: Vec<[f64; 2]> = waypoints.iter().map(|w| [w.x, w.y]).collect();
    let mut ov = vec![
        Overlay {
            label: "step-and-heading (no map)",
            points: &shs,
            color: RGBColor(150, 150, 150),
            line: true,
        },
        Overlay {
            label: "particle filter",
            points: &filter,
            color: RGBColor(31, 119, 180),
            line: true,
        },
    ];
    if !wps.is_empty() {
        ov.push(Overlay {
            label: "ground-truth waypoints",
            points: &wps,
            color: RGBColor(214, 39, 40),
            line: false,
        });
    }
    plot_floor_zoomed(path, map, &ov, 10.0)
}
