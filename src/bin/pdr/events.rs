//! `pdr events REC [-o events.csv]` and `pdr eval events REC...`.

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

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

#[derive(Default, Clone, Copy, serde::Serialize)]
struct Counts {
    truth: usize,
    detected: usize,
    matched: usize,
}

#[derive(serde::Serialize)]
struct Row {
    name: String,
    minutes: f64,
    per_type: std::collections::BTreeMap<String, Counts>,
    offset_error_s: Option<f64>,
}

pub fn eval(a: EvalArgs) -> u8 {
    let paths = match crate::common::expand(&a.paths) {
        Ok(p) => p,
        Err(c) => return c,
    };
    let results: Vec<pdr::Result<Row>> = paths
        .par_iter()
        .progress_with(crate::common::progress(paths.len(), "recordings"))
        .map(|p| {
            let rec = pdr::io::read(p, a.format.0)?;
            let d = detect(&rec, &a.opts)?;
            let truth = rec.truth.events.clone().unwrap_or_default();
            let mut per_type: std::collections::BTreeMap<String, Counts> = Default::default();
            let kinds: std::collections::BTreeSet<String> = truth
                .iter()
                .map(|e| e.kind.clone())
                .chain(d.events.iter().map(|e| e.kind.clone()))
                .collect();
            for k in kinds {
                let tt: Vec<f64> = truth.iter().filter(|e| e.kind == k).map(|e| e.t).collect();
                let dd: Vec<f64> = d
                    .events
                    .iter()
                    .filter(|e| e.kind == k)
                    .map(|e| e.t)
                    .collect();
                let pairs = pdr::eval::steps::match_pairs(&tt, &dd, a.tolerance);
                per_type.insert(
                    k,
                    Counts {
                        truth: tt.len(),
                        detected: dd.len(),
                        matched: pairs.len(),
                    },
                );
            }
            let acc = rec.require(pdr::SensorKind::Accelerometer)?;
            let minutes = (acc.t[acc.len() - 1] - acc.t[0]) / 60.0;
            let sim = p.join("sim.toml");
            let true_offset = std::fs::read_to_string(&sim).ok().and_then(|s| {
                s.parse::<toml::Table>()
                    .ok()
                    .and_then(|t| t.get("watch_offset_s").and_then(|v| v.as_float()))
            });
            Ok(Row {
                name: rec.name.clone(),
                minutes,
                per_type,
                offset_error_s: match (d.watch_offset_s, true_offset) {
                    (Some(e), Some(t)) => Some(e - t),
                    _ => None,
                },
            })
        })
        .collect();
    let (rows, failures) = crate::common::partition(&paths, results);
    if let Err(e) = crate::common::write_rows_csv(a.csv.as_deref(), &rows) {
        eprintln!("{e}");
        return 2;
    }
    let mut pooled: std::collections::BTreeMap<String, Counts> = Default::default();
    for r in &rows {
        for (k, c) in &r.per_type {
            let p = pooled.entry(k.clone()).or_default();
            p.truth += c.truth;
            p.detected += c.detected;
            p.matched += c.matched;
        }
    }
    let minutes: f64 = rows.iter().map(|r| r.minutes).sum();
    let ratio = |a: usize, b: usize| {
        if b == 0 {
            f64::NAN
        } else {
            a as f64 / b as f64
        }
    };
    // Without any truth of a type (a data set that does not label it), precision is as
    // unknown as recall: null, not 0.
    let precision = |c: &Counts| {
        if c.truth == 0 {
            f64::NAN
        } else {
            ratio(c.matched, c.detected)
        }
    };
    let offsets: Vec<f64> = rows.iter().filter_map(|r| r.offset_error_s).collect();
    if a.json {
        let v = serde_json::json!({
            "recordings": rows,
            "pooled": pooled.iter().map(|(k, c)| (k.clone(), serde_json::json!({
                "truth": c.truth, "detected": c.detected, "matched": c.matched,
                "precision": precision(c), "recall": ratio(c.matched, c.truth),
                "per_minute": c.detected as f64 / minutes.max(1e-9),
            }))).collect::<serde_json::Map<_, _>>(),
            "minutes": minutes,
            "max_abs_offset_error_s": offsets.iter().map(|o| o.abs()).fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v)))),
            "failed": crate::common::failures_json(&failures),
            "skipped": crate::common::skipped_json(&failures),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!(
            "events of {} recording(s), {:.1} minutes, tolerance ±{} s",
            rows.len(),
            minutes,
            a.tolerance
        );
        println!(
            "{:<14} {:>6} {:>8} {:>8} {:>9} {:>8} {:>8}",
            "type", "truth", "detected", "matched", "precision", "recall", "per min"
        );
        for (k, c) in &pooled {
            // Precision needs detections, recall needs truth: say which is missing.
            let cell = |x: f64, none: &str| {
                if x.is_finite() {
                    format!("{x:.3}")
                } else {
                    none.to_string()
                }
            };
            println!(
                "{:<14} {:>6} {:>8} {:>8} {:>9} {:>8} {:>8.2}",
                k,
                c.truth,
                c.detected,
                c.matched,
                cell(precision(c), if c.truth == 0 { "no truth" } else { "none" }),
                cell(ratio(c.matched, c.truth), "no truth"),
                c.detected as f64 / minutes.max(1e-9)
            );
        }
        if !offsets.is_empty() {
            let worst = offsets.iter().map(|o| o.abs()).fold(0.0, f64::max);
            println!(
                "watch clock offset: worst error {:.1} ms over {} recording(s)",
                worst * 1000.0,
                offsets.len()
            );
        }
    }
    crate::common::batch_code(&failures, paths.len())
}
