//! All detectors over one recording, in time order: still (phone), turns (step headings),
//! doors (wrist gyroscope within still periods), stairs (barometer). The watch's samples
//! are moved to the phone's clock first (given offset, or estimated, see [`super::align`]).

use serde::Serialize;

use std::collections::VecDeque;

use super::{
    DoorDetector, Event, EventSettings, PostureDetector, StairsDetector, StillDetector,
    TurnDetector, align,
};
use crate::error::Result;
use crate::recording::{Recording, SensorKind};
use crate::signal::resample::Resampler;
use crate::steps::Step;

/// How the watch's clock relates to the phone's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WatchClock {
    /// Estimate the offset from the accelerations.
    Auto,
    /// watch = phone + this many seconds.
    Offset(f64),
}

/// Which device's gyroscope is the wrist for door detection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Wrist {
    /// The second device (a watch), if the recording has one.
    Watch,
    /// The phone itself (a phone held in the hand that opens doors).
    Phone,
}

#[derive(Clone, Debug, Serialize)]
pub struct Detected {
    pub events: Vec<Event>,
    /// The watch's clock offset used (s) and, when estimated, the estimate's confidence.
    pub watch_offset_s: Option<f64>,
    pub offset_confidence: Option<f64>,
    pub notes: Vec<String>,
}

/// Where the door detector's wrist is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WristInput {
    /// No wrist: no door is judged.
    None,
    /// The phone is in the hand that opens doors: its gyroscope is the wrist.
    Phone,
    /// A watch, whose clock reads `offset_s` more than the phone's.
    Watch { offset_s: f64 },
}

/// How long the still, door and posture detectors trail the newest phone accelerometer
/// sample, s: the steps they need come out of the step detector within a few seconds
/// (at most `max_interval_s` + 2 s of its window plus its filters' delay), and the door
/// detector looks 0.5 s past each sample on the wrist.
pub const HOLD_S: f64 = 10.0;

/// Pressure samples the stairs detector's rate is measured on (the first ones).
const RATE_SAMPLES: usize = 100;

/// Which detector an event came from, for [`sort`]: at equal times turns, then still,
/// door and posture events, then stairs.
fn rank(kind: &str) -> u8 {
    match kind {
        "turn_left" | "turn_right" => 0,
        "stairs_up" | "stairs_down" => 2,
        _ => 1,
    }
}

/// Puts events in time order (at equal times by detector, else as they came), as
/// [`detect`] returns them.
pub fn sort(events: &mut [Event]) {
    events.sort_by(|a, b| {
        a.t.total_cmp(&b.t)
            .then_with(|| rank(&a.kind).cmp(&rank(&b.kind)))
    });
}

/// Every detector, streaming: samples go in as they come (in time order across sensors,
/// within a second or two; the phone's on the phone's clock, the watch's on its own) and
/// each `push` returns the events it completes, which are not in time order (a still
/// period is reported at its start, a door when its still period ends: [`sort`] them).
/// Memory is bounded: [`HOLD_S`] of phone accelerations and wrist rates, the detectors'
/// windows. Steps come from the caller's step detector ([`Self::push_step`], within
/// [`HOLD_S`] of their time).
pub struct EventDetector {
    turns: TurnDetector,
    /// Phone gyroscope samples waiting for the next accelerometer sample (the turn detector
    /// takes the accelerometer first at equal times).
    turn_gyro: VecDeque<(f64, [f64; 3])>,
    resampler: Resampler<3>,
    resampled: Vec<(f64, [f64; 3])>,
    /// 50 Hz phone accelerations not yet given to the still, door and posture detectors.
    grid: VecDeque<(f64, [f64; 3])>,
    acc_newest: f64,
    steps: VecDeque<f64>,
    wrist_input: WristInput,
    wrist: VecDeque<(f64, [f64; 3])>,
    body: VecDeque<(f64, [f64; 3])>,
    still: StillDetector,
    door: DoorDetector,
    posture: Option<PostureDetector>,
    pressure: Vec<(f64, f64)>,
    stairs: Option<StairsDetector>,
    stairs_min_hpa: f64,
    stairs_within_s: f64,
}

impl EventDetector {
    /// The detectors with `settings`' thresholds; `in_hand`: the phone is carried in a
    /// hand (its tilt follows the hand: no posture events).
    pub fn new(settings: &EventSettings, wrist: WristInput, in_hand: bool) -> Self {
        let mut turns = TurnDetector::default();
        turns.min_deg = settings.turn_min_deg;
        turns.within_s = settings.turn_within_s;
        let mut door = DoorDetector::default();
        door.min_angle_deg = settings.door_min_angle_deg;
        door.min_peak = settings.door_min_peak_rad_s;
        EventDetector {
            turns,
            turn_gyro: VecDeque::new(),
            resampler: Resampler::new(50.0),
            resampled: Vec::new(),
            grid: VecDeque::new(),
            acc_newest: f64::NEG_INFINITY,
            steps: VecDeque::new(),
            wrist_input: wrist,
            wrist: VecDeque::new(),
            body: VecDeque::new(),
            still: StillDetector::new(50.0)
                .with_thresholds(settings.still_max_std, settings.still_min_s),
            door,
            posture: (!in_hand).then(PostureDetector::default),
            pressure: Vec::new(),
            stairs: None,
            stairs_min_hpa: settings.stairs_min_hpa,
            stairs_within_s: settings.stairs_within_s,
        }
    }

    /// A phone accelerometer sample (m/s², with gravity).
    pub fn push_acc(&mut self, t: f64, a: [f64; 3]) -> Vec<Event> {
        let mut out = Vec::new();
        while let Some(&(tg, w)) = self.turn_gyro.front().filter(|g| g.0 < t) {
            out.extend(self.turns.push_gyro(tg, w));
            self.turn_gyro.pop_front();
        }
        self.turns.push_acc(t, a);
        let mut grid = std::mem::take(&mut self.resampled);
        self.resampler.push(t, a, &mut grid);
        self.grid.extend(grid.drain(..));
        self.resampled = grid;
        self.acc_newest = self.acc_newest.max(t);
        self.release(self.acc_newest - HOLD_S, &mut out);
        out
    }

    /// A phone gyroscope sample (rad/s): turns, and the body's (or with the phone as the
    /// wrist, the wrist's) rotation for doors.
    pub fn push_gyro(&mut self, t: f64, w: [f64; 3]) -> Vec<Event> {
        self.turn_gyro.push_back((t, w));
        match self.wrist_input {
            WristInput::Phone => self.wrist.push_back((t, w)),
            WristInput::Watch { .. } => self.body.push_back((t, w)),
            WristInput::None => {}
        }
        Vec::new()
    }

    /// A watch gyroscope sample (rad/s) at `t` on the watch's clock.
    pub fn push_watch_gyro(&mut self, t: f64, w: [f64; 3]) {
        if let WristInput::Watch { offset_s } = self.wrist_input {
            self.wrist.push_back((t - offset_s, w));
        }
    }

    /// A pressure sample (hPa): stairs.
    pub fn push_pressure(&mut self, t: f64, hpa: f64) -> Vec<Event> {
        match &mut self.stairs {
            Some(st) => st.push(t, hpa).into_iter().collect(),
            None => {
                self.pressure.push((t, hpa));
                if self.pressure.len() >= RATE_SAMPLES {
                    self.start_stairs()
                } else {
                    Vec::new()
                }
            }
        }
    }

    /// A step detected at `t` (steps end stillness and bound the posture's walking bouts).
    pub fn push_step(&mut self, t: f64) {
        self.steps.push_back(t);
    }

    /// Whether the barometer gave enough samples for the stairs detector (after
    /// [`Self::finish`]).
    pub fn has_barometer(&self) -> bool {
        self.stairs.is_some()
    }

    /// The end of every stream: what the detectors still hold.
    pub fn finish(&mut self) -> Vec<Event> {
        let mut out = Vec::new();
        for (t, w) in std::mem::take(&mut self.turn_gyro) {
            out.extend(self.turns.push_gyro(t, w));
        }
        let mut grid = std::mem::take(&mut self.resampled);
        self.resampler.finish(&mut grid);
        self.grid.extend(grid.drain(..));
        self.release(f64::INFINITY, &mut out);
        for (t, w) in self.wrist.drain(..) {
            self.door.push_wrist(t, w);
        }
        for (t, w) in self.body.drain(..) {
            self.door.push_body(t, w);
        }
        if let Some(p) = self.still.finish() {
            self.judge(p, &mut out);
        }
        if let Some(p) = &mut self.posture {
            for t in self.steps.drain(..) {
                p.push_step(t);
            }
            out.extend(p.finish());
        }
        if self.stairs.is_none() && self.pressure.len() > 10 {
            out.extend(self.start_stairs());
        }
        out
    }

    /// The stairs detector at the rate of the first pressure samples, given them.
    fn start_stairs(&mut self) -> Vec<Event> {
        let p = std::mem::take(&mut self.pressure);
        let n = p.len();
        let rate = (n - 1) as f64 / (p[n - 1].0 - p[0].0).max(1e-3);
        let mut st = StairsDetector::new(rate);
        st.min_hpa = self.stairs_min_hpa;
        st.within_s = self.stairs_within_s;
        let out = p.into_iter().filter_map(|(t, v)| st.push(t, v)).collect();
        self.stairs = Some(st);
        out
    }

    fn judge(&mut self, p: (f64, f64), out: &mut Vec<Event>) {
        if self.wrist_input != WristInput::None {
            out.extend(self.door.judge(p.0, p.1));
        }
    }

    /// The 50 Hz samples up to `until` through the still, door and posture detectors.
    fn release(&mut self, until: f64, out: &mut Vec<Event>) {
        while let Some(&(t, a)) = self.grid.front().filter(|g| g.0 <= until) {
            self.grid.pop_front();
            while let Some(s) = self.steps.front().copied().filter(|&s| s <= t) {
                self.steps.pop_front();
                self.still.step(s);
                if let Some(p) = &mut self.posture {
                    p.push_step(s);
                }
            }
            if let Some(p) = &mut self.posture {
                out.extend(p.push_acc(t, a));
            }
            // The wrist up to 0.5 s ahead (the judge looks 0.3 s past a period's end).
            while let Some(&(tw, w)) = self.wrist.front().filter(|w| w.0 <= t + 0.5) {
                self.wrist.pop_front();
                self.door.push_wrist(tw, w);
            }
            while let Some(&(tb, w)) = self.body.front().filter(|b| b.0 <= t + 0.5) {
                self.body.pop_front();
                self.door.push_body(tb, w);
            }
            out.extend(
                self.still
                    .push(t, (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()),
            );
            if let Some(p) = self.still.take_closed() {
                self.judge(p, out);
            }
        }
    }
}

/// Whether a carrying mode is a phone in a hand (no posture events: its tilt follows the
/// hand).
pub fn in_hand(carrying_mode: Option<&str>) -> bool {
    carrying_mode.is_some_and(|m| {
        [
            "texting", "in_hand", "hand", "reading", "swinging", "calling", "wrist",
        ]
        .iter()
        .any(|h| m.contains(h))
    })
}

/// The watch's clock for `rec`'s second device: given, or estimated from the first
/// minutes of both devices ([`align::estimate_auto`]); with the note that says which.
pub fn watch_clock(
    phone: &crate::recording::Device,
    watch: &crate::recording::Device,
    clock: WatchClock,
) -> (f64, Option<f64>, Option<String>) {
    match clock {
        WatchClock::Offset(o) => (o, None, None),
        WatchClock::Auto => {
            let (Some(pa), Some(wa)) = (
                phone.stream(SensorKind::Accelerometer),
                watch.stream(SensorKind::Accelerometer),
            ) else {
                return (0.0, None, None);
            };
            match align::estimate_auto(
                (pa, phone.stream(SensorKind::Gyroscope)),
                (wa, watch.stream(SensorKind::Gyroscope)),
                10.0,
            ) {
                Some(o) => (
                    o.offset_s,
                    Some(o.confidence),
                    Some(format!(
                        "watch clock offset {:+.3} s (confidence {:.2}), from the accelerations",
                        o.offset_s, o.confidence
                    )),
                ),
                None => (
                    0.0,
                    None,
                    Some("watch clock offset: too little overlap to estimate; assumed 0".into()),
                ),
            }
        }
    }
}

/// The notes of a run: what the detectors could not do with these inputs, and the
/// watch's clock.
pub fn input_notes(
    gyro: bool,
    clock: Option<String>,
    wrist: Wrist,
    watch: bool,
    barometer: bool,
) -> Vec<String> {
    let mut notes = Vec::new();
    if !gyro {
        notes.push("no gyroscope: turns cannot be detected".into());
    }
    notes.extend(clock);
    if wrist == Wrist::Watch && !watch {
        notes.push("no watch in this recording: door openings cannot be detected (unless the phone is taken as the wrist, when it is in the hand that opens doors)".into());
    }
    if !barometer {
        notes.push("no barometer: stairs cannot be detected".into());
    }
    notes
}

/// Every detector over `rec` (whose steps, with headings, are `steps`), with the clock,
/// wrist and thresholds of `settings`: [`EventDetector`] over the recording's samples in
/// time order.
pub fn detect(rec: &Recording, steps: &[Step], settings: &EventSettings) -> Result<Detected> {
    let phone = rec
        .devices
        .first()
        .ok_or_else(|| crate::Error::invalid(&rec.source, "has no devices"))?;
    let acc = rec.require(SensorKind::Accelerometer)?;
    let gyro = phone.stream(SensorKind::Gyroscope);
    let watch = rec.devices.get(1);
    let (mut clock_note, mut offset, mut confidence) = (None, None, None);
    let wrist = match (settings.wrist, watch) {
        (Wrist::Phone, _) => WristInput::Phone,
        (Wrist::Watch, Some(w)) => {
            let (o, c, note) = watch_clock(phone, w, settings.clock());
            clock_note = note;
            (offset, confidence) = (Some(o), c);
            WristInput::Watch { offset_s: o }
        }
        (Wrist::Watch, None) => WristInput::None,
    };
    let mut d = EventDetector::new(settings, wrist, in_hand(rec.meta.carrying_mode.as_deref()));
    let mut events = Vec::new();
    // Every stream in time order; at equal times the phone's gyroscope, accelerometer,
    // pressure, then the watch.
    let streams: Vec<(u8, &crate::recording::Stream)> = [
        gyro.map(|g| (0, g)),
        Some((1, acc)),
        phone.stream(SensorKind::Pressure).map(|p| (2, p)),
        watch
            .filter(|_| matches!(wrist, WristInput::Watch { .. }))
            .and_then(|w| w.stream(SensorKind::Gyroscope))
            .map(|g| (3, g)),
    ]
    .into_iter()
    .flatten()
    .collect();
    let mut next = vec![0usize; streams.len()];
    let mut k = 0;
    loop {
        let mut best: Option<(f64, usize)> = None;
        for (j, (id, s)) in streams.iter().enumerate() {
            // The watch's samples by their time on the phone's clock.
            let shift = if *id == 3 { offset.unwrap_or(0.0) } else { 0.0 };
            if let Some(&t) = s.t.get(next[j])
                && best.is_none_or(|(bt, _)| t - shift < bt)
            {
                best = Some((t - shift, j));
            }
        }
        let Some((_, j)) = best else { break };
        let (id, s) = streams[j];
        let (t, v) = (s.t[next[j]], s.row(next[j]));
        next[j] += 1;
        match id {
            0 => events.extend(d.push_gyro(t, [v[0], v[1], v[2]])),
            1 => {
                while k < steps.len() && steps[k].t <= t {
                    d.push_step(steps[k].t);
                    k += 1;
                }
                events.extend(d.push_acc(t, [v[0], v[1], v[2]]))
            }
            2 => events.extend(d.push_pressure(t, v[0])),
            _ => d.push_watch_gyro(t, [v[0], v[1], v[2]]),
        }
    }
    for s in &steps[k..] {
        d.push_step(s.t);
    }
    events.extend(d.finish());
    sort(&mut events);
    let notes = input_notes(
        gyro.is_some(),
        clock_note,
        settings.wrist,
        watch.is_some(),
        d.has_barometer(),
    );
    Ok(Detected {
        events,
        watch_offset_s: offset,
        offset_confidence: confidence,
        notes,
    })
}

/// [`detect`] on a recording read as it streams ([`crate::io::stream`]: pdr's CSV and
/// recording folder, whose watch is read alongside), in memory that does not grow with it:
/// the steps from a step detector with `steps` (the default pipeline's steps, without
/// its headings), the watch's clock (unless given) from a first pass over the first
/// [`align::ALIGN_WINDOW_S`] of both devices. Returns the recording as far as it was read
/// (metadata, notes; no samples, no ground truth) with what was detected; `None` when the
/// format cannot stream (or the phone has only an uncalibrated gyroscope): read it whole.
pub fn detect_streamed(
    path: &std::path::Path,
    format: Option<crate::io::Format>,
    settings: &EventSettings,
    steps: &crate::steps::DetectorSettings,
) -> Result<Option<(Recording, Detected)>> {
    use crate::io::stream::{self, MAX_WAIT_S, Sample, TimeMerge};
    use SensorKind::{Accelerometer as Acc, Gyroscope as Gyro, Pressure};
    let kinds = [Gyro, Acc, Pressure, SensorKind::GyroscopeUncalibrated];
    let Some(mut phone) = stream::open(path, format, &kinds, false)? else {
        return Ok(None);
    };
    let gyro = phone.kinds.contains(&Gyro);
    if !phone.kinds.contains(&Acc) || (!gyro && phone.kinds.contains(&kinds[3])) {
        return Ok(None);
    }
    let has_watch = stream::open_watch(path, format, &[Gyro])?.is_some();
    let (mut clock_note, mut offset, mut confidence) = (None, None, None);
    let wrist = match (settings.wrist, has_watch) {
        (Wrist::Phone, _) => WristInput::Phone,
        (Wrist::Watch, true) => {
            let clock = settings.clock();
            let (pd, wd) = if clock == WatchClock::Auto {
                let head = [Acc, Gyro];
                let device = |name: &str, streams: Vec<crate::recording::Stream>| {
                    let mut d = crate::recording::Device::new(name);
                    d.streams = streams.into_iter().filter(|s| !s.is_empty()).collect();
                    d
                };
                let mut p = stream::open(path, format, &head, false)?
                    .ok_or_else(|| crate::Error::invalid(path, "could not be opened again"))?;
                let pd = device(
                    "phone",
                    stream::read_head(p.source.as_mut(), &head, align::ALIGN_WINDOW_S)?,
                );
                let mut w = stream::open_watch(path, format, &head)?.ok_or_else(|| {
                    crate::Error::invalid(path, "its watch could not be opened again")
                })?;
                let wd = device(
                    "watch",
                    stream::read_head(w.as_mut(), &head, align::ALIGN_WINDOW_S)?,
                );
                (pd, wd)
            } else {
                (
                    crate::recording::Device::new("phone"),
                    crate::recording::Device::new("watch"),
                )
            };
            let (o, c, note) = watch_clock(&pd, &wd, clock);
            clock_note = note;
            (offset, confidence) = (Some(o), c);
            WristInput::Watch { offset_s: o }
        }
        (Wrist::Watch, false) => WristInput::None,
    };
    let mut d = EventDetector::new(
        settings,
        wrist,
        in_hand(phone.rec.meta.carrying_mode.as_deref()),
    );
    let mut step_detector = crate::steps::StepDetector::new(steps.clone())?;
    let mut watch = match wrist {
        WristInput::Watch { .. } => stream::open_watch(path, format, &[Gyro])?,
        _ => None,
    };
    let shift = offset.unwrap_or(0.0);
    let mut watch_queue: VecDeque<Sample> = VecDeque::new();
    let mut watch_row = Vec::new();
    // The watch's gyroscope samples before phone time `t` (the phone first at equal times).
    let mut feed_watch = |d: &mut EventDetector, t: f64| -> Result<()> {
        while let Some(w) = watch.as_mut() {
            if watch_queue.is_empty() {
                watch_row.clear();
                let more = w.next_row(&mut watch_row)?;
                watch_queue.extend(watch_row.drain(..).filter(|s| s.kind == Gyro));
                if !more && watch_queue.is_empty() {
                    watch = None;
                }
                continue;
            }
            match watch_queue.front() {
                Some(s) if s.t - shift < t => {
                    d.push_watch_gyro(s.t, s.xyz());
                    watch_queue.pop_front();
                }
                _ => break,
            }
        }
        Ok(())
    };
    // At equal times the gyroscope, the accelerometer, pressure (as `detect` has them).
    let mut merge = TimeMerge::new(&[Gyro, Acc, Pressure], MAX_WAIT_S);
    let (mut row, mut found, mut events) = (Vec::new(), Vec::new(), Vec::new());
    loop {
        row.clear();
        let more = phone.source.next_row(&mut row)?;
        for s in row.drain(..) {
            merge.push(s);
        }
        while let Some(s) = merge.pop(!more) {
            feed_watch(&mut d, s.t)?;
            match s.kind {
                Gyro => {
                    step_detector.push_gyro(s.t, s.xyz());
                    events.extend(d.push_gyro(s.t, s.xyz()));
                }
                Acc => {
                    step_detector.push(s.t, s.xyz(), &mut found);
                    for st in found.drain(..) {
                        d.push_step(st.t);
                    }
                    events.extend(d.push_acc(s.t, s.xyz()));
                }
                _ => events.extend(d.push_pressure(s.t, s.v[0])),
            }
        }
        if !more {
            break;
        }
    }
    feed_watch(&mut d, f64::INFINITY)?;
    step_detector.finish(&mut found);
    for st in found.drain(..) {
        d.push_step(st.t);
    }
    events.extend(d.finish());
    sort(&mut events);
    let notes = input_notes(
        gyro,
        clock_note,
        settings.wrist,
        has_watch,
        d.has_barometer(),
    );
    Ok(Some((
        phone.rec,
        Detected {
            events,
            watch_offset_s: offset,
            offset_confidence: confidence,
            notes,
        },
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::floor::bundled;
    use crate::sim::{SimSettings, simulate};

    /// The events of a simulated walk's samples fed in time order, at equal times the
    /// gyroscope first or the accelerometer first, the watch's samples on time or a second
    /// late, steps as soon as known or 5 s late.
    fn run(sim: &crate::sim::Simulation, gyro_first: bool, late: f64, offset: f64) -> Vec<Event> {
        let mut d = EventDetector::new(
            &EventSettings::default(),
            WristInput::Watch { offset_s: offset },
            false,
        );
        let mut out = Vec::new();
        let mut steps = sim.positions.iter().map(|p| p[0]).peekable();
        let mut w = sim.watch.iter().peekable();
        for r in &sim.phone {
            let t = r[0];
            while let Some(x) = w.next_if(|x| x[0] - offset + late <= t) {
                d.push_watch_gyro(x[0], [x[4], x[5], x[6]]);
            }
            while let Some(s) = steps.next_if(|&s| s + 5.0 * late <= t) {
                d.push_step(s);
            }
            let (a, g) = ([r[1], r[2], r[3]], [r[4], r[5], r[6]]);
            if gyro_first {
                out.extend(d.push_gyro(t, g));
                out.extend(d.push_acc(t, a));
            } else {
                out.extend(d.push_acc(t, a));
                out.extend(d.push_gyro(t, g));
            }
            if r[10].is_finite() {
                out.extend(d.push_pressure(t, r[10]));
            }
        }
        for x in w {
            d.push_watch_gyro(x[0], [x[4], x[5], x[6]]);
        }
        for s in steps {
            d.push_step(s);
        }
        out.extend(d.finish());
        sort(&mut out);
        out
    }

    #[test]
    fn the_streaming_detector_gives_the_same_events_however_the_samples_interleave() {
        let s = SimSettings {
            minutes: 3.0,
            seed: 3,
            ..Default::default()
        };
        let sim = simulate(&bundled(), None, &s).unwrap();
        let o = s.watch_offset_s;
        let reference = run(&sim, true, 0.0, o);
        let doors = reference.iter().filter(|e| e.kind == "door").count();
        let true_doors = sim.events.iter().filter(|e| e.1 == "door").count();
        assert!(
            true_doors >= 3 && doors == true_doors,
            "{doors} of {true_doors}"
        );
        assert!(reference.iter().any(|e| e.kind == "still"));
        assert!(reference.windows(2).all(|w| w[0].t <= w[1].t));
        for (gyro_first, late) in [(false, 0.0), (true, 1.0), (false, 1.0)] {
            assert_eq!(
                run(&sim, gyro_first, late, o),
                reference,
                "{gyro_first} {late}"
            );
        }
    }
}
