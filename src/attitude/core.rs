//! What both attitude filters ([`super::ekf`], [`super::mekf`]) share: the initial
//! averaging, the gyroscope's time step, the accelerometer gate, the field reference they
//! track, and the magnetometer statistics, all on the samples' own clocks (no assumed
//! rate).

use std::collections::VecDeque;

use nalgebra::{Vector3, Vector4};

use super::ekf::{EkfSettings, EkfStats, FieldRef};
use super::init::Initialiser;
use crate::error::Result;

/// Gyroscope gaps this long or longer are not integrated: the phone may have turned any
/// way meanwhile.
const MAX_GYRO_DT_S: f64 = 0.5;

/// The magnetometer's field-stability window, s (a quasi-static field test, Michel et al.
/// 2018).
const STABILITY_S: f64 = 1.0;

/// Still periods for the gyroscope's bias: this long ...
const STILL_S: f64 = 1.0;
/// ... with every axis's rate varying by less than this (sd), rad/s ...
const STILL_GYRO_SD: f64 = 0.035;
/// ... its mean (the bias) under this, rad/s (5.7°/s; a steadier turn is no bias) ...
const STILL_MAX_BIAS: f64 = 0.15;
/// ... and |a| varying by less than this (sd), m/s².
const STILL_ACC_SD: f64 = 0.2;
/// A field refused for `field_reset_s` becomes the reference once its magnitude has been
/// steady over this long, s.
const STEADY_S: f64 = 10.0;
/// The bias estimate follows the still periods' means with this time constant, s.
const BIAS_TAU_S: f64 = 2.0;

#[derive(Clone, Debug, Default)]
struct RunningSums {
    w: Vector3<f64>,
    w2: Vector3<f64>,
    a: f64,
    a2: f64,
    updates: u64,
}

/// A run of refused magnetometer samples: its start, and the last [`STEADY_S`] of (t, |m|,
/// dip) with their sums Σ|m|, Σ|m|², Σdip.
#[derive(Clone, Debug)]
struct RefusedRun {
    start: f64,
    recent: VecDeque<(f64, f64, f64)>,
    sums: [f64; 3],
}

#[derive(Clone, Debug)]
pub(crate) struct Core {
    pub(crate) s: EkfSettings,
    pub(crate) field: FieldRef,
    pub(crate) stats: EkfStats,
    init: Option<Initialiser>,
    last_gyro: Option<f64>,
    last_mag: Option<f64>,
    /// |m| of the last [`STABILITY_S`] of samples.
    recent_norms: VecDeque<f64>,
    /// The first magnetometer intervals, until the window's sample count is known.
    first_dts: Vec<f64>,
    /// Samples in [`STABILITY_S`] at the magnetometer's measured rate.
    window: Option<usize>,
    /// The last [`STILL_S`] of gyroscope samples (raw) and of |a|.
    still_gyro: VecDeque<(f64, Vector3<f64>)>,
    still_acc: VecDeque<(f64, f64)>,
    /// Running Σw, Σw² over `still_gyro` and Σ|a|, Σ|a|² over `still_acc`: a cheap first
    /// test that skips the exact one when the phone is clearly moving.
    sums: RunningSums,
    /// The gyroscope bias learnt in still periods, rad/s.
    pub(crate) bias: Vector3<f64>,
    /// ... and while standing with the phone in a swaying hand.
    standing: super::standing_bias::StandingBias,
    /// The current run of refused magnetometer samples.
    gated_run: Option<RefusedRun>,
}

impl Core {
    pub(crate) fn new(settings: EkfSettings) -> Result<Core> {
        settings.check()?;
        Ok(Core {
            init: Some(Initialiser::new(settings.init_window_s)),
            s: settings,
            field: FieldRef {
                magnitude: 0.0,
                dip: 0.0,
            },
            stats: EkfStats::default(),
            last_gyro: None,
            last_mag: None,
            recent_norms: VecDeque::new(),
            first_dts: Vec::new(),
            window: None,
            still_gyro: VecDeque::new(),
            still_acc: VecDeque::new(),
            sums: RunningSums::default(),
            bias: Vector3::zeros(),
            standing: Default::default(),
            gated_run: None,
        })
    }

    /// An accelerometer sample's magnitude, for the still test.
    pub(crate) fn note_acc(&mut self, t: f64, a: &Vector3<f64>) {
        let n = a.norm();
        if self.s.standing_gyro_bias {
            self.standing.acc(a, n);
        }
        if !self.s.still_gyro_bias {
            return;
        }
        self.still_acc.push_back((t, n));
        self.sums.a += n;
        self.sums.a2 += n * n;
        while self.still_acc.front().is_some_and(|x| t - x.0 > STILL_S) {
            let (_, o) = self.still_acc.pop_front().expect("front");
            self.sums.a -= o;
            self.sums.a2 -= o * o;
        }
    }

    /// Whether the phone may be still by the running sums: `false` only when it clearly
    /// moves (each statistic at least twice its threshold's scale), so that the exact test
    /// decides every case near the thresholds and the result is the exact test's.
    fn maybe_still(&mut self) -> bool {
        let s = &mut self.sums;
        s.updates += 1;
        if s.updates.is_multiple_of(4096) {
            // Rounding in the running sums stays bounded: start them afresh now and then.
            s.w = Vector3::zeros();
            s.w2 = Vector3::zeros();
            for x in &self.still_gyro {
                s.w += x.1;
                s.w2 += x.1.component_mul(&x.1);
            }
            s.a = self.still_acc.iter().map(|x| x.1).sum();
            s.a2 = self.still_acc.iter().map(|x| x.1 * x.1).sum();
        }
        let n = self.still_gyro.len() as f64;
        let na = self.still_acc.len() as f64;
        let mean = s.w / n;
        let var = (s.w2 / n - mean.component_mul(&mean)).max();
        let ma = s.a / na;
        let va = s.a2 / na - ma * ma;
        var < 4.0 * STILL_GYRO_SD.powi(2)
            && mean.norm() < 2.0 * STILL_MAX_BIAS
            && va < 4.0 * STILL_ACC_SD.powi(2)
    }

    /// A gyroscope sample less the bias learnt so far; while the phone lies or is held
    /// still (every axis's rate steady and small over the last second, |a| steady), the
    /// bias follows the mean rate (time constant [`BIAS_TAU_S`]); while the walker stands
    /// with it in a swaying hand, the mean over several seconds
    /// ([`super::standing_bias`]).
    pub(crate) fn unbias(&mut self, t: f64, w: [f64; 3]) -> [f64; 3] {
        if !self.s.still_gyro_bias && !self.s.standing_gyro_bias {
            return w;
        }
        let w = Vector3::from(w);
        let dt = self.still_gyro.back().map_or(0.0, |b| t - b.0);
        if !(0.0..MAX_GYRO_DT_S).contains(&dt) {
            self.still_gyro.clear();
            self.sums.w = Vector3::zeros();
            self.sums.w2 = Vector3::zeros();
            self.standing.reset();
        }
        if self.s.standing_gyro_bias
            && let Some(m) = self.standing.gyro(t, &w)
        {
            self.bias += (m - self.bias) * self.standing.gain();
        }
        if self.s.still_gyro_bias {
            self.still(t, dt, w);
        }
        let c = w - self.bias;
        [c.x, c.y, c.z]
    }

    /// The still-period test over the last [`STILL_S`] (see [`Self::unbias`]).
    fn still(&mut self, t: f64, dt: f64, w: Vector3<f64>) {
        self.still_gyro.push_back((t, w));
        self.sums.w += w;
        self.sums.w2 += w.component_mul(&w);
        while self.still_gyro.front().is_some_and(|x| t - x.0 > STILL_S) {
            let (_, o) = self.still_gyro.pop_front().expect("front");
            self.sums.w -= o;
            self.sums.w2 -= o.component_mul(&o);
        }
        let span = t - self.still_gyro.front().map_or(t, |x| x.0);
        let n = self.still_gyro.len() as f64;
        if span >= 0.9 * STILL_S && n >= 10.0 && self.still_acc.len() >= 5 && self.maybe_still() {
            let mean = self.still_gyro.iter().map(|x| x.1).sum::<Vector3<f64>>() / n;
            let var = self
                .still_gyro
                .iter()
                .map(|x| (x.1 - mean).component_mul(&(x.1 - mean)))
                .sum::<Vector3<f64>>()
                / n;
            let na = self.still_acc.len() as f64;
            let ma = self.still_acc.iter().map(|x| x.1).sum::<f64>() / na;
            let va = self
                .still_acc
                .iter()
                .map(|x| (x.1 - ma).powi(2))
                .sum::<f64>()
                / na;
            if var.max() < STILL_GYRO_SD.powi(2)
                && mean.norm() < STILL_MAX_BIAS
                && va < STILL_ACC_SD.powi(2)
                && dt > 0.0
            {
                let k = (dt / BIAS_TAU_S).min(1.0);
                self.bias += k * (mean - self.bias);
            }
        }
    }

    /// Skips the initial averaging: the filter starts from a known field.
    pub(crate) fn start_with(&mut self, field: FieldRef) {
        self.field = field;
        self.init = None;
    }

    pub(crate) fn initialised(&self) -> bool {
        self.init.is_none()
    }

    /// While initialising, feeds the averaging and returns `true` (the sample is used up);
    /// at its end sets the field reference and `q` (the state quaternion, scalar first) to
    /// the initial attitude. `false` once initialised.
    pub(crate) fn initialising(
        &mut self,
        t: f64,
        a: Option<Vector3<f64>>,
        m: Option<Vector3<f64>>,
        q: &mut Vector4<f64>,
    ) -> bool {
        let Some(init) = self.init.as_mut() else {
            return false;
        };
        if let Some((q0, field)) = init.push(t, a, m) {
            *q = super::quat::from_unit(&q0);
            match field {
                Some(f) => self.field = f,
                None => self.stats.relative_heading = true,
            }
            self.init = None;
        }
        true
    }

    /// No magnetometer samples will come (a six-axis recording, or one run without its
    /// magnetometer): initialise from gravity as soon as the window is full.
    pub(crate) fn six_axis(&mut self) {
        if let Some(i) = &mut self.init {
            i.six_axis();
        }
    }

    /// While the heading is relative (started without a magnetometer), the first usable
    /// magnetometer sample sets the field reference and turns the estimate about Up so that
    /// the field points north: from then on the heading is magnetic. Returns `true` when
    /// the sample was used up so (the caller resets its heading variance).
    pub(crate) fn align_heading(&mut self, m: &Vector3<f64>, q: &mut Vector4<f64>) -> bool {
        if !self.stats.relative_heading {
            return false;
        }
        let norm = m.norm();
        let m_n = super::quat::rotation(q) * m;
        if norm.is_nan() || norm <= 0.0 || m_n[0].hypot(m_n[1]) < 1e-3 * norm {
            return true;
        }
        // The field's azimuth ψ (clockwise from north); turning the estimate by +ψ about
        // Up (counter-clockwise) brings it to north (as the heading update's η_z does).
        let psi = m_n[0].atan2(m_n[1]);
        let dq = super::quat::exp(&Vector3::new(0.0, 0.0, 0.5 * psi));
        *q = super::quat::left(&dq) * *q;
        *q /= q.norm();
        self.field = FieldRef {
            magnitude: norm,
            dip: (-m_n[2] / norm).clamp(-1.0, 1.0).asin(),
        };
        self.stats.relative_heading = false;
        self.stats.mag_aligned = true;
        true
    }

    /// The time step of a gyroscope sample at `t` since the previous one; `None` while
    /// initialising, for the first sample, and across a repeated time or a gap (which is
    /// not integrated). Counts the time updates.
    pub(crate) fn gyro_dt(&mut self, t: f64) -> Option<f64> {
        let last = self.last_gyro.replace(t);
        if self.init.is_some() {
            return None;
        }
        let dt = t - last?;
        (dt > 0.0 && dt < MAX_GYRO_DT_S).then(|| {
            self.stats.gyro_updates += 1;
            dt
        })
    }

    /// The accelerometer gate: `true` when `|a|` is within `acc_gate` of gravity (the phone
    /// is not accelerating much), else counts the sample as gated.
    pub(crate) fn acc_passes(&mut self, a: &Vector3<f64>) -> bool {
        let ok = (a.norm() - self.s.gravity).abs() < self.s.acc_gate;
        if !ok {
            self.stats.acc_gated += 1;
        }
        ok
    }

    /// A magnetometer sample's bookkeeping: its time step since the previous sample (for
    /// the field tracking; 0 for the first and across gaps over a second) and the
    /// standard deviation of |m| over the last second of samples (`None` below two).
    pub(crate) fn mag_sample(&mut self, t: f64, norm: f64) -> (f64, Option<f64>) {
        let dt = match self.last_mag.replace(t) {
            Some(l) if t > l && t - l <= 1.0 => t - l,
            _ => 0.0,
        };
        // The window holds a second of samples at the measured rate (the median of the
        // first intervals): a count, not a time span, so that timestamp jitter does not
        // change its size from sample to sample.
        if self.window.is_none() && dt > 0.0 {
            self.first_dts.push(dt);
            if self.first_dts.len() >= 10 {
                let med = crate::math::median(&mut self.first_dts).unwrap_or(0.02);
                self.window = Some(((STABILITY_S / med).round() as usize).clamp(2, 1000));
            }
        }
        self.recent_norms.push_back(norm);
        while self.window.is_some_and(|w| self.recent_norms.len() > w) {
            self.recent_norms.pop_front();
        }
        let n = self.recent_norms.len();
        let sd = (n > 1).then(|| {
            let mean = self.recent_norms.iter().sum::<f64>() / n as f64;
            let var = self
                .recent_norms
                .iter()
                .map(|v| (v - mean).powi(2))
                .sum::<f64>()
                / n as f64;
            var.sqrt()
        });
        (dt, sd)
    }

    /// A magnetometer sample the gates passed (`false`) or refused (`true`). After a run of
    /// refused samples at least `field_reset_s` long whose |m| has been steady over the last
    /// [`STEADY_S`] (sd under 15 % of its mean), the field itself has changed (a phone that recalibrates its magnetometer
    /// after the app starts, a new building part), not a local disturbance: returns the
    /// new reference (those seconds' mean magnitude and dip), which the caller adopts with a
    /// heading as uncertain as at the start.
    pub(crate) fn gated(&mut self, t: f64, refused: bool, norm: f64, dip: f64) -> Option<FieldRef> {
        let secs = self.s.field_reset_s;
        if secs <= 0.0 || !refused {
            self.gated_run = None;
            return None;
        }
        let RefusedRun {
            start,
            recent,
            sums,
        } = self.gated_run.get_or_insert_with(|| RefusedRun {
            start: t,
            recent: VecDeque::new(),
            sums: [0.0; 3],
        });
        recent.push_back((t, norm, dip));
        *sums = [sums[0] + norm, sums[1] + norm * norm, sums[2] + dip];
        while recent.front().is_some_and(|r| t - r.0 > STEADY_S) {
            let (_, n, d) = recent.pop_front().expect("front");
            *sums = [sums[0] - n, sums[1] - n * n, sums[2] - d];
        }
        let span = t - recent.front().map_or(t, |r| r.0);
        if t - *start < secs || span < 0.9 * STEADY_S || recent.len() < 10 {
            return None;
        }
        let n = recent.len() as f64;
        let mean = sums[0] / n;
        let sd = (sums[1] / n - mean * mean).max(0.0).sqrt();
        if sd >= 0.15 * mean {
            return None;
        }
        let dip = sums[2] / n;
        self.gated_run = None;
        Some(FieldRef {
            magnitude: mean,
            dip,
        })
    }

    /// After an accepted magnetometer update: the field reference follows the measured
    /// magnitude and dip with time constant `field_tracking_s` (a first-order low pass,
    /// step `dt / τ`), so that a slowly changing building field does not gate everything.
    pub(crate) fn track_field(&mut self, norm: f64, dip: f64, dt: f64) {
        let tau = self.s.field_tracking_s;
        if tau > 0.0 {
            let k = (dt / tau).min(1.0);
            self.field.magnitude += k * (norm - self.field.magnitude);
            self.field.dip += k * (dip - self.field.dip);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_and_windows_follow_the_clock_not_a_rate() {
        let mut c = Core::new(EkfSettings::default()).unwrap();
        c.start_with(FieldRef {
            magnitude: 40.0,
            dip: 1.0,
        });
        assert_eq!(c.gyro_dt(0.0), None);
        assert!((c.gyro_dt(0.01).unwrap() - 0.01).abs() < 1e-12);
        assert_eq!(c.gyro_dt(0.9), None, "a gap is not integrated");
        // 100 Hz and 25 Hz magnetometers: the same one-second window.
        for (rate, n) in [(100.0, 100), (25.0, 25)] {
            let mut c = Core::new(EkfSettings::default()).unwrap();
            let mut last = None;
            for i in 0..400 {
                let t = i as f64 / rate;
                let (dt, sd) = c.mag_sample(t, 40.0 + (i % 2) as f64);
                if i > 0 {
                    assert!((dt - 1.0 / rate).abs() < 1e-9);
                }
                last = sd;
            }
            assert_eq!(c.recent_norms.len(), n, "{rate} Hz");
            assert!((last.unwrap() - 0.5).abs() < 0.01);
        }
        // Field tracking: one time constant of samples moves the reference by about 63 %.
        let mut c = Core::new(EkfSettings::default()).unwrap();
        c.start_with(FieldRef {
            magnitude: 40.0,
            dip: 1.0,
        });
        let tau = c.s.field_tracking_s;
        let n = 2000;
        for _ in 0..n {
            c.track_field(50.0, 1.0, tau / n as f64);
        }
        assert!((c.field.magnitude - (50.0 - 10.0 * (-1f64).exp())).abs() < 0.01);
    }
}
