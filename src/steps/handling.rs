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
//! The opening seconds of a calibration wave are slower: the phone is rocked at a walking
//! rhythm, 0.6–0.9 rad/s about the third axis, below the rate tests and inside what pocket
//! walks reach. Two things a walk has and the rocking lacks (the [`SmoothTest`]): a steady
//! tilt, and heel strikes. The tilt stability `|Σa| / Σ|a|` over the window is 1 when
//! gravity keeps its direction in the phone's frame (median 0.99 in the hand, 0.94–0.96 in
//! a pocket) and falls as the phone turns over (0.67 median in the waving); the impact ratio,
//! the RMS of |a| in 4–12 Hz over its sd below 3 Hz, is what heel strikes put into the
//! magnitude (median 0.99 in the sp-sw-har pockets, 0.46 in the IPIN hands, 0.36 in the
//! waving). A step is refused when all three say handling: a third-axis rate above 0.5
//! rad/s, a tilt below 0.9 and a ratio below 0.5. A swinging arm, smooth and turning, keeps
//! its tilt. On the 25 IPIN logfiles this takes the steps before the walks from 371 to 148
//! (959 ungated) with the walks' 3826 kept; the six Inria walks lose 6 of 837 (4 in their
//! seconds), the sp-sw-har walks 2 more of 1518 (the last two of one recording).
//!
//! A handling episode lasts seconds, and between its refused steps some slip through. So the
//! detector (not this gate) holds: after the rate tests refuse a step, the steps of the next
//! 6 s are refused too, 2 s after the smooth test, and the hold ends early once the RMS rate
//! about the third axis over the window falls to 0.3 rad/s (a walk in the hand stays below
//! that; one that starts right after the handling loses its first 2 s, the window's
//! length). IPIN: 148 → 75 false steps; the walks' 3826 kept; Inria 6 more lost, sp-sw-har
//! 10 more (its fast pocket turns, where the rate tests fire).
//!
//! What still passed (70 false steps on the IPIN logfiles, most in a recording's first
//! 4 s) turns the phone to and fro about gravity, the rocking of a hand held level: the
//! rate about the mean acceleration's direction has a median sd of 1.5 rad/s over the
//! window, 0.94 of its RMS (no net turn), and the principal rotation axis lies within 16°
//! of gravity (|cos| 0.96). The yaw test ([`YawTest`]) refuses a step when that sd exceeds
//! 0.8 rad/s, its share 0.95, the axis's |cos| 0.8, and the impact ratio is below the smooth
//! test's. A walk turns the phone about gravity too, but one way (a turn's share is lower:
//! the IPIN walks' turns reach sd 1.4 rad/s at shares below 0.95), and a swinging arm or a
//! thigh about a horizontal axis (median |cos| 0.25 in the Inria swinging walks). IPIN: 75
//! → 34 false steps (at most 4 a logfile); not one step lost of the 14 824 of the IPIN
//! walks (3826), the Inria (875) and sp-sw-har (1506) recordings and the 125 ILC traces
//! (8617). pdr's simulated walks, whose |a| has no impacts, lose 40 of 7778, at the turns
//! into doors.
//!
//! 29 of those 34 came in a recording's first 2.3 s, where the window before a step is
//! shorter than 2 s: the handling that opens a recording had not shown itself yet. So the
//! detector judges a step whose window would begin before the first gyroscope sample on the
//! gate's first full window instead (the first 2 s; such steps wait until then, at most the
//! window's length). IPIN: 34 → 12 false steps (at most 4 a logfile, T01 repetition 02,
//! whose first 2 s have heel strikes); the real recordings keep every step (ILC 8617,
//! sp-sw-har 1506; the Inria walks gain 3, NoDist Swinging 164 → 167, a hold no longer
//! started in its first second), the magnetometer calibration recordings lose 4 of 20.
//! Those first steps must also pass the window a second after the first full one (the
//! detector's `handling_first_look_s`; T01 repetition 02's first 2 s look like walking, the
//! waving follows): 12 → 5, at most 2 a logfile, no real step lost.
//!
//! Streaming with bounded memory: the rates, accelerations and band powers are summed in blocks of [`BLOCK_S`] on a fixed
//! grid, the last [`KEEP_S`] kept; the window before a step is the whole blocks inside it,
//! so the answer does not depend on how far the gyroscope has run ahead of the step.

use std::collections::VecDeque;

use nalgebra::Matrix3;

use crate::signal::{Butterworth, SosFilter};

/// The blocks' length, s.
pub const BLOCK_S: f64 = 0.1;
/// How much of the past is kept, s: more than the detector's delay (its hold) plus the
/// window.
pub const KEEP_S: f64 = 20.0;

#[derive(Clone, Copy, Debug, Default)]
struct Block {
    /// The block's index on the grid (start = index · BLOCK_S).
    k: i64,
    /// Σ ωωᵀ (xx, yy, zz, xy, xz, yz), Σ ω and the gyroscope's sample count.
    s: [f64; 6],
    m: [f64; 3],
    n: usize,
    /// Σ a, Σ |a| and the accelerometer's sample count.
    a: [f64; 4],
    na: usize,
    /// Σ and Σ² of the magnitude's impact band and of its gait band, and their count.
    band: [f64; 4],
    nb: usize,
}

impl Block {
    /// Adds another block's sums (a window's sums are a block's, `k` unused).
    fn add(&mut self, o: &Block) {
        for (a, v) in self.s.iter_mut().zip(o.s) {
            *a += v;
        }
        for (a, v) in self.m.iter_mut().zip(o.m) {
            *a += v;
        }
        for (a, v) in self.a.iter_mut().zip(o.a) {
            *a += v;
        }
        for (a, v) in self.band.iter_mut().zip(o.band) {
            *a += v;
        }
        self.n += o.n;
        self.na += o.na;
        self.nb += o.nb;
    }
}

/// The smooth-handling test: a step does not count when, over the window, the RMS rate
/// about the third principal axis exceeds `rate3` (rad/s), the tilt stability `|Σa| / Σ|a|`
/// is below `tilt` and the impact ratio (RMS of |a| in 4–12 Hz over RMS in the gait band,
/// below 3 Hz) is below `ratio`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothTest {
    pub rate3: f64,
    pub tilt: f64,
    pub ratio: f64,
}

/// The yaw-waving test: a step does not count when, over the window, the rotation rate
/// about gravity's direction oscillates with an sd above `sd` (rad/s), that oscillation is
/// more than `share` of its RMS (no net turn), the principal rotation axis is within
/// acos(`axis`) of gravity, and the smooth test's impact ratio says no heel strikes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YawTest {
    pub sd: f64,
    pub share: f64,
    pub axis: f64,
}

/// The gate (see the module docs). `window_s` the window before a step; `rate2`, `rate3`
/// the thresholds on the RMS rates about the second and third principal axes, rad/s (0 =
/// that test off); `smooth` the test for slow, smooth handling.
#[derive(Clone, Debug)]
pub struct HandlingGate {
    window_s: f64,
    rate2: f64,
    rate3: f64,
    smooth: Option<SmoothTest>,
    yaw: Option<YawTest>,
    /// |a| on the detector's uniform grid through 12 Hz low-pass, 4 Hz high-pass (the
    /// impacts), and through the 3 Hz low-pass (the gait band).
    impact: Option<(SosFilter, SosFilter, SosFilter)>,
    settled: bool,
    blocks: VecDeque<Block>,
}

impl HandlingGate {
    pub fn new(window_s: f64, rate2: f64, rate3: f64) -> Self {
        HandlingGate {
            window_s,
            rate2,
            rate3,
            smooth: None,
            yaw: None,
            impact: None,
            settled: false,
            blocks: VecDeque::new(),
        }
    }

    /// Adds the smooth-handling test, with |a| pushed at `rate_hz` ([`Self::push_magnitude`]).
    pub fn with_smooth(mut self, test: SmoothTest, rate_hz: f64) -> Self {
        if test.rate3 > 0.0 {
            // Below Nyquist at any grid the detector allows.
            let hi = 12f64.min(0.4 * rate_hz);
            let lo = 4f64.min(0.5 * hi);
            self.impact = Some((
                Butterworth::lowpass(4, hi, rate_hz).filter(),
                Butterworth::highpass(2, lo, rate_hz).filter(),
                Butterworth::lowpass(4, 3f64.min(0.3 * rate_hz), rate_hz).filter(),
            ));
            self.smooth = Some(test);
        }
        self
    }

    /// Adds the yaw-waving test (it needs the smooth test, for the tilt's and the impact
    /// ratio's sums; without one it stays off).
    pub fn with_yaw(mut self, test: YawTest) -> Self {
        if test.sd > 0.0 && self.smooth.is_some() {
            self.yaw = Some(test);
        }
        self
    }

    /// Whether the gate can ever close (a threshold is set).
    pub fn enabled(&self) -> bool {
        self.rate2 > 0.0 || self.rate3 > 0.0 || self.smooth.is_some()
    }

    /// The block of grid index `k`, made if missing (the streams arrive nearly in time
    /// order, so it is at or near the back); old blocks are dropped, and a sample older
    /// than what is kept (a stream that lags the others across a gap) is `None`.
    fn block(&mut self, k: i64) -> Option<&mut Block> {
        let keep = (KEEP_S / BLOCK_S).ceil() as i64;
        if self.blocks.back().is_some_and(|b| k < b.k - keep) {
            return None;
        }
        let mut i = self.blocks.len();
        while i > 0 && self.blocks[i - 1].k > k {
            i -= 1;
        }
        if i == 0 || self.blocks[i - 1].k != k {
            self.blocks.insert(
                i,
                Block {
                    k,
                    ..Block::default()
                },
            );
            i += 1;
            // The new block is within `keep` of the newest, so it stays.
            let newest = self.blocks.back().map_or(k, |b| b.k);
            while self.blocks.front().is_some_and(|b| b.k < newest - keep) {
                self.blocks.pop_front();
                i -= 1;
            }
        }
        self.blocks.get_mut(i - 1)
    }

    /// One gyroscope sample, rad/s, in time order.
    pub fn push(&mut self, t: f64, w: [f64; 3]) {
        if !self.enabled() || !t.is_finite() || w.iter().any(|v| !v.is_finite()) {
            return;
        }
        let sq = [
            w[0] * w[0],
            w[1] * w[1],
            w[2] * w[2],
            w[0] * w[1],
            w[0] * w[2],
            w[1] * w[2],
        ];
        let Some(b) = self.block((t / BLOCK_S).floor() as i64) else {
            return;
        };
        for (a, v) in b.s.iter_mut().zip(sq) {
            *a += v;
        }
        for (a, v) in b.m.iter_mut().zip(w) {
            *a += v;
        }
        b.n += 1;
    }

    /// One accelerometer sample, m/s² with gravity, in time order (for the tilt).
    pub fn push_accel(&mut self, t: f64, a: [f64; 3]) {
        if self.smooth.is_none() || !t.is_finite() || a.iter().any(|v| !v.is_finite()) {
            return;
        }
        let m = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let Some(b) = self.block((t / BLOCK_S).floor() as i64) else {
            return;
        };
        for (s, v) in b.a.iter_mut().zip([a[0], a[1], a[2], m]) {
            *s += v;
        }
        b.na += 1;
    }

    /// |a| on the detector's uniform grid, in time order (for the impact ratio).
    pub fn push_magnitude(&mut self, t: f64, m: f64) {
        let Some((lp, hp, gait)) = self.impact.as_mut() else {
            return;
        };
        if !t.is_finite() || !m.is_finite() {
            return;
        }
        if !self.settled {
            lp.settle(m);
            hp.settle(m);
            gait.settle(m);
            self.settled = true;
        }
        let h = hp.push(lp.push(m));
        let g = gait.push(m);
        let Some(b) = self.block((t / BLOCK_S).floor() as i64) else {
            return;
        };
        for (s, v) in b.band.iter_mut().zip([h, h * h, g, g * g]) {
            *s += v;
        }
        b.nb += 1;
    }

    /// The sums over the whole blocks within `window_s` before `t`.
    fn window(&self, t: f64) -> Block {
        // Blocks [k·B, (k+1)·B) with k·B ≥ t − window and (k+1)·B ≤ t.
        let last = (t / BLOCK_S).floor() as i64 - 1;
        let first = ((t - self.window_s) / BLOCK_S).ceil() as i64;
        let mut w = Block::default();
        for b in self.blocks.iter().rev() {
            if b.k < first {
                break;
            }
            if b.k <= last {
                w.add(b);
            }
        }
        w
    }

    /// The rotation rate's second moment `C = mean(ω ωᵀ)` over the window's samples.
    fn moment_of(w: &Block) -> Option<Matrix3<f64>> {
        if w.n == 0 {
            return None;
        }
        let s = w.s;
        Some(
            Matrix3::new(
                s[0], s[3], s[4], //
                s[3], s[1], s[5], //
                s[4], s[5], s[2],
            ) / w.n as f64,
        )
    }

    fn rates_of(w: &Block) -> Option<[f64; 3]> {
        let c = Self::moment_of(w)?;
        let mut e: Vec<f64> = c
            .symmetric_eigenvalues()
            .iter()
            .map(|v| v.max(0.0).sqrt())
            .collect();
        e.sort_by(|a, b| b.total_cmp(a));
        Some([e[0], e[1], e[2]])
    }

    /// The RMS rotation rates about the three principal axes over the whole blocks within
    /// `window_s` before `t`, largest first; `None` without samples there.
    pub fn rates(&self, t: f64) -> Option<[f64; 3]> {
        Self::rates_of(&self.window(t))
    }

    /// The tilt stability `|Σa| / Σ|a|` over the window before `t` (1: the phone's tilt
    /// did not change; lower the more gravity turned in the phone's frame).
    pub fn tilt(&self, t: f64) -> Option<f64> {
        Self::tilt_of(&self.window(t))
    }

    fn tilt_of(w: &Block) -> Option<f64> {
        (w.na > 0 && w.a[3] > 0.0)
            .then(|| w.a[..3].iter().map(|v| v * v).sum::<f64>().sqrt() / w.a[3])
    }

    /// The impact ratio over the window before `t`: the RMS of |a| in the 4–12 Hz band
    /// (heel strikes) over its standard deviation below 3 Hz (the gait's sway).
    pub fn impact_ratio(&self, t: f64) -> Option<f64> {
        Self::ratio_of(&self.window(t))
    }

    fn ratio_of(w: &Block) -> Option<f64> {
        if w.nb < 2 {
            return None;
        }
        let n = w.nb as f64;
        let sd = |s: f64, s2: f64| (s2 / n - (s / n).powi(2)).max(0.0).sqrt();
        let gait = sd(w.band[2], w.band[3]);
        (gait > 0.0).then(|| sd(w.band[0], w.band[1]) / gait)
    }

    /// The rotation about gravity over the window before `t`: the sd of the rate about the
    /// mean acceleration's direction, that sd's share of its RMS, and |cos| of the angle
    /// between the principal rotation axis and that direction; `None` without samples.
    pub fn yaw(&self, t: f64) -> Option<[f64; 3]> {
        Self::yaw_of(&self.window(t))
    }

    fn yaw_of(w: &Block) -> Option<[f64; 3]> {
        if w.na == 0 {
            return None;
        }
        let c = Self::moment_of(w)?;
        let g = nalgebra::Vector3::new(w.a[0], w.a[1], w.a[2]).try_normalize(1e-9)?;
        let mean = nalgebra::Vector3::new(w.m[0], w.m[1], w.m[2]) / w.n as f64;
        // E[(ω·g)²] and E[ω·g]: the rate about gravity's RMS and mean.
        let ms = g.dot(&(c * g)).max(0.0);
        let sd = (ms - mean.dot(&g).powi(2)).max(0.0).sqrt();
        let share = if ms > 0.0 { sd / ms.sqrt() } else { 0.0 };
        let eig = c.symmetric_eigen();
        let top = eig.eigenvalues.imax();
        let axis = eig.eigenvectors.column(top).dot(&g).abs();
        Some([sd, share, axis])
    }

    /// Whether the rate tests alone refuse at `t` (surer than the smooth test: they never
    /// fire on the walks measured but in the fastest pocket turns).
    pub fn strong(&self, t: f64) -> bool {
        self.enabled() && self.rate_test(&self.window(t))
    }

    fn rate_test(&self, w: &Block) -> bool {
        Self::rates_of(w).is_some_and(|[_, r2, r3]| {
            (self.rate2 > 0.0 && r2 > self.rate2) || (self.rate3 > 0.0 && r3 > self.rate3)
        })
    }

    /// Whether the phone was being handled (not walked with) in the window before `t`.
    pub fn handling(&self, t: f64) -> bool {
        if !self.enabled() {
            return false;
        }
        let w = self.window(t);
        let Some([_, _, r3]) = Self::rates_of(&w) else {
            return false;
        };
        if self.rate_test(&w) {
            return true;
        }
        let Some(sm) = self.smooth else {
            return false;
        };
        let Some(ratio) = Self::ratio_of(&w) else {
            return false;
        };
        if ratio >= sm.ratio {
            return false;
        }
        if r3 > sm.rate3 && Self::tilt_of(&w).is_some_and(|tilt| tilt < sm.tilt) {
            return true;
        }
        self.yaw.is_some_and(|y| {
            Self::yaw_of(&w)
                .is_some_and(|[sd, share, axis]| sd > y.sd && share > y.share && axis > y.axis)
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

    /// Slow rocking at a walking rhythm (the opening of a calibration wave): rates below the
    /// rate tests, but gravity turns in the phone's frame and |a| has no impacts. The same
    /// rotation with heel strikes in |a| (a phone in a pocket) is walking, and so is the
    /// rocking with a steady tilt.
    #[test]
    fn smooth_rocking_is_handling_and_walking_with_impacts_is_not() {
        let tau = std::f64::consts::TAU;
        let test = SmoothTest {
            rate3: 0.5,
            tilt: 0.9,
            ratio: 0.5,
        };
        let run = |tilt_amp: f64, impacts: f64| {
            let mut g = HandlingGate::new(2.0, 2.6, 1.5).with_smooth(test, 100.0);
            for i in 0..1000 {
                let t = i as f64 * 0.01;
                let w = [
                    2.5 * (tau * 0.8 * t).sin(),
                    1.5 * (tau * 1.1 * t).sin(),
                    0.9 * (tau * 0.5 * t).sin(),
                ];
                let th = tilt_amp * (tau * 0.8 * t).sin();
                // A heel strike every 0.55 s: a 20 ms pulse.
                let ph = (t % 0.55) - 0.1;
                let m = 9.81 * (1.0 + 0.3 * (tau * 1.6 * t).sin())
                    + impacts * (-(ph * ph) / (2.0 * 0.02 * 0.02)).exp();
                g.push(t, w);
                g.push_accel(t, [0.0, m * th.sin(), m * th.cos()]);
                g.push_magnitude(t, m);
            }
            let r = g.rates(10.0).unwrap();
            assert!(r[1] < 2.6 && r[2] < 1.5 && r[2] > 0.5, "{r:?}");
            (
                g.handling(10.0),
                g.tilt(10.0).unwrap(),
                g.impact_ratio(10.0).unwrap(),
            )
        };
        let (rocking, tilt, ratio) = run(0.8, 0.0);
        assert!(rocking, "tilt {tilt}, ratio {ratio}");
        assert!((tilt - 0.846).abs() < 0.03, "{tilt}");
        // The 2nd-order high-pass passes (1.6 / 4)² of the 1.6 Hz sway.
        assert!(ratio < 0.25, "{ratio}");
        let (pocket, _, ratio) = run(0.8, 15.0);
        assert!(!pocket, "ratio {ratio}");
        assert!(ratio > 0.5, "{ratio}");
        let (steady, tilt, _) = run(0.2, 0.0);
        assert!(!steady, "tilt {tilt}");
        // Off without the test, and without accelerometer samples no verdict of its own.
        let mut g = HandlingGate::new(2.0, 2.6, 1.5);
        for i in 0..300 {
            g.push(i as f64 * 0.01, [2.5, 0.9, 0.7]);
        }
        assert!(!g.handling(3.0) && g.tilt(3.0).is_none());
    }

    /// Yawing the phone to and fro about gravity at a walking rhythm without heel strikes
    /// (the IPIN waving that passes the other tests) is handling; the same rotation about a
    /// horizontal axis (a swinging arm), a turn about gravity, and the yawing with heel
    /// strikes are walking.
    #[test]
    fn yawing_about_gravity_is_handling_and_turns_and_swings_are_not() {
        let tau = std::f64::consts::TAU;
        let smooth = SmoothTest {
            rate3: 0.5,
            tilt: 0.9,
            ratio: 0.5,
        };
        let yaw = YawTest {
            sd: 0.8,
            share: 0.95,
            axis: 0.8,
        };
        // `rate(t)` about the unit `axis` in the phone's frame, gravity along z.
        let run = |axis: [f64; 3], rate: &dyn Fn(f64) -> f64, impacts: f64| {
            let mut g = HandlingGate::new(2.0, 2.6, 1.5)
                .with_smooth(smooth, 100.0)
                .with_yaw(yaw);
            for i in 0..1000 {
                let t = i as f64 * 0.01;
                let r = rate(t);
                let ph = (t % 0.55) - 0.1;
                let m = 9.81 * (1.0 + 0.1 * (tau * 1.8 * t).sin())
                    + impacts * (-(ph * ph) / (2.0 * 0.02 * 0.02)).exp();
                g.push(t, [r * axis[0] + 0.1, r * axis[1] + 0.05, r * axis[2]]);
                g.push_accel(t, [0.0, 0.0, m]);
                g.push_magnitude(t, m);
            }
            (g.handling(10.0), g.yaw(10.0).unwrap())
        };
        let wave = |t: f64| 2.0 * (tau * 0.9 * t).sin();
        let (waving, [sd, share, axis]) = run([0.0, 0.0, 1.0], &wave, 0.0);
        assert!(waving, "sd {sd} share {share} axis {axis}");
        assert!((sd - 2.0 / 2f64.sqrt()).abs() < 0.05 && share > 0.99 && axis > 0.99);
        let (swing, [.., axis]) = run([1.0, 0.0, 0.0], &wave, 0.0);
        assert!(!swing && axis < 0.1, "axis {axis}");
        // A 90° turn in the last second of the window: a mean rate, a share of 0.7.
        let turn = |t: f64| if t > 9.0 { tau / 4.0 } else { 0.0 };
        let (turning, [sd, share, _]) = run([0.0, 0.0, 1.0], &turn, 0.0);
        assert!(!turning && share < 0.75, "sd {sd} share {share}");
        let (strikes, _) = run([0.0, 0.0, 1.0], &wave, 15.0);
        assert!(!strikes);
        // Off without the smooth test (no tilt or impact sums to go by).
        let g = HandlingGate::new(2.0, 2.6, 1.5).with_yaw(yaw);
        assert!(g.yaw.is_none());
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
