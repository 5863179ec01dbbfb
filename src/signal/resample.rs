//! Resampling irregular sensor timestamps to a uniform grid by linear interpolation.
//!
//! Phones deliver 50–400 Hz with jitter, repeated rows and gaps. The grid starts at the
//! first input timestamp (`t0 + k / rate`), so outputs stay on the recording's clock.
//! Samples with equal timestamps are averaged; a sample earlier than the previous one is
//! dropped and counted (readers already reject such files, so this only guards misuse).
//! Gaps up to [`MAX_BRIDGE_S`] are bridged linearly; a longer gap (a logger paused, a
//! corrupt timestamp) is a break: the grid restarts at the sample after it instead of
//! filling the gap sample by sample, so a gap costs nothing, however long. Callers that care
//! look at [`Resampler::largest_gap`] and [`Resampler::breaks`].

/// The longest gap bridged by interpolation, s.
pub const MAX_BRIDGE_S: f64 = 5.0;

/// Streaming linear resampler for `N`-dimensional samples.
#[derive(Clone, Debug)]
pub struct Resampler<const N: usize> {
    rate: f64,
    t0: Option<f64>,
    /// Index of the next grid point to emit.
    k: u64,
    prev: Option<(f64, [f64; N], u32)>,
    dropped: usize,
    largest_gap: f64,
    breaks: usize,
}

impl<const N: usize> Resampler<N> {
    /// `rate_hz` must be positive and finite.
    pub fn new(rate_hz: f64) -> Self {
        assert!(
            rate_hz.is_finite() && rate_hz > 0.0,
            "rate must be positive"
        );
        Resampler {
            rate: rate_hz,
            t0: None,
            k: 0,
            prev: None,
            dropped: 0,
            largest_gap: 0.0,
            breaks: 0,
        }
    }

    fn grid(&self, k: u64) -> f64 {
        self.t0.unwrap_or(0.0) + k as f64 / self.rate
    }

    /// Feeds one sample; appends every grid sample that is now determined to `out`.
    pub fn push(&mut self, t: f64, x: [f64; N], out: &mut Vec<(f64, [f64; N])>) {
        let Some((tp, xp, n)) = self.prev else {
            self.t0 = Some(t);
            self.prev = Some((t, x, 1));
            return;
        };
        if t < tp || !t.is_finite() {
            self.dropped += 1;
            return;
        }
        if t == tp {
            // Duplicate timestamp: running mean of the values.
            let mut m = xp;
            for i in 0..N {
                m[i] += (x[i] - m[i]) / (n + 1) as f64;
            }
            self.prev = Some((tp, m, n + 1));
            return;
        }
        self.largest_gap = self.largest_gap.max(t - tp);
        if t - tp > MAX_BRIDGE_S {
            // A break: flush the grid point at the last sample if it falls there, then
            // restart the grid at this sample.
            self.finish(out);
            self.breaks += 1;
            self.t0 = Some(t);
            self.k = 0;
            self.prev = Some((t, x, 1));
            return;
        }
        loop {
            let g = self.grid(self.k);
            if g >= t {
                break;
            }
            let a = ((g - tp) / (t - tp)).clamp(0.0, 1.0);
            let mut y = [0.0; N];
            for i in 0..N {
                y[i] = xp[i] + a * (x[i] - xp[i]);
            }
            out.push((g, y));
            self.k += 1;
        }
        self.prev = Some((t, x, 1));
    }

    /// Emits the last grid sample if it falls exactly on the last input.
    pub fn finish(&mut self, out: &mut Vec<(f64, [f64; N])>) {
        if let Some((tp, xp, _)) = self.prev {
            let g = self.grid(self.k);
            if (g - tp).abs() <= 1e-9 / self.rate {
                out.push((g, xp));
                self.k += 1;
            }
        }
    }

    /// Samples dropped because their time went backwards.
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    /// The longest interval between distinct input timestamps seen so far, seconds.
    pub fn largest_gap(&self) -> f64 {
        self.largest_gap
    }

    /// Gaps longer than [`MAX_BRIDGE_S`] that restarted the grid.
    pub fn breaks(&self) -> usize {
        self.breaks
    }
}

/// Batch helper: resamples `(t, x)` to `rate_hz`.
pub fn resample<const N: usize>(t: &[f64], x: &[[f64; N]], rate_hz: f64) -> Vec<(f64, [f64; N])> {
    let mut r = Resampler::new(rate_hz);
    let mut out = Vec::with_capacity(
        ((t.last().unwrap_or(&0.0) - t.first().unwrap_or(&0.0)) * rate_hz) as usize + 2,
    );
    for (&ti, &xi) in t.iter().zip(x) {
        r.push(ti, xi, &mut out);
    }
    r.finish(&mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_gap_is_a_break_not_a_fill() {
        let mut r = Resampler::<1>::new(100.0);
        let mut out = Vec::new();
        for t in [0.0, 0.01, 0.02, 1.0e6, 1.0e6 + 0.01, 1.0e6 + 0.02] {
            r.push(t, [t], &mut out);
        }
        r.finish(&mut out);
        // 3 grid points before the gap, 3 after; none inside it.
        assert_eq!(out.len(), 6, "{out:?}");
        assert_eq!(r.breaks(), 1);
        assert!((out[3].0 - 1.0e6).abs() < 1e-9);
        // A short gap is bridged as before.
        let mut r = Resampler::<1>::new(100.0);
        let mut out = Vec::new();
        for t in [0.0, 1.0] {
            r.push(t, [t], &mut out);
        }
        r.finish(&mut out);
        assert_eq!(out.len(), 101);
        assert_eq!(r.breaks(), 0);
    }

    #[test]
    fn linear_signal_is_reproduced_on_the_grid() {
        // Jittered timestamps of x = 2t + 1, with a duplicate and a gap.
        let t = [10.0, 10.013, 10.021, 10.021, 10.04, 10.1, 10.1005];
        let x: Vec<[f64; 1]> = t.iter().map(|&t| [2.0 * t + 1.0]).collect();
        let out = resample(&t, &x, 100.0);
        assert_eq!(out.len(), 11);
        for (k, (g, y)) in out.iter().enumerate() {
            assert!((g - (10.0 + k as f64 / 100.0)).abs() < 1e-12);
            assert!((y[0] - (2.0 * g + 1.0)).abs() < 1e-9, "{g} {y:?}");
        }
    }

    #[test]
    fn duplicates_are_averaged() {
        let out = resample(&[0.0, 0.5, 0.5, 1.0], &[[0.0], [1.0], [3.0], [2.0]], 2.0);
        let v: Vec<f64> = out.iter().map(|s| s.1[0]).collect();
        assert_eq!(v, vec![0.0, 2.0, 2.0]);
    }

    #[test]
    fn streaming_drops_backwards_samples() {
        let mut r = Resampler::<1>::new(10.0);
        let mut out = Vec::new();
        r.push(0.0, [0.0], &mut out);
        r.push(0.25, [1.0], &mut out);
        r.push(0.2, [9.0], &mut out);
        r.push(0.3, [1.0], &mut out);
        assert_eq!(r.dropped(), 1);
        assert_eq!(out.len(), 3);
        assert!((out[2].1[0] - 0.8).abs() < 1e-12);
    }
}
