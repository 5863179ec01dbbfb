//! Standing up and sitting down, for a phone in a trouser pocket: it lies along the thigh,
//! which is about vertical while standing and walking and about horizontal while seated.
//! The phone's gravity direction (the accelerometer's mean over 0.5 s) during a walking
//! bout (steps at most 2 s apart, at least three) is the upright reference; the posture
//! before the bout (the 0.3 s at most 4 s before its first step) and after it (the 0.3 s
//! ending at most 4 s after its last step) is compared with it. Differing by at least
//! `min_deg` (20°; standing still differs by under ~15°, sitting by 25–90° depending on
//! the pocket), the bout began with `stand_up` or ended with `sit_down`, at the time the
//! tilt from the reference passes half of that difference. Streaming with bounded memory
//! (the last 7 s of directions); `stand_up` comes 2 s into the bout, `sit_down` 4 s after
//! its last step (or at the end).
//!
//! On the sp-sw-har recordings (115 timed up-and-go executions): `stand_up` recall 1.00,
//! precision 1.00; `sit_down` 0.97 and 1.00 (the misses end while the person sits down).
//! Not for a phone held in the hand (its tilt follows the hand, not the posture):
//! [`fn@super::detect`] runs it unless the recording says the phone was in a hand.

use std::collections::VecDeque;

use nalgebra::Vector3;

use super::Event;

/// The accelerometer's averaging for the gravity direction, s.
const MEAN_S: f64 = 0.5;
/// Directions kept, s.
const HISTORY_S: f64 = 7.0;
/// Steps further apart than this end a bout, s.
const BOUT_GAP_S: f64 = 2.0;
/// The posture before and after a bout is looked for this far from it, s.
const QUIET_S: f64 = 4.0;
/// ... averaged over this long, s.
const POSTURE_S: f64 = 0.3;
/// `stand_up` is judged this long into a bout, against the walking posture so far, s.
const JUDGE_AFTER_S: f64 = 2.0;

struct Bout {
    first: f64,
    last: f64,
    steps: usize,
    /// Sum of the unit gravity directions since the first step.
    sum: Vector3<f64>,
    stand_judged: bool,
}

pub struct PostureDetector {
    /// The least tilt between a bout's posture and the one before or after it, degrees.
    pub min_deg: f64,
    win: VecDeque<(f64, Vector3<f64>)>,
    sum: Vector3<f64>,
    /// (time the mean is centred at, unit direction).
    hist: VecDeque<(f64, Vector3<f64>)>,
    first: Option<f64>,
    bout: Option<Bout>,
    out: Vec<Event>,
}

impl Default for PostureDetector {
    fn default() -> Self {
        PostureDetector {
            min_deg: 20.0,
            win: VecDeque::new(),
            sum: Vector3::zeros(),
            hist: VecDeque::new(),
            first: None,
            bout: None,
            out: Vec::new(),
        }
    }
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.dot(b).clamp(-1.0, 1.0).acos().to_degrees()
}

impl PostureDetector {
    /// An accelerometer sample (m/s², with gravity). Returns the events now decided.
    pub fn push_acc(&mut self, t: f64, a: [f64; 3]) -> Vec<Event> {
        let a = Vector3::from(a);
        self.win.push_back((t, a));
        self.sum += a;
        while self.win.front().is_some_and(|w| t - w.0 > MEAN_S) {
            let (_, old) = self.win.pop_front().expect("front");
            self.sum -= old;
        }
        let span = t - self.win.front().map_or(t, |w| w.0);
        if span >= 0.8 * MEAN_S
            && let Some(g) = self.sum.try_normalize(1e-9)
        {
            let tc = t - 0.5 * span;
            self.first.get_or_insert(tc);
            self.hist.push_back((tc, g));
            if let Some(b) = &mut self.bout
                && tc >= b.first
            {
                b.sum += g;
            }
        }
        while self.hist.front().is_some_and(|h| t - h.0 > HISTORY_S) {
            self.hist.pop_front();
        }
        self.judge(t, false);
        std::mem::take(&mut self.out)
    }

    /// A detected step.
    pub fn push_step(&mut self, t: f64) {
        let gap = self.bout.as_ref().map(|b| t - b.last);
        match gap {
            Some(g) if g <= BOUT_GAP_S => {
                let b = self.bout.as_mut().expect("bout");
                b.last = t;
                b.steps += 1;
            }
            _ => {
                // A new bout: the previous one's end is judged first (the posture between
                // them ends half a second before this step).
                if let Some(b) = self.bout.take() {
                    self.sit_down(&b, (b.last + QUIET_S).min(t - 0.5));
                }
                self.bout = Some(Bout {
                    first: t,
                    last: t,
                    steps: 1,
                    sum: Vector3::zeros(),
                    stand_judged: false,
                });
            }
        }
    }

    /// The end of the stream: the last bout's end is judged on what there is.
    pub fn finish(&mut self) -> Vec<Event> {
        let now = self.hist.back().map_or(f64::NEG_INFINITY, |h| h.0);
        self.judge(now, true);
        if let Some(b) = self.bout.take() {
            self.sit_down(&b, (b.last + QUIET_S).min(now));
        }
        std::mem::take(&mut self.out)
    }

    fn judge(&mut self, t: f64, at_end: bool) {
        let Some(b) = &self.bout else { return };
        if !b.stand_judged && b.steps >= 3 && (t - b.first >= JUDGE_AFTER_S || at_end) {
            let (first, up) = (b.first, b.sum.try_normalize(1e-9));
            if let Some(b) = &mut self.bout {
                b.stand_judged = true;
            }
            if let Some(up) = up {
                self.stand_up(first, &up);
            }
        }
        if let Some(b) = &self.bout
            && t - b.last >= QUIET_S
        {
            let b = self.bout.take().expect("bout");
            self.sit_down(&b, b.last + QUIET_S);
        }
    }

    /// The mean direction over `[t0, t1]` of the history.
    fn mean(&self, t0: f64, t1: f64) -> Option<Vector3<f64>> {
        let s: Vector3<f64> = self
            .hist
            .iter()
            .filter(|h| h.0 >= t0 && h.0 <= t1)
            .map(|h| h.1)
            .sum();
        s.try_normalize(1e-9)
    }

    fn stand_up(&mut self, first: f64, up: &Vector3<f64>) {
        let Some(start) = self.first else { return };
        let q0 = start.max(first - QUIET_S);
        if q0 + POSTURE_S > first {
            return;
        }
        let Some(before) = self.mean(q0, q0 + POSTURE_S) else {
            return;
        };
        let d = angle_deg(&before, up);
        if d < self.min_deg {
            return;
        }
        // The last moment the tilt was above half the difference, before walking.
        let half = 0.5 * d;
        let t = self
            .hist
            .iter()
            .filter(|h| h.0 >= q0 && h.0 <= first + 0.5)
            .filter(|h| angle_deg(&h.1, up) > half)
            .map(|h| h.0)
            .next_back()
            .unwrap_or(first);
        self.out
            .push(Event::new(t, "stand_up", (d / 45.0).clamp(0.5, 1.0)));
    }

    fn sit_down(&mut self, b: &Bout, end: f64) {
        if b.steps < 3 || end - POSTURE_S < b.last {
            return;
        }
        let (Some(up), Some(after)) = (b.sum.try_normalize(1e-9), self.mean(end - POSTURE_S, end))
        else {
            return;
        };
        let d = angle_deg(&after, &up);
        if d < self.min_deg {
            return;
        }
        // Just after the last moment the tilt was within half the difference.
        let half = 0.5 * d;
        let window: Vec<_> = self
            .hist
            .iter()
            .filter(|h| h.0 >= b.last - 0.5 && h.0 <= end)
            .collect();
        let k = window.iter().rposition(|h| angle_deg(&h.1, &up) <= half);
        let t = match k {
            Some(k) => window.get(k + 1).unwrap_or(&window[k]).0,
            None => b.last,
        };
        self.out
            .push(Event::new(t, "sit_down", (d / 45.0).clamp(0.5, 1.0)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seated (thigh horizontal: gravity along the phone's y), stands up at 2-3 s, walks
    /// 3-10 s (steps every 0.55 s, the thigh swinging ±15°), sits down at 10.5-11.5 s.
    #[test]
    fn seated_walk_seated_gives_stand_up_then_sit_down() {
        let mut d = PostureDetector::default();
        let mut events = Vec::new();
        let mut next_step = 3.0;
        for i in 0..1400 {
            let t = i as f64 * 0.01;
            // The thigh's angle from vertical, degrees.
            let tilt: f64 = if !(2.0..11.5).contains(&t) {
                85.0
            } else if t < 3.0 {
                85.0 * (3.0 - t)
            } else if t < 10.5 {
                15.0 * (std::f64::consts::TAU * t / 1.1).sin()
            } else {
                85.0 * (t - 10.5)
            };
            let r = tilt.to_radians();
            events.extend(d.push_acc(t, [0.0, 9.81 * r.sin(), 9.81 * r.cos()]));
            if (3.0..10.0).contains(&t) && t >= next_step {
                d.push_step(t);
                next_step += 0.55;
            }
        }
        events.extend(d.finish());
        let kinds: Vec<_> = events.iter().map(|e| e.kind.as_str()).collect();
        assert_eq!(kinds, ["stand_up", "sit_down"], "{events:?}");
        assert!((2.0..3.2).contains(&events[0].t), "{:?}", events[0]);
        assert!((10.5..11.7).contains(&events[1].t), "{:?}", events[1]);
        // Standing still, then walking: no event.
        let mut d = PostureDetector::default();
        let mut n = 0;
        for i in 0..800 {
            let t = i as f64 * 0.01;
            let r = if t < 3.0 {
                5f64.to_radians()
            } else {
                (15.0 * (std::f64::consts::TAU * t / 1.1).sin()).to_radians()
            };
            n += d.push_acc(t, [0.0, 9.81 * r.sin(), 9.81 * r.cos()]).len();
            if t >= 3.0 && ((t - 3.0) / 0.55).fract() < 0.01 {
                d.push_step(t);
            }
        }
        n += d.finish().len();
        assert_eq!(n, 0);
    }
}
