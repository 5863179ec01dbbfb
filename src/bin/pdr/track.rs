//! `pdr track REC --no-map [--start first-waypoint|x,y] [...] [-o traj.csv]` and
//! `pdr eval track REC...`: the step-and-heading trajectory (the map-aided particle filter
//! is the next part of this command).

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::eval::track::{WaypointError, waypoint_errors};
use pdr::eval::{Num, Stats};
use pdr::filter::Start;
use pdr::io::trajectory::{OutputFormat, trajectory_text};
use pdr::pipeline::{self, HeadingSource, Options};
use pdr::steps::heading::HeadingMethod;

#[derive(clap::Args, Clone)]
pub struct TrackOpts {
    /// Start: `first-waypoint` (the recording's first ground-truth position, nothing else
    /// from the truth), `x,y` in the map's metres, `x,y,heading` (heading in degrees
    /// clockwise from the map's north), or `anywhere` (particles over the whole map: global
    /// localisation; needs many particles, and the SHS then starts at the first waypoint,
    /// or 0,0 without one).
    #[arg(
        long,
        default_value = "first-waypoint",
        value_name = "START",
        allow_hyphen_values = true
    )]
    pub start: pdr::filter::StartSpec,
    /// Landmark events: a CSV `t,type[,device][,confidence]` (t on the recording's clock),
    /// `detect` (pdr's detectors, see `pdr events`), or `truth` (the recording's own true
    /// events, e.g. a simulation's: the upper bound). Each event reweights the particles by
    /// their distance to the map's landmarks of that type.
    #[arg(long, value_name = "FILE|detect|truth", requires = "map")]
    pub events: Option<PathBuf>,
    #[command(flatten)]
    pub detect: crate::events::DetectOpts,
    /// Landmarks (CSV `x,y,type` or GeoJSON points, map metres), added to the map's own.
    #[arg(long, value_name = "FILE", requires = "map")]
    pub landmarks: Option<PathBuf>,
    /// A step-length profile from `pdr fit-steps` (default: Tian, K = 0.3076 from the SLE
    /// walks, height 1.75 m unless known).
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
    /// The walker's height in metres.
    #[arg(long, value_name = "METRES", value_parser = crate::height)]
    pub height: Option<f64>,
    /// Headings from pdr's attitude filter (ekf) or the phone's rotation vector.
    #[arg(long, default_value = "ekf", value_name = "SOURCE")]
    pub heading_source: HeadingSource,
    /// Step heading method: auto, axis or pca.
    #[arg(long, default_value = "auto")]
    pub heading_method: HeadingMethod,
    /// Magnetic declination, degrees east (the map's y axis is then true north).
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "DEG",
        allow_hyphen_values = true, value_parser = crate::declination)]
    pub declination: f64,
    #[command(flatten)]
    pub attitude: crate::attitude::AttitudeOpts,
    #[command(flatten)]
    pub step: crate::common::StepOpts,
    /// Track without a map: the step-and-heading trajectory alone.
    #[arg(long, conflicts_with = "map")]
    pub no_map: bool,
    /// The floor plan for the particle filter: a map spec, an ILC floor folder, or `auto`
    /// (an ILC trace's own floor).
    #[arg(long, value_name = "SPEC")]
    pub map: Option<PathBuf>,
    /// Particle count (the most, with adaptive KLD-sampling) [default: 2000, or the settings
    /// file's].
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub particles: Option<usize>,
    /// Random seed: runs are deterministic for a seed [default: 1, or the settings file's].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// A TOML file with particle-filter settings (noises, spreads; see the docs). Options
    /// given on the command line win over the file.
    #[arg(long, value_name = "FILE")]
    pub pf_settings: Option<PathBuf>,
    /// Smoothed trajectory from the particles' ancestry: `off`, `all` (offline, the whole
    /// walk from the particles alive at its end) or a fixed lag in steps (e.g. 10: each
    /// step estimated 10 steps later). Default: off for `track`, all for `eval track`
    /// (which reports the filter and the smoothed trajectory side by side).
    #[arg(long, value_name = "off|all|LAG")]
    pub smooth: Option<pdr::filter::Smoothing>,
}

impl TrackOpts {
    pub fn options(&self) -> pdr::Result<Options> {
        if self.map.is_none() && !self.no_map {
            return Err(pdr::Error::Usage(
                "give the floor plan with --map SPEC (or --map auto for an ILC trace), or --no-map for the step-and-heading trajectory alone".into(),
            ));
        }
        let (ekf, calibs) = self.attitude.load()?;
        Ok(Options {
            detector: self.step.load()?,
            profile: match &self.profile {
                Some(p) => pdr::steps::Profile::load(p)?,
                None => pipeline::default_profile(),
            },
            height_m: self.height,
            ekf,
            calibs,
            heading_source: self.heading_source,
            heading_method: self.heading_method,
            declination_deg: self.declination,
        })
    }

    /// The filter settings: the defaults (smoothing `smoothing`), the settings file on top,
    /// then the command line's --particles, --seed and --smooth: flags win over files.
    pub fn pf(&self, smoothing: pdr::filter::Smoothing) -> pdr::Result<pdr::filter::PfSettings> {
        let base = pdr::filter::PfSettings {
            smoothing,
            ..Default::default()
        };
        let mut s = crate::common::toml_settings(
            base,
            self.pf_settings.as_deref(),
            "particle-filter settings",
        )?;
        if let Some(n) = self.particles {
            s.particles = n;
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        if let Some(sm) = self.smooth {
            s.smoothing = sm;
        }
        Ok(s)
    }

    /// The filter's start, the SHS's start point, and the start time.
    pub fn start(&self, rec: &pdr::Recording) -> pdr::Result<(Start, [f64; 2], f64)> {
        let r = self.start.resolve(rec)?;
        Ok((r.filter, r.point, r.t0))
    }

    /// The events file (if any) and the extra landmarks.
    /// Is --events per recording (detect, truth) rather than one file?
    fn events_per_recording(&self) -> bool {
        self.events
            .as_ref()
            .is_some_and(|p| p.as_os_str() == "detect" || p.as_os_str() == "truth")
    }

    /// The events of one recording: from its truth, the detectors, or the events file
    /// (`file`, read once by [`TrackOpts::events`]).
    pub fn events_for(
        &self,
        rec: &pdr::Recording,
        file: &[pdr::events::Event],
        sh: &pipeline::StepsAndHeadings,
    ) -> pdr::Result<Vec<pdr::events::Event>> {
        match self
            .events
            .as_ref()
            .map(|p| p.as_os_str().to_string_lossy().into_owned())
        {
            Some(s) if s == "truth" => Ok(rec
                .truth
                .events
                .as_ref()
                .ok_or_else(|| {
                    pdr::Error::invalid(
                        &rec.source,
                        "--events truth: the recording has no true events",
                    )
                })?
                .iter()
                .map(|e| pdr::events::Event::new(e.t, &e.kind, 1.0))
                .collect()),
            Some(s) if s == "detect" => {
                Ok(crate::events::detect_with(rec, sh, &self.detect)?.events)
            }
            _ => Ok(file.to_vec()),
        }
    }

    /// The particle filter over `sh` on `map`, with the map's landmarks plus `extra` and
    /// this recording's events; also returns the events used.
    #[allow(clippy::too_many_arguments)]
    pub fn run_filter(
        &self,
        rec: &pdr::Recording,
        sh: &pipeline::StepsAndHeadings,
        map: &std::sync::Arc<pdr::map::FloorMap>,
        (start, t0): (Start, f64),
        (extra, file_events): (&[pdr::map::Landmark], &[pdr::events::Event]),
        pf: &pdr::filter::PfSettings,
        snapshot: usize,
    ) -> pdr::Result<(pipeline::FilterRun, Vec<pdr::events::Event>)> {
        // A start the user gives must be walkable; a surveyed first waypoint need not be.
        if let pdr::filter::StartSpec::Point(p) | pdr::filter::StartSpec::Pose(p, _) = self.start {
            pdr::filter::check_start(p, pf.start_radius_m, &map.grid)?;
        }
        let landmarks: Vec<_> = map.landmarks.iter().chain(extra).cloned().collect();
        let events = self.events_for(rec, file_events, sh)?;
        let run = sh.filter(&pipeline::FilterInput {
            start,
            t0,
            map: map.clone(),
            landmarks: &landmarks,
            events: &events,
            pf,
            snapshot,
        })?;
        Ok((run, events))
    }

    pub fn events(&self) -> pdr::Result<(Vec<pdr::events::Event>, Vec<pdr::map::Landmark>)> {
        let events = match &self.events {
            Some(_) if self.events_per_recording() => Vec::new(),
            Some(p) => {
                let (e, notes) = pdr::events::read_csv(p)?;
                for n in notes {
                    eprintln!("note: {}: {n}", p.display());
                }
                e
            }
            None => Vec::new(),
        };
        let landmarks = match &self.landmarks {
            Some(p) => pdr::map::landmarks::load(p)?,
            None => Vec::new(),
        };
        Ok((events, landmarks))
    }
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr track demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz --map auto --plot traj.svg -o traj.csv\n  pdr simulate -o walk && pdr track walk --map auto --start 2,10 --seed 7 -o walk.csv\n  pdr track walk --no-map -o shs.csv\n\n\
Output: with a map t,x,y,heading,std_x,std_y (the particle filter's mean and spread), without \
one t,x,y,heading; heading in degrees clockwise from the map's north; one row at the start and \
one per step, t on the recording's clock (ILC: unix ms / 1000). --particles, --seed and \
--smooth win over the same keys in --pf-settings."
)]
pub struct Args {
    /// The recording.
    pub path: PathBuf,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: TrackOpts,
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
    let o = a.opts.options()?;
    let rec = pdr::io::read(&a.path, a.format.0)?;
    let (start, shs_start, t0) = a.opts.start(&rec)?;
    let (file_events, extra_landmarks) = a.opts.events()?;
    let sh = pipeline::steps_and_headings(&rec, &o)?;
    let shs = sh.dead_reckon(shs_start, t0);
    let mut geo = None;
    let rows: Vec<pdr::Pose> = match &a.opts.map {
        None => {
            if let Some(out) = &a.plot {
                // No plan: the path and the truth on a blank metric canvas.
                let wps = rec.truth.waypoints.as_deref().unwrap_or(&[]);
                let pts: Vec<[f64; 2]> = shs
                    .iter()
                    .map(|p| [p.x, p.y])
                    .chain(wps.iter().map(|w| [w.x, w.y]))
                    .collect();
                let blank = pdr::map::FloorMap::blank(&pts, 10.0);
                let title = pdr::report::trajectory_title(&rec.name, &blank, &shs, &[], wps);
                pdr::report::plot_trajectories(out, &blank, &shs, &[], wps, &title)?;
                eprintln!("plot written to {}", out.display());
            }
            shs
        }
        Some(spec) => {
            let map = std::sync::Arc::new(pipeline::map_for(&rec, spec)?);
            if let Some(w) = pipeline::floor_mismatch(&rec, &map) {
                eprintln!("warning: {w}");
            }
            geo = map.geo;
            let pf = a.opts.pf(pdr::filter::Smoothing::Off)?;
            let (run, events) = a.opts.run_filter(
                &rec,
                &sh,
                &map,
                (start, t0),
                (&extra_landmarks, &file_events),
                &pf,
                0,
            )?;
            note_walls(&run);
            if a.opts.events.is_some() {
                eprintln!(
                    "events: {} of {} reweighted the particles",
                    run.summary.events_used,
                    events.len()
                );
                for why in &run.summary.events_ignored {
                    eprintln!("  ignored: {why}");
                }
            }
            let track = run.best();
            if let Some(out) = &a.plot {
                let pf: Vec<_> = track.to_vec();
                let wps = rec.truth.waypoints.as_deref().unwrap_or(&[]);
                let title = pdr::report::trajectory_title(&rec.name, &map, &shs, &pf, wps);
                pdr::report::plot_trajectories(out, &map, &shs, &pf, wps, &title)?;
                eprintln!("plot written to {}", out.display());
            }
            track.to_vec()
        }
    };
    let text = trajectory_text(&rows, format, geo.as_ref())?;
    crate::common::write_output(a.output.as_deref(), &text, "the trajectory")?;
    if a.output.as_ref().is_some_and(|p| p.as_os_str() != "-") {
        headline(&rec, &rows, a.opts.map.is_some());
    }
    Ok(())
}

/// The figures a user wants after `pdr track -o FILE` (on stderr): steps, time, distance,
/// and the errors at the recording's waypoints when it has them.
fn headline(rec: &pdr::Recording, rows: &[pdr::Pose], filter: bool) {
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return;
    };
    let walked: f64 = rows
        .windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .sum();
    eprintln!(
        "{}: {} steps over {:.1} s, {:.1} m walked ({})",
        rec.name,
        rows.len() - 1,
        last.t - first.t,
        walked,
        if filter {
            "particle filter on the map"
        } else {
            "step-and-heading, no map"
        }
    );
    if let Some(wps) = rec.truth.waypoints.as_deref().filter(|w| w.len() >= 2) {
        let e = waypoint_errors(rows, wps);
        let s = Stats::of(&e.iter().map(|e| e.error_m).collect::<Vec<_>>());
        eprintln!(
            "error at the {} later waypoints: mean {:.2} m, median {:.2} m, max {:.2} m",
            s.n,
            Num(s.mean),
            Num(s.median),
            Num(s.max)
        );
    }
}

/// Says on stderr when the cloud had to pass a wall or be re-seeded.
fn note_walls(run: &pipeline::FilterRun) {
    if run.summary.wall_passes > 0 {
        eprintln!(
            "note: at {} step(s) every particle's step crossed a wall; the cloud was let through",
            run.summary.wall_passes
        );
    }
    if run.summary.recoveries > 0 {
        eprintln!(
            "note: the cloud was stuck against walls {} time(s) and re-seeded around the last estimate",
            run.summary.recoveries
        );
    }
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr eval track tests/fixtures/ilc/site1 --map auto\n  pdr eval track tests/fixtures/ilc/site1 --no-map --csv per-recording.csv\n\n\
Errors at every ground-truth waypoint after the first (the estimate interpolated linearly at \
the waypoint's time), pooled over recordings and per floor, and by distance walked (along the \
waypoint polyline) 0–20 m, 20–50 m, > 50 m."
)]
pub struct EvalArgs {
    /// Recordings with waypoints, or folders to search.
    #[arg(required = true, value_name = "REC")]
    pub paths: Vec<PathBuf>,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: TrackOpts,
    /// Print JSON instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Draw the pooled error CDF of each method (SHS, filter, smoothed) to SVG.
    #[arg(long, value_name = "FILE.svg", value_parser = crate::svg_path)]
    pub plot_cdf: Option<PathBuf>,
    /// Parallel jobs (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub jobs: Option<usize>,
    /// Also write one CSV row per recording (name, floor, n, and mean/median/p75/p90/max
    /// per method) to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Draw each recording's trajectories (filter, SHS) and waypoints on its floor plan,
    /// one SVG per recording in this folder (created if missing; needs --map).
    #[arg(long, value_name = "DIR", requires = "map")]
    pub plot_dir: Option<PathBuf>,
}

#[derive(serde::Serialize)]
struct Row {
    name: String,
    floor: Option<String>,
    /// Per method (see `METHODS`), its errors' statistics.
    stats: std::collections::BTreeMap<&'static str, Stats>,
    recoveries: usize,
    wall_passes: usize,
    /// The filter's heading offset (degrees) and step-length scale at the end: mean, sd.
    offset_deg: Option<[f64; 2]>,
    scale: Option<[f64; 2]>,
    mean_particles: Option<f64>,
    #[serde(skip)]
    errors: Vec<Vec<WaypointError>>,
}

/// The trajectories compared, in table order: key and column heading.
const METHODS: [(&str, &str); 3] = [("shs", "SHS"), ("filter", "PF"), ("smoothed", "smooth")];

pub fn eval(a: EvalArgs) -> u8 {
    let o = match a.opts.options() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    let paths = match crate::common::expand(&a.paths) {
        Ok(p) => p,
        Err(c) => return c,
    };
    if a.opts.events.is_some() && !a.opts.events_per_recording() && paths.len() != 1 {
        eprintln!(
            "--events FILE belongs to one recording: give exactly one with it (or --events detect|truth)"
        );
        return 2;
    }
    let (events, extra_landmarks) = match a.opts.events() {
        Ok(e) => e,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    if let Some(dir) = &a.plot_dir
        && let Err(e) = std::fs::create_dir_all(dir)
    {
        eprintln!("{}: {e}", dir.display());
        return 2;
    }
    let maps = pipeline::MapCache::default();
    // The filter settings file is read once, not per recording.
    let pf = match a
        .opts
        .map
        .as_ref()
        .map(|_| a.opts.pf(pdr::filter::Smoothing::All))
        .transpose()
    {
        Ok(pf) => pf,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    let results: Vec<pdr::Result<Row>> = paths
        .par_iter()
        .progress_with(crate::common::progress(paths.len(), "recordings"))
        .map(|p| {
            let rec = pdr::io::read(p, a.format.0)?;
            let wps = rec.truth.waypoints.clone().unwrap_or_default();
            if wps.len() < 2 {
                return Err(pdr::Error::no_truth(
                    p,
                    "has fewer than two waypoints or positions to evaluate against",
                ));
            }
            let (start, shs_start, t0) = a.opts.start(&rec)?;
            // Steps, attitude and headings once; the SHS and the filter both use them.
            let sh = pipeline::steps_and_headings(&rec, &o)?;
            let mut errors = vec![waypoint_errors(&sh.dead_reckon(shs_start, t0), &wps)];
            let (mut recoveries, mut wall_passes) = (0, 0);
            let (mut offset_deg, mut scale, mut mean_particles) = (None, None, None);
            if let (Some(spec), Some(pf)) = (&a.opts.map, &pf) {
                let map = maps.get(&rec, spec)?;
                if let Some(w) = pipeline::floor_mismatch(&rec, &map) {
                    eprintln!("warning: {w}");
                }
                let (run, _) = a.opts.run_filter(
                    &rec,
                    &sh,
                    &map,
                    (start, t0),
                    (&extra_landmarks, &events),
                    pf,
                    0,
                )?;
                let score = |t: &[pdr::Pose]| {
                    let pts: Vec<_> = t.to_vec();
                    waypoint_errors(&pts, &wps)
                };
                errors.push(score(&run.track));
                if let Some(dir) = &a.plot_dir {
                    let pts: Vec<_> = run.track.to_vec();
                    let shs = sh.dead_reckon(shs_start, t0);
                    let title = pdr::report::trajectory_title(&rec.name, &map, &shs, &pts, &wps);
                    pdr::report::plot_trajectories(
                        &dir.join(format!("{}.svg", rec.name)),
                        &map,
                        &shs,
                        &pts,
                        &wps,
                        &title,
                    )?;
                }
                if let Some(sm) = &run.smoothed {
                    errors.push(score(sm));
                }
                recoveries = run.summary.recoveries;
                wall_passes = run.summary.wall_passes;
                offset_deg = Some(run.summary.offset_deg);
                scale = Some(run.summary.scale);
                mean_particles = Some(run.summary.mean_particles);
            }
            let stats = errors
                .iter()
                .zip(METHODS)
                .map(|(e, (k, _))| {
                    (
                        k,
                        Stats::of(&e.iter().map(|e| e.error_m).collect::<Vec<_>>()),
                    )
                })
                .collect();
            Ok(Row {
                name: rec.name.clone(),
                floor: rec.meta.extra.get("floor").cloned(),
                stats,
                recoveries,
                wall_passes,
                offset_deg,
                scale,
                mean_particles,
                errors,
            })
        })
        .collect();
    let (rows, failures) = crate::common::partition(&paths, results);
    let methods = rows.iter().map(|r| r.errors.len()).max().unwrap_or(1);
    let pooled = |m: usize, f: &dyn Fn(&Row, &WaypointError) -> bool| {
        Stats::of(
            &rows
                .iter()
                .flat_map(|r| {
                    r.errors
                        .get(m)
                        .into_iter()
                        .flatten()
                        .filter(|e| f(r, e))
                        .map(|e| e.error_m)
                })
                .collect::<Vec<_>>(),
        )
    };
    type Select<'a> = Box<dyn Fn(&Row, &WaypointError) -> bool + 'a>;
    let mut selections: Vec<(String, Select)> = vec![("all".into(), Box::new(|_, _| true))];
    let mut floors: Vec<String> = rows.iter().filter_map(|r| r.floor.clone()).collect();
    floors.sort();
    floors.dedup();
    for fl in floors {
        let name = format!("floor {fl}");
        selections.push((
            name,
            Box::new(move |r, _| r.floor.as_deref() == Some(fl.as_str())),
        ));
    }
    for (label, lo, hi) in [
        ("walked 0-20 m", 0.0, 20.0),
        ("walked 20-50 m", 20.0, 50.0),
        ("walked > 50 m", 50.0, f64::INFINITY),
    ] {
        selections.push((
            label.into(),
            Box::new(move |_, e| e.walked_m >= lo && e.walked_m < hi),
        ));
    }
    let groups: Vec<(String, Vec<Stats>)> = selections
        .iter()
        .map(|(k, f)| {
            (
                k.clone(),
                (0..methods).map(|m| pooled(m, f.as_ref())).collect(),
            )
        })
        .collect();
    if let Some(out) = &a.plot_cdf {
        let curves: Vec<(&str, Vec<f64>)> = METHODS
            .iter()
            .take(methods)
            .enumerate()
            .map(|(m, (_, name))| {
                let e = rows
                    .iter()
                    .flat_map(|r| r.errors.get(m).into_iter().flatten().map(|e| e.error_m))
                    .collect();
                (*name, e)
            })
            .collect();
        let title = format!(
            "position error CDF, {} recording(s), {} waypoints",
            rows.len(),
            groups.first().map(|g| g.1[0].n).unwrap_or(0)
        );
        match pdr::report::plot_error_cdf(out, &title, &curves) {
            Ok(()) => eprintln!("plot written to {}", out.display()),
            Err(e) => {
                eprintln!("{e}");
                return 2;
            }
        }
    }
    if let Some(out) = &a.csv {
        let mut text = String::from("name,floor,n");
        for (k, _) in METHODS.iter().take(methods) {
            for q in ["mean", "median", "p75", "p90", "max"] {
                text.push_str(&format!(",{k}_{q}"));
            }
        }
        text.push('\n');
        for r in &rows {
            let n = r.errors.first().map(|e| e.len()).unwrap_or(0);
            text.push_str(&format!(
                "{},{},{n}",
                r.name,
                r.floor.as_deref().unwrap_or("")
            ));
            for (k, _) in METHODS.iter().take(methods) {
                match r.stats.get(k) {
                    Some(s) => text.push_str(&format!(
                        ",{:.3},{:.3},{:.3},{:.3},{:.3}",
                        s.mean, s.median, s.p75, s.p90, s.max
                    )),
                    None => text.push_str(",,,,,"),
                }
            }
            text.push('\n');
        }
        if let Err(e) = std::fs::write(out, &text).map_err(|e| pdr::Error::io(out, e)) {
            eprintln!("{e}");
            return 2;
        }
    }
    let recoveries: usize = rows.iter().map(|r| r.recoveries).sum();
    let wall_passes: usize = rows.iter().map(|r| r.wall_passes).sum();
    if a.json {
        let mut pooled = serde_json::Map::new();
        for (m, (key, _)) in METHODS.iter().enumerate().take(methods) {
            let g: std::collections::BTreeMap<_, _> =
                groups.iter().map(|(k, s)| (k.clone(), s[m])).collect();
            pooled.insert((*key).into(), serde_json::to_value(g).expect("json"));
        }
        let v = serde_json::json!({
            "recordings": rows,
            "pooled": pooled,
            "recoveries": recoveries,
            "wall_passes": wall_passes,
            "failed": crate::common::failures_json(&failures),
            "skipped": crate::common::skipped_json(&failures),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        let captions = [
            "SHS: step-and-heading, no map",
            "PF: particle filter on the map",
            "smooth: the filter's smoothed trajectory",
        ];
        println!(
            "error at waypoints, metres ({})",
            captions[..methods].join("; ")
        );
        // One row per recording: n and each method's mean.
        let w = rows
            .iter()
            .map(|r| r.name.chars().count())
            .max()
            .unwrap_or(9)
            .max(9);
        print!("{:<w$} {:<6} {:>4}", "recording", "floor", "n");
        for (_, name) in METHODS.iter().take(methods) {
            print!(" {:>11}", format!("{name} mean"));
        }
        println!();
        for r in &rows {
            print!(
                "{:<w$} {:<6} {:>4}",
                r.name,
                r.floor.as_deref().unwrap_or("-"),
                r.errors.first().map_or(0, |e| e.len())
            );
            for (k, _) in METHODS.iter().take(methods) {
                print!(
                    " {:>11.2}",
                    Num(r.stats.get(k).map_or(f64::NAN, |s| s.mean))
                );
            }
            println!();
        }
        println!();
        print!("{:<18} {:>5}", "pooled", "");
        for (_, name) in METHODS.iter().take(methods) {
            print!(" | {name:<34}");
        }
        println!();
        print!("{:<18} {:>5}", "", "n");
        for _ in METHODS.iter().take(methods) {
            print!(
                " | {:>6} {:>6} {:>6} {:>6} {:>6}",
                "mean", "median", "p75", "p90", "max"
            );
        }
        println!();
        for (k, st) in &groups {
            print!("{:<18} {:>5}", k, st[0].n);
            for s in st {
                print!(
                    " | {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2}",
                    Num(s.mean),
                    Num(s.median),
                    Num(s.p75),
                    Num(s.p90),
                    Num(s.max)
                );
            }
            println!();
        }
        if wall_passes > 0 {
            println!(
                "every particle's step crossed a wall at {wall_passes} step(s): the cloud was let through"
            );
        }
        if recoveries > 0 {
            println!("the cloud was stuck against walls and re-seeded {recoveries} time(s)");
        }
    }
    crate::common::batch_code(&failures, paths.len())
}
