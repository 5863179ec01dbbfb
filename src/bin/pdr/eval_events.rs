//! `pdr eval events REC...`: detected events against the true ones (the scoring and the
//! table are `pdr::eval::events`).

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::eval::events::{self as ev_eval, EventRow};
use pdr::settings::EventSettings;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  for s in 1 2 3; do pdr simulate --seed $s -o sim/$s; done; pdr eval events sim\n  pdr eval events tests/fixtures/ilc/site1 --wrist phone\n\n\
A detected event matches a true one of the same type within ±tolerance (one to one, nearest \
first). Precision = matched / detected, recall = matched / true, per type, pooled. For \
simulated recordings (sim.toml beside them) the watch clock offset's error is reported too."
)]
pub struct EvalArgs {
    #[arg(required = true, value_name = "REC")]
    pub paths: Vec<PathBuf>,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: crate::events::DetectOpts,
    /// Matching tolerance, s.
    #[arg(long, default_value_t = 1.0, value_parser = crate::positive)]
    pub tolerance: f64,
    /// Shift the watch's timestamps by this many seconds before detecting (a test of
    /// `--watch-offset auto`: on recordings whose devices share a clock, or simulated ones,
    /// the offset error is then measured against the known shift).
    #[arg(long, value_name = "S", allow_hyphen_values = true, value_parser = crate::finite)]
    pub shift_watch: Option<f64>,
    /// Parallel jobs (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub jobs: Option<usize>,
    /// Also write one CSV row per recording (its JSON fields, flattened) to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    #[arg(long)]
    pub json: bool,
}

pub fn eval(a: EvalArgs) -> u8 {
    crate::batch::finish_batch(go_eval(&a))
}

fn go_eval(a: &EvalArgs) -> pdr::Result<u8> {
    let mut s = EventSettings::default();
    a.opts.apply(&mut s)?;
    let paths = pdr::io::find_recordings(&a.paths)?;
    let results: Vec<pdr::Result<EventRow>> = paths
        .par_iter()
        .progress_with(crate::batch::progress(paths.len(), "recordings"))
        .map(|p| {
            let mut rec = crate::common::read(p, a.format.0)?;
            if let Some(dt) = a.shift_watch
                && !rec.shift_device("watch", dt)
            {
                return Err(pdr::Error::invalid(p, "has no watch to shift"));
            }
            ev_eval::score_recording(&rec, &s, a.tolerance)
        })
        .collect();
    let (rows, failures) = crate::batch::partition(&paths, results);
    crate::common::write_rows_csv(a.csv.as_deref(), &rows)?;
    if a.json {
        let mut v = serde_json::json!({
            "recordings": rows,
            "failed": crate::batch::failures_json(&failures),
            "skipped": crate::batch::skipped_json(&failures),
        });
        if let (Some(m), serde_json::Value::Object(x)) =
            (v.as_object_mut(), ev_eval::summary_json(&rows))
        {
            m.extend(x);
        }
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        print!("{}", ev_eval::table(&rows, a.tolerance));
    }
    Ok(crate::batch::batch_code(&failures, paths.len()))
}
