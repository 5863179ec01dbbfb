//! `pdr eval steps`: step detection against the recordings' true steps (the scoring and
//! the tables are `pdr::eval::steps`).

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::eval::steps as step_eval;

#[derive(clap::Args)]
pub struct Common {
    /// Recordings, or folders to search for recordings.
    #[arg(required = true, value_name = "REC")]
    pub paths: Vec<PathBuf>,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub step: crate::common::StepOpts,
    /// Print JSON instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Parallel jobs (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub jobs: Option<usize>,
    /// Also write one CSV row per recording (its JSON fields, flattened) to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr eval steps tests/fixtures/oxford-steps\n  pdr eval steps tests/fixtures/oxford-steps --step-preset thesis --json\n\n\
Per recording: true and detected counts, signed count error (%), and one-to-one matching of \
detected to true instants within --tolerance (greedy, nearest first): precision, recall, F1. \
Summary: mean and median absolute count error over recordings, the worst one, pooled F1, and \
the same per carrying mode."
)]
pub struct StepsArgs {
    #[command(flatten)]
    pub common: Common,
    /// Matching tolerance, seconds.
    #[arg(long, default_value_t = 0.2, value_parser = crate::positive)]
    pub tolerance: f64,
    /// Drop true steps closer than this to the previous one (foot-switch bounce), seconds;
    /// 0 evaluates against the truth as recorded.
    #[arg(long, default_value_t = 0.0, value_name = "S", value_parser = crate::non_negative)]
    pub truth_debounce: f64,
    /// Draw the detector's stages for one recording (the first, or --plot-recording) with
    /// detected and true steps to this SVG file (like thesis Fig. 3-1).
    #[arg(long, value_name = "FILE.svg", value_parser = crate::svg_path)]
    pub plot: Option<PathBuf>,
    /// Which recording to plot: the first whose name contains this text.
    #[arg(long, value_name = "TEXT", requires = "plot")]
    pub plot_recording: Option<String>,
    /// Plot window START:END in seconds since the recording's start (default: 12 s from
    /// 2 s before the first true or detected step).
    #[arg(long, value_name = "START:END", requires = "plot")]
    pub plot_window: Option<String>,
}

pub fn steps(a: StepsArgs) -> u8 {
    crate::batch::finish_batch(go_steps(&a))
}

fn go_steps(a: &StepsArgs) -> pdr::Result<u8> {
    let settings = a.common.step.load()?;
    let window = a
        .plot_window
        .as_deref()
        .map(|w| crate::parse::parse_window(w, "--plot-window"))
        .transpose()?;
    let paths = pdr::io::find_recordings(&a.common.paths)?;
    let results: Vec<pdr::Result<step_eval::StepRow>> = paths
        .par_iter()
        .progress_with(crate::batch::progress(paths.len(), "recordings"))
        .map(|p| {
            let rec = crate::common::read(p, a.common.format.0)?;
            step_eval::score_recording(&rec, &settings, a.tolerance, a.truth_debounce)
        })
        .collect();
    let (rows, failures) = crate::batch::partition(&paths, results);
    crate::common::write_rows_csv(a.common.csv.as_deref(), &rows)?;
    let preset = a.common.step.preset_name();
    if let Some(out) = &a.plot {
        let want = a.plot_recording.as_deref();
        let row = rows
            .iter()
            .find(|r| want.is_none_or(|n| r.name.contains(n)))
            .ok_or_else(|| {
                pdr::Error::Settings("--plot-recording matches no evaluated recording".into())
            })?;
        let rec = crate::common::read(std::path::Path::new(&row.path), a.common.format.0)?;
        let title = format!("{} — preset {preset}", row.name);
        pdr::report::step_stages::plot_recording_steps(
            out,
            &rec,
            &settings,
            a.truth_debounce,
            window,
            &title,
        )?;
        eprintln!("plot written to {}", out.display());
    }
    if a.common.json {
        let v = step_eval::report_json(
            &rows,
            &failures,
            preset,
            &settings,
            a.tolerance,
            a.truth_debounce,
        );
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        let debounce = if a.truth_debounce > 0.0 {
            format!(", truth debounced at {} s", a.truth_debounce)
        } else {
            String::new()
        };
        let setup = format!("preset {preset}, tolerance ±{} s{debounce}", a.tolerance);
        print!("{}", step_eval::table(&rows, &setup));
    }
    Ok(crate::batch::batch_code(&failures, paths.len()))
}
