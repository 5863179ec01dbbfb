//! `pdr map SPEC [--render map.svg] [--waypoints REC...] [--json]`

use std::path::PathBuf;

use pdr::report::Overlay;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr map tests/fixtures/ilc/site1/B1 --render b1.svg\n  pdr map demo/ilc-F2 --render f2.svg --waypoints demo/ilc-F2\n  pdr simulate -o walk && pdr map walk/map.toml --render office.svg\n\n\
SPEC is a map spec (.toml: image, width_m/height_m or meters_per_pixel, [rules]), an ILC floor \
folder (floor_image.png + floor_info.json), or a building spec (.toml with [[floors]] and \
[[connectors]]: each floor's plan and height, the stairs, escalators and lifts; --render then \
draws one SVG per floor, NAME_floorI.svg, with its connectors). Prints the grid's size, cell size and free share; \
with --waypoints, the share of the recordings' ground-truth waypoints that land on free cells \
(a wrong scale or a flipped y shows here at once)."
)]
pub struct Args {
    /// The map spec or floor folder.
    pub spec: PathBuf,
    /// Draw what pdr understood (free space, obstacles, outside, metre axes) to SVG.
    #[arg(long, value_name = "FILE.svg", value_parser = crate::svg_path)]
    pub render: Option<PathBuf>,
    /// Recordings (or folders of them) whose waypoints to check and draw.
    #[arg(long, value_name = "REC", num_args = 1..)]
    pub waypoints: Vec<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> u8 {
    crate::common::finish(go(a))
}

/// A building spec: its floors and connectors, and with --render one plot per floor.
fn building(a: &Args) -> pdr::Result<()> {
    let b = pdr::map::load_building(&a.spec)?;
    if a.json {
        let v = serde_json::json!({
            "name": b.name,
            "source": b.source.display().to_string(),
            "floors": b.floors.iter().map(|f| serde_json::json!({
                "index": f.index,
                "name": f.name,
                "height_m": f.height_m,
                "map": f.map.source.display().to_string(),
                "free_fraction": f.map.grid.free_fraction(),
            })).collect::<Vec<_>>(),
            "connectors": b.connectors,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!(
            "{} ({}): {} floors",
            b.name,
            b.source.display(),
            b.floors.len()
        );
        for f in &b.floors {
            let (w, h) = f.map.grid.size_m();
            println!(
                "  floor {:>3} {:<16} at {:>6.2} m: {w:.1} m × {h:.1} m, {:.1} % walkable ({})",
                f.index,
                f.name,
                f.height_m,
                100.0 * f.map.grid.free_fraction(),
                f.map.source.display()
            );
        }
        for c in &b.connectors {
            let floors: Vec<String> = c.floors.iter().map(|f| f.to_string()).collect();
            println!(
                "  {:<9} at {:.1}, {:.1} (radius {:.1} m) joins floors {}",
                c.kind,
                c.x,
                c.y,
                c.radius_m,
                floors.join(", ")
            );
        }
    }
    if let Some(out) = &a.render {
        let stem = out.with_extension("");
        for f in &b.floors {
            let path = std::path::PathBuf::from(format!("{}_floor{}.svg", stem.display(), f.index));
            // Each connector of this floor as a ring of points around its centre.
            let mut rings: Vec<(String, Vec<[f64; 2]>, plotters::style::RGBColor)> = Vec::new();
            for c in b.connectors.iter().filter(|c| c.floors.contains(&f.index)) {
                let pts = (0..24)
                    .map(|k| {
                        let a = k as f64 * std::f64::consts::TAU / 24.0;
                        [c.x + c.radius_m * a.cos(), c.y + c.radius_m * a.sin()]
                    })
                    .chain(std::iter::once([c.x, c.y]))
                    .collect();
                let colour = match c.kind.as_str() {
                    "lift" => plotters::style::RGBColor(148, 103, 189),
                    _ => plotters::style::RGBColor(255, 127, 14),
                };
                rings.push((c.kind.clone(), pts, colour));
            }
            let ov: Vec<Overlay> = rings
                .iter()
                .map(|(k, pts, c)| Overlay {
                    size: 2,
                    label: k.as_str(),
                    points: pts,
                    color: *c,
                    line: false,
                })
                .collect();
            pdr::report::plot_floor(&path, &f.map, &ov)?;
            eprintln!("written {}", path.display());
        }
    }
    Ok(())
}

fn go(a: Args) -> pdr::Result<()> {
    if pdr::map::is_building(&a.spec) {
        return building(&a);
    }
    let map = pdr::map::load(&a.spec)?;
    let g = &map.grid;
    let mut points: Vec<[f64; 2]> = Vec::new();
    let recs = if a.waypoints.is_empty() {
        vec![]
    } else {
        pdr::io::find_recordings(&a.waypoints)?
    };
    for p in recs {
        let rec = crate::common::read(&p, None)?;
        if let Some(w) = &rec.truth.waypoints {
            points.extend(w.iter().map(|w| [w.x, w.y]));
        }
    }
    let free = points.iter().filter(|p| g.is_free(p[0], p[1])).count();
    let (w, h) = g.size_m();
    if a.json {
        let v = serde_json::json!({
            "name": map.name,
            "source": map.source.display().to_string(),
            "width_m": w,
            "height_m": h,
            "cols": g.cols,
            "rows": g.rows,
            "cell_x_m": g.cell_x,
            "cell_y_m": g.cell_y,
            "free_fraction": g.free_fraction(),
            "waypoints": points.len(),
            "waypoints_on_free_cells": free,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!("{} ({})", map.name, map.source.display());
        println!(
            "  size        {w:.2} m × {h:.2} m ({} × {} cells)",
            g.cols, g.rows
        );
        println!("  cell        {:.3} m × {:.3} m", g.cell_x, g.cell_y);
        println!(
            "  walkable    {:.1} % of the grid",
            100.0 * g.free_fraction()
        );
        if !points.is_empty() {
            println!(
                "  waypoints   {free} of {} on walkable cells ({:.2} %)",
                points.len(),
                100.0 * free as f64 / points.len() as f64
            );
        }
    }
    if let Some(out) = &a.render {
        let ov = [Overlay {
            size: 3,
            label: "waypoints",
            points: &points,
            color: plotters::style::RGBColor(214, 39, 40),
            line: false,
        }];
        pdr::report::plot_floor(out, &map, if points.is_empty() { &[] } else { &ov })?;
        eprintln!("written {}", out.display());
    }
    Ok(())
}
