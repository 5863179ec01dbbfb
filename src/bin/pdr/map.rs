//! `pdr map SPEC [--render map.svg] [--waypoints REC...] [--json]`

use std::path::PathBuf;

use pdr::report::Overlay;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr map tests/fixtures/ilc/site1/B1 --render b1.svg\n  pdr map demo/ilc-F2 --render f2.svg --waypoints demo/ilc-F2\n  pdr simulate -o walk && pdr map walk/map.toml --render office.svg\n\n\
SPEC is a map spec (.toml: image, width_m/height_m or meters_per_pixel, [rules]) or an ILC floor \
folder (floor_image.png + floor_info.json). Prints the grid's size, cell size and free share; \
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

fn go(a: Args) -> pdr::Result<()> {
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
