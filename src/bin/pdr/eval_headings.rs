//! `pdr eval headings REC...`: step headings against the reference walking direction (the
//! scoring and the table are `pdr::eval::heading`).

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::eval::heading::{self as head_eval, HeadingRow};

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr calibrate tests/fixtures/attitude/calib_mag_Nexus5_d1 --sensor mag -o mag.toml\n  pdr eval headings tests/fixtures/attitude --declination 1.47 --calib mag.toml\n\n\
Steps from the default detector, the attitude from the filter, one heading per step (--method: \
axis = the phone's top edge, pca = the principal axis of the horizontal acceleration over the \
last stride with the sign from the gait, auto = axis when the phone is held in front, pca \
otherwise). The reference is the azimuth of the reference trajectory's displacement over ±0.5 s \
around the step, where it moves faster than 0.3 m/s and has no gap."
)]
pub struct HeadingsArgs {
    /// Recordings with a reference trajectory (positions), or folders to search.
    #[arg(required = true, value_name = "REC")]
    pub paths: Vec<PathBuf>,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: crate::attitude::AttitudeOpts,
    #[command(flatten)]
    pub north: crate::attitude::North,
    /// Step heading method: auto, axis or pca.
    #[arg(long, default_value = "auto", value_name = "METHOD")]
    pub heading_method: pdr::steps::heading::HeadingMethod,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write one CSV row per recording (its JSON fields, flattened) to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Parallel jobs (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub jobs: Option<usize>,
}

pub fn headings(a: HeadingsArgs) -> u8 {
    crate::batch::finish_batch(go_headings(&a))
}

fn go_headings(a: &HeadingsArgs) -> pdr::Result<u8> {
    let (attitude, calibs) = a.opts.load()?;
    let mut o = pdr::pipeline::Options {
        calibs,
        ..Default::default()
    };
    o.settings.attitude = attitude;
    o.settings.heading.method = a.heading_method;
    o.settings.heading.declination_deg = a.north.declination()?.map_or(0.0, |d| d.0);
    let paths = pdr::io::find_recordings(&a.paths)?;
    let results: Vec<pdr::Result<HeadingRow>> = paths
        .par_iter()
        .progress_with(crate::batch::progress(paths.len(), "recordings"))
        .map(|p| head_eval::score_recording(&crate::common::read(p, a.format.0)?, &o))
        .collect();
    let (rows, failures) = crate::batch::partition(&paths, results);
    crate::common::write_rows_csv(a.csv.as_deref(), &rows)?;
    if a.json {
        let v = serde_json::json!({
            "recordings": rows,
            "failed": crate::batch::failures_json(&failures),
            "skipped": crate::batch::skipped_json(&failures),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        print!("{}", head_eval::table(&rows));
    }
    Ok(crate::batch::batch_code(&failures, paths.len()))
}
