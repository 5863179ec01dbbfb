//! The streaming tracker: sensor samples in, steps, attitude and poses out as soon as they
//! are known, with bounded memory. This is the whole chain of [`crate::pipeline`] for an
//! app that gets samples one at a time; the batch pipeline is a loop over it.
//!
//! ```
//! use pdr::tracker::{Tracker, TrackerSetup, Update};
//! let mut tr = Tracker::new(TrackerSetup::default())?;
//! let mut steps = 0;
//! // 10 s of a phone lying still (100 Hz): no steps, an attitude from the first samples.
//! for i in 0..1000 {
//!     let t = i as f64 * 0.01;
//!     for u in tr.push_gyro(t, [0.0; 3]).into_iter()
//!         .chain(tr.push_accel(t, [0.0, 0.0, 9.81]))
//!         .chain(tr.push_mag(t, [0.0, 20.0, -40.0]))
//!     {
//!         if let Update::Step(_) = u { steps += 1 }
//!     }
//! }
//! tr.finish()?;
//! assert_eq!(steps, 0);
//! assert!(tr.attitude().is_some());
//! # Ok::<(), pdr::Error>(())
//! ```

use std::collections::VecDeque;
use std::sync::Arc;

use nalgebra::{Quaternion, UnitQuaternion};

use crate::attitude::{self, Calibration, quat};
use crate::error::Result;
use crate::events::Event;
use crate::filter::{FilterSummary, MapFilter, ResolvedStart, Start};
use crate::map::{FloorMap, Landmark};
use crate::pose::Pose;
use crate::recording::SensorKind;
use crate::settings::{HeadingSource, Settings};
use crate::steps::heading::{HeadingEstimator, forward_hint};
use crate::steps::length::StepLength;
use crate::steps::{Step, StepDetector};

/// What one run needs besides the recording: the settings, the calibrations (from
/// `pdr calibrate`) and the walker's height when the caller knows it (it wins over the
/// recording's and the settings').
#[derive(Clone, Debug, Default)]
pub struct Options {
    pub settings: Settings,
    pub calibs: Vec<Calibration>,
    pub height_m: Option<f64>,
}

/// What the tracker found, as soon as it is known.
#[derive(Clone, Debug, PartialEq)]
pub enum Update {
    /// A step with its length and heading (either `None` where unknown).
    Step(Step),
    /// The step-and-heading position: at the start, then after every step.
    DeadReckoned(Pose),
    /// The particle filter's estimate (with a map): at the start, then after every step
    /// with a length.
    Filtered(Pose),
    /// A smoothed estimate (with smoothing): `lag` steps late, or all at the end.
    Smoothed(Pose),
    /// The attitude (body → ENU, north of the map) after a gyroscope sample, when asked
    /// for with [`TrackerSetup::attitude_updates`].
    Attitude(f64, UnitQuaternion<f64>),
    /// A subsample of the particles after a filter step, when asked for with
    /// [`TrackerSetup::snapshot`].
    Particles(Vec<[f32; 2]>),
    /// A floor change from the barometer ([`Tracker::push_pressure`]), once its new level
    /// is certain (8 s after the climb by default); poses after it carry the new floor.
    FloorChange(crate::events::FloorChange),
}

/// The particle filter's part of a [`TrackerSetup`] (its settings are
/// `options.settings.filter`).
#[derive(Clone)]
pub struct MapSetup {
    /// The plan (with a building: the start floor's).
    pub map: Arc<FloorMap>,
    /// Landmarks besides the map's own.
    pub extra_landmarks: Vec<Landmark>,
    /// A building: each particle walks on its floor's plan and the barometer's floor
    /// changes ([`Tracker::push_pressure`]) move the particles through its connectors
    /// ([`MapFilter::with_building`]); the walk starts on `start_floor` (else 0).
    pub building: Option<Arc<crate::map::Building>>,
}

impl MapSetup {
    /// Tracking through `building` from floor `start`: that floor's plan, the building's
    /// floors and connectors; an error when the building has no such floor.
    pub fn in_building(building: Arc<crate::map::Building>, start: i32) -> Result<MapSetup> {
        let map = building
            .floor(start)
            .ok_or_else(|| {
                crate::Error::Settings(format!(
                    "the building {} has no floor {start} to start on",
                    building.source.display()
                ))
            })?
            .map
            .clone();
        Ok(MapSetup {
            map,
            extra_landmarks: Vec::new(),
            building: Some(building),
        })
    }
}

/// Everything a [`Tracker`] is built from.
#[derive(Clone, Default)]
pub struct TrackerSetup {
    /// The stages' settings (step detector, length profile, attitude, headings).
    pub options: Options,
    /// The walker's height (m; overrides the profile's), name (for a per-person K) and how
    /// the phone is carried (e.g. `texting`, `front_pocket`: it picks the heading method).
    pub height_m: Option<f64>,
    pub person: Option<String>,
    pub carrying_mode: Option<String>,
    /// Where the walk starts. Default: the point 0,0 at the first sample's time.
    pub start: Option<ResolvedStart>,
    /// The particle filter on a floor plan; `None`: dead reckoning only.
    pub map: Option<MapSetup>,
    /// Emit [`Update::Attitude`] after every gyroscope sample.
    pub attitude_updates: bool,
    /// No magnetometer samples will come: the attitude starts from gravity alone, its
    /// heading relative to the start, and the particle filter learns the heading offset
    /// from the walls (uniform at first, unless the start gives a heading).
    pub six_axis: bool,
    /// Emit [`Update::Particles`] with up to this many particles per step (0: none).
    pub snapshot: usize,
    /// The floor the walk starts on: every pose then carries a floor (0 when pressure
    /// samples come without one).
    pub start_floor: Option<i32>,
    /// An attitude per gyroscope sample computed beforehand (the offline smoother,
    /// [`crate::attitude::smooth`]): given instead of the attitude filter's at the samples
    /// it covers (magnetic north, as the filter's); the tracker then runs no filter of its own.
    pub attitude_track: Option<Arc<crate::attitude::AttitudeTrack>>,
}

/// Sensors in the order the attitude filter takes samples of equal time.
const GYRO: usize = 0;
const ACC: usize = 1;
const MAG: usize = 2;
const RV: usize = 3;

/// A sensor that has sent nothing for this long behind the others is not waited for.
const MAX_WAIT_S: f64 = 2.0;

/// An accelerometer gap longer than this (s) loses the steps walked in it (the detector sees
/// nothing, the path jumps where the samples resume): [`Tracker::gap_note`] says so.
pub const SENSOR_GAP_S: f64 = 2.0;

/// The accelerometer's gaps over [`SENSOR_GAP_S`] after the walk's start, in bounded
/// memory: how many, and the longest (its start and length, s).
#[derive(Clone, Copy, Debug, Default)]
struct Gaps {
    last: Option<f64>,
    count: usize,
    longest: Option<(f64, f64)>,
}

impl Gaps {
    fn see(&mut self, t: f64, t0: Option<f64>) {
        if let Some(prev) = self.last.replace(t) {
            let gap = t - prev;
            if gap > SENSOR_GAP_S && t0.is_none_or(|t0| t > t0) {
                self.count += 1;
                if self.longest.is_none_or(|(_, g)| gap > g) {
                    self.longest = Some((prev, gap));
                }
            }
        }
    }

    fn note(&self) -> Option<String> {
        let (at, gap) = self.longest?;
        let what = if self.count == 1 {
            format!("the accelerometer stops for {gap:.1} s at t = {at:.1} s")
        } else {
            format!(
                "the accelerometer stops {} times for over {SENSOR_GAP_S} s, the longest {gap:.1} s at t = {at:.1} s",
                self.count
            )
        };
        Some(format!(
            "{what}: steps walked there are not counted and the path jumps where the samples resume"
        ))
    }
}

/// The streaming tracker. Push samples of each sensor in time order (any order across
/// sensors, any rates); each push returns what became known. Call [`Tracker::finish`] at
/// the end.
pub struct Tracker {
    setup: TrackerSetup,
    calib: [Option<Calibration>; 3],
    north: UnitQuaternion<f64>,
    /// Samples waiting for the merge, per sensor (gyro, acc, mag, rotation vector).
    queues: [VecDeque<(f64, [f64; 4])>; 4],
    expected: [bool; 4],
    detector: StepDetector,
    length: StepLength,
    attitude: Option<attitude::run::Filter>,
    /// The next sample of `setup.attitude_track` to give.
    track_cursor: usize,
    q: Option<UnitQuaternion<f64>>,
    headings: HeadingEstimator,
    /// Steps before the first heading: the walk's start waits for it.
    waiting: Vec<Step>,
    started: bool,
    events: Vec<Event>,
    shs: [f64; 3],
    /// Added to every heading of the step-and-heading path: with relative headings and a
    /// start heading, the turn from the one to the other.
    shs_offset: f64,
    t0: Option<f64>,
    filter: Option<MapFilter>,
    notes: Vec<String>,
    finished: bool,
    /// Why the particle filter did not start (given by `finish`).
    error: Option<crate::Error>,
    scratch: Vec<Step>,
    /// The barometer's floor track (from the first pressure sample), and the floor now.
    floors: Option<crate::events::FloorTracker>,
    floor: Option<i32>,
    /// The times of the last minute's steps (a climb with steps is stairs, without a lift).
    recent_steps: VecDeque<f64>,
    gaps: Gaps,
}

impl Tracker {
    pub fn new(setup: TrackerSetup) -> Result<Tracker> {
        let o = &setup.options;
        let s = &o.settings;
        s.check()?;
        let detector = StepDetector::new(s.steps.clone())?;
        let length = s
            .length
            .for_walker(o.height_m.or(setup.height_m), setup.person.as_deref())?;
        let mode = setup.carrying_mode.as_deref();
        let headings = HeadingEstimator::new(s.heading.method.resolve(mode), forward_hint(mode))?;
        // With an attitude computed beforehand no filter runs here (its statistics are the
        // track's).
        let attitude = match s.heading.source {
            HeadingSource::Ekf if setup.attitude_track.is_none() => {
                Some(attitude::run::Filter::new(&s.attitude)?)
            }
            _ => None,
        };
        let mut attitude = attitude;
        if setup.six_axis
            && let Some(f) = &mut attitude
        {
            f.six_axis();
        }
        let expected = match s.heading.source {
            HeadingSource::Ekf => [true, true, !setup.six_axis, false],
            HeadingSource::RotationVector => [false, true, false, true],
        };
        let find = |k: SensorKind| o.calibs.iter().find(|c| c.sensor == k).cloned();
        let calib = [
            find(SensorKind::Gyroscope),
            find(SensorKind::Accelerometer),
            find(SensorKind::Magnetometer),
        ];
        let north = quat::about_up(-s.heading.declination_deg.to_radians());
        Ok(Tracker {
            calib,
            north,
            queues: Default::default(),
            expected,
            detector,
            length,
            attitude,
            track_cursor: 0,
            q: None,
            headings,
            waiting: Vec::new(),
            started: false,
            events: Vec::new(),
            shs: [0.0; 3],
            shs_offset: 0.0,
            t0: setup.start.map(|s| s.t0),
            filter: None,
            notes: Vec::new(),
            finished: false,
            error: None,
            scratch: Vec::new(),
            floors: None,
            floor: setup.start_floor,
            recent_steps: VecDeque::new(),
            gaps: Gaps::default(),
            setup,
        })
    }

    /// A pressure sample, hPa: the floor track (see [`crate::events::floors`]). Returns
    /// [`Update::FloorChange`] when a change becomes certain.
    pub fn push_pressure(&mut self, t: f64, hpa: f64) -> Vec<Update> {
        if self.finished {
            return Vec::new();
        }
        let events = &self.setup.options.settings.events;
        let f = self
            .floors
            .get_or_insert_with(|| crate::events::FloorTracker::new(events));
        let floor = self.floor.get_or_insert(0);
        match f.push(t, hpa) {
            Some(mut c) => {
                crate::events::floors::classify(&mut c, self.recent_steps.make_contiguous());
                *floor += c.floors;
                if let Some(f) = &mut self.filter {
                    f.push_floor_change(c);
                }
                vec![Update::FloorChange(c)]
            }
            None => Vec::new(),
        }
    }

    /// The floor now, when known (a start floor or pressure samples).
    pub fn floor(&self) -> Option<i32> {
        self.floor
    }

    /// Every pose in `out` without a floor gets the floor now.
    fn stamp(&self, out: &mut [Update]) {
        let Some(f) = self.floor else { return };
        for u in out {
            if let Update::DeadReckoned(p) | Update::Filtered(p) | Update::Smoothed(p) = u
                && p.floor.is_none()
            {
                p.floor = Some(f);
            }
        }
    }

    /// An accelerometer sample, m/s² with gravity, in the phone's frame.
    pub fn push_accel(&mut self, t: f64, a: [f64; 3]) -> Vec<Update> {
        self.push(ACC, t, [a[0], a[1], a[2], 0.0])
    }

    /// A gyroscope sample, rad/s.
    pub fn push_gyro(&mut self, t: f64, w: [f64; 3]) -> Vec<Update> {
        self.push(GYRO, t, [w[0], w[1], w[2], 0.0])
    }

    /// A magnetometer sample, µT.
    pub fn push_mag(&mut self, t: f64, m: [f64; 3]) -> Vec<Update> {
        self.push(MAG, t, [m[0], m[1], m[2], 0.0])
    }

    /// A rotation-vector sample as a quaternion `[w, x, y, z]` (body → ENU), for
    /// [`HeadingSource::RotationVector`].
    pub fn push_rotation(&mut self, t: f64, q: [f64; 4]) -> Vec<Update> {
        self.push(RV, t, q)
    }

    /// A landmark event (a door opened, ...), in time order: it reweights the particles
    /// before the first step that ends after it. Push it before the samples of its time
    /// (or at least before the step after it is confirmed).
    pub fn push_event(&mut self, e: Event) {
        match &mut self.filter {
            Some(f) => f.push_event(e),
            None => self.events.push(e),
        }
    }

    /// The attitude now (body → ENU, north of the map), once the filter has started.
    pub fn attitude(&self) -> Option<UnitQuaternion<f64>> {
        self.q
    }

    /// The particle filter's summary so far (`None` without a map, or before its start).
    pub fn filter_summary(&self) -> Option<FilterSummary> {
        self.filter.as_ref().map(|f| f.summary())
    }

    /// Whether the headings are relative to the start (a six-axis attitude): the particle
    /// filter's heading offset is then unknown.
    pub fn relative_heading(&self) -> bool {
        self.setup.six_axis && self.setup.options.settings.heading.source == HeadingSource::Ekf
    }

    /// What the attitude filter did so far (`None` with the rotation vector as heading;
    /// with [`TrackerSetup::attitude_track`], what its filter did over the whole recording).
    pub fn attitude_stats(&self) -> Option<crate::attitude::EkfStats> {
        match &self.setup.attitude_track {
            Some(track) => Some(track.stats),
            None => self.attitude.as_ref().map(|f| f.stats()),
        }
    }

    /// Which streams were used and how (for reports).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// What the accelerometer's gaps over [`SENSOR_GAP_S`] after the walk's start cost, so
    /// far; `None` without one.
    pub fn gap_note(&self) -> Option<String> {
        self.gaps.note()
    }

    fn push(&mut self, sensor: usize, t: f64, v: [f64; 4]) -> Vec<Update> {
        let mut out = Vec::new();
        if self.finished {
            return out;
        }
        self.queues[sensor].push_back((t, v));
        self.drain(false, &mut out);
        self.stamp(&mut out);
        out
    }

    /// Everything still pending: the last steps, the smoothed trajectory. Errors when the
    /// particle filter could not start (no walkable cell at the start).
    pub fn finish(&mut self) -> Result<Vec<Update>> {
        let mut out = Vec::new();
        if self.finished {
            return Ok(out);
        }
        self.drain(true, &mut out);
        let mut steps = std::mem::take(&mut self.scratch);
        self.detector.finish(&mut steps);
        for s in steps.drain(..) {
            self.new_step(s);
        }
        self.headings.finish(&mut steps);
        for s in steps.drain(..) {
            self.on_step(s, &mut out);
        }
        self.scratch = steps;
        if !self.started {
            self.start(0.0, &mut out);
        }
        if let Some(f) = &mut self.filter {
            out.extend(f.finish().into_iter().map(Update::Smoothed));
        }
        self.stamp(&mut out);
        if let Some(mut c) = self.floors.as_mut().and_then(|f| f.finish()) {
            // After the last step: the poses are out, only the change is told.
            crate::events::floors::classify(&mut c, self.recent_steps.make_contiguous());
            *self.floor.get_or_insert(0) += c.floors;
            out.push(Update::FloorChange(c));
        }
        self.finished = true;
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok(out),
        }
    }

    /// Processes queued samples in time order (at equal times gyroscope, accelerometer,
    /// magnetometer, as the batch attitude filter does), as far as every expected sensor
    /// has samples (or, at the end, all of them).
    fn drain(&mut self, all: bool, out: &mut Vec<Update>) {
        loop {
            let mut best: Option<(f64, usize)> = None;
            let mut blocked = false;
            let newest = self
                .queues
                .iter()
                .filter_map(|q| q.back().map(|s| s.0))
                .fold(f64::NEG_INFINITY, f64::max);
            for (k, q) in self.queues.iter().enumerate() {
                match q.front() {
                    Some(&(t, _)) if best.is_none_or(|(bt, _)| t < bt) => best = Some((t, k)),
                    Some(_) => {}
                    None if self.expected[k] && !all => blocked = true,
                    None => {}
                }
            }
            let Some((t, k)) = best else { break };
            // Wait for a silent sensor, but not for long: a recording may lack it.
            if blocked && newest - t < MAX_WAIT_S {
                break;
            }
            let (t, v) = self.queues[k].pop_front().expect("front");
            self.process(k, t, v, out);
        }
    }

    fn process(&mut self, k: usize, t: f64, v: [f64; 4], out: &mut Vec<Update>) {
        if self.t0.is_none() {
            self.t0 = Some(t);
        }
        let mut x = [v[0], v[1], v[2]];
        if k == GYRO {
            // Raw, as batch `detect_steps` has it: the gate's thresholds are rad/s, a bias
            // is hundredths.
            self.detector.push_gyro(t, x);
        }
        if k < 3
            && let Some(c) = &self.calib[k]
        {
            x = c.apply(x);
        }
        match k {
            GYRO => {
                let q = match (&self.setup.attitude_track, &mut self.attitude) {
                    (Some(track), _) => {
                        let c = &mut self.track_cursor;
                        while track.t.get(*c).is_some_and(|&tt| tt < t) {
                            *c += 1;
                        }
                        (track.t.get(*c) == Some(&t)).then(|| track.q[*c])
                    }
                    (None, Some(f)) => {
                        f.gyro(t, x);
                        f.attitude()
                    }
                    (None, None) => None,
                };
                if let Some(q) = q {
                    self.set_attitude(t, self.north * q, out);
                }
            }
            ACC => {
                self.gaps.see(t, self.t0);
                if let Some(f) = &mut self.attitude {
                    f.acc(t, x);
                }
                self.headings.push_acc(t, x);
                let mut steps = std::mem::take(&mut self.scratch);
                self.detector.push(t, x, &mut steps);
                for s in steps.drain(..) {
                    self.new_step(s);
                }
                self.scratch = steps;
            }
            MAG => {
                if let Some(f) = &mut self.attitude {
                    f.mag(t, x);
                }
            }
            _ => {
                let q = UnitQuaternion::from_quaternion(Quaternion::new(v[0], v[1], v[2], v[3]));
                self.set_attitude(t, self.north * q, out);
            }
        }
        let mut ready = std::mem::take(&mut self.scratch);
        self.headings.poll(&mut ready);
        for s in ready.drain(..) {
            self.on_step(s, out);
        }
        self.scratch = ready;
    }

    fn set_attitude(&mut self, t: f64, q: UnitQuaternion<f64>, out: &mut Vec<Update>) {
        self.q = Some(q);
        self.headings.push_attitude(t, q);
        if self.setup.attitude_updates {
            out.push(Update::Attitude(t, q));
        }
    }

    /// A step from the detector: its length now, its heading when the attitude is in.
    fn new_step(&mut self, mut s: Step) {
        s.length_m = self.length.of(&s);
        self.headings.push_step(s);
    }

    /// A step with everything known.
    fn on_step(&mut self, s: Step, out: &mut Vec<Update>) {
        out.push(Update::Step(s));
        while self.recent_steps.front().is_some_and(|&t| t < s.t - 60.0) {
            self.recent_steps.pop_front();
        }
        self.recent_steps.push_back(s.t);
        if !self.started {
            match s.heading {
                Some(h) => {
                    self.start(h, out);
                }
                None => {
                    self.waiting.push(s);
                    return;
                }
            }
        }
        self.advance(&s, out);
    }

    /// The walk's start, once its first heading is known; then the steps that waited.
    fn start(&mut self, first_heading: f64, out: &mut Vec<Update>) {
        self.started = true;
        let t0 = self.t0.unwrap_or(0.0);
        let (point, filter_start) = match self.setup.start {
            Some(r) => (r.point, r.filter),
            None => ([0.0, 0.0], Start::Point([0.0, 0.0])),
        };
        if let Start::Pose(_, h) = filter_start {
            // A given start heading wins: a relative (six-axis) path is turned to it, and
            // so is an absolute one (the magnetometer indoors is the less reliable).
            self.shs_offset = h - first_heading;
            if !self.relative_heading() {
                self.notes.push(start_heading_note(h, self.shs_offset));
            }
        }
        self.shs = [point[0], point[1], first_heading + self.shs_offset];
        out.push(Update::DeadReckoned(Pose::new(
            t0,
            point[0],
            point[1],
            self.shs[2],
        )));
        if let Some(m) = &self.setup.map {
            let landmarks = m
                .map
                .landmarks
                .iter()
                .chain(&m.extra_landmarks)
                .cloned()
                .collect();
            let mut pf = self.setup.options.settings.filter.clone();
            if self.relative_heading() {
                pf = pf.with_unknown_heading();
            }
            let smoothing = pf.smoothing;
            match MapFilter::new(
                pf,
                &filter_start,
                t0,
                first_heading,
                m.map.clone(),
                landmarks,
            ) {
                Ok((mut f, mut first)) => {
                    f = f.with_snapshots(self.setup.snapshot);
                    if let Some(b) = &m.building {
                        f = f.with_building(b.clone(), self.floor.unwrap_or(0), &[]);
                        first.floor = f.floor();
                    }
                    for e in self.events.drain(..) {
                        f.push_event(e);
                    }
                    out.push(Update::Filtered(first));
                    if smoothing != crate::filter::Smoothing::Off {
                        out.push(Update::Smoothed(first));
                    }
                    self.filter = Some(f);
                }
                Err(e) => self.error = Some(e),
            }
        }
        for s in std::mem::take(&mut self.waiting) {
            self.advance(&s, out);
        }
    }

    /// One step through dead reckoning and the filter (thesis eq. 2-1 for the former).
    fn advance(&mut self, s: &Step, out: &mut Vec<Update>) {
        let t0 = self.t0.unwrap_or(0.0);
        // The walk starts at t0 (a waypoint's time, or the user's): a step before it does
        // not move the estimate (e.g. calibration waving before the start).
        if s.t < t0 {
            return;
        }
        if let Some(h) = s.heading {
            self.shs[2] = h + self.shs_offset;
        }
        if let Some(l) = s.length_m {
            self.shs[0] += l * self.shs[2].sin();
            self.shs[1] += l * self.shs[2].cos();
        }
        out.push(Update::DeadReckoned(Pose::new(
            s.t.max(t0),
            self.shs[0],
            self.shs[1],
            self.shs[2],
        )));
        if let Some(f) = &mut self.filter
            && let Some(p) = f.step(s)
        {
            out.push(Update::Filtered(p));
            if self.setup.snapshot > 0 {
                out.push(Update::Particles(f.particles()));
            }
            out.extend(f.take_smoothed().into_iter().map(Update::Smoothed));
        }
    }
}

/// What a given start heading did to an absolute (nine-axis) dead-reckoned path.
pub(crate) fn start_heading_note(heading: f64, turn: f64) -> String {
    format!(
        "start heading {:.1}° given: the dead-reckoned path is turned by {:+.1}° from the magnetometer's",
        heading.to_degrees(),
        crate::math::wrap(turn).to_degrees()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accelerometer_gaps_after_the_start_are_told() {
        let mut g = Gaps::default();
        // 100 Hz with a 3 s gap before the start (t0 = 10 s), then gaps of 2.5 s and 30 s.
        let mut times: Vec<f64> = (0..500).map(|i| i as f64 * 0.01).collect();
        times.extend((0..1000).map(|i| 8.0 + i as f64 * 0.01));
        times.extend((0..1000).map(|i| 20.5 + i as f64 * 0.01));
        times.extend((0..100).map(|i| 60.49 + i as f64 * 0.01));
        for (i, &t) in times.iter().enumerate() {
            g.see(t, Some(10.0));
            if i == 1400 {
                assert!(g.note().is_none(), "a gap before the start: {:?}", g.note());
            }
        }
        assert_eq!(g.count, 2);
        let note = g.note().unwrap();
        assert!(
            note.contains("stops 2 times") && note.contains("the longest 30.0 s at t = 30.5 s"),
            "{note}"
        );
        // Samples 2 s apart at most are not a gap.
        let mut g = Gaps::default();
        (0..100).for_each(|i| g.see(i as f64 * 2.0, None));
        assert!(g.note().is_none());
    }
}
