//! [`super::track`] on a recording read as it streams, in memory that does not grow with
//! the walk: the samples go through the [`Tracker`] as they are read, and each pose leaves
//! as soon as it is final (at once without a barometer; with one, once no floor change still
//! to come can be dated before it, seconds later). The same trajectory and notes as the
//! whole-recording path ([`crate::eval::track::track_each_scored`] adds the headline).

use std::collections::VecDeque;
use std::sync::Arc;

use super::{FloorTrack, TrackJob, options_for, run_notes, setup_for};
use crate::error::{Error, Result};
use crate::events::{EventSource, FloorChange, FloorTracker, floors};
use crate::filter::{FilterSummary, ResolvedStart, Smoothing};
use crate::io::stream::{Sample, Streamed};
use crate::map::FloorMap;
use crate::pose::Pose;
use crate::recording::{Recording, SensorKind, Waypoint};
use crate::settings::HeadingSource;
use crate::tracker::{MapSetup, Tracker, Update};

/// What [`track_each`] found besides the poses.
pub struct StreamedRun {
    /// The recording as far as it was kept: metadata, each stream's first and last sample.
    pub rec: Recording,
    pub start: ResolvedStart,
    pub warnings: Vec<String>,
    /// What [`super::TrackRun::notes`] says.
    pub notes: Vec<String>,
    pub filter: Option<FilterSummary>,
    pub floors: Option<FloorTrack>,
}

/// Why [`track_each`] cannot run `job` (the whole-walk path can): `None` when it can.
pub fn cannot_track_each(job: &TrackJob, building: bool) -> Option<&'static str> {
    if building {
        Some("tracking through a building takes the floor changes whole")
    } else if job.start_time.is_some() {
        Some("a start time is checked against the recording's end")
    } else if !matches!(job.events, EventSource::None) {
        Some("events are detected over the whole recording")
    } else if job.options.settings.filter.smoothing == Smoothing::All {
        Some("whole-walk smoothing keeps every cloud")
    } else if job.options.settings.heading.source != HeadingSource::Ekf {
        Some("streaming takes the headings from pdr's attitude filter")
    } else {
        None
    }
}

/// The floor track as it streams: the barometer's changes so far (from the walk's start on,
/// each with the steps taken during its climb).
struct Floors {
    tracker: Option<FloorTracker>,
    /// The start floor when known (`--start-floor`, the first waypoint's).
    known: Option<i32>,
    pressure_samples: usize,
    changes: Vec<(FloorChange, usize)>,
    /// Step times a climb still to come may hold.
    steps: VecDeque<f64>,
    t0: f64,
}

impl Floors {
    fn change(&mut self, c: FloorChange) {
        // Before the walk's start a change is part of the start floor.
        if c.t() >= self.t0 {
            let n = self
                .steps
                .iter()
                .filter(|&&t| floors::during(&c, t))
                .count();
            self.changes.push((c, n));
        }
    }

    fn step(&mut self, t: f64) {
        let Some(f) = &self.tracker else { return };
        for (c, n) in &mut self.changes {
            *n += usize::from(floors::during(c, t));
        }
        self.steps.push_back(t);
        let keep = f.starts_after();
        while self.steps.front().is_some_and(|&s| s < keep) {
            self.steps.pop_front();
        }
    }

    /// Poses before this time have their final floor.
    fn settled(&self) -> f64 {
        self.tracker
            .as_ref()
            .map_or(f64::INFINITY, |f| f.settled_until())
    }

    /// The start floor, when the walk has floors at all (a known start or a barometer).
    fn start(&self) -> Option<i32> {
        let baro = self.pressure_samples > 1;
        self.known.or(baro.then_some(0))
    }

    fn floor_at(&self, t: f64) -> Option<i32> {
        let start = self.start()?;
        Some(
            start
                + self
                    .changes
                    .iter()
                    .filter(|(c, _)| c.t() <= t)
                    .map(|(c, _)| c.floors)
                    .sum::<i32>(),
        )
    }
}

/// [`super::track`] on `streamed` (see the module): every pose of the trajectory to report
/// (the filter's, smoothed at a fixed lag when asked for, else the step-and-heading one)
/// goes to `each` in time order, with its floor; `first_wp` (the ground truth's) is
/// the start for [`crate::filter::StartSpec::FirstWaypoint`] and gives the start floor. Errors for what
/// [`cannot_track_each`] refuses.
pub fn track_each(
    mut streamed: Streamed,
    first_wp: Option<Waypoint>,
    job: &TrackJob,
    map: Option<Arc<FloorMap>>,
    each: &mut dyn FnMut(&Pose) -> Result<()>,
) -> Result<StreamedRun> {
    if let Some(why) = cannot_track_each(job, false) {
        return Err(Error::Settings(format!(
            "cannot track as it streams: {why}"
        )));
    }
    super::start_needs_map(job, map.as_deref())?;
    let kinds = streamed.kinds.clone();
    // The sensors every run needs, before any is read (as the whole-recording path says).
    for need in [SensorKind::Gyroscope, SensorKind::Accelerometer] {
        if !kinds.contains(&need) {
            let have: Vec<&str> = kinds.iter().map(|k| k.name()).collect();
            return Err(Error::missing_sensor(
                &streamed.rec.source,
                need.name(),
                &have,
            ));
        }
    }
    let mut kept = crate::io::stream::Ends::new(&kinds, &[]);
    // The rows up to the first accelerometer sample: the start's time without a waypoint.
    let mut rows: VecDeque<Vec<Sample>> = VecDeque::new();
    let mut more = true;
    while more && kinds.contains(&SensorKind::Accelerometer) {
        let mut row = Vec::new();
        more = streamed.source.next_row(&mut row)?;
        let has_acc = row.iter().any(|s| s.kind == SensorKind::Accelerometer);
        rows.push_back(row);
        if has_acc {
            break;
        }
    }
    let rec = &mut streamed.rec;
    let mut ends = crate::io::stream::Ends::new(&[SensorKind::Accelerometer], &[]);
    if let Some(s) = rows
        .iter()
        .flatten()
        .find(|s| s.kind == SensorKind::Accelerometer)
    {
        ends.see(s);
    }
    // What the start and the floor need of the truth: its first waypoint.
    rec.truth.waypoints = first_wp.map(|w| vec![w]);
    if rec.devices.is_empty() {
        rec.devices.push(crate::recording::Device::new("phone"));
    }
    rec.devices[0].streams = ends.firsts();
    let start = job.start.resolve(rec);
    rec.truth.waypoints = None;
    rec.devices[0].streams.clear();
    let start = start?;
    let warnings = super::map_checks(rec, job, map.as_deref())?;
    let (options, declination) = options_for(rec, job, map.as_deref());
    let mut setup = setup_for(rec, &options);
    setup.six_axis = !kinds.contains(&SensorKind::Magnetometer);
    setup.start = Some(start);
    let smoothing = job.options.settings.filter.smoothing;
    setup.map = map.clone().map(|m| MapSetup {
        map: m,
        extra_landmarks: job.extra_landmarks.clone(),
        building: None,
    });
    let mut tracker = Tracker::new(setup)?;
    let mut fl = Floors {
        tracker: kinds
            .contains(&SensorKind::Pressure)
            .then(|| FloorTracker::new(&job.options.settings.events)),
        known: job.start_floor.or(first_wp.and_then(|w| w.floor)),
        pressure_samples: 0,
        changes: Vec::new(),
        steps: VecDeque::new(),
        t0: start.t0,
    };
    let mut out = Out {
        map: map.is_some(),
        smoothing,
        first_heading: None,
        buffer: VecDeque::new(),
    };
    let mut row = Vec::new();
    loop {
        row.clear();
        match rows.pop_front() {
            Some(r) => row = r,
            None if more => more = streamed.source.next_row(&mut row)?,
            None => break,
        }
        for s in &row {
            if !kept.see(s) {
                continue;
            }
            let ups = match s.kind {
                SensorKind::Gyroscope => tracker.push_gyro(s.t, s.xyz()),
                SensorKind::Accelerometer => tracker.push_accel(s.t, s.xyz()),
                SensorKind::Magnetometer => tracker.push_mag(s.t, s.xyz()),
                SensorKind::Pressure => {
                    if let Some(f) = &mut fl.tracker {
                        fl.pressure_samples += 1;
                        if let Some(c) = f.push(s.t, s.v[0]) {
                            fl.change(c);
                        }
                    }
                    continue;
                }
                _ => continue,
            };
            out.take(ups, &mut fl);
        }
        out.release(&fl, fl.settled(), each)?;
    }
    out.take(tracker.finish()?, &mut fl);
    if let Some(c) = fl.tracker.as_mut().and_then(|f| f.finish()) {
        fl.change(c);
    }
    out.release(&fl, f64::INFINITY, each)?;
    let floor_track = fl.start().map(|start| FloorTrack {
        start,
        changes: fl
            .changes
            .iter()
            .map(|&(mut c, n)| {
                floors::classify_count(&mut c, n);
                c
            })
            .collect(),
        barometer: fl.pressure_samples > 1,
    });
    let filter = tracker.filter_summary();
    let bias = super::bias_note(&tracker);
    let mut warnings = warnings;
    warnings.extend(
        tracker
            .gap_note()
            .map(|g| format!("{}: {g}", streamed.rec.source.display())),
    );
    let mut notes = run_notes(&super::RunNotes {
        declination: declination.as_deref(),
        attitude: bias.as_deref(),
        relative_heading: tracker.relative_heading(),
        start_turn: match start.filter {
            crate::filter::Start::Pose(_, h) => Some(h - out.first_heading.unwrap_or(0.0)),
            _ => None,
        },
        start: &start,
        filter: filter.as_ref(),
        floors: floor_track.as_ref(),
    });
    if options.settings.attitude.smooth_heading && kinds.contains(&SensorKind::Magnetometer) {
        notes.push(super::STREAMED_HEADING_NOTE.into());
    }
    streamed.rec.devices[0].streams.extend(kept.into_streams());
    // A sensor with columns but no samples fails here, as on the whole-recording path.
    crate::attitude::run::select(&streamed.rec, &options.calibs)?;
    Ok(StreamedRun {
        rec: streamed.rec,
        start,
        warnings,
        notes,
        filter,
        floors: floor_track,
    })
}

/// The poses on their way out.
struct Out {
    map: bool,
    smoothing: Smoothing,
    first_heading: Option<f64>,
    buffer: VecDeque<Pose>,
}

impl Out {
    fn take(&mut self, ups: Vec<Update>, fl: &mut Floors) {
        for u in ups {
            let pose = match u {
                Update::Step(s) => {
                    if self.first_heading.is_none() {
                        self.first_heading = s.heading;
                    }
                    fl.step(s.t);
                    continue;
                }
                Update::DeadReckoned(p) if !self.map => p,
                Update::Filtered(p) if self.map && self.smoothing == Smoothing::Off => p,
                Update::Smoothed(p) if self.map && self.smoothing != Smoothing::Off => p,
                _ => continue,
            };
            self.buffer.push_back(pose);
        }
    }

    /// The poses before `until` out, each with its floor.
    fn release(
        &mut self,
        fl: &Floors,
        until: f64,
        each: &mut dyn FnMut(&Pose) -> Result<()>,
    ) -> Result<()> {
        while self
            .buffer
            .front()
            .is_some_and(|p| p.t < until || until == f64::INFINITY)
        {
            let mut p = self.buffer.pop_front().expect("front");
            p.floor = fl.floor_at(p.t);
            each(&p)?;
        }
        Ok(())
    }
}
