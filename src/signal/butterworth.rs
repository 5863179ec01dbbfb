//! Butterworth low-pass (and high-pass) filters as cascaded second-order sections (biquads).
//!
//! Design: analog Butterworth prototype, bilinear transform with the cutoff pre-warped,
//! `K = tan(π fc / fs)`. Pole pair `k` of order `n` has `1/Q = 2 sin((2k−1)π / 2n)`; each
//! pair becomes the biquad `b = K²(1, 2, 1)/D`, `a = (1, 2(K²−1)/D, (1 − K/Q + K²)/D)` with
//! `D = 1 + K/Q + K²`; an odd order adds the first-order section `b = K(1, 1)/(K+1)`,
//! `a = (1, (K−1)/(K+1))`. The high-pass has the same poles with `b = (1, −2, 1)/D` (and
//! `(1, −1)/(K+1)`). Filtering uses the transposed direct form II.
//!
//! [`SosFilter`] is causal and streaming (for real time); [`filtfilt`] runs it forward and
//! backward for zero phase offline, with odd padding and steady-state initial conditions
//! exactly as SciPy's `sosfiltfilt`, which the tests compare against.

use std::f64::consts::PI;

/// One biquad: `b0 b1 b2` over `1 a1 a2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    pub b: [f64; 3],
    pub a: [f64; 2],
}

impl Section {
    fn dc_gain(&self) -> f64 {
        (self.b[0] + self.b[1] + self.b[2]) / (1.0 + self.a[0] + self.a[1])
    }

    /// Transposed-DF-II state that makes a constant input `x` pass with no transient.
    fn steady_state(&self, x: f64) -> [f64; 2] {
        let y = self.dc_gain() * x;
        let z2 = self.b[2] * x - self.a[1] * y;
        let z1 = self.b[1] * x - self.a[0] * y + z2;
        [z1, z2]
    }
}

/// A low-pass design: the sections of an order-`n` Butterworth filter.
#[derive(Clone, Debug, PartialEq)]
pub struct Butterworth {
    pub sections: Vec<Section>,
}

impl Butterworth {
    /// Low-pass of `order` (≥ 1) with cutoff `cutoff_hz` at sample rate `fs_hz`
    /// (`0 < cutoff < fs/2`).
    pub fn lowpass(order: usize, cutoff_hz: f64, fs_hz: f64) -> Butterworth {
        assert!(order >= 1, "order must be at least 1");
        assert!(
            cutoff_hz > 0.0 && cutoff_hz < fs_hz / 2.0,
            "cutoff must lie between 0 and the Nyquist frequency"
        );
        let k = (PI * cutoff_hz / fs_hz).tan();
        let k2 = k * k;
        let mut sections = Vec::new();
        for i in 1..=order / 2 {
            let inv_q = 2.0 * ((2 * i - 1) as f64 * PI / (2 * order) as f64).sin();
            let d = 1.0 + k * inv_q + k2;
            let b0 = k2 / d;
            sections.push(Section {
                b: [b0, 2.0 * b0, b0],
                a: [2.0 * (k2 - 1.0) / d, (1.0 - k * inv_q + k2) / d],
            });
        }
        if order % 2 == 1 {
            let b0 = k / (k + 1.0);
            sections.push(Section {
                b: [b0, b0, 0.0],
                a: [(k - 1.0) / (k + 1.0), 0.0],
            });
        }
        Butterworth { sections }
    }

    /// High-pass of `order` (≥ 1) with cutoff `cutoff_hz` at `fs_hz`: the low-pass's poles,
    /// zeros at DC (the bilinear transform of `s → ωc / s`).
    pub fn highpass(order: usize, cutoff_hz: f64, fs_hz: f64) -> Butterworth {
        let mut d = Butterworth::lowpass(order, cutoff_hz, fs_hz);
        let k = (PI * cutoff_hz / fs_hz).tan();
        for s in &mut d.sections {
            if s.b[2] == 0.0 {
                let b0 = 1.0 / (k + 1.0);
                s.b = [b0, -b0, 0.0];
            } else {
                // The low-pass's b0 is K²/D.
                let b0 = s.b[0] / (k * k);
                s.b = [b0, -2.0 * b0, b0];
            }
        }
        d
    }

    /// The complex frequency response at `f_hz` as (re, im).
    pub fn response_at(&self, f_hz: f64, fs_hz: f64) -> (f64, f64) {
        let w = 2.0 * PI * f_hz / fs_hz;
        let z1 = (w.cos(), -w.sin());
        let z2 = ((2.0 * w).cos(), -(2.0 * w).sin());
        let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        self.sections.iter().fold((1.0, 0.0), |acc, s| {
            let num = (
                s.b[0] + s.b[1] * z1.0 + s.b[2] * z2.0,
                s.b[1] * z1.1 + s.b[2] * z2.1,
            );
            let den = (
                1.0 + s.a[0] * z1.0 + s.a[1] * z2.0,
                s.a[0] * z1.1 + s.a[1] * z2.1,
            );
            let d2 = den.0 * den.0 + den.1 * den.1;
            mul(acc, mul(num, (den.0 / d2, -den.1 / d2)))
        })
    }

    /// The magnitude response at `f_hz`.
    pub fn gain_at(&self, f_hz: f64, fs_hz: f64) -> f64 {
        let (re, im) = self.response_at(f_hz, fs_hz);
        re.hypot(im)
    }

    /// Group delay −dφ/dω at `f_hz`, in seconds (central difference of the phase).
    pub fn group_delay_s(&self, f_hz: f64, fs_hz: f64) -> f64 {
        let df = 1e-4 * fs_hz;
        let (a, b) = (
            self.response_at(f_hz - df, fs_hz),
            self.response_at(f_hz + df, fs_hz),
        );
        // Phase of b relative to a, which is small and so needs no unwrapping.
        let dphi = (b.1 * a.0 - b.0 * a.1).atan2(b.0 * a.0 + b.1 * a.1);
        -dphi / (2.0 * PI * 2.0 * df)
    }

    pub fn filter(&self) -> SosFilter {
        SosFilter {
            sections: self.sections.clone(),
            state: vec![[0.0; 2]; self.sections.len()],
        }
    }
}

/// Causal streaming filter: one output per input, no delay beyond the filter's phase.
#[derive(Clone, Debug)]
pub struct SosFilter {
    sections: Vec<Section>,
    state: Vec<[f64; 2]>,
}

impl SosFilter {
    /// Sets the state as if the input had been `x` forever (no start-up transient).
    pub fn settle(&mut self, x: f64) {
        let mut u = x;
        for (s, z) in self.sections.iter().zip(self.state.iter_mut()) {
            *z = s.steady_state(u);
            u *= s.dc_gain();
        }
    }

    pub fn push(&mut self, x: f64) -> f64 {
        let mut u = x;
        for (s, z) in self.sections.iter().zip(self.state.iter_mut()) {
            let y = s.b[0] * u + z[0];
            z[0] = s.b[1] * u - s.a[0] * y + z[1];
            z[1] = s.b[2] * u - s.a[1] * y;
            u = y;
        }
        u
    }
}

/// Zero-phase filtering (forward, then backward), as SciPy's `sosfiltfilt` with its default
/// odd padding of `3 · (2·sections + 1 − first-order sections)` samples (shorter for short
/// inputs). Offline only: it needs the whole signal.
pub fn filtfilt(design: &Butterworth, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let first_order = design
        .sections
        .iter()
        .filter(|s| s.b[2] == 0.0 && s.a[1] == 0.0)
        .count();
    let pad = (3 * (2 * design.sections.len() + 1 - first_order)).min(n - 1);
    let mut ext = Vec::with_capacity(n + 2 * pad);
    ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
    ext.extend_from_slice(x);
    ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
    let mut f = design.filter();
    f.settle(ext[0]);
    for v in ext.iter_mut() {
        *v = f.push(*v);
    }
    let mut f = design.filter();
    f.settle(ext[ext.len() - 1]);
    for v in ext.iter_mut().rev() {
        *v = f.push(*v);
    }
    ext[pad..pad + n].to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The high-pass's magnitude against scipy.signal.butter(n, 4, 'high', fs=100).
    #[test]
    fn highpass_matches_scipy_response() {
        use std::f64::consts::FRAC_1_SQRT_2;
        for (order, want) in [
            (2, [0.06176563, FRAC_1_SQRT_2, 0.98876645, 0.99996452]),
            (3, [0.01539266, FRAC_1_SQRT_2, 0.99827727, 0.9999997]),
        ] {
            let d = Butterworth::highpass(order, 4.0, 100.0);
            for (f, w) in [1.0, 4.0, 10.0, 30.0].into_iter().zip(want) {
                let g = d.gain_at(f, 100.0);
                assert!((g - w).abs() < 1e-6, "order {order} at {f} Hz: {g} vs {w}");
            }
            // A constant passes as nothing, from the first sample once settled.
            let mut f = d.filter();
            f.settle(9.81);
            assert!(f.push(9.81).abs() < 1e-9);
        }
    }

    fn test_signal() -> Vec<f64> {
        (0..40)
            .map(|i| (i as f64 * 0.3).sin() + 0.1 * i as f64)
            .collect()
    }

    #[test]
    fn matches_scipy_design() {
        // scipy.signal.butter(4, 5, fs=100, output='sos'): total response is the product,
        // so compare the overall a-polynomials of the two pole pairs.
        let d = Butterworth::lowpass(4, 5.0, 100.0);
        let mut a: Vec<[f64; 2]> = d.sections.iter().map(|s| s.a).collect();
        a.sort_by(|x, y| x[0].total_cmp(&y[0]));
        assert!((a[0][0] + 1.70096433).abs() < 1e-8 && (a[0][1] - 0.78849974).abs() < 1e-8);
        assert!((a[1][0] + 1.47967422).abs() < 1e-8 && (a[1][1] - 0.555821543).abs() < 1e-8);
        let gain: f64 = d.sections.iter().map(|s| s.b[0]).product();
        assert!((gain - 4.16599204e-04).abs() < 1e-11);
    }

    #[test]
    fn response_is_flat_then_minus_3_db_at_cutoff() {
        // |H(20 Hz)| from scipy.signal.freqz(*butter(order, 5, fs=100), [20], fs=100).
        let at20 = [0.21299515, 0.04746933, 0.01035932, 0.00225842, 0.00049233];
        for order in 1..=5 {
            let d = Butterworth::lowpass(order, 5.0, 100.0);
            assert!((d.gain_at(0.0, 100.0) - 1.0).abs() < 1e-12);
            assert!((d.gain_at(5.0, 100.0) - 0.5f64.sqrt()).abs() < 1e-9);
            let g = d.gain_at(20.0, 100.0);
            assert!(
                (g / at20[order - 1] - 1.0).abs() < 1e-5,
                "order {order}: {g}"
            );
        }
    }

    #[test]
    fn causal_filter_matches_scipy_sosfilt() {
        // scipy.signal.sosfilt(butter(4, 5, fs=100, output='sos'), x) at 0, 5, 20, 39.
        let mut f = Butterworth::lowpass(4, 5.0, 100.0).filter();
        let y: Vec<f64> = test_signal().into_iter().map(|v| f.push(v)).collect();
        for (i, want) in [
            (0, 0.0),
            (5, 0.051312564403598215),
            (20, 1.1481902913805553),
            (39, 3.5530788966040117),
        ] {
            assert!((y[i] - want).abs() < 1e-10, "{i}: {} vs {want}", y[i]);
        }
    }

    #[test]
    fn filtfilt_matches_scipy_sosfiltfilt() {
        let x = test_signal();
        let y = filtfilt(&Butterworth::lowpass(4, 5.0, 100.0), &x);
        for (i, want) in [
            (0, 0.048285868175118145),
            (5, 1.1089798533856443),
            (20, 1.7957398793178938),
            (39, 3.062795827948403),
        ] {
            assert!((y[i] - want).abs() < 1e-9, "{i}: {} vs {want}", y[i]);
        }
        let y = filtfilt(&Butterworth::lowpass(3, 2.0, 50.0), &x);
        for (i, want) in [
            (0, -0.013148622207903502),
            (5, 0.7842595276920205),
            (20, 1.9173679904087426),
            (39, 3.193829187812936),
        ] {
            assert!(
                (y[i] - want).abs() < 1e-9,
                "odd order {i}: {} vs {want}",
                y[i]
            );
        }
    }

    #[test]
    fn group_delay_known_answer() {
        // An order-n Butterworth at f -> 0 delays by Σ 1/Q_k / ω_c' with ω_c' the pre-warped
        // cutoff; for order 2, 1/Q = √2: τ = √2 / (2 fs tan(π fc / fs)).
        let d = Butterworth::lowpass(2, 5.0, 100.0);
        let want = 2f64.sqrt() / (2.0 * 100.0 * (PI * 5.0 / 100.0).tan());
        let got = d.group_delay_s(0.01, 100.0);
        assert!((got - want).abs() < 1e-6, "{got} vs {want}");
        // scipy.signal.group_delay(butter(...), w=[2.0], fs=100) / 100.
        assert!((d.group_delay_s(2.0, 100.0) - 0.05063343).abs() < 1e-6);
        let d4 = Butterworth::lowpass(4, 3.0, 100.0);
        assert!((d4.group_delay_s(2.0, 100.0) - 0.18061603).abs() < 1e-6);
    }

    #[test]
    fn settled_filter_passes_a_constant() {
        let mut f = Butterworth::lowpass(4, 3.0, 200.0).filter();
        f.settle(9.81);
        for _ in 0..10 {
            assert!((f.push(9.81) - 9.81).abs() < 1e-12);
        }
    }
}
