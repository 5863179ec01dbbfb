//! `pdr track REC (--map SPEC | --no-map) [...] [-o traj.csv]`: the particle filter on a
//! floor plan, or the step-and-heading trajectory alone.

use std::path::PathBuf;

use pdr::io::trajectory::{OutputFormat, TrajectoryWriter, trajectory_text};
use pdr::pipeline::{self, MapCache};

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr track demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz --map auto --plot traj.svg -o traj.csv\n  pdr simulate -o walk && pdr track walk --map auto --start 2,10 --seed 7 -o walk.csv\n  pdr track walk --no-map -o shs.csv\n\n\
Output: with a map t,x,y,heading,std_x,std_y (the particle filter's mean and spread), without \
one t,x,y,heading; heading in degrees clockwise from the map's north; one row at the start and \
one per step, t on the recording's clock (ILC: unix ms / 1000). --particles, --seed and \
--smooth win over the same keys in --pf-settings and --settings.\n\nMemory: pdr's CSV and recording folders stream, each pose written as soon as it is final (with a barometer seconds later, when its floor is certain), in memory that does not grow with the walk; --events, --plot, --smooth all, --start-time, a building and GeoJSON output keep the walk's steps and poses."
)]
pub struct Args {
    /// The recording.
    pub path: PathBuf,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: crate::track_opts::TrackOpts,
    /// Write the trajectory here (default: standard output); `.tum` writes TUM,
    /// `.geojson` a GeoJSON LineString in lon/lat.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// The trajectory's format, whatever the extension of -o (--format names the input's).
    #[arg(long, value_name = "csv|tum|geojson")]
    pub output_format: Option<OutputFormat>,
    /// Draw the trajectories (filter, SHS) and the ground-truth waypoints on the floor plan
    /// to SVG (without a map: the step-and-heading path on a blank metric canvas).
    #[arg(long, value_name = "FILE.svg", value_parser = crate::svg_path)]
    pub plot: Option<PathBuf>,
}

pub fn run(a: Args) -> u8 {
    crate::common::finish(go(a))
}

fn go(a: Args) -> pdr::Result<()> {
    let format = OutputFormat::resolve(a.output_format, a.output.as_deref())?;
    let mut job = a.opts.job(pdr::filter::Smoothing::Off)?;
    // Without events, a plot, whole-walk smoothing or a smoothed heading the recording streams where its format
    // can: each pose is written when it is final (flat memory), or through a building, with
    // a start time or to GeoJSON, at the end (memory that grows with the steps).
    let streamed = if a.opts.events.is_none()
        && a.plot.is_none()
        && job.options.settings.filter.smoothing != pdr::filter::Smoothing::All
        && job.options.settings.heading.source == pipeline::HeadingSource::Ekf
        && !pdr::io::stream::whole_for_smoothing(
            &a.path,
            job.options.settings.attitude.smooth_heading,
        ) {
        crate::common::open_samples(
            &a.path,
            a.format.0,
            &[
                pdr::SensorKind::Accelerometer,
                pdr::SensorKind::Gyroscope,
                pdr::SensorKind::Magnetometer,
                pdr::SensorKind::Pressure,
            ],
            false,
        )?
    } else {
        None
    };
    let mut streamed = streamed;
    let whole = match streamed {
        Some(_) => None,
        None => Some(crate::common::read(&a.path, a.format.0)?),
    };
    let known = whole.as_ref().or(streamed.as_ref().map(|s| &s.rec));
    let (map, building) = a
        .opts
        .place(known.expect("a recording"), &MapCache::default())?;
    if let Some(s) = streamed.take() {
        // Poses out as they are final, when nothing needs the whole walk.
        if format != OutputFormat::Geojson
            && pipeline::cannot_track_each(&job, building.is_some()).is_none()
        {
            return flat(&a, format, s, &job, map);
        }
        let mut s = s;
        if s.rec.format == pdr::Format::Folder {
            pdr::io::folder::read_truth(&a.path, &mut s.rec)?;
        }
        streamed = Some(s);
    }
    // Long filter runs (many particles) show how far they are, on a terminal.
    let bar = crate::batch::work_bar(
        job.options.settings.filter.particles,
        map.is_some(),
        "particle filter: steps",
    );
    if let Some(pb) = &bar {
        let pb = pb.clone();
        job.progress = pipeline::Progress(Some(std::sync::Arc::new(move |k, n| {
            pb.set_length(n as u64);
            pb.set_position(k as u64);
        })));
    }
    let (rec, run) = match (whole, streamed) {
        (Some(rec), _) => {
            let run = pipeline::track_in(&rec, &job, map.clone(), building.clone())?;
            (rec, run)
        }
        (None, Some(s)) => pipeline::track_streamed(s, &job, map.clone(), building.clone())?,
        (None, None) => unreachable!("read or streamed"),
    };
    // Through a building the plan is that of the floor the walk ends on.
    let map = match (&building, run.filter.as_ref().and_then(|f| f.track.last())) {
        (Some(b), Some(p)) => p
            .floor
            .and_then(|f| b.floor(f))
            .map(|f| f.map.clone())
            .or(map),
        _ => map,
    };
    if let Some(pb) = bar {
        pb.finish_and_clear();
    }
    finish(&a, format, &rec, map, &run)
}

/// The run as it streams: each pose written when it is final, the notes and the headline
/// at the end (as [`finish`] says them).
fn flat(
    a: &Args,
    format: OutputFormat,
    s: pdr::io::stream::Streamed,
    job: &pipeline::TrackJob,
    map: Option<std::sync::Arc<pdr::map::FloorMap>>,
) -> pdr::Result<()> {
    let waypoints = if s.rec.format == pdr::Format::Folder {
        pdr::io::folder::WaypointStream::open(&a.path)?
    } else {
        None
    };
    // The map's frame when tracking on one, else the recording's own.
    let geo = match &map {
        Some(m) => m.geo,
        None => s.rec.geo_ref(),
    };
    let mut out = crate::common::OutputStream::create(a.output.as_deref())?;
    let mut writer: Option<TrajectoryWriter> = None;
    let mut text = String::new();
    let mut each = |p: &pdr::Pose| -> pdr::Result<()> {
        let w = match &mut writer {
            Some(w) => w,
            // Every pose of a walk with floors has one.
            None => writer.insert(TrajectoryWriter::new(
                format,
                geo.as_ref(),
                p.floor.is_some(),
            )?),
        };
        w.push(p, &mut text);
        if text.len() > 1 << 16 {
            out.write(&text)?;
            text.clear();
        }
        Ok(())
    };
    let run = pdr::eval::track::track_each_scored(s, waypoints, job, map, &mut each);
    let (run, headline) = match run {
        Ok(r) => r,
        Err(e) => {
            out.abandon();
            return Err(e);
        }
    };
    match &mut writer {
        Some(w) => w.finish(&mut text),
        None => TrajectoryWriter::new(format, geo.as_ref(), false)?.finish(&mut text),
    }
    for w in &run.warnings {
        eprintln!("warning: {w}");
    }
    for n in &run.notes {
        eprintln!("note: {n}");
    }
    out.write(&text)?;
    out.finish("the trajectory")?;
    if a.output.as_ref().is_some_and(|p| p.as_os_str() != "-")
        && let Some(h) = &headline
    {
        eprintln!("{h}");
    }
    Ok(())
}

/// Says what the run found, draws it and writes the trajectory.
fn finish(
    a: &Args,
    format: OutputFormat,
    rec: &pdr::Recording,
    map: Option<std::sync::Arc<pdr::map::FloorMap>>,
    run: &pipeline::TrackRun,
) -> pdr::Result<()> {
    for w in &run.warnings {
        eprintln!("warning: {w}");
    }
    for n in run.notes() {
        eprintln!("note: {n}");
    }
    if a.opts.events.is_some() {
        run.event_notes().iter().for_each(|n| eprintln!("{n}"));
    }
    if let Some(out) = &a.plot {
        pdr::report::plot_run(out, rec, map.as_deref(), run)?;
        eprintln!("plot written to {}", out.display());
    }
    // The map's frame when tracking on one, else the recording's own (IPIN's POSI frame).
    let geo = match &map {
        Some(m) => m.geo,
        None => rec.geo_ref(),
    };
    let text = trajectory_text(run.best(), format, geo.as_ref())?;
    crate::common::write_output(a.output.as_deref(), &text, "the trajectory")?;
    if a.output.as_ref().is_some_and(|p| p.as_os_str() != "-")
        && let Some(h) = pdr::eval::track::headline(rec, run)
    {
        eprintln!("{h}");
    }
    Ok(())
}
