//! Floors from a barometer: the height relative to the current floor, re-anchored while the
//! walker stays on a level, and floor changes with their size in floors.
//!
//! The pressure is averaged over `floor_smooth_s` and turned into a height by the
//! hypsometric equation ([`crate::signal::barometer`]). The walker is *on a level* while
//! the height has stayed within `floor_level_range_m` over the last `floor_level_s`. On a
//! level the floor's anchor height follows the height (time constant `floor_anchor_tau_s`)
//! as long as it is within `2 · floor_level_range_m` of it: the weather and the sensor's
//! drift move the pressure by tenths of a hPa over minutes, a metre or two over a long
//! walk, and never build up against the anchor. A pressure spike from a door comes back
//! and never makes a level away from the anchor. When a level is reached at least
//! `floor_change_storeys` storeys (`storey_m`) from the anchor, that is a floor change of
//! round(Δh / storey) floors, from the moment the height left the anchor to the moment the
//! new level began; the anchor moves there. A stop midway up the stairs is a level too far
//! from the anchor to follow and too near to be a floor: the anchor waits.
//!
//! Streaming: [`FloorTracker::push`] takes pressure samples in time order and returns a
//! change once its new level is certain (`floor_level_s` after the height settles).

use std::collections::VecDeque;

use serde::Serialize;

use super::source::EventSettings;
use crate::signal::barometer::height_above;

/// A change of floor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FloorChange {
    /// When the height left the old floor, and when it settled on the new one (s).
    pub t_start: f64,
    pub t_end: f64,
    /// Floors up (positive) or down.
    pub floors: i32,
    /// The height change, m.
    pub height_m: f64,
    /// `stairs` or `lift` (a lift ride has no steps), when the steps are known
    /// ([`classify`]); `None` before.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub via: Option<&'static str>,
}

impl FloorChange {
    /// The moment the floor is taken to change: the middle of the climb.
    pub fn t(&self) -> f64 {
        0.5 * (self.t_start + self.t_end)
    }
}

pub struct FloorTracker {
    storey_m: f64,
    smooth_s: f64,
    level_s: f64,
    level_range_m: f64,
    tau_s: f64,
    change_storeys: f64,
    /// Raw samples within the smoothing window, and their sum.
    raw: VecDeque<(f64, f64)>,
    raw_sum: f64,
    /// The first smoothed pressure: heights are above it.
    p0: Option<f64>,
    /// Smoothed heights over the level window.
    window: VecDeque<(f64, f64)>,
    anchor: Option<f64>,
    /// The last time the height was near the anchor.
    t_near: f64,
    last_t: f64,
    floor: i32,
}

impl FloorTracker {
    pub fn new(s: &EventSettings) -> Self {
        FloorTracker {
            storey_m: s.storey_m,
            smooth_s: s.floor_smooth_s,
            level_s: s.floor_level_s,
            level_range_m: s.floor_level_range_m,
            tau_s: s.floor_anchor_tau_s,
            change_storeys: s.floor_change_storeys,
            raw: VecDeque::new(),
            raw_sum: 0.0,
            p0: None,
            window: VecDeque::new(),
            anchor: None,
            t_near: f64::NEG_INFINITY,
            last_t: f64::NEG_INFINITY,
            floor: 0,
        }
    }

    /// Floors changed since the start (the sum of the changes so far).
    pub fn floor(&self) -> i32 {
        self.floor
    }

    /// No change still to come can be dated before this time (s): a change's middle is at
    /// least halfway between its start (not before the last time the height was near the
    /// floor, nor the level window's start) and its end (not before the window's start),
    /// less the moving mean's lag. A pose before it has its final floor. Minus infinity
    /// before the first level is found.
    pub fn settled_until(&self) -> f64 {
        if self.anchor.is_none() {
            return f64::NEG_INFINITY;
        }
        let wf = self.window.front().map_or(self.last_t, |w| w.0);
        0.5 * (self.t_near.min(wf) + wf) - 0.5 * self.smooth_s
    }

    /// No change still to come starts before this time (s): the steps before it cannot
    /// tell one's stairs from a lift.
    pub fn starts_after(&self) -> f64 {
        if self.anchor.is_none() {
            return f64::NEG_INFINITY;
        }
        let wf = self.window.front().map_or(self.last_t, |w| w.0);
        self.t_near.min(wf) - 0.5 * self.smooth_s
    }

    /// The end of the stream: a climb that ended less than `floor_level_s` before it (the
    /// recording stops on arrival) counts when its last two seconds are level.
    pub fn finish(&mut self) -> Option<FloorChange> {
        let anchor = self.anchor?;
        let t = self.last_t;
        let tail: Vec<f64> = self
            .window
            .iter()
            .filter(|w| t - w.0 <= 2.0)
            .map(|w| w.1)
            .collect();
        let first = self.window.iter().find(|w| t - w.0 <= 2.0)?.0;
        if t - first < 1.5 {
            return None;
        }
        let (lo, hi) = tail
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &h| {
                (lo.min(h), hi.max(h))
            });
        let here = 0.5 * (lo + hi);
        let d = here - anchor;
        if hi - lo > self.level_range_m || d.abs() < self.change_storeys * self.storey_m {
            return None;
        }
        Some(self.commit(here, d, first))
    }

    /// A change of `d` metres onto the level at `here` that began at `t_level`: the floors
    /// (at least one), the new anchor, the times (less the moving mean's lag of half its
    /// window).
    fn commit(&mut self, here: f64, d: f64, t_level: f64) -> FloorChange {
        let floors = (d / self.storey_m).round() as i32;
        let n = if floors == 0 {
            d.signum() as i32
        } else {
            floors
        };
        self.floor += n;
        self.anchor = Some(here);
        let lag = 0.5 * self.smooth_s;
        FloorChange {
            t_start: self.t_near.min(t_level) - lag,
            t_end: t_level - lag,
            floors: n,
            height_m: d,
            via: None,
        }
    }

    /// One pressure sample (hPa, any unit as long as it is the same throughout).
    pub fn push(&mut self, t: f64, p: f64) -> Option<FloorChange> {
        if !(p.is_finite() && p > 0.0) || t < self.last_t {
            return None;
        }
        let dt = if self.last_t.is_finite() {
            t - self.last_t
        } else {
            0.0
        };
        self.last_t = t;
        self.raw.push_back((t, p));
        self.raw_sum += p;
        while self.raw.front().is_some_and(|r| t - r.0 > self.smooth_s) {
            let (_, old) = self.raw.pop_front().expect("front");
            self.raw_sum -= old;
        }
        let mean = self.raw_sum / self.raw.len() as f64;
        let p0 = *self.p0.get_or_insert(mean);
        let h = height_above(mean, p0);
        self.window.push_back((t, h));
        while self.window.front().is_some_and(|w| t - w.0 > self.level_s) {
            self.window.pop_front();
        }
        let span = t - self.window.front().map_or(t, |w| w.0);
        let (lo, hi) = self
            .window
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), w| {
                (lo.min(w.1), hi.max(w.1))
            });
        let level = span >= 0.8 * self.level_s && hi - lo <= self.level_range_m;
        let here = 0.5 * (lo + hi);
        // The first floor's height is that of the first level (not the first sample,
        // which may be a door's spike or a climb).
        let anchor = self.anchor.or_else(|| level.then_some(here))?;
        self.anchor = Some(anchor);
        if (h - anchor).abs() <= self.level_range_m {
            self.t_near = t;
        }
        if !level {
            return None;
        }
        let d = here - anchor;
        if d.abs() >= self.change_storeys * self.storey_m {
            let t_level = self.window.front().map_or(t, |w| w.0);
            let change = self.commit(here, d, t_level);
            self.t_near = t;
            return Some(change);
        }
        if d.abs() <= 2.0 * self.level_range_m {
            // Follow the drift: an exponential average, its weight by the time step.
            let a = 1.0 - (-dt / self.tau_s.max(1e-3)).exp();
            self.anchor = Some(anchor + a * (here - anchor));
        }
        None
    }
}

/// `stairs` when the walker took steps through the climb (at least one every two seconds),
/// else `lift`.
pub fn classify(change: &mut FloorChange, step_times: &[f64]) {
    let steps = step_times.iter().filter(|&&t| during(change, t)).count();
    classify_count(change, steps);
}

/// Whether a step at `t` is one of the climb's ([`classify`]).
pub fn during(change: &FloorChange, t: f64) -> bool {
    t >= change.t_start && t <= change.t_end.max(change.t_start)
}

/// [`classify`] from the number of steps [`during`] the climb.
pub fn classify_count(change: &mut FloorChange, steps: usize) {
    let (a, b) = (change.t_start, change.t_end.max(change.t_start));
    let rate = steps as f64 / (b - a).max(1.0);
    change.via = Some(if rate >= 0.5 { "stairs" } else { "lift" });
}

/// The floor changes of a pressure stream (hPa), in order.
pub fn floor_changes(t: &[f64], hpa: &[f64], s: &EventSettings) -> Vec<FloorChange> {
    let mut f = FloorTracker::new(s);
    let mut out: Vec<FloorChange> = t
        .iter()
        .zip(hpa)
        .filter_map(|(&t, &p)| f.push(t, p))
        .collect();
    out.extend(f.finish());
    out
}

/// The floor at time `t` from a start floor and the changes (each at its middle).
pub fn floor_at(start: i32, changes: &[FloorChange], t: f64) -> i32 {
    start
        + changes
            .iter()
            .filter(|c| c.t() <= t)
            .map(|c| c.floors)
            .sum::<i32>()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 10 Hz pressure (hPa) from a height profile (m), with noise, a slow drift and door
    /// spikes.
    fn pressure(minutes: f64, height: impl Fn(f64) -> f64, drift_hpa: f64) -> (Vec<f64>, Vec<f64>) {
        let n = (minutes * 600.0) as usize;
        let mut t = Vec::with_capacity(n);
        let mut p = Vec::with_capacity(n);
        let mut state = 12345u64;
        for i in 0..n {
            let ti = i as f64 / 10.0;
            // A uniform noise of ±0.04 hPa (a phone barometer's ~0.02 hPa rms).
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            let noise = 0.08 * (u - 0.5);
            // A door every 50 s: +0.15 hPa for 1.5 s.
            let door = if (ti % 50.0) < 1.5 { 0.15 } else { 0.0 };
            let drift = drift_hpa * ti / (minutes * 60.0);
            let z = height(ti);
            t.push(ti);
            p.push(
                980.0 * (-z / crate::signal::barometer::SCALE_HEIGHT_M).exp()
                    + noise
                    + door
                    + drift,
            );
        }
        (t, p)
    }

    #[test]
    fn drift_and_doors_over_ten_minutes_on_one_floor_change_nothing() {
        let s = EventSettings::default();
        // 0.35 hPa of drift (3 m) over 10 minutes, doors, noise: no floor change.
        for drift in [0.35, -0.35] {
            let (t, p) = pressure(10.0, |_| 0.0, drift);
            assert_eq!(floor_changes(&t, &p, &s), vec![], "drift {drift}");
        }
    }

    /// Up one 4 m storey by stairs (20 s from t = 60), down two by lift (8 m in 10 s from
    /// t = 150), then up 2 m, a minute's pause, and 2 m more (t = 300 and 380).
    fn climbs(t: f64) -> f64 {
        let ramp = |a: f64, d: f64| ((t - a) / d).clamp(0.0, 1.0);
        4.0 * ramp(60.0, 20.0) - 8.0 * ramp(150.0, 10.0)
            + 2.0 * ramp(300.0, 8.0)
            + 2.0 * ramp(380.0, 8.0)
    }

    /// The bounds a streaming consumer relies on: no change is dated (its middle) before
    /// what `settled_until` said at any earlier sample, nor starts before `starts_after`;
    /// and the bound keeps up (within a minute of the samples on a level floor).
    #[test]
    fn no_change_is_dated_before_the_settled_time() {
        let s = EventSettings::default();
        let z = climbs;
        let (t, p) = pressure(8.0, z, 0.1);
        let mut f = FloorTracker::new(&s);
        let (mut settled, mut starts) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut changes = 0;
        for (&ti, &pi) in t.iter().zip(&p) {
            if let Some(c) = f.push(ti, pi) {
                assert!(
                    c.t() >= settled && c.t_start >= starts,
                    "{c:?} {settled} {starts}"
                );
                changes += 1;
            }
            assert!(f.settled_until() >= settled && f.starts_after() >= starts);
            (settled, starts) = (f.settled_until(), f.starts_after());
            if ti > 30.0 && z(ti) == z(ti - 60.0) {
                assert!(ti - settled < 60.0, "{ti}: settled {settled}");
            }
        }
        assert_eq!(changes, 3);
    }

    #[test]
    fn stairs_a_lift_and_a_pause_midway() {
        let s = EventSettings::default();
        let (t, p) = pressure(8.0, climbs, 0.1);
        let mut c = floor_changes(&t, &p, &s);
        let floors: Vec<i32> = c.iter().map(|c| c.floors).collect();
        assert_eq!(floors, vec![1, -2, 1], "{c:?}");
        assert!((c[0].t() - 70.0).abs() < 6.0, "{:?}", c[0]);
        assert!((c[1].t() - 155.0).abs() < 6.0, "{:?}", c[1]);
        assert!((c[1].height_m + 8.0).abs() < 0.5, "{:?}", c[1]);
        // The pause midway does not split the second climb; it counts when it ends.
        assert!(c[2].t_end > 385.0, "{:?}", c[2]);
        assert_eq!(floor_at(0, &c, 100.0), 1);
        assert_eq!(floor_at(0, &c, 200.0), -1);
        assert_eq!(floor_at(2, &c, 470.0), 2);
        // Steps through the first climb, none in the lift.
        let steps: Vec<f64> = (0..40).map(|i| 60.0 + 0.5 * i as f64).collect();
        classify(&mut c[0], &steps);
        classify(&mut c[1], &steps);
        assert_eq!((c[0].via, c[1].via), (Some("stairs"), Some("lift")));
        // A recording that stops 3 s after the walker arrives on the floor below.
        let (t, p) = pressure(1.5, |t| -4.0 * ((t - 70.0) / 15.0).clamp(0.0, 1.0), 0.0);
        let end = t.partition_point(|&t| t < 88.0);
        let c = floor_changes(&t[..end], &p[..end], &s);
        assert_eq!(
            c.iter().map(|c| c.floors).collect::<Vec<_>>(),
            vec![-1],
            "{c:?}"
        );
    }
}
