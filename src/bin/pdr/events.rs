//! `pdr events REC [-o events.csv]`: the detectors over one recording.

use std::path::PathBuf;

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
    pdr::events::detect(rec, &sh.steps, &s)
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr simulate -o walk && pdr events walk -o events.csv\n  pdr events tests/fixtures/attitude/Thibaud_Nexus5_NoDist_Texting --wrist phone --json\n\n\
Output t,type,confidence (t on the phone's clock): still (no step and little motion for ≥ 1 s, \
at its start), door (the wrist turns through ≥ 120° while the walker stands), turn_left / \
turn_right (the phone turns ≥ 60° about the vertical at ≥ 30°/s, from the gyroscope and the \
accelerometer: no magnetometer needed), stand_up / sit_down (a phone in a pocket: its tilt \
before or after a walking bout differs from the walking one by ≥ 20°), stairs_up / \
stairs_down (barometer, ≥ 0.25 hPa within 8 s). What could not be detected (no watch, no \
barometer) is said on stderr. pdr's CSV and recording folders are read as they stream \
(memory does not grow with the recording); the watch's clock comes from the first 10 minutes."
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
    let mut s = EventSettings::default();
    a.opts.apply(&mut s)?;
    // pdr's CSV and folders stream (memory that does not grow with the recording).
    let streamed = match crate::common::can_stream() {
        true => pdr::events::detect::detect_streamed(
            &a.path,
            a.format.0,
            &s,
            &Options::default().settings.steps,
        )?,
        false => None,
    };
    let d = match streamed {
        Some((_, d)) => d,
        None => detect(&crate::common::read(&a.path, a.format.0)?, &a.opts)?,
    };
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
