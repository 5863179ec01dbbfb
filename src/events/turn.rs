//! Sharp turns: the walking heading changes by at least 60° within 2 s (a map can match
//! them against corners). Input: per-step headings (azimuth, rad); one event per turn, at
//! the middle of the change; streaming.

use std::collections::VecDeque;

use super::Event;

pub struct TurnDetector {
    window: VecDeque<(f64, f64)>,
    unwrapped: Option<f64>,
    last_event: f64,
    pub min_deg: f64,
    pub within_s: f64,
}

impl Default for TurnDetector {
    fn default() -> Self {
        TurnDetector {
            window: VecDeque::new(),
            unwrapped: None,
            last_event: f64::NEG_INFINITY,
            min_deg: 60.0,
            within_s: 2.0,
        }
    }
}

impl TurnDetector {
    /// The heading of a step at `t`.
    pub fn push(&mut self, t: f64, heading: f64) -> Option<Event> {
        let h = match self.unwrapped {
            Some(prev) => {
                let d = heading - prev;
                prev + d.sin().atan2(d.cos())
            }
            None => heading,
        };
        self.unwrapped = Some(h);
        self.window.push_back((t, h));
        while self.window.front().is_some_and(|w| t - w.0 > self.within_s) {
            self.window.pop_front();
        }
        if t - self.last_event < self.within_s {
            return None;
        }
        let (t0, h0) = *self
            .window
            .iter()
            .max_by(|a, b| (a.1 - h).abs().total_cmp(&(b.1 - h).abs()))?;
        let turn = (h - h0).abs().to_degrees();
        if turn >= self.min_deg {
            self.last_event = t;
            self.window.clear();
            let kind = if h > h0 { "turn_right" } else { "turn_left" };
            return Some(Event::new(
                0.5 * (t0 + t),
                kind,
                (turn / 90.0).clamp(0.5, 1.0),
            ));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_event_per_sharp_turn_none_for_a_slow_one() {
        let mut d = TurnDetector::default();
        let mut out = vec![];
        let mut h: f64 = 0.0;
        for i in 0..200 {
            let t = i as f64 * 0.55;
            // A 90° right turn over 3 steps at 20 s; a slow 90° left drift over 60-100 s.
            if (20.0..21.7).contains(&t) {
                h += 30f64.to_radians();
            }
            if (60.0..100.0).contains(&t) {
                h -= 90f64.to_radians() / 73.0;
            }
            out.extend(d.push(t, h));
        }
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].kind, "turn_right");
        assert!((out[0].t - 20.7).abs() < 1.0);
    }
}
