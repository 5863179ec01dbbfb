//! `pdr eval attitude REC...`: pdr's EKF and the phone's rotation vector against a
//! reference orientation (the scoring and the table are `pdr::eval::attitude`).

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::eval::attitude::{self as att_eval, AttitudeEval, AttitudeRow};

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr eval attitude tests/fixtures/attitude --declination 1.47\n  pdr calibrate tests/fixtures/attitude/calib_mag_Nexus5_d1 --sensor mag -o mag.toml\n  pdr eval attitude tests/fixtures/attitude --calib mag.toml --plot yaw.svg\n\n\
Per recording and frame of the reference (slerp of the estimate, no extrapolation, no \
interpolation across gaps, the first --skip seconds of the common interval left out): the \
total angle error 2·acos|<q_est, q_ref>| and the heading error (the twist about Up of \
q_est·q_ref⁻¹), mean, median and p90 in degrees; the same for the phone's rotation vector \
when the recording has one. The summary averages the recordings' means."
)]
pub struct AttitudeArgs {
    /// Recordings, or folders to search for recordings.
    #[arg(required = true, value_name = "REC")]
    pub paths: Vec<PathBuf>,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: crate::attitude::AttitudeOpts,
    /// The reference orientation (t,qw,qx,qy,qz CSV) when the recording has none.
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// North for pdr's estimate and the rotation vector, when the reference is relative to
    /// true north: --declination DEG, or --lat/--lon/--date (World Magnetic Model).
    #[command(flatten)]
    pub north: crate::attitude::North,
    /// Seconds left out at the start (filters converge).
    #[arg(long, default_value_t = 5.0, value_name = "S", value_parser = crate::non_negative)]
    pub skip: f64,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Draw the heading of pdr, the rotation vector and the reference over time for the
    /// first recording to this SVG file.
    #[arg(long, value_name = "FILE.svg", value_parser = crate::svg_path)]
    pub plot: Option<PathBuf>,
    /// Parallel jobs (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub jobs: Option<usize>,
    /// Also write one CSV row per recording (its JSON fields, flattened) to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}

pub fn run(a: AttitudeArgs) -> u8 {
    crate::batch::finish_batch(go(&a))
}

fn go(a: &AttitudeArgs) -> pdr::Result<u8> {
    let (settings, calibs) = a.opts.load()?;
    let declination = a.north.declination()?.map_or(0.0, |d| d.0);
    let e = AttitudeEval {
        settings,
        calibs,
        declination_deg: declination,
        skip_s: a.skip,
        reference: a
            .truth
            .as_deref()
            .map(pdr::io::senslogs::read_groundtruth)
            .transpose()?,
    };
    let paths = pdr::io::find_recordings(&a.paths)?;
    let results: Vec<pdr::Result<AttitudeRow>> = paths
        .par_iter()
        .progress_with(crate::batch::progress(paths.len(), "recordings"))
        .enumerate()
        .map(|(k, p)| {
            let rec = crate::common::read(p, a.format.0)?;
            att_eval::score_recording(&rec, &e, k == 0 && a.plot.is_some())
        })
        .collect();
    let (rows, failures) = crate::batch::partition(&paths, results);
    crate::common::write_rows_csv(a.csv.as_deref(), &rows)?;
    let preset = a.opts.attitude_preset.as_deref().unwrap_or("default");
    if a.json {
        let v = serde_json::json!({
            "preset": preset,
            "settings": e.settings,
            "declination_deg": declination,
            "skip_s": a.skip,
            "recordings": rows,
            "summary": att_eval::summary_json(&rows),
            "failed": crate::batch::failures_json(&failures),
            "skipped": crate::batch::skipped_json(&failures),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        let setup = format!(
            "preset {preset}, declination {declination} deg, first {} s skipped",
            a.skip
        );
        print!("{}", att_eval::table(&rows, &setup));
    }
    if let Some(out) = &a.plot
        && let Some((r, s)) = rows.iter().find_map(|r| Some((r, r.series.as_ref()?)))
    {
        let title = format!(
            "{}: heading of the phone's y axis (azimuth from north)",
            r.name
        );
        pdr::report::plot_headings(
            out,
            &title,
            (&s.t, &s.pdr),
            &s.rv,
            &s.truth,
            (&s.pdr_err.t, &s.pdr_err.yaw_deg),
        )?;
        eprintln!("plot written to {}", out.display());
    }
    Ok(crate::batch::batch_code(&failures, paths.len()))
}
