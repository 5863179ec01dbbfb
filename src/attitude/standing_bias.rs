//! The gyroscope's bias while the walker stands holding the phone: the hand sways (rates
//! of ±0.1-0.3 rad/s) but does not turn the phone on the whole, so over several seconds
//! without walking the mean rate is the bias. Measured on the IPIN 2023 logfiles, whose
//! phones stand in a hand for 20-30 s before each walk with biases of 0.04-0.09 rad/s and
//! a sway too large for the still-period test ([`super::core`]: 0.035 rad/s). One-second
//! blocks: a block is calm when every axis's rate sd is under [`GYRO_SD`] and |a|'s under
//! [`ACC_SD`] (walking shakes |a| by 1-3 m/s²); after [`BLOCKS`] calm blocks in a row
//! whose mean rate is under [`MAX_BIAS`], the bias moves toward that mean by 1/[`BLOCKS`]
//! per block (all the way for the first stretch). A rate about a horizontal axis must not
//! have tilted the phone (gravity in the phone's frame stays put within [`MIN_TILT_RAD`],
//! or half the tilt the rate would make): a slow deliberate tilt is no bias. A slow turn
//! on the spot about the vertical looks like a bias: the cap bounds what it can teach.

use std::collections::VecDeque;

use nalgebra::Vector3;

/// Block length, s.
const BLOCK_S: f64 = 1.0;
/// Calm blocks in a row before the mean is taken (and the averaging time constant).
pub(crate) const BLOCKS: usize = 8;
/// Largest per-axis rate sd within a calm block, rad/s.
const GYRO_SD: f64 = 0.3;
/// Largest |a| sd within a calm block, m/s².
const ACC_SD: f64 = 0.4;
/// Largest mean rate taken as a bias, rad/s (7°/s).
const MAX_BIAS: f64 = 0.12;
/// A hand's sway tilts the phone by this much anyway, rad (3°).
const MIN_TILT_RAD: f64 = 0.05;

#[derive(Clone, Debug, Default)]
struct Block {
    t0: Option<f64>,
    n: f64,
    w: Vector3<f64>,
    w2: Vector3<f64>,
    na: f64,
    a: f64,
    a2: f64,
    /// Σa (the gravity direction).
    av: Vector3<f64>,
}

#[derive(Clone, Copy, Debug)]
struct Calm {
    mean: Vector3<f64>,
    gravity: Vector3<f64>,
}

#[derive(Clone, Debug, Default)]
pub(crate) struct StandingBias {
    block: Block,
    /// The last blocks' mean rates, when calm (`None`: not calm).
    recent: VecDeque<Option<Calm>>,
    /// Calm stretches taken so far.
    taken: usize,
}

impl StandingBias {
    /// An accelerometer sample, m/s², and its magnitude.
    pub(crate) fn acc(&mut self, a: &Vector3<f64>, norm: f64) {
        let b = &mut self.block;
        b.na += 1.0;
        b.a += norm;
        b.a2 += norm * norm;
        b.av += a;
    }

    /// A gap in the gyroscope: the blocks start afresh.
    pub(crate) fn reset(&mut self) {
        self.block = Block::default();
        self.recent.clear();
    }

    /// How far the bias moves toward a stretch's mean: all the way for the first (the
    /// bias is unknown), then a running mean over the last [`BLOCKS`].
    pub(crate) fn gain(&self) -> f64 {
        1.0 / self.taken.clamp(1, BLOCKS) as f64
    }

    /// A raw gyroscope sample at `t`; at the end of a block that completes a calm stretch,
    /// the stretch's mean rate (the bias to move toward).
    pub(crate) fn gyro(&mut self, t: f64, w: &Vector3<f64>) -> Option<Vector3<f64>> {
        let t0 = *self.block.t0.get_or_insert(t);
        let mut out = None;
        if t - t0 >= BLOCK_S {
            let b = std::mem::take(&mut self.block);
            out = self.close(b);
            self.block.t0 = Some(t);
        }
        let b = &mut self.block;
        b.n += 1.0;
        b.w += w;
        b.w2 += w.component_mul(w);
        out
    }

    fn close(&mut self, b: Block) -> Option<Vector3<f64>> {
        let calm = (b.n >= 10.0 && b.na >= 5.0).then(|| {
            let mean = b.w / b.n;
            let var = (b.w2 / b.n - mean.component_mul(&mean)).max();
            let ma = b.a / b.na;
            let va = b.a2 / b.na - ma * ma;
            (var < GYRO_SD * GYRO_SD && va < ACC_SD * ACC_SD).then_some(Calm {
                mean,
                gravity: b.av / b.na,
            })
        });
        self.recent.push_back(calm.flatten());
        if self.recent.len() > BLOCKS {
            self.recent.pop_front();
        }
        if self.recent.len() < BLOCKS {
            return None;
        }
        let calm: Option<Vec<Calm>> = self.recent.iter().copied().collect();
        let calm = calm?;
        let mean = calm.iter().map(|c| c.mean).sum::<Vector3<f64>>() / BLOCKS as f64;
        // A rate about a horizontal axis that gravity did not follow is a bias; one it
        // followed is the phone turning (about the vertical the two look alike).
        let (g0, g1) = (calm[0].gravity, calm[BLOCKS - 1].gravity);
        let turned = g0.angle(&g1);
        let span = (BLOCKS - 1) as f64 * BLOCK_S;
        let predicted = mean.cross(&g0.normalize()).norm() * span;
        let ok = mean.norm() < MAX_BIAS && turned <= (0.5 * predicted).max(MIN_TILT_RAD);
        self.taken += ok as usize;
        ok.then_some(mean)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 30 s at 100 Hz: `rate(t)` the true rotation rate (body), `gravity(t)` the
    /// accelerometer, the gyroscope reading the rate plus `bias`; the bias learnt (the
    /// last stretch's mean and how many were taken).
    fn run(
        bias: Vector3<f64>,
        rate: impl Fn(f64) -> Vector3<f64>,
        acc: impl Fn(f64) -> Vector3<f64>,
    ) -> (Option<Vector3<f64>>, usize) {
        let mut s = StandingBias::default();
        let mut last = None;
        for i in 0..3000 {
            let t = i as f64 * 0.01;
            let a = acc(t);
            s.acc(&a, a.norm());
            if let Some(m) = s.gyro(t, &(rate(t) + bias)) {
                last = Some(m);
            }
        }
        (last, s.taken)
    }

    #[test]
    fn a_swaying_hand_teaches_the_bias_a_tilt_or_a_walk_does_not() {
        let bias = Vector3::new(0.08, -0.05, 0.04);
        let tau = std::f64::consts::TAU;
        // Sway: ±0.15 rad/s about x at 1.3 Hz (a 1° wobble); gravity wobbles with it.
        let sway = |t: f64| Vector3::new(0.15 * (tau * 1.3 * t).sin(), 0.0, 0.0);
        let level = |t: f64| {
            let a = 0.15 / (tau * 1.3) * -(tau * 1.3 * t).cos();
            Vector3::new(0.0, 9.81 * a.sin(), 9.81 * a.cos())
        };
        let (m, taken) = run(bias, sway, level);
        let m = m.expect("learnt");
        assert!((m - bias).norm() < 0.01, "{m:?}");
        assert!(taken >= 10, "{taken}");
        // A slow tilt (0.08 rad/s about x, gravity following) is the phone turning.
        let tilt = |_t: f64| Vector3::new(0.08, 0.0, 0.0);
        let tilted = |t: f64| Vector3::new(0.0, 9.81 * (0.08 * t).sin(), 9.81 * (0.08 * t).cos());
        assert_eq!(run(Vector3::zeros(), tilt, tilted).1, 0);
        // Walking shakes |a|: never calm.
        let walk = |t: f64| Vector3::new(0.0, 0.0, 9.81 + 2.0 * (tau * 1.8 * t).sin());
        assert_eq!(run(bias, sway, walk).1, 0);
        // A turn faster than a bias can be: not taken either.
        let spin = |_t: f64| Vector3::new(0.0, 0.0, 0.3);
        assert_eq!(run(Vector3::zeros(), spin, level).1, 0);
    }
}
