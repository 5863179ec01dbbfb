//! Standing still: no step and low motion for at least `min_s` (1 s): the phone's
//! acceleration magnitude varies by less than `max_std` (0.25 m/s²) over 0.5 s. Emits one
//! event per still period, at its start, once it has lasted `min_s`; streaming, with a
//! 50 Hz input (see [`fn@super::detect`]).

use super::Event;
use crate::signal::moving::MovingStats;

pub struct StillDetector {
    stats: MovingStats,
    rate: f64,
    max_std: f64,
    min_s: f64,
    start: Option<f64>,
    emitted: bool,
    last_step: f64,
    /// Still periods found so far (start, end), the last possibly open.
    pub periods: Vec<(f64, f64)>,
    closed: Option<(f64, f64)>,
}

impl StillDetector {
    pub fn new(rate_hz: f64) -> Self {
        StillDetector {
            stats: MovingStats::new((0.5 * rate_hz).round().max(2.0) as usize),
            rate: rate_hz,
            max_std: 0.25,
            min_s: 1.0,
            start: None,
            emitted: false,
            last_step: f64::NEG_INFINITY,
            periods: Vec::new(),
            closed: None,
        }
    }

    /// The thresholds: acceleration-magnitude std below `max_std` (m/s²) for `min_s`.
    pub fn with_thresholds(mut self, max_std: f64, min_s: f64) -> Self {
        self.max_std = max_std;
        self.min_s = min_s;
        self
    }

    /// A still period (of at least `min_s`) that has just ended, once.
    pub fn take_closed(&mut self) -> Option<(f64, f64)> {
        self.closed.take()
    }

    /// The end of the stream: an open still period ends here.
    pub fn finish(&mut self) -> Option<(f64, f64)> {
        if self.start.take().is_some() && self.emitted {
            return self.periods.last().copied();
        }
        self.closed.take()
    }

    /// A detected step at `t` (steps end stillness).
    pub fn step(&mut self, t: f64) {
        self.last_step = self.last_step.max(t);
    }

    /// One sample of |acceleration| (m/s²) at `t`.
    pub fn push(&mut self, t: f64, magnitude: f64) -> Option<Event> {
        let (_, sd) = self.stats.push(magnitude)?;
        // The window's samples span the last 0.5 s: stillness began at its oldest sample
        // (count - 1 intervals back, so never before the recording's first sample).
        let window = (self.stats.count() - 1) as f64 / self.rate;
        let still = sd < self.max_std && t - self.last_step > window;
        match (still, self.start) {
            (true, None) => {
                self.start = Some(t - window);
                self.emitted = false;
                None
            }
            (true, Some(s)) => {
                if let Some(p) = self.periods.last_mut().filter(|p| p.0 == s) {
                    p.1 = t;
                }
                if !self.emitted && t - s >= self.min_s {
                    self.emitted = true;
                    self.periods.push((s, t));
                    let confidence = (1.0 - sd / self.max_std).clamp(0.5, 1.0);
                    return Some(Event::new(s, "still", confidence));
                }
                None
            }
            (false, start) => {
                if start.is_some() && self.emitted {
                    self.closed = self.periods.last().copied();
                }
                self.start = None;
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stillness_from_the_first_sample_starts_there_not_before() {
        let mut d = StillDetector::new(50.0);
        let mut out = Vec::new();
        for i in 0..200 {
            out.extend(d.push(i as f64 / 50.0, 9.81));
        }
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].t, 0.0, "{:?}", out[0]);
    }

    #[test]
    fn finds_a_pause_between_walking() {
        let mut d = StillDetector::new(50.0);
        let mut out = vec![];
        for i in 0..1000 {
            let t = i as f64 / 50.0;
            // Walking 0..5 s and 8..20 s (1.8 Hz bounce), standing 5..8 s.
            let walking = !(5.0..8.0).contains(&t);
            if walking && i % 28 == 0 {
                d.step(t);
            }
            let m = 9.81
                + if walking {
                    2.5 * (std::f64::consts::TAU * 1.8 * t).cos()
                } else {
                    0.0
                };
            out.extend(d.push(t, m));
        }
        assert_eq!(out.len(), 1, "{out:?}");
        assert!((out[0].t - 5.0).abs() < 0.8, "{:?}", out[0]);
        assert_eq!(d.periods.len(), 1);
        assert!((d.periods[0].1 - 8.0).abs() < 0.5, "{:?}", d.periods);
    }
}
