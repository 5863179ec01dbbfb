//! Handling that is not walking: a gate on the gyroscope that keeps the step detector from
//! counting calibration waving, picking the phone up or fiddling with it as steps.
//!
//! Periodicity alone does not separate them: a figure-eight calibration wave has a rhythm of
//! 0.5–0.7 s like a walk. What does is the rotation. A walking phone rotates about one axis at
//! a time (the thigh's or the arm's swing, a turn about the vertical; in the hand hardly at
//! all), so of the rotation-rate second moment `C = mean(ω ωᵀ)` over the last seconds only
//! the largest eigenvalue is large. Waving and handling turn the phone about changing axes:
//! the second and third eigenvalues grow too. Measured as RMS rates (√eigenvalue) over 2 s
//! before each detected step: the six Inria walks (texting, swinging, front pocket, with and
//! without magnetic disturbance) reach 1.84 rad/s about the second axis and 1.09 rad/s about
//! the third at their 99th percentile, the IPIN 2023 walks 0.42 and 0.27; the IPIN logfiles'
//! calibration waving has medians of 2.9 and 1.9 rad/s. But the two overlap: a phone in a
//! trouser pocket through a fast 180° turn (sp-sw-har subject 6) passes 1.2 rad/s about the
//! third axis, and half the waving stays below 1.5. A step counts unless one of the two
//! exceeds its threshold; the defaults are set where real walks lose almost nothing.
//!
//! Streaming with bounded memory: the rates are summed in blocks of [`BLOCK_S`] on a fixed
//! grid, the last [`KEEP_S`] kept; the window before a step is the whole blocks inside it,
//! so the answer does not depend on how far the gyroscope has run ahead of the step.

use std::collections::VecDeque;

use nalgebra::Matrix3;

/// The blocks' length, s.
pub const BLOCK_S: f64 = 0.1;
/// How much of the past is kept, s: more than the detector's delay (its hold) plus the
/// window.
pub const KEEP_S: f64 = 20.0;

#[derive(Clone, Copy, Debug)]
struct Block {
    /// The block's index on the grid (start = index · BLOCK_S).
    k: i64,
    /// Σ ωωᵀ (xx, yy, zz, xy, xz, yz) and the sample count.
    s: [f64; 6],
    n: usize,
}

/// The gate (see the module docs). `window_s` the window before a step; `rate2`, `rate3`
/// the thresholds on the RMS rates about the second and third principal axes, rad/s (0 =
/// that test off).
#[derive(Clone, Debug)]
pub struct HandlingGate {
    window_s: f64,
    rate2: f64,
    rate3: f64,
    blocks: VecDeque<Block>,
}

impl HandlingGate {
    pub fn new(window_s: f64, rate2: f64, rate3: f64) -> Self {
        HandlingGate {
            window_s,
            rate2,
            rate3,
            blocks: VecDeque::new(),
        }
    }

    /// Whether the gate can ever close (a threshold is set).
    pub fn enabled(&self) -> bool {
        self.rate2 > 0.0 || self.rate3 > 0.0
    }

    /// One gyroscope sample, rad/s, in time order.
    pub fn push(&mut self, t: f64, w: [f64; 3]) {
        if !self.enabled() || !t.is_finite() || w.iter().any(|v| !v.is_finite()) {
            return;
        }
        let k = (t / BLOCK_S).floor() as i64;
        let sq = [
            w[0] * w[0],
            w[1] * w[1],
            w[2] * w[2],
            w[0] * w[1],
            w[0] * w[2],
            w[1] * w[2],
        ];
        match self.blocks.back_mut() {
            Some(b) if b.k == k => {
                for (a, v) in b.s.iter_mut().zip(sq) {
                    *a += v;
                }
                b.n += 1;
            }
            _ => self.blocks.push_back(Block { k, s: sq, n: 1 }),
        }
        let keep = (KEEP_S / BLOCK_S).ceil() as i64;
        while self.blocks.front().is_some_and(|b| b.k < k - keep) {
            self.blocks.pop_front();
        }
    }

    /// The RMS rotation rates about the three principal axes over the whole blocks within
    /// `window_s` before `t`, largest first; `None` without samples there.
    pub fn rates(&self, t: f64) -> Option<[f64; 3]> {
        // Blocks [k·B, (k+1)·B) with k·B ≥ t − window and (k+1)·B ≤ t.
        let last = (t / BLOCK_S).floor() as i64 - 1;
        let first = ((t - self.window_s) / BLOCK_S).ceil() as i64;
        let (mut s, mut n) = ([0.0; 6], 0usize);
        for b in self.blocks.iter().rev() {
            if b.k < first {
                break;
            }
            if b.k <= last {
                for (a, v) in s.iter_mut().zip(b.s) {
                    *a += v;
                }
                n += b.n;
            }
        }
        if n == 0 {
            return None;
        }
        let m = 1.0 / n as f64;
        let c = Matrix3::new(
            s[0], s[3], s[4], //
            s[3], s[1], s[5], //
            s[4], s[5], s[2],
        ) * m;
        let mut e: Vec<f64> = c
            .symmetric_eigenvalues()
            .iter()
            .map(|v| v.max(0.0).sqrt())
            .collect();
        e.sort_by(|a, b| b.total_cmp(a));
        Some([e[0], e[1], e[2]])
    }

    /// Whether the phone was being handled (not walked with) in the window before `t`.
    pub fn handling(&self, t: f64) -> bool {
        if !self.enabled() {
            return false;
        }
        self.rates(t).is_some_and(|[_, r2, r3]| {
            (self.rate2 > 0.0 && r2 > self.rate2) || (self.rate3 > 0.0 && r3 > self.rate3)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(g: &mut HandlingGate, secs: f64, w: impl Fn(f64) -> [f64; 3]) {
        let mut t = 0.0;
        while t < secs {
            g.push(t, w(t));
            t += 0.01;
        }
    }

    /// A swing about one axis (a leg or an arm, 2.5 rad/s RMS) is walking; the same rate
    /// about an axis that turns (a figure eight) is handling.
    #[test]
    fn one_axis_swings_pass_and_turning_axes_do_not() {
        let tau = std::f64::consts::TAU;
        let mut g = HandlingGate::new(2.0, 2.2, 1.2);
        feed(&mut g, 10.0, |t| [3.5 * (tau * 0.9 * t).sin(), 0.3, 0.1]);
        let r = g.rates(10.0).unwrap();
        assert!((r[0] - 3.5 / 2f64.sqrt()).abs() < 0.15, "{r:?}");
        assert!(r[2] < 0.15, "{r:?}");
        assert!(!g.handling(10.0));
        let mut g = HandlingGate::new(2.0, 2.2, 1.2);
        feed(&mut g, 10.0, |t| {
            let (a, b) = ((tau * 0.8 * t).sin(), (tau * 1.6 * t).sin());
            [4.0 * a, 4.0 * b, 2.5 * (a * b)]
        });
        let r = g.rates(10.0).unwrap();
        assert!(r[1] > 2.2, "{r:?}");
        assert!(g.handling(10.0));
        // Only the window before t counts; no samples there, no verdict.
        assert!(g.rates(-5.0).is_none());
        assert!(!HandlingGate::new(2.0, 0.0, 0.0).handling(10.0));
    }

    /// The answer at t is the same whether the gyroscope stopped at t or ran on (the
    /// streaming tracker's gyroscope is ahead of its steps), and memory stays bounded.
    #[test]
    fn the_verdict_does_not_depend_on_samples_after_it() {
        let w = |t: f64| [2.0 * t.sin(), 1.5 * (2.0 * t).cos(), 0.7];
        let mut a = HandlingGate::new(2.0, 2.2, 1.2);
        let mut b = a.clone();
        feed(&mut a, 5.037, w);
        feed(&mut b, 60.0, w);
        assert_eq!(a.rates(5.037), {
            let mut c = HandlingGate::new(2.0, 2.2, 1.2);
            feed(&mut c, 8.0, w);
            c.rates(5.037)
        });
        assert!(b.blocks.len() <= (KEEP_S / BLOCK_S) as usize + 2);
    }
}
