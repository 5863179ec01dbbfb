//! `pdr report REC --map SPEC [track options] -o report.html`.

use std::path::PathBuf;

use pdr::pipeline::{self, MapCache};

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr report demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz --map auto -o report.html\n  pdr simulate -o walk && pdr report walk --map auto --events detect -o walk.html\n  pdr report tests/fixtures/attitude/Thibaud_Nexus5_NoDist_Texting --no-map -o att.html\n\n\
One self-contained HTML file (no network needed to view it): the trajectory on the floor plan \
(particle filter, smoothed, step-and-heading, waypoints, events) with a slider that shows the \
particle cloud at each step; the errors at the waypoints and their CDF when the recording has \
waypoints; a window of the step detection; the attitude over time; and a header with the \
recording, the settings and pdr's version. Open report.html#selftest to let the page move its \
own slider (the CI's headless-browser check does)."
)]
pub struct Args {
    pub path: PathBuf,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: crate::track_opts::TrackOpts,
    /// The report file.
    #[arg(short, long, value_name = "FILE.html", default_value = "report.html")]
    pub output: PathBuf,
    /// The step-detection window, START:END in seconds since the first sample (default:
    /// 12 s from the middle of the walk).
    #[arg(long, value_name = "START:END")]
    pub window: Option<String>,
}

pub fn run(a: Args) -> u8 {
    crate::common::finish(go(a))
}

fn go(a: Args) -> pdr::Result<()> {
    crate::common::check_ext(Some(&a.output), &["html", "htm"])?;
    let window = a
        .window
        .as_deref()
        .map(|w| crate::parse::parse_window(w, "--window"))
        .transpose()?;
    let mut job = a.opts.job(pdr::filter::Smoothing::All)?;
    // Particle snapshots for the report's slider.
    job.snapshot = 150;
    let rec = crate::common::read(&a.path, a.format.0)?;
    let (map, building) = a.opts.place(&rec, &MapCache::default())?;
    let run = pipeline::track_in(&rec, &job, map.clone(), building)?;
    for w in &run.warnings {
        eprintln!("warning: {w}");
    }
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    pdr::report::write_track_report(
        &a.output,
        &rec,
        map.as_deref(),
        &run,
        &job.options.settings,
        window,
        &command,
    )?;
    eprintln!("report written to {}", a.output.display());
    Ok(())
}
