//! `pdr events REC [-o events.csv]` and `pdr eval events REC...`.

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::eval::events::{self as ev_eval, EventRow};
use pdr::events::{Event, Wrist};
use pdr::pipeline::{self, Options};
use pdr::settings::EventSettings;

#[derive(clap::Args, Clone)]
pub struct DetectOpts {
    /// The watch's clock (for detected events): `auto` (estimated from the
    /// accelerations) or its offset in seconds (watch = phone + offset; 0: a shared clock)
    /// [default: auto].
    #[arg(long, value_name = "auto|S", allow_hyphen_values = true)]
    pub watch_offset: Option<String>,
    /// Whose gyroscope is the hand that opens doors (for detected events): the watch, or
    /// the phone itself [default: watch].
    #[arg(long, value_name = "watch|phone")]
    pub wrist: Option<String>,
}

impl DetectOpts {
    /// `s` with these options on top.
    pub fn apply(&self, s: &mut EventSettings) -> pdr::Result<()> {
        match self.watch_offset.as_deref() {
            None => {}
            Some("auto") => s.watch_offset_s = None,
            Some(v) => {
                s.watch_offset_s = Some(v.parse().map_err(|_| {
                    pdr::Error::Settings(format!("--watch-offset wants auto or seconds, got '{v}'"))
                })?)
            }
        }
        match self.wrist.as_deref() {
            None => {}
            Some("watch") => s.wrist = Wrist::Watch,
            Some("phone") => s.wrist = Wrist::Phone,
            Some(v) => {
                return Err(pdr::Error::Settings(format!(
                    "--wrist wants watch or phone, got '{v}'"
                )));
            }
        }
        Ok(())
    }
}

/// Runs the detectors over a recording (steps and headings from the default pipeline).
pub fn detect(rec: &pdr::Recording, o: &DetectOpts) -> pdr::Result<pdr::events::Detected> {
    let mut s = EventSettings::default();
    o.apply(&mut s)?;
    let sh = pipeline::steps_and_headings(rec, &Options::default())?;
    pdr::events::detect(rec, &sh.steps, s.clock(), s.wrist)
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr simulate -o walk && pdr events walk -o events.csv\n  pdr events tests/fixtures/attitude/Thibaud_Nexus5_NoDist_Texting --wrist phone --json\n\n\
Output t,type,confidence (t on the phone's clock): still (no step and little motion for ≥ 1 s, \
at its start), door (the wrist turns through ≥ 120° while the walker stands), turn_left / \
turn_right (≥ 60° within 2 s), stairs_up / stairs_down (barometer, ≥ 0.25 hPa within 8 s). \
What could not be detected (no watch, no barometer) is said on stderr."
)]
pub struct Args {
    pub path: PathBuf,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: DetectOpts,
    /// Write the events CSV here (default: standard output).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Print JSON (events, the watch offset, notes).
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> u8 {
    crate::common::finish(go(a))
}

fn go(a: Args) -> pdr::Result<()> {
    crate::common::check_ext(
        a.output.as_deref(),
        if a.json { &["json"] } else { &["csv"] },
    )?;
    let rec = pdr::io::read(&a.path, a.format.0)?;
    let d = detect(&rec, &a.opts)?;
    for n in &d.notes {
        eprintln!("note: {n}");
    }
    let text = if a.json {
        serde_json::to_string_pretty(&d).expect("json") + "\n"
    } else {
        events_csv(&d.events)
    };
    crate::common::write_output(a.output.as_deref(), &text, "the events")?;
    Ok(())
}

pub fn events_csv(events: &[Event]) -> String {
    let mut s = String::from("t,type,confidence\n");
    for e in events {
        s.push_str(&format!("{:.3},{},{:.2}\n", e.t, e.kind, e.confidence));
    }
    s
}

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
    pub opts: DetectOpts,
    /// Matching tolerance, s.
    #[arg(long, default_value_t = 1.0, value_parser = crate::positive)]
    pub tolerance: f64,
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
    crate::common::finish_batch(go_eval(&a))
}

fn go_eval(a: &EvalArgs) -> pdr::Result<u8> {
    let mut s = EventSettings::default();
    a.opts.apply(&mut s)?;
    let paths = pdr::io::find_recordings(&a.paths)?;
    let results: Vec<pdr::Result<EventRow>> = paths
        .par_iter()
        .progress_with(crate::common::progress(paths.len(), "recordings"))
        .map(|p| ev_eval::score_recording(&pdr::io::read(p, a.format.0)?, &s, a.tolerance))
        .collect();
    let (rows, failures) = crate::common::partition(&paths, results);
    crate::common::write_rows_csv(a.csv.as_deref(), &rows)?;
    if a.json {
        let mut v = serde_json::json!({
            "recordings": rows,
            "failed": crate::common::failures_json(&failures),
            "skipped": crate::common::skipped_json(&failures),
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
    Ok(crate::common::batch_code(&failures, paths.len()))
}
