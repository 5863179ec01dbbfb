//! Door openings from the wrist: while the walker stands (a still period of the phone, see
//! [`super::still`]), the hand reaches, turns a handle or pushes, and returns: the wrist's
//! gyroscope turns through a large angle although the body does not move. Rule: within a
//! still period (± 0.3 s), the wrist rotates by ≥ 120° in all beyond the body's own turning
//! (∫ max(0, |ω_wrist| − |ω_phone|) dt) with a peak rate ≥ 1.5 rad/s; the event's time is the rotation-weighted centre of the period.
//! Streaming: wrist samples go in as they come; each still period is judged when it ends.

use std::collections::VecDeque;

use super::Event;

pub struct DoorDetector {
    /// (t on the phone's clock, |ω| rad/s) of the last seconds.
    wrist: VecDeque<(f64, f64)>,
    /// The phone's |ω| likewise: the body's own turns, which the wrist feels too.
    body: VecDeque<(f64, f64)>,
    pub min_angle_deg: f64,
    pub min_peak: f64,
}

impl Default for DoorDetector {
    fn default() -> Self {
        DoorDetector {
            wrist: VecDeque::new(),
            body: VecDeque::new(),
            min_angle_deg: 120.0,
            min_peak: 1.5,
        }
    }
}

impl DoorDetector {
    /// One wrist gyroscope sample at `t` (already on the phone's clock).
    pub fn push_wrist(&mut self, t: f64, w: [f64; 3]) {
        self.wrist
            .push_back((t, (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()));
        // Still periods longer than a minute are not door openings.
        while self.wrist.front().is_some_and(|s| t - s.0 > 60.0) {
            self.wrist.pop_front();
        }
    }

    /// One phone gyroscope sample (the body's rotation, subtracted from the wrist's).
    pub fn push_body(&mut self, t: f64, w: [f64; 3]) {
        self.body
            .push_back((t, (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()));
        while self.body.front().is_some_and(|s| t - s.0 > 60.0) {
            self.body.pop_front();
        }
    }

    /// The body's |ω| at `t` (nearest sample; 0 without a phone gyroscope).
    fn body_at(&self, t: f64) -> f64 {
        let i = self.body.partition_point(|s| s.0 < t);
        [i.checked_sub(1), Some(i)]
            .into_iter()
            .flatten()
            .filter_map(|j| self.body.get(j))
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
            .map(|s| s.1)
            .unwrap_or(0.0)
    }

    /// A still period [a, b] has ended: was a door opened in it?
    pub fn judge(&mut self, a: f64, b: f64) -> Option<Event> {
        let (lo, hi) = (a - 0.3, b + 0.3);
        let (mut angle, mut peak, mut tw, mut prev) = (0.0, 0.0f64, 0.0, None::<f64>);
        for &(t, w) in self.wrist.iter().filter(|s| (lo..=hi).contains(&s.0)) {
            // Turning on the spot moves wrist and phone alike: count what the wrist adds.
            let w = (w - self.body_at(t)).max(0.0);
            if let Some(p) = prev {
                let dt = (t - p).min(0.1);
                angle += w * dt;
                tw += w * dt * t;
            }
            peak = peak.max(w);
            prev = Some(t);
        }
        if angle.to_degrees() >= self.min_angle_deg && peak >= self.min_peak {
            let confidence = (angle.to_degrees() / 200.0).clamp(0.5, 1.0);
            return Some(Event::new(tw / angle, "door", confidence));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_handle_turn_in_a_pause_is_a_door_stillness_alone_is_not() {
        let mut d = DoorDetector::default();
        for i in 0..500 {
            let t = i as f64 / 50.0;
            // Reach (3.8 rad/s peak) at 2.2–2.7 s, twist 2.7–3.3, return 3.6–4.1.
            let bump = |a: f64, len: f64, peak: f64| {
                if (a..a + len).contains(&t) {
                    peak * (std::f64::consts::PI * (t - a) / len).sin()
                } else {
                    0.0
                }
            };
            let w = bump(2.2, 0.5, 3.8) + bump(2.7, 0.6, 4.0) + bump(3.6, 0.5, 3.8);
            d.push_wrist(t, [w, 0.01, 0.0]);
        }
        let e = d.judge(2.0, 4.3).expect("a door");
        assert!((e.t - 3.1).abs() < 0.5, "{e:?}");
        assert!(d.judge(6.0, 9.0).is_none(), "standing still is no door");
    }
}
