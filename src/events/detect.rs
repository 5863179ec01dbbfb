//! All detectors over one recording, in time order: still (phone), turns (step headings),
//! doors (wrist gyroscope within still periods), stairs (barometer). The watch's samples
//! are moved to the phone's clock first (given offset, or estimated, see [`super::align`]).

use serde::Serialize;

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

/// Every detector over `rec` (whose steps, with headings, are `steps`), with the clock,
/// wrist and thresholds of `settings`.
pub fn detect(rec: &Recording, steps: &[Step], settings: &EventSettings) -> Result<Detected> {
    let (clock, wrist) = (settings.clock(), settings.wrist);
    let mut notes = Vec::new();
    let mut events = Vec::new();
    let phone = rec
        .devices
        .first()
        .ok_or_else(|| crate::Error::invalid(&rec.source, "has no devices"))?;
    let acc = rec.require(SensorKind::Accelerometer)?;
    // Turns: the phone's rotation about the vertical (gyroscope and accelerometer in time
    // order, the accelerometer first at equal times).
    let mut turns = TurnDetector::default();
    turns.min_deg = settings.turn_min_deg;
    turns.within_s = settings.turn_within_s;
    match phone.stream(SensorKind::Gyroscope) {
        Some(g) => {
            let mut ia = 0;
            for (t, w) in g.rows() {
                while ia < acc.len() && acc.t[ia] <= t {
                    let a = acc.row(ia);
                    turns.push_acc(acc.t[ia], [a[0], a[1], a[2]]);
                    ia += 1;
                }
                events.extend(turns.push_gyro(t, [w[0], w[1], w[2]]));
            }
        }
        None => notes.push("no gyroscope: turns cannot be detected".into()),
    }
    // The wrist's gyroscope on the phone's clock.
    let watch = rec.devices.get(1);
    let (mut offset, mut confidence) = (None, None);
    let wrist_gyro: Option<Vec<(f64, [f64; 3])>> = match (wrist, watch) {
        (Wrist::Phone, _) => phone
            .stream(SensorKind::Gyroscope)
            .map(|g| g.rows().map(|(t, v)| (t, [v[0], v[1], v[2]])).collect()),
        (Wrist::Watch, Some(w)) => {
            let off = match clock {
                WatchClock::Offset(o) => Some(o),
                WatchClock::Auto => match w.stream(SensorKind::Accelerometer) {
                    Some(wa) => match align::estimate(acc, wa, 10.0).or_else(|| {
                        // A short recording: the rotation rates help.
                        let pg = phone.stream(SensorKind::Gyroscope)?;
                        let wg = w.stream(SensorKind::Gyroscope)?;
                        align::estimate_short((acc, pg), (wa, wg), 10.0)
                    }) {
                        Some(o) => {
                            confidence = Some(o.confidence);
                            notes.push(format!(
                                "watch clock offset {:+.3} s (confidence {:.2}), from the accelerations",
                                o.offset_s, o.confidence
                            ));
                            Some(o.offset_s)
                        }
                        None => {
                            notes.push(
                                "watch clock offset: too little overlap to estimate; assumed 0"
                                    .into(),
                            );
                            Some(0.0)
                        }
                    },
                    None => Some(0.0),
                },
            };
            offset = off;
            let o = off.unwrap_or(0.0);
            w.stream(SensorKind::Gyroscope)
                .map(|g| g.rows().map(|(t, v)| (t - o, [v[0], v[1], v[2]])).collect())
        }
        (Wrist::Watch, None) => {
            notes.push("no watch in this recording: door openings cannot be detected (unless the phone is taken as the wrist, when it is in the hand that opens doors)".into());
            None
        }
    };
    // Still periods and doors, over the phone's acceleration at 50 Hz.
    let mut still =
        StillDetector::new(50.0).with_thresholds(settings.still_max_std, settings.still_min_s);
    let mut door = DoorDetector::default();
    door.min_angle_deg = settings.door_min_angle_deg;
    door.min_peak = settings.door_min_peak_rad_s;
    let mut rs = Resampler::<3>::new(50.0);
    let mut grid = Vec::new();
    for (t, v) in acc.rows() {
        rs.push(t, [v[0], v[1], v[2]], &mut grid);
    }
    rs.finish(&mut grid);
    let mut k = 0;
    let mut wi = 0;
    let empty = Vec::new();
    let wg = wrist_gyro.as_ref().unwrap_or(&empty);
    // The body's rotation, unless the phone is the wrist.
    let body: Vec<(f64, [f64; 3])> = match (wrist, phone.stream(SensorKind::Gyroscope)) {
        (Wrist::Watch, Some(g)) => g.rows().map(|(t, v)| (t, [v[0], v[1], v[2]])).collect(),
        _ => Vec::new(),
    };
    let mut bi = 0;
    // Posture changes, for a phone in a pocket (not in a hand: its tilt follows the hand).
    let in_hand = rec.meta.carrying_mode.as_deref().is_some_and(|m| {
        [
            "texting", "in_hand", "hand", "reading", "swinging", "calling", "wrist",
        ]
        .iter()
        .any(|h| m.contains(h))
    });
    let mut posture = (!in_hand).then(PostureDetector::default);
    let judge = |door: &mut DoorDetector, p: (f64, f64), events: &mut Vec<Event>| {
        if wrist_gyro.is_some() {
            events.extend(door.judge(p.0, p.1));
        }
    };
    for &(t, a) in &grid {
        while k < steps.len() && steps[k].t <= t {
            still.step(steps[k].t);
            if let Some(p) = &mut posture {
                p.push_step(steps[k].t);
            }
            k += 1;
        }
        if let Some(p) = &mut posture {
            events.extend(p.push_acc(t, a));
        }
        // The wrist up to 0.5 s ahead (the judge looks 0.3 s past a period's end).
        while wi < wg.len() && wg[wi].0 <= t + 0.5 {
            door.push_wrist(wg[wi].0, wg[wi].1);
            wi += 1;
        }
        while bi < body.len() && body[bi].0 <= t + 0.5 {
            door.push_body(body[bi].0, body[bi].1);
            bi += 1;
        }
        events.extend(still.push(t, (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()));
        if let Some(p) = still.take_closed() {
            judge(&mut door, p, &mut events);
        }
    }
    while wi < wg.len() {
        door.push_wrist(wg[wi].0, wg[wi].1);
        wi += 1;
    }
    while bi < body.len() {
        door.push_body(body[bi].0, body[bi].1);
        bi += 1;
    }
    if let Some(p) = still.finish() {
        judge(&mut door, p, &mut events);
    }
    if let Some(p) = &mut posture {
        for s in &steps[k..] {
            p.push_step(s.t);
        }
        events.extend(p.finish());
    }
    // Stairs.
    match phone.stream(SensorKind::Pressure) {
        Some(p) if p.len() > 10 => {
            let rate = (p.len() - 1) as f64 / (p.t[p.len() - 1] - p.t[0]).max(1e-3);
            let mut st = StairsDetector::new(rate);
            st.min_hpa = settings.stairs_min_hpa;
            st.within_s = settings.stairs_within_s;
            for (t, v) in p.rows() {
                events.extend(st.push(t, v[0]));
            }
        }
        _ => notes.push("no barometer: stairs cannot be detected".into()),
    }
    events.sort_by(|a, b| a.t.total_cmp(&b.t));
    Ok(Detected {
        events,
        watch_offset_s: offset,
        offset_confidence: confidence,
        notes,
    })
}
