//! Stairs from a barometer: the pressure changes by about 0.12 hPa per metre of height, so
//! a sustained change of ≥ 0.25 hPa (≈ 2 m) within 8 s, on the pressure smoothed over 2 s,
//! is a flight of stairs (or a lift): `stairs_up` when it falls, `stairs_down` when it
//! rises. One event per flight, at its middle; streaming.

use std::collections::VecDeque;

use super::Event;
use crate::signal::moving::MovingStats;

pub struct StairsDetector {
    smooth: MovingStats,
    window: VecDeque<(f64, f64)>,
    last_event: f64,
    pub min_hpa: f64,
    pub within_s: f64,
}

impl StairsDetector {
    /// `rate_hz`: the pressure stream's rate.
    pub fn new(rate_hz: f64) -> Self {
        StairsDetector {
            smooth: MovingStats::new((2.0 * rate_hz).round().max(1.0) as usize),
            window: VecDeque::new(),
            last_event: f64::NEG_INFINITY,
            min_hpa: 0.25,
            within_s: 8.0,
        }
    }

    /// One pressure sample (hPa).
    pub fn push(&mut self, t: f64, hpa: f64) -> Option<Event> {
        let (m, _) = self.smooth.push(hpa)?;
        self.window.push_back((t, m));
        while self.window.front().is_some_and(|w| t - w.0 > self.within_s) {
            self.window.pop_front();
        }
        if t - self.last_event < self.within_s {
            return None;
        }
        let &(t0, p0) = self.window.front()?;
        let d = m - p0;
        if d.abs() >= self.min_hpa {
            self.last_event = t;
            self.window.clear();
            let kind = if d < 0.0 { "stairs_up" } else { "stairs_down" };
            return Some(Event::new(
                0.5 * (t0 + t),
                kind,
                (d.abs() / 0.5).clamp(0.5, 1.0),
            ));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_floor_up_is_one_event_noise_is_none() {
        let mut d = StairsDetector::new(10.0);
        let mut out = vec![];
        for i in 0..1200 {
            let t = i as f64 / 10.0;
            // Up 3.5 m (0.42 hPa) between 50 and 60 s, noise ±0.03 hPa.
            let climb = ((t - 50.0) / 10.0).clamp(0.0, 1.0) * 0.42;
            let noise = 0.03 * ((i * 7919) % 13) as f64 / 13.0;
            out.extend(d.push(t, 1013.0 - climb + noise));
        }
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].kind, "stairs_up");
        assert!((out[0].t - 55.0).abs() < 6.0, "{:?}", out[0]);
    }
}
