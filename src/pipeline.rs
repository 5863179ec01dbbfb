//! The whole chain for one recording, as the commands run it: steps → lengths → attitude →
//! headings → step-and-heading trajectory.

use std::sync::Arc;

use nalgebra::UnitQuaternion;

use crate::attitude;
use crate::error::{Error, Result};
use crate::events::{Event, EventSource};
use crate::filter::{FilterSummary, MapFilter, ResolvedStart, Smoothing, StartSpec, dead_reckon};
use crate::map::FloorMap;
use crate::pose::{Pose, Trajectory};
use crate::recording::{Recording, SensorKind, Stream};
use crate::steps::Step;
use crate::tracker::{Tracker, TrackerSetup, Update};

mod streamed;

pub use crate::settings::HeadingSource;
pub use streamed::{StreamedRun, cannot_track_each, track_each};

pub use crate::tracker::Options;

/// Steps with lengths and headings, and the attitude they came from.
pub struct StepsAndHeadings {
    /// Each with its length and heading where known.
    pub steps: Vec<Step>,
    pub notes: Vec<String>,
    /// The attitude the headings came from (body → map-north ENU), for reports.
    pub attitude_t: Vec<f64>,
    pub attitude_q: Vec<UnitQuaternion<f64>>,
    /// The headings are relative to the start (six-axis attitude, no magnetometer).
    pub relative_heading: bool,
    /// Said when the attitude filter found a gyroscope bias while moving.
    pub bias_note: Option<String>,
    /// Said when the accelerometer stops for a while ([`Tracker::gap_note`]).
    pub gap_note: Option<String>,
}

/// Whether a recording has a magnetometer stream (calibrated or not).
pub fn has_magnetometer(rec: &Recording) -> bool {
    rec.stream(SensorKind::Magnetometer).is_some()
        || rec.stream(SensorKind::MagnetometerUncalibrated).is_some()
}

/// The tracker's setup for a recording: `o`, and what the recording says about its walker
/// (height, name, carrying mode).
pub fn setup_for(rec: &Recording, o: &Options) -> TrackerSetup {
    TrackerSetup {
        options: o.clone(),
        height_m: rec.meta.person_height_m,
        person: rec.meta.extra.get("person").cloned(),
        carrying_mode: rec.meta.carrying_mode.clone(),
        six_axis: !has_magnetometer(rec),
        ..Default::default()
    }
}

/// Feeds a recording's streams to `tracker` in time order (at equal times gyroscope,
/// accelerometer, magnetometer), one sample at a time as an app would, and finishes it;
/// returns every update. The streams are those the attitude filter takes (see
/// [`attitude::run::select`]; the tracker applies the calibrations), or with the rotation
/// vector as the heading source the accelerometer and the rotation vector. Also returns
/// which streams were used.
pub fn replay(
    rec: &Recording,
    o: &Options,
    tracker: &mut Tracker,
) -> Result<(Vec<Update>, Vec<String>)> {
    let (streams, notes): (Vec<(usize, &Stream)>, Vec<String>);
    let selected;
    match o.settings.heading.source {
        HeadingSource::Ekf => {
            selected = attitude::run::select(rec, &o.calibs)?;
            streams = vec![(0, &selected.gyro), (1, &selected.acc), (2, &selected.mag)];
            notes = selected.notes.clone();
        }
        HeadingSource::RotationVector => {
            let acc = rec.require(SensorKind::Accelerometer)?;
            let rv = rec.require(SensorKind::RotationVector)?;
            streams = vec![(1, acc), (3, rv)];
            notes = vec!["headings from the rotation vector".into()];
        }
    }
    let mut next = vec![0usize; streams.len()];
    let mut out = Vec::new();
    loop {
        // The stream whose next sample is earliest; ties go to the lower sensor index.
        let mut best: Option<(f64, usize)> = None;
        for (j, (_, s)) in streams.iter().enumerate() {
            if let Some(&t) = s.t.get(next[j])
                && best.is_none_or(|(bt, _)| t < bt)
            {
                best = Some((t, j));
            }
        }
        let Some((t, j)) = best else { break };
        let (sensor, s) = streams[j];
        let r = s.row(next[j]);
        next[j] += 1;
        out.extend(match sensor {
            0 => tracker.push_gyro(t, [r[0], r[1], r[2]]),
            1 => tracker.push_accel(t, [r[0], r[1], r[2]]),
            2 => tracker.push_mag(t, [r[0], r[1], r[2]]),
            _ => tracker.push_rotation(t, [r[0], r[1], r[2], r[3]]),
        });
    }
    out.extend(tracker.finish()?);
    Ok((out, notes))
}

/// Says when the attitude filter found a gyroscope bias while moving and took the
/// bias-learning filter's attitude (`attitude.gyro_bias_switch`).
pub(crate) fn bias_note(tracker: &Tracker) -> Option<String> {
    let n = tracker.attitude_stats()?.bias_switches;
    (n > 0).then(|| {
        format!(
            "the gyroscope has a bias the rest periods did not teach: the attitude filter with a bias state took over ({n} time{})",
            if n == 1 { "" } else { "s" }
        )
    })
}

/// [`setup_for`] a recording read whole: with `attitude.smooth_heading` (and pdr's filter
/// as the heading source) the tracker is given the attitude smoothed over the recording
/// ([`attitude::smooth`]) instead of running its own filter.
pub fn setup_whole(rec: &Recording, o: &Options) -> Result<TrackerSetup> {
    let mut setup = setup_for(rec, o);
    if o.settings.attitude.smooth_heading && o.settings.heading.source == HeadingSource::Ekf {
        let inputs = attitude::run::inputs(rec, &o.calibs)?;
        let track = attitude::smooth::estimate_smoothed(&inputs, &o.settings.attitude)?;
        setup.attitude_track = Some(Arc::new(track));
    }
    Ok(setup)
}

pub fn steps_and_headings(rec: &Recording, o: &Options) -> Result<StepsAndHeadings> {
    let mut setup = setup_whole(rec, o)?;
    setup.attitude_updates = true;
    let mut tracker = Tracker::new(setup)?;
    let (updates, notes) = replay(rec, o, &mut tracker)?;
    let mut out = StepsAndHeadings {
        steps: Vec::new(),
        notes,
        attitude_t: Vec::new(),
        attitude_q: Vec::new(),
        relative_heading: tracker.relative_heading(),
        bias_note: bias_note(&tracker),
        gap_note: tracker.gap_note(),
    };
    for u in updates {
        match u {
            Update::Step(s) => out.steps.push(s),
            Update::Attitude(t, q) => {
                out.attitude_t.push(t);
                out.attitude_q.push(q);
            }
            _ => {}
        }
    }
    Ok(out)
}

/// What [`steps_and_headings_streamed`] notes when the settings ask for a smoothed heading.
pub const STREAMED_HEADING_NOTE: &str = "heading: the attitude filter's forward estimate (a recording read as it streams cannot be smoothed backward; attitude.smooth_heading)";

/// [`steps_and_headings`] over a recording read as it streams ([`crate::io::stream`]), in
/// memory that does not grow with it: the accelerometer, gyroscope and magnetometer samples
/// pass through the tracker and are not kept (nor is the attitude track); pressure samples
/// are kept whole (a low rate; the floor track needs them); of the others `streamed.rec`
/// gets the first and the last sample, their time range (where a walk may start). The same
/// steps and headings as the batch path. Headings from pdr's attitude filter only.
pub fn steps_and_headings_streamed(
    streamed: &mut crate::io::stream::Streamed,
    o: &Options,
) -> Result<StepsAndHeadings> {
    if o.settings.heading.source != HeadingSource::Ekf {
        return Err(Error::Settings(
            "streaming takes the headings from pdr's attitude filter; read the recording whole for the rotation vector".into(),
        ));
    }
    let kinds = streamed.kinds.clone();
    let mut setup = setup_for(&streamed.rec, o);
    setup.six_axis = !kinds.contains(&SensorKind::Magnetometer);
    let mut tracker = Tracker::new(setup)?;
    // The pressure is kept whole for the floor track.
    let mut kept = crate::io::stream::Ends::new(&kinds, &[SensorKind::Pressure]);
    let (mut row, mut steps) = (Vec::new(), Vec::new());
    let take = |ups: Vec<Update>, steps: &mut Vec<Step>| {
        steps.extend(ups.into_iter().filter_map(|u| match u {
            Update::Step(s) => Some(s),
            _ => None,
        }))
    };
    loop {
        row.clear();
        let more = streamed.source.next_row(&mut row)?;
        for s in &row {
            if !kept.see(s) {
                continue;
            }
            let ups = match s.kind {
                SensorKind::Gyroscope => tracker.push_gyro(s.t, s.xyz()),
                SensorKind::Accelerometer => tracker.push_accel(s.t, s.xyz()),
                SensorKind::Magnetometer => tracker.push_mag(s.t, s.xyz()),
                _ => continue,
            };
            take(ups, &mut steps);
        }
        if !more {
            break;
        }
    }
    take(tracker.finish()?, &mut steps);
    streamed.rec.devices[0].streams.extend(kept.into_streams());
    // The notes say which streams the attitude used, as the batch path's do.
    let mut notes = attitude::run::select(&streamed.rec, &o.calibs)?.notes;
    if o.settings.attitude.smooth_heading && kinds.contains(&SensorKind::Magnetometer) {
        notes.push(STREAMED_HEADING_NOTE.into());
    }
    Ok(StepsAndHeadings {
        steps,
        notes,
        attitude_t: Vec::new(),
        attitude_q: Vec::new(),
        relative_heading: tracker.relative_heading(),
        bias_note: bias_note(&tracker),
        gap_note: tracker.gap_note(),
    })
}

impl StepsAndHeadings {
    /// The step-and-heading trajectory from `start` at `t0`.
    pub fn dead_reckon(&self, start: [f64; 2], t0: f64) -> Vec<Pose> {
        dead_reckon(start, t0, &self.steps)
    }

    /// [`Self::dead_reckon`] from a resolved start: with a start heading, the path is turned
    /// so that it leaves in that direction (relative six-axis headings and absolute nine-axis
    /// ones alike: the given heading wins over the magnetometer's).
    pub fn dead_reckon_from(&self, start: &ResolvedStart) -> Vec<Pose> {
        let Some(turn) = self.start_turn(start) else {
            return self.dead_reckon(start.point, start.t0);
        };
        let turned: Vec<Step> = self
            .steps
            .iter()
            .map(|s| Step {
                heading: s.heading.map(|x| x + turn),
                ..*s
            })
            .collect();
        dead_reckon(start.point, start.t0, &turned)
    }

    /// The turn [`Self::dead_reckon_from`] gives the path, rad: the start heading less the
    /// first measured one (as the filter and the tracker take it); `None` without a start
    /// heading.
    pub fn start_turn(&self, start: &ResolvedStart) -> Option<f64> {
        let crate::filter::Start::Pose(_, h) = start.filter else {
            return None;
        };
        let first = self.steps.iter().find_map(|s| s.heading).unwrap_or(0.0);
        Some(h - first)
    }

    /// The map-aided particle filter over these steps: its estimate after each step and,
    /// when `pf.smoothing` asks for one, the smoothed trajectory. `events` (in time order)
    /// reweight the cloud by the `landmarks` of their type when they happen.
    pub fn filter(&self, input: &FilterInput) -> Result<FilterRun> {
        let first_heading = self.steps.iter().find_map(|s| s.heading).unwrap_or(0.0);
        let pf = if self.relative_heading {
            input.pf.clone().with_unknown_heading()
        } else {
            input.pf.clone()
        };
        let (f, first) = MapFilter::new(
            pf,
            &input.start,
            input.t0,
            first_heading,
            input.map.clone(),
            input.landmarks.to_vec(),
        )?;
        let mut f = f.with_snapshots(input.snapshot);
        if let Some((b, start, changes)) = &input.building {
            f = f.with_building(b.clone(), *start, changes);
        }
        let first = Pose {
            floor: f.floor().or(first.floor),
            ..first
        };
        for e in input.events {
            f.push_event(e.clone());
        }
        let mut track = vec![first];
        let mut smoothed = vec![first];
        let mut snapshots = Vec::new();
        let n = self.steps.len();
        // Steps before the start do not move the estimate (as in the tracker).
        for (k, s) in self
            .steps
            .iter()
            .enumerate()
            .filter(|(_, s)| s.t >= input.t0)
        {
            if let Some(report) = input.progress {
                report(k + 1, n);
            }
            if let Some(p) = f.step(s) {
                track.push(p);
                if input.snapshot > 0 {
                    snapshots.push(f.particles());
                }
                smoothed.extend(f.take_smoothed());
            }
        }
        smoothed.extend(f.finish());
        Ok(FilterRun {
            track,
            smoothed: (input.pf.smoothing != Smoothing::Off).then_some(smoothed),
            summary: f.summary(),
            snapshots,
        })
    }
}

/// What the particle filter runs on besides the steps.
pub struct FilterInput<'a> {
    pub start: crate::filter::Start,
    /// Time of the start, s.
    pub t0: f64,
    pub map: Arc<FloorMap>,
    /// The landmarks events are matched to (the map's own and any extra).
    pub landmarks: &'a [crate::map::Landmark],
    pub events: &'a [Event],
    pub pf: &'a crate::filter::PfSettings,
    /// Keep up to this many particles' positions per step (for reports); 0: none.
    pub snapshot: usize,
    /// Called before each step with (steps done, steps in all), for long runs.
    pub progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
    /// Through a building: it, the start floor (`map` is its plan) and the barometer's
    /// floor changes.
    pub building: Option<(
        Arc<crate::map::Building>,
        i32,
        &'a [crate::events::FloorChange],
    )>,
}

/// A progress report for long work: called with (done, total).
#[derive(Clone, Default)]
pub struct Progress(pub Option<Arc<dyn Fn(usize, usize) + Send + Sync>>);

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Progress(on)"
        } else {
            "Progress(off)"
        })
    }
}

/// What [`StepsAndHeadings::filter`] produced.
#[derive(Clone, Debug)]
pub struct FilterRun {
    /// The filter's estimate: the start, then one pose per step with a length.
    pub track: Trajectory,
    /// The smoothed trajectory, same times, when smoothing was asked for.
    pub smoothed: Option<Trajectory>,
    pub summary: FilterSummary,
    /// Per step (pose k + 1 of `track`), a subsample of the particles' positions, when
    /// asked for.
    pub snapshots: Vec<Vec<[f32; 2]>>,
}

impl FilterRun {
    /// The smoothed trajectory when there is one, else the filter's.
    pub fn best(&self) -> &[Pose] {
        self.smoothed.as_deref().unwrap_or(&self.track)
    }
}

/// One recording through the whole chain, as `pdr track` runs it; see [`track_in`] for a
/// building.
#[derive(Clone, Debug, Default)]
pub struct TrackJob {
    pub options: Options,
    pub start: StartSpec,
    /// The start's time on the recording's clock, instead of the one the start gives.
    pub start_time: Option<f64>,
    /// Landmarks besides the map's own.
    pub extra_landmarks: Vec<crate::map::Landmark>,
    pub events: EventSource,
    /// Keep up to this many particles' positions per step (for reports); 0: none.
    pub snapshot: usize,
    /// Told how far the particle filter has got, step by step.
    pub progress: Progress,
    /// The floor the walk starts on (else the first waypoint's, else 0 with a barometer).
    pub start_floor: Option<i32>,
    /// Take the declination from the World Magnetic Model where the recording's place and
    /// day are known (see [`auto_declination`]), instead of `heading.declination_deg`.
    pub declination_auto: bool,
}

/// The declination (degrees east) at the recording's place and day from the World Magnetic
/// Model, with a note saying what was used: the place is the map's geographic reference
/// (an ILC floor, a lon/lat plan) or the recording's own (an IPIN logfile's first POSI), the
/// day the recording's ([`Recording::date`]). An error saying which is unknown otherwise.
pub fn auto_declination(
    rec: &Recording,
    map: Option<&FloorMap>,
) -> std::result::Result<(f64, String), String> {
    let geo = map.and_then(|m| m.geo).or_else(|| rec.geo_ref()).ok_or(
        "the recording's place is unknown (no map or recording with a geographic reference)",
    )?;
    let date = rec
        .date()
        .ok_or("the recording's day is unknown (no start time or date in it)")?;
    let wmm = |d: &str| crate::attitude::declination::wmm(geo.lat0, geo.lon0, 0.0, d);
    // The bundled models cover 2020-2029: a day outside them takes the nearest one (the
    // declination moves by about 0.1° a year).
    let (w, day) = match wmm(&date) {
        Ok(w) => (w, date.clone()),
        Err(_) => {
            let near = if date.as_str() < "2020-01-01" {
                "2020-01-01"
            } else {
                "2029-12-31"
            };
            let w = wmm(near).map_err(|e| e.to_string())?;
            (w, format!("{near} (the model's day nearest to {date})"))
        }
    };
    Ok((
        w.declination_deg,
        format!(
            "declination {:.2}° from the World Magnetic Model at {:.5}, {:.5} on {day}",
            w.declination_deg, geo.lat0, geo.lon0
        ),
    ))
}

/// What [`track`] produced.
pub struct TrackRun {
    pub sh: StepsAndHeadings,
    pub start: ResolvedStart,
    /// The step-and-heading trajectory: the start, then one pose per step.
    pub shs: Trajectory,
    /// The particle filter's run, with a map.
    pub filter: Option<FilterRun>,
    /// The landmark events the filter was given.
    pub events: Vec<Event>,
    /// What the user should know (the recording says another floor than the map's, the
    /// accelerometer stops for a while, ...).
    pub warnings: Vec<String>,
    /// The floor track, when there is a barometer or a known start floor.
    pub floors: Option<FloorTrack>,
    /// With `declination_auto`: which declination was used and where it came from.
    pub declination_note: Option<String>,
}

/// The floors of a walk: the start floor and the barometer's floor changes.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FloorTrack {
    pub start: i32,
    pub changes: Vec<crate::events::FloorChange>,
    /// Whether the changes come from a barometer (else the floor is the start's throughout).
    pub barometer: bool,
}

impl FloorTrack {
    /// The floor at time `t`.
    pub fn at(&self, t: f64) -> i32 {
        crate::events::floors::floor_at(self.start, &self.changes, t)
    }

    /// Every pose gets its floor.
    pub fn apply(&self, poses: &mut [Pose]) {
        for p in poses {
            p.floor = Some(self.at(p.t));
        }
    }
}

/// The floor track of `rec`: from `start_floor`, else the first waypoint's floor, else 0
/// (relative floors) when there is a barometer; `None` with neither. Changes are those of
/// the barometer ([`crate::events::floors`]), each said to be by stairs or lift from the
/// steps during it; changes before `t0` (the walk's start) are part of the start floor.
pub fn floor_track(
    rec: &Recording,
    steps: &[Step],
    start_floor: Option<i32>,
    t0: f64,
    settings: &crate::events::EventSettings,
) -> Option<FloorTrack> {
    let known = start_floor.or_else(|| {
        rec.truth
            .waypoints
            .as_deref()
            .and_then(|w| w.first())
            .and_then(|w| w.floor)
    });
    let baro = rec
        .stream(SensorKind::Pressure)
        .filter(|p| p.len() > 1 && p.columns.len() == 1);
    let start = match (known, baro) {
        (None, None) => return None,
        (k, _) => k.unwrap_or(0),
    };
    let mut changes = match baro {
        Some(p) => crate::events::floors::floor_changes(&p.t, &p.data, settings),
        None => Vec::new(),
    };
    changes.retain(|c| c.t() >= t0);
    let times: Vec<f64> = steps.iter().map(|s| s.t).collect();
    for c in &mut changes {
        crate::events::floors::classify(c, &times);
    }
    Some(FloorTrack {
        start,
        changes,
        barometer: baro.is_some(),
    })
}

/// Steps, headings, the step-and-heading trajectory and, on `map`, the particle filter
/// with the job's events.
pub fn track(rec: &Recording, job: &TrackJob, map: Option<Arc<FloorMap>>) -> Result<TrackRun> {
    track_in(rec, job, map, None)
}

/// [`track`] through a building: the particle filter starts on the start floor's plan
/// (`map` is ignored) and follows the barometer's floor changes through the building's
/// connectors ([`MapFilter::with_building`]); the floors are those of the building's
/// heights.
pub fn track_in(
    rec: &Recording,
    job: &TrackJob,
    map: Option<Arc<FloorMap>>,
    building: Option<Arc<crate::map::Building>>,
) -> Result<TrackRun> {
    track_core(rec, job, map, building, None)
}

/// [`track_in`] on a recording read as it streams ([`crate::io::stream::open`]): the
/// samples are not kept (see [`steps_and_headings_streamed`]), the steps and the poses are;
/// the same trajectory as the batch path. Without a map, or with one and smoothing off or at
/// a fixed lag, memory grows with the steps, not the samples (whole-walk smoothing keeps
/// every cloud). Returns the recording as far as it was kept (metadata, truth, pressure,
/// each stream's first and last sample) with the run.
pub fn track_streamed(
    mut streamed: crate::io::stream::Streamed,
    job: &TrackJob,
    map: Option<Arc<FloorMap>>,
    building: Option<Arc<crate::map::Building>>,
) -> Result<(Recording, TrackRun)> {
    let (options, _) = options_for(&streamed.rec, job, map.as_deref());
    let sh = steps_and_headings_streamed(&mut streamed, &options)?;
    let run = track_core(&streamed.rec, job, map, building, Some(sh))?;
    Ok((streamed.rec, run))
}

/// A start anywhere needs a map to find the walker on.
fn start_needs_map(job: &TrackJob, map: Option<&FloorMap>) -> Result<()> {
    if map.is_none() && job.start == StartSpec::Anywhere {
        return Err(Error::Settings(
            "a start anywhere needs a map to find the walker on; without one give the start as x,y (or first-waypoint)".into(),
        ));
    }
    Ok(())
}

/// On a map: a start the user gives must be walkable (a surveyed first waypoint need not
/// be); the warnings (a recording made on another floor than the map's).
fn map_checks(rec: &Recording, job: &TrackJob, map: Option<&FloorMap>) -> Result<Vec<String>> {
    let Some(map) = map else {
        return Ok(Vec::new());
    };
    if let StartSpec::Point(p) | StartSpec::Pose(p, _) = job.start {
        crate::filter::check_start(p, job.options.settings.filter.start_radius_m, &map.grid)?;
    }
    Ok(floor_mismatch(rec, map).into_iter().collect())
}

/// The job's options for `rec`: with `--declination auto` the declination at the place on
/// the day (and the note that says so).
fn options_for<'a>(
    rec: &Recording,
    job: &'a TrackJob,
    map: Option<&FloorMap>,
) -> (std::borrow::Cow<'a, Options>, Option<String>) {
    if !job.declination_auto {
        return (std::borrow::Cow::Borrowed(&job.options), None);
    }
    let mut o = job.options.clone();
    let note = match auto_declination(rec, map) {
        Ok((d, note)) => {
            o.settings.heading.declination_deg = d;
            note
        }
        Err(why) => format!(
            "declination auto: {why}; {}° used",
            o.settings.heading.declination_deg
        ),
    };
    (std::borrow::Cow::Owned(o), Some(note))
}

fn track_core(
    rec: &Recording,
    job: &TrackJob,
    map: Option<Arc<FloorMap>>,
    building: Option<Arc<crate::map::Building>>,
    pre: Option<StepsAndHeadings>,
) -> Result<TrackRun> {
    start_needs_map(job, map.as_deref())?;
    let mut start = job.start.resolve(rec)?;
    if let Some(t) = job.start_time {
        start.t0 = start_time_within(rec, t)?;
    }
    let warnings = map_checks(rec, job, map.as_deref())?;
    let (options, declination_note) = options_for(rec, job, map.as_deref());
    let sh = match pre {
        Some(sh) => sh,
        None => steps_and_headings(rec, &options)?,
    };
    let mut warnings = warnings;
    warnings.extend(
        sh.gap_note
            .as_ref()
            .map(|g| format!("{}: {g}", rec.source.display())),
    );
    let shs = sh.dead_reckon_from(&start);
    let events = job
        .events
        .events_for(rec, &sh.steps, &job.options.settings.events)?;
    let mut floors = floor_track(
        rec,
        &sh.steps,
        job.start_floor,
        start.t0,
        &job.options.settings.events,
    );
    if let (Some(b), Some(ft)) = (&building, &mut floors) {
        // The building's heights say which floor a climb reaches.
        let mut cur = ft.start;
        for c in &mut ft.changes {
            let to = b.destination(cur, c.height_m, c.floors);
            c.floors = to - cur;
            cur = to;
        }
    }
    let start_floor = floors.as_ref().map_or(0, |f| f.start);
    let map = match &building {
        Some(b) => Some(
            b.floor(start_floor)
                .ok_or_else(|| {
                    Error::Settings(format!(
                        "the walk starts on floor {start_floor}, which the building {} does not have (give --start-floor)",
                        b.source.display()
                    ))
                })?
                .map
                .clone(),
        ),
        None => map,
    };
    let mut shs = shs;
    let filter = match map {
        Some(map) => {
            let landmarks: Vec<_> = map
                .landmarks
                .iter()
                .chain(&job.extra_landmarks)
                .cloned()
                .collect();
            Some(
                sh.filter(&FilterInput {
                    start: start.filter,
                    t0: start.t0,
                    map,
                    landmarks: &landmarks,
                    events: &events,
                    pf: &job.options.settings.filter,
                    snapshot: job.snapshot,
                    progress: job
                        .progress
                        .0
                        .as_deref()
                        .map(|f| f as &(dyn Fn(usize, usize) + Sync)),
                    building: building.clone().map(|b| {
                        (
                            b,
                            start_floor,
                            floors.as_ref().map_or(&[][..], |f| &f.changes[..]),
                        )
                    }),
                })?,
            )
        }
        None => None,
    };
    let mut filter = filter;
    if let Some(ft) = &floors {
        ft.apply(&mut shs);
        if let Some(f) = filter.as_mut().filter(|_| building.is_none()) {
            ft.apply(&mut f.track);
            if let Some(s) = &mut f.smoothed {
                ft.apply(s);
            }
        }
    }
    Ok(TrackRun {
        sh,
        start,
        shs,
        filter,
        events,
        warnings,
        floors,
        declination_note,
    })
}

impl TrackRun {
    /// The trajectory to report: the filter's (smoothed when asked for), else the SHS.
    pub fn best(&self) -> &[Pose] {
        self.filter.as_ref().map_or(&self.shs, |f| f.best())
    }

    /// The floor track, then the filter's notes: walls passed and re-seeds.
    pub fn notes(&self) -> Vec<String> {
        run_notes(&RunNotes {
            declination: self.declination_note.as_deref(),
            attitude: self.sh.bias_note.as_deref(),
            relative_heading: self.sh.relative_heading,
            start_turn: self.sh.start_turn(&self.start),
            start: &self.start,
            filter: self.filter.as_ref().map(|f| &f.summary),
            floors: self.floors.as_ref(),
        })
    }

    /// How many events reweighted the particles, then one line per event that did not
    /// (and why).
    pub fn event_notes(&self) -> Vec<String> {
        let Some(f) = &self.filter else {
            return Vec::new();
        };
        let s = &f.summary;
        std::iter::once(format!(
            "events: {} of {} reweighted the particles",
            s.events_used,
            self.events.len()
        ))
        .chain(s.events_ignored.iter().map(|w| format!("  ignored: {w}")))
        .collect()
    }
}

/// A start time `t` checked against the recording's accelerometer: within its samples.
pub fn start_time_within(rec: &Recording, t: f64) -> Result<f64> {
    let acc = rec.require(SensorKind::Accelerometer)?;
    let (Some(&a), Some(&b)) = (acc.t.first(), acc.t.last()) else {
        return Err(Error::invalid(&rec.source, "has no accelerometer samples"));
    };
    if !(t.is_finite() && t >= a && t <= b) {
        return Err(Error::Settings(format!(
            "the start time {t} s is outside the recording, whose samples run from {a} to {b} s (the file's clock)"
        )));
    }
    Ok(t)
}

/// The recording's first waypoint (position and time), for `--start first-waypoint`.
pub fn first_waypoint(rec: &Recording) -> Result<([f64; 2], f64)> {
    let r = crate::filter::StartSpec::FirstWaypoint.resolve(rec)?;
    Ok((r.point, r.t0))
}

/// Where the map of a recording is: `spec`, or with `auto` the recording folder's own
/// `map.toml` (a simulation's) or the ILC floor folder the trace sits in
/// (`<floor>/path_data_files/<trace>`), with `auto:geojson` that floor's vector plan.
pub fn map_path(rec: &Recording, spec: &std::path::Path) -> Result<std::path::PathBuf> {
    let vector = spec.as_os_str() == "auto:geojson";
    // A recording folder that carries its map (`pdr simulate` writes map.toml).
    if spec.as_os_str() == "auto" && rec.source.join("map.toml").is_file() {
        return Ok(rec.source.join("map.toml"));
    }
    if spec.as_os_str() == "auto" || vector {
        // An ILC trace in <floor>/path_data_files/, or beside its floor's files.
        let parent = rec.source.parent();
        let floor = [parent, parent.and_then(|p| p.parent())]
            .into_iter()
            .flatten()
            .find(|d| d.join("floor_info.json").is_file())
            .ok_or_else(|| {
                Error::invalid(
                    &rec.source,
                    "the floor plan is found automatically only for an ILC trace inside <floor>/path_data_files/ or beside floor_info.json (or a simulated walk); name the map spec instead",
                )
            })?;
        return Ok(if vector {
            floor.join("geojson_map.json")
        } else {
            floor.to_path_buf()
        });
    }
    Ok(spec.to_path_buf())
}

/// The map for a recording (see [`map_path`]).
pub fn map_for(rec: &Recording, spec: &std::path::Path) -> Result<crate::map::FloorMap> {
    crate::map::load(&map_path(rec, spec)?)
}

/// A warning when the recording says it was made on another floor than the map's (an ILC
/// trace names its floor; an ILC floor folder is named after its floor), e.g. a B1 walk
/// tracked on the F1 plan. `None` when they agree or either does not say.
pub fn floor_mismatch(rec: &Recording, map: &crate::map::FloorMap) -> Option<String> {
    let floor = rec.meta.extra.get("floor")?;
    let is_floor_folder = map.source.join("floor_info.json").is_file();
    // The folder's name holds the floor as a token ("F2", "ilc-F2", "site1_F2").
    let same = map
        .name
        .split(|c: char| !c.is_ascii_alphanumeric())
        .any(|t| t.eq_ignore_ascii_case(floor));
    if !is_floor_folder || map.name.is_empty() || same {
        return None;
    }
    Some(format!(
        "{}: the recording says it was made on floor {floor}, but the map is floor {} ({}); the track is likely wrong",
        rec.source.display(),
        map.name,
        map.source.display()
    ))
}

/// Maps loaded once per path and shared between threads (a batch of traces on a few floors).
#[derive(Default)]
pub struct MapCache {
    maps: std::sync::Mutex<
        std::collections::HashMap<std::path::PathBuf, std::sync::Arc<crate::map::FloorMap>>,
    >,
    buildings: std::sync::Mutex<
        std::collections::HashMap<std::path::PathBuf, std::sync::Arc<crate::map::Building>>,
    >,
}

impl MapCache {
    /// The building `spec` names: a building spec file, or with `auto` a recording folder's
    /// own `building.toml` (`pdr simulate --floors` writes one); `None` for a floor plan.
    pub fn building(
        &self,
        rec: &Recording,
        spec: &std::path::Path,
    ) -> Result<Option<std::sync::Arc<crate::map::Building>>> {
        let path = if spec.as_os_str() == "auto" && rec.source.join("building.toml").is_file() {
            rec.source.join("building.toml")
        } else if crate::map::is_building(spec) {
            spec.to_path_buf()
        } else {
            return Ok(None);
        };
        if let Some(b) = self
            .buildings
            .lock()
            .ok()
            .and_then(|m| m.get(&path).cloned())
        {
            return Ok(Some(b));
        }
        let b = std::sync::Arc::new(crate::map::load_building(&path)?);
        if let Ok(mut m) = self.buildings.lock() {
            m.insert(path, b.clone());
        }
        Ok(Some(b))
    }

    pub fn get(
        &self,
        rec: &Recording,
        spec: &std::path::Path,
    ) -> Result<std::sync::Arc<crate::map::FloorMap>> {
        let path = map_path(rec, spec)?;
        if let Some(m) = self.maps.lock().ok().and_then(|m| m.get(&path).cloned()) {
            return Ok(m);
        }
        let m = std::sync::Arc::new(crate::map::load(&path)?);
        if let Ok(mut maps) = self.maps.lock() {
            maps.insert(path, m.clone());
        }
        Ok(m)
    }
}

/// What [`TrackRun::notes`] says, from the parts of a run (whole or streamed).
pub(crate) struct RunNotes<'a> {
    pub declination: Option<&'a str>,
    /// What the attitude filter found (a gyroscope bias while moving).
    pub attitude: Option<&'a str>,
    pub relative_heading: bool,
    /// The turn from the first step's heading to a given start heading.
    pub start_turn: Option<f64>,
    pub start: &'a ResolvedStart,
    pub filter: Option<&'a FilterSummary>,
    pub floors: Option<&'a FloorTrack>,
}

pub(crate) fn run_notes(r: &RunNotes) -> Vec<String> {
    let mut out: Vec<String> = r.declination.iter().map(|s| s.to_string()).collect();
    out.extend(r.attitude.map(str::to_string));
    if let (false, Some(turn), crate::filter::Start::Pose(_, h)) =
        (r.relative_heading, r.start_turn, r.start.filter)
    {
        out.push(crate::tracker::start_heading_note(h, turn));
    }
    if let Some(s) = r.filter {
        out.extend(s.floor_notes.iter().map(|n| format!("building: {n}")));
    }
    if let Some(ft) = r.floors.filter(|f| f.barometer) {
        let changes: Vec<String> = ft
            .changes
            .iter()
            .map(|c| {
                format!(
                    "{:+} at {:.1} s ({}, {:+.1} m)",
                    c.floors,
                    c.t(),
                    c.via.unwrap_or("?"),
                    c.height_m
                )
            })
            .collect();
        out.push(format!(
            "floors from the barometer: start on floor {}, {}",
            ft.start,
            if changes.is_empty() {
                "no floor change".to_string()
            } else {
                format!("changes {}", changes.join(", "))
            }
        ));
    }
    let Some(s) = r.filter else { return out };
    if s.wall_passes > 0 {
        out.push(format!(
            "at {} step(s) every particle's step crossed a wall; the cloud was let through",
            s.wall_passes
        ));
    }
    if s.recoveries > 0 {
        out.push(format!(
            "the cloud was stuck against walls {} time(s) and re-seeded around the last estimate",
            s.recoveries
        ));
    }
    out
}
