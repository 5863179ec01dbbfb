//! `pdr demo`: the first thing a newcomer runs. It tracks the bundled sample walk
//! (demo/ilc-F2: one ILC 2.0 trace and its floor plan, MIT licence, compiled into the
//! binary) on its floor plan, prints the errors at the surveyed waypoints for the particle
//! filter and the plain step-and-heading trajectory, and draws both on the plan.

use std::path::{Path, PathBuf};

use pdr::map::{ColourRules, FloorMap, Grid};
use pdr::pipeline;
use pdr::summary::RecordingSummary;

const SAMPLE_NAME: &str = "demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz";
const SAMPLE: &[u8] = include_bytes!("../../../demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz");
const FLOOR_PNG: &[u8] = include_bytes!("../../../demo/ilc-F2/floor_image.png");
const FLOOR_INFO: &str = include_str!("../../../demo/ilc-F2/floor_info.json");

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr demo\n  pdr demo --plot demo.svg\n  pdr demo --info --json"
)]
pub struct Args {
    /// Only describe the sample (`pdr info`), no tracking.
    #[arg(long)]
    pub info: bool,
    /// With --info: print JSON.
    #[arg(long, requires = "info")]
    pub json: bool,
    /// Where to draw the trajectories on the floor plan.
    #[arg(long, default_value = "pdr-demo.svg", value_name = "FILE.svg", value_parser = crate::svg_path)]
    pub plot: PathBuf,
}

pub fn run(a: Args) -> u8 {
    crate::common::finish(go(a))
}

fn go(a: Args) -> pdr::Result<()> {
    let rec = crate::common::as_asked(pdr::io::read_bytes(
        Path::new(SAMPLE_NAME),
        SAMPLE.to_vec(),
        None,
    )?)?;
    if a.info {
        crate::info::print_summaries(&[RecordingSummary::of(&rec)], a.json, false);
        return Ok(());
    }
    let info: serde_json::Value = serde_json::from_str(FLOOR_INFO).map_err(|e| {
        pdr::Error::parse(
            Path::new("demo/ilc-F2/floor_info.json"),
            e.line(),
            e.to_string(),
        )
    })?;
    let (w, h) = (
        info["map_info"]["width"].as_f64().unwrap_or(0.0),
        info["map_info"]["height"].as_f64().unwrap_or(0.0),
    );
    let grid = Grid::from_image_bytes(
        Path::new("demo/ilc-F2/floor_image.png"),
        FLOOR_PNG,
        w,
        h,
        &ColourRules::default(),
    )?;
    let map = std::sync::Arc::new(FloorMap {
        name: "ILC site1 F2".into(),
        source: PathBuf::from("demo/ilc-F2"),
        grid,
        landmarks: Vec::new(),
        geo: None,
    });
    let run = pipeline::track(&rec, &pipeline::TrackJob::default(), Some(map.clone()))?;
    let score = pdr::eval::track::score_run(&rec, &run)?;
    let (s_pf, s_shs) = (score.stats["filter"], score.stats["shs"]);
    let shs = &run.shs;
    let steps = shs.len().saturating_sub(1);
    println!(
        "pdr demo: a {:.0} s walk in a shopping mall (ILC 2.0, site1 floor F2, phone held in front),\n\
         bundled with pdr; {steps} steps, started at the first surveyed waypoint (position only).\n",
        rec.stream(pdr::SensorKind::Accelerometer)
            .map(|s| s.t[s.len() - 1] - s.t[0])
            .unwrap_or(0.0)
    );
    println!("error at the {} later waypoints, metres", s_pf.n);
    println!(
        "{:<34} {:>6} {:>7} {:>6} {:>6}",
        "", "mean", "median", "p90", "max"
    );
    for (k, s) in [
        ("particle filter on the floor plan", s_pf),
        ("step-and-heading, no map", s_shs),
    ] {
        println!(
            "{:<34} {:>6.2} {:>7.2} {:>6.2} {:>6.2}",
            k, s.mean, s.median, s.p90, s.max
        );
    }
    pdr::report::plot_run(&a.plot, &rec, Some(&map), &run)?;
    println!("\nplot: {}", a.plot.display());
    Ok(())
}
