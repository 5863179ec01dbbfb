//! `pdr report REC --map SPEC [track options] -o report.html`.

use std::path::PathBuf;

use pdr::eval::Stats;
use pdr::eval::track::waypoint_errors;
use pdr::pipeline;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr report ../shared/data/ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz --map auto -o report.html\n  pdr simulate -o walk && pdr report walk --map auto --events detect -o walk.html\n\n\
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
    pub opts: crate::track::TrackOpts,
    /// The report file.
    #[arg(short, long, value_name = "FILE.html", default_value = "report.html")]
    pub output: PathBuf,
}

pub fn run(a: Args) -> u8 {
    crate::common::finish(go(a))
}

fn go(a: Args) -> pdr::Result<()> {
    let Some(spec) = a.opts.map.clone() else {
        return Err(pdr::Error::Usage(
            "a report needs the floor plan: give --map SPEC (or --map auto)".into(),
        ));
    };
    let o = a.opts.options()?;
    let rec = pdr::io::read(&a.path, a.format.0)?;
    let (start, shs_start, t0) = a.opts.start(&rec)?;
    let (file_events, extra) = a.opts.events()?;
    let events = a.opts.events_for(&rec, &file_events)?;
    let sh = pipeline::steps_and_headings(&rec, &o)?;
    let shs = sh.dead_reckon(shs_start, t0);
    let map = pipeline::map_for(&rec, &spec)?;
    let landmarks: Vec<_> = map.landmarks.iter().chain(&extra).cloned().collect();
    let pf = a.opts.pf(pdr::filter::Smoothing::All)?;
    let run = sh.filter(&pipeline::FilterInput {
        start,
        t0,
        grid: &map.grid,
        landmarks: &landmarks,
        events: &events,
        pf: &pf,
        snapshot: 150,
    })?;
    let tri = |v: &[pipeline::FilterPoint]| v.iter().map(|p| (p.t, p.x, p.y)).collect::<Vec<_>>();
    let filter = tri(&run.track);
    let smoothed = run.smoothed.as_deref().map(tri);
    let shs3: Vec<_> = shs.iter().map(|p| (p.t, p.x, p.y)).collect();
    let wps = rec.truth.waypoints.clone().unwrap_or_default();
    let (mut tables, mut cdf) = (Vec::new(), Vec::new());
    if wps.len() >= 2 {
        let score = |name: &str, pts: Vec<pdr::filter::TrackPoint>| {
            let e: Vec<f64> = waypoint_errors(&pts, &wps)
                .iter()
                .map(|e| e.error_m)
                .collect();
            ((name.to_string(), Stats::of(&e)), (name.to_string(), e))
        };
        let mut add = |x: ((String, Stats), (String, Vec<f64>))| {
            tables.push(x.0);
            cdf.push(x.1);
        };
        add(score("step-and-heading", shs.clone()));
        add(score(
            "particle filter",
            run.track.iter().map(|p| p.track_point()).collect(),
        ));
        if let Some(s) = &run.smoothed {
            add(score(
                "smoothed",
                s.iter().map(|p| p.track_point()).collect(),
            ));
        }
    }
    // Events at the filter's position when they happened.
    let at = |t: f64| {
        let i = run
            .track
            .partition_point(|p| p.t < t)
            .min(run.track.len() - 1);
        (run.track[i].x, run.track[i].y)
    };
    let ev: Vec<_> = events
        .iter()
        .map(|e| {
            let (x, y) = at(e.t);
            (e.t, e.kind.clone(), x, y)
        })
        .collect();
    // A 10 s window of step detection from the middle of the walk.
    let acc = rec.require(pdr::SensorKind::Accelerometer)?;
    // Charts count seconds from the recording's first sample.
    let ts = acc.t[0];
    let tm = 0.5 * (acc.t[0] + acc.t[acc.len() - 1]);
    let window: Vec<(f64, f64)> = acc
        .rows()
        .filter(|(t, _)| (tm - 5.0..tm + 5.0).contains(t))
        .map(|(t, v)| (t - ts, (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()))
        .collect();
    let marks: Vec<f64> = sh
        .steps
        .iter()
        .map(|s| s.t)
        .filter(|t| (tm - 5.0..tm + 5.0).contains(t))
        .map(|t| t - ts)
        .collect();
    // Attitude, at most ~3000 points.
    let every = sh.attitude_t.len().div_ceil(3000).max(1);
    let mut yaw = Vec::new();
    let mut pitch = Vec::new();
    let mut roll = Vec::new();
    for (t, q) in sh.attitude_t.iter().zip(&sh.attitude_q).step_by(every) {
        let (r, p, y) = q.euler_angles();
        let t = t - ts;
        let y = y.to_degrees();
        // Break the line where the yaw wraps around ±180°.
        if yaw
            .last()
            .is_some_and(|&(_, last): &(f64, f64)| (y - last).abs() > 180.0)
        {
            yaw.push((t, f64::NAN));
        }
        yaw.push((t, y));
        pitch.push((t, p.to_degrees()));
        roll.push((t, r.to_degrees()));
    }
    let attitude = vec![
        (
            "yaw (about up, from east)".to_string(),
            "#1f77b4".to_string(),
            yaw,
        ),
        ("pitch".to_string(), "#2ca02c".to_string(), pitch),
        ("roll".to_string(), "#d62728".to_string(), roll),
    ];
    let header = vec![
        ("recording".into(), rec.source.display().to_string()),
        ("format".into(), rec.format.to_string()),
        (
            "map".into(),
            format!("{} ({})", map.name, map.source.display()),
        ),
        (
            "pdr".into(),
            format!("{} {}", env!("CARGO_PKG_NAME"), env!("CARGO_PKG_VERSION")),
        ),
        (
            "command".into(),
            std::env::args().collect::<Vec<_>>().join(" "),
        ),
        (
            "filter settings".into(),
            serde_json::to_string(&pf).expect("json"),
        ),
        (
            "filter".into(),
            format!(
                "{} steps, {:.0} particles per step on average, {} wall passes, {} re-seeds, {} of {} events used",
                run.track.len().saturating_sub(1),
                run.mean_particles,
                run.wall_passes,
                run.recoveries,
                run.events_used,
                events.len()
            ),
        ),
    ];
    let input = pdr::report::html::ReportInput {
        title: format!("pdr report: {}", rec.name),
        header,
        map: &map,
        filter,
        smoothed,
        shs: shs3,
        waypoints: &wps,
        events: ev,
        snapshots: &run.snapshots,
        step_window: (window, marks),
        attitude,
        tables,
        cdf,
    };
    pdr::report::html::write_html(&a.output, &input)?;
    eprintln!("report written to {}", a.output.display());
    Ok(())
}
