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
    /// Dot radius in pixels (dots only).
    pub size: u32,
}

pub fn plot_floor(path: &Path, map: &FloorMap, overlays: &[Overlay]) -> Result<()> {
    let g = &map.grid;
    let (w, h) = g.size_m();
    draw(
        path,
        map,
        overlays,
        [g.origin[0], g.origin[1], g.origin[0] + w, g.origin[1] + h],
        None,
    )
}

/// The plan cropped to the overlays' extent plus `margin_m`.
pub fn plot_floor_zoomed(
    path: &Path,
    map: &FloorMap,
    overlays: &[Overlay],
    margin_m: f64,
) -> Result<()> {
    zoomed(path, map, overlays, margin_m, None)
}

fn zoomed(
    path: &Path,
    map: &FloorMap,
    overlays: &[Overlay],
    margin_m: f64,
    caption: Option<&str>,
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
    // Never beyond the plan itself.
    let g = &map.grid;
    let (w, h) = g.size_m();
    let view = [
        (x0 - margin_m).max(g.origin[0]),
        (y0 - margin_m).max(g.origin[1]),
        (x1 + margin_m).min(g.origin[0] + w),
        (y1 + margin_m).min(g.origin[1] + h),
    ];
    let view = if view[2] - view[0] < 1.0 || view[3] - view[1] < 1.0 {
        [g.origin[0], g.origin[1], g.origin[0] + w, g.origin[1] + h]
    } else {
        view
    };
    draw(path, map, overlays, view, caption)
}

fn draw(
    path: &Path,
    map: &FloorMap,
    overlays: &[Overlay],
    view: [f64; 4],
    caption: Option<&str>,
) -> Result<()> {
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
            caption.map(str::to_string).unwrap_or_else(|| {
                format!(
                    "{}: {:.1} m × {:.1} m, cells {:.2} × {:.2} m, {:.0} % free (white: walkable, blue: obstacle, grey: outside)",
                    map.name,
                    g.size_m().0,
                    g.size_m().1,
                    g.cell_x,
                    g.cell_y,
                    100.0 * g.free_fraction()
                )
            }),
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
            let r = o.size.max(1);
            c.draw_series(
                o.points
                    .iter()
                    .map(|p| Circle::new((p[0], p[1]), r, color.filled())),
            )
            .map_err(|e| fail(&e))?
            .label(o.label)
            .legend(move |(x, y)| Circle::new((x + 9, y), r.min(6), color.filled()));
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

/// A run's trajectories (the filter's best and the step-and-heading path) with the
/// recording's waypoints on `map`, or without a map on a blank metric grid around them.
pub fn plot_run(
    path: &Path,
    rec: &crate::Recording,
    map: Option<&FloorMap>,
    run: &crate::pipeline::TrackRun,
) -> Result<()> {
    let wps = rec.truth.waypoints.as_deref().unwrap_or(&[]);
    let filter = run.filter.as_ref().map_or(&[][..], |f| f.best());
    let blank;
    let map = match map {
        Some(m) => m,
        None => {
            let pts: Vec<[f64; 2]> = run
                .shs
                .iter()
                .map(|p| [p.x, p.y])
                .chain(wps.iter().map(|w| [w.x, w.y]))
                .collect();
            blank = FloorMap::blank(&pts, 10.0);
            &blank
        }
    };
    let title = trajectory_title(&rec.name, map, &run.shs, filter, wps);
    plot_trajectories(path, map, &run.shs, filter, wps, &title)
}

/// The filter's and the step-and-heading trajectories with the ground truth on the plan,
/// cropped to the walk (`pdr track --plot`, `pdr demo`): the true path as a line through
/// the waypoints in time order, the start (green) and the end (black), and `title` above.
pub fn plot_trajectories(
    path: &Path,
    map: &FloorMap,
    shs: &[crate::pose::Pose],
    filter: &[crate::pose::Pose],
    waypoints: &[crate::recording::Waypoint],
    title: &str,
) -> Result<()> {
    let xy = |t: &[crate::pose::Pose]| t.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let (shs, filter) = (xy(shs), xy(filter));
    let mut wps: Vec<(f64, [f64; 2])> = waypoints.iter().map(|w| (w.t, [w.x, w.y])).collect();
    wps.sort_by(|a, b| a.0.total_cmp(&b.0));
    let wps: Vec<[f64; 2]> = wps.into_iter().map(|w| w.1).collect();
    // The walk's ends: the truth's when there is one, else the filter's (or the SHS's).
    let ends = if wps.len() >= 2 {
        &wps
    } else if filter.is_empty() {
        &shs
    } else {
        &filter
    };
    let start: Vec<[f64; 2]> = ends.first().copied().into_iter().collect();
    let end: Vec<[f64; 2]> = ends.last().copied().into_iter().collect();
    let mut ov = vec![Overlay {
        label: "step-and-heading (no map)",
        points: &shs,
        color: RGBColor(150, 150, 150),
        line: true,
        size: 0,
    }];
    if !wps.is_empty() {
        ov.push(Overlay {
            label: "true path (waypoints in time order)",
            points: &wps,
            color: RGBColor(214, 39, 40),
            line: true,
            size: 0,
        });
        ov.push(Overlay {
            label: "surveyed waypoints",
            points: &wps,
            color: RGBColor(214, 39, 40),
            line: false,
            size: 4,
        });
    }
    if !filter.is_empty() {
        ov.push(Overlay {
            label: "particle filter",
            points: &filter,
            color: RGBColor(31, 119, 180),
            line: true,
            size: 0,
        });
    }
    ov.push(Overlay {
        label: "start",
        points: &start,
        color: RGBColor(44, 160, 44),
        line: false,
        size: 9,
    });
    ov.push(Overlay {
        label: "end",
        points: &end,
        color: RGBColor(0, 0, 0),
        line: false,
        size: 7,
    });
    zoomed(path, map, &ov, 10.0, Some(title))
}

/// A trajectory plot's title: the recording, the map, and the mean errors at the later
/// waypoints of both trajectories when the recording has waypoints.
pub fn trajectory_title(
    recording: &str,
    map: &FloorMap,
    shs: &[crate::pose::Pose],
    filter: &[crate::pose::Pose],
    waypoints: &[crate::recording::Waypoint],
) -> String {
    let mut t = format!("{recording} on {}", map.name);
    if waypoints.len() >= 2 {
        let mean = |p: &[crate::pose::Pose]| {
            crate::eval::mean(
                crate::eval::track::waypoint_errors(p, waypoints)
                    .iter()
                    .map(|e| e.error_m),
            )
        };
        if filter.is_empty() {
            t.push_str(&format!(
                ": mean error step-and-heading {:.2} m at {} waypoints",
                mean(shs),
                waypoints.len() - 1
            ));
        } else {
            t.push_str(&format!(
                ": mean error particle filter {:.2} m, step-and-heading {:.2} m at {} waypoints",
                mean(filter),
                mean(shs),
                waypoints.len() - 1
            ));
        }
    }
    t
}
