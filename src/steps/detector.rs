//! Streaming step detection: a shared front end, then one of two peak pickers.
//!
//! Front end (van Ingen 2020, §3-1): |a|, linear resampling to `rate_hz` (phones deliver
//! 50–400 Hz with jitter and duplicated rows), a causal Butterworth low-pass, and walk
//! detection (Brajdic & Harle 2013): the std of the filtered magnitude over `walk_window_s`
//! exceeds `walk_std` m/s².
//!
//! Peak pickers (`method`):
//! - `salvi`: the windowed peak detector of Salvi et al. (2018) as the thesis ran it
//!   (Gaussian smoothing, mean-difference score, running-statistics threshold, 200 ms
//!   minimum interval); see [`super::salvi`]. The `thesis` preset is exactly that pipeline.
//! - `periodic` (pdr's default): peaks judged against the walker's step period from the
//!   autocorrelation, with an adaptive prominence threshold; see [`super::periodic`].
//!
//! Step instants are the peak of the filtered signal shifted back by the low-pass filter's
//! group delay at 2 Hz (a typical step frequency), so they sit on the signal's own peak and on
//! the recording's clock; `instant_shift_s` overrides that shift.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::handling::{HandlingGate, SmoothTest, YawTest};
use super::periodic::Periodic;
use super::salvi::Salvi;
use crate::error::{Error, Result};
use crate::recording::{Recording, SensorKind, Stream};
use crate::signal::{Butterworth, MovingStats, Resampler, SosFilter};

/// Which peak picker runs after the front end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Salvi et al. (2018), as in the thesis.
    Salvi,
    /// pdr's period-aware peak picker.
    Periodic,
}

/// Every parameter of the detector. `Default` is pdr's preset; [`DetectorSettings::thesis`]
/// reproduces the thesis. Settings of the method not chosen are ignored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectorSettings {
    /// The peak picker.
    pub method: Method,
    /// Uniform rate the magnitude is resampled to, Hz; sample counts below assume it.
    pub rate_hz: f64,
    /// Low-pass cutoff on the magnitude, Hz.
    pub lowpass_hz: f64,
    /// Butterworth order of that low-pass.
    pub lowpass_order: usize,
    /// Walk detection window, s.
    pub walk_window_s: f64,
    /// Walk detection threshold on the std of the magnitude, m/s².
    pub walk_std: f64,
    /// Shift from the filtered peak back to the step instant, s; `None` = the low-pass
    /// group delay at 2 Hz.
    pub instant_shift_s: Option<f64>,
    /// Longest interval that still counts as consecutive steps (for frequency), s.
    pub max_interval_s: f64,
    /// salvi: Gaussian smoothing window, samples.
    pub smooth_len: usize,
    /// salvi: Gaussian sd as a fraction of the half window (Salvi's convention).
    pub smooth_sd: f64,
    /// salvi: mean-difference scoring window, samples (odd).
    pub score_len: usize,
    /// salvi: a candidate's score exceeds the running mean by this many running std.
    pub threshold_sd: f64,
    /// salvi: window of the running score statistics, s; `None` = since the start (Salvi).
    pub stats_window_s: Option<f64>,
    /// salvi: minimum time between two steps, s.
    pub min_interval_s: f64,
    /// periodic: window of the autocorrelation that gives the step period, s.
    pub period_window_s: f64,
    /// periodic: shortest stride (two steps) searched, s.
    pub stride_min_s: f64,
    /// periodic: longest stride (two steps) searched, s.
    pub stride_max_s: f64,
    /// periodic: a step is the largest sample within ± this fraction of the period.
    pub peak_window: f64,
    /// periodic: prominence over the preceding period must exceed this many std of the
    /// signal over `amplitude_window_s`.
    pub prominence_sd: f64,
    /// periodic: window of the signal's std that scales the prominence test, s.
    pub amplitude_window_s: f64,
    /// periodic: of two steps closer than this fraction of the period, keep the larger.
    pub merge_gap: f64,
    /// periodic: steps count only while the autocorrelation at the stride reaches this
    /// (0 = no gate); handling the phone before and after a walk is not periodic.
    pub periodicity_min: f64,
    /// periodic: how long a step waits for the periodicity gate, s (the first steps of a
    /// walk are confirmed when the window has seen enough of them).
    pub hold_s: f64,
    /// periodic: a burst of this many steps in a walking rhythm (intervals 0.3–0.92 s,
    /// within `burst_ratio` of each other), starting within 2.5 s of walking after at least
    /// 1 s of standing, counts while the periodicity gate is still closed: the short walks
    /// between pauses (0 = off).
    pub burst_steps: usize,
    /// periodic: the burst's intervals may differ by this factor at most (longest over
    /// shortest).
    pub burst_ratio: f64,
    /// periodic: a peak also counts as walking when the walk detector says so half a
    /// peak window later (its window trails: at the first step after standing it has not
    /// seen the step yet).
    pub walk_lookahead: bool,
    /// Handling gate (with a gyroscope): the window before a step whose rotation is
    /// measured, s. A step in a recording's first window is judged on the first full one
    /// (it waits until then).
    pub handling_window_s: f64,
    /// Handling gate: those first steps count only if the window ending this much after
    /// the first full one passes too, s (they wait until then; 0 = the first full window
    /// alone).
    pub handling_first_look_s: f64,
    /// Handling gate: a step does not count when the RMS rotation rate about the second
    /// principal axis over the window exceeds this, rad/s (waving turns the phone about
    /// changing axes, walking about one; 0 = off).
    pub handling_rate2: f64,
    /// Handling gate: the same for the third principal axis, rad/s (0 = off).
    pub handling_rate3: f64,
    /// Handling gate, slow smooth handling: a step does not count when the RMS rate about
    /// the third principal axis exceeds this (rad/s), and the tilt and impact tests below
    /// agree (0 = this test off).
    pub handling_smooth_rate3: f64,
    /// Handling gate, slow smooth handling: the tilt stability |Σa| / Σ|a| over the window
    /// is below this (gravity turned in the phone's frame; walking keeps it near 1).
    pub handling_smooth_tilt: f64,
    /// Handling gate, slow smooth handling: the RMS of |a| in 4–12 Hz over its sd below 3 Hz
    /// is below this (no heel-strike impacts).
    pub handling_smooth_ratio: f64,
    /// Handling gate, yaw waving: a step does not count when the rotation rate about
    /// gravity oscillates with an sd above this over the window (rad/s), and
    /// `handling_yaw_share`, `handling_yaw_axis` and the smooth test's impact ratio agree
    /// (0 = this test off).
    pub handling_yaw_sd: f64,
    /// Handling gate, yaw waving: the oscillation is more than this share of the rate's RMS
    /// about gravity (a turn has a mean rate: its share is lower).
    pub handling_yaw_share: f64,
    /// Handling gate, yaw waving: the principal rotation axis is within acos(this) of
    /// gravity (a swinging arm or a thigh turns the phone about a horizontal axis).
    pub handling_yaw_axis: f64,
    /// Handling gate: after the rate tests refuse a step, the steps within this many
    /// seconds are refused too (the same episode), s.
    pub handling_hold_s: f64,
    /// Handling gate: the same after the smooth-handling test, s.
    pub handling_smooth_hold_s: f64,
    /// Handling gate: a hold ends early once the RMS rate about the third principal axis
    /// falls to this, rad/s (the phone has stopped turning over: a walk began).
    pub handling_hold_rate3: f64,
}

impl Default for DetectorSettings {
    fn default() -> Self {
        DetectorSettings {
            method: Method::Periodic,
            lowpass_hz: 3.0,
            walk_std: 0.4,
            // The foot-switch contact precedes the filtered peak by less than the 2 Hz group
            // delay (0.18 s at 3 Hz): impact peaks are sharper than a sinusoid. Measured on
            // the Oxford foot-switch data: median offset −0.08 s with the group delay.
            instant_shift_s: Some(0.10),
            // Above what real walks reach (the 115 sp-sw-har pocket walks with their 180°
            // turns lose 3 of 2096 steps, the Inria walks none), below the medians of the
            // IPIN calibration waving (2.9 and 1.9 rad/s): half its false steps go.
            handling_rate2: 2.6,
            handling_rate3: 1.5,
            // The slow opening of the IPIN calibration waving (rocking the phone at a walking
            // rhythm, 0.6-0.9 rad/s about the third axis) passes the rate tests; what gives
            // it away is that gravity turns in the phone's frame and the motion has no
            // impacts. Real walks that turn the phone as much (a swinging arm, a pocket) have
            // heel strikes or a steady tilt: see the module docs of `handling`.
            handling_smooth_rate3: 0.5,
            handling_smooth_tilt: 0.9,
            handling_smooth_ratio: 0.5,
            // The IPIN waving's false steps that pass the tests above turn the phone to and
            // fro about the vertical (median sd 1.5 rad/s, share 0.94, axis 0.96); no walk
            // step measured does that without heel strikes: see the module docs.
            handling_yaw_sd: 0.8,
            handling_yaw_share: 0.95,
            handling_yaw_axis: 0.8,
            // IPIN: 148 -> 75 false steps before the walks; the Inria walks lose 6 more of
            // 837 steps, the sp-sw-har pocket walks 10 more of 1521 (fast turns).
            handling_hold_s: 6.0,
            handling_smooth_hold_s: 2.0,
            handling_hold_rate3: 0.3,
            // IPIN: 12 -> 5 false steps before the walks (at most 2 a logfile); no walk
            // step lost (ILC, sp-sw-har, Inria, Oxford, SLE, the simulated walks).
            handling_first_look_s: 1.0,
            ..Self::thesis()
        }
    }
}

impl DetectorSettings {
    /// The thesis's pipeline (van Ingen 2020 §3-1, Salvi et al. 2018) at 100 Hz.
    pub fn thesis() -> Self {
        DetectorSettings {
            method: Method::Salvi,
            rate_hz: 100.0,
            lowpass_hz: 5.0,
            lowpass_order: 4,
            walk_window_s: 0.8,
            walk_std: 0.6,
            instant_shift_s: None,
            max_interval_s: 1.5,
            smooth_len: 13,
            smooth_sd: 0.35,
            score_len: 35,
            threshold_sd: 1.2,
            stats_window_s: None,
            min_interval_s: 0.2,
            period_window_s: 4.0,
            stride_min_s: 0.7,
            stride_max_s: 2.2,
            peak_window: 0.35,
            prominence_sd: 0.8,
            amplitude_window_s: 2.0,
            merge_gap: 0.6,
            periodicity_min: 0.5,
            hold_s: 3.0,
            burst_steps: 0,
            burst_ratio: 1.2,
            walk_lookahead: false,
            handling_window_s: 2.0,
            handling_first_look_s: 0.0,
            handling_rate2: 0.0,
            handling_rate3: 0.0,
            handling_smooth_rate3: 0.0,
            handling_smooth_tilt: 0.9,
            handling_smooth_ratio: 0.5,
            handling_yaw_sd: 0.0,
            handling_yaw_share: 0.95,
            handling_yaw_axis: 0.8,
            handling_hold_s: 0.0,
            handling_smooth_hold_s: 0.0,
            handling_hold_rate3: 0.3,
        }
    }

    /// `default` (pdr's), `stop-and-go` (the default plus short bursts between pauses and
    /// the first step after standing) or `thesis`.
    pub fn preset(name: &str) -> Result<Self> {
        if name == "stop-and-go" {
            return Ok(DetectorSettings {
                burst_steps: 3,
                walk_lookahead: true,
                ..DetectorSettings::default()
            });
        }
        match name {
            "default" | "pdr" => Ok(Self::default()),
            "thesis" => Ok(Self::thesis()),
            _ => Err(Error::Settings(format!(
                "unknown preset '{name}'; use default, stop-and-go or thesis"
            ))),
        }
    }

    fn check(&self) -> Result<()> {
        let bad = |m: &str| Err(Error::Settings(format!("step detector settings: {m}")));
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !pos(self.rate_hz) {
            return bad("rate_hz must be positive");
        }
        if !(pos(self.lowpass_hz) && self.lowpass_hz < self.rate_hz / 2.0) {
            return bad("lowpass_hz must lie between 0 and rate_hz / 2");
        }
        if self.lowpass_order == 0 || self.smooth_len == 0 || self.score_len < 3 {
            return bad("lowpass_order and smooth_len must be ≥ 1, score_len ≥ 3");
        }
        if !(pos(self.walk_window_s) && pos(self.smooth_sd) && self.min_interval_s >= 0.0) {
            return bad("walk_window_s and smooth_sd must be positive, min_interval_s ≥ 0");
        }
        if !(pos(self.period_window_s)
            && pos(self.stride_min_s)
            && self.stride_max_s > self.stride_min_s
            && self.stride_max_s < 0.8 * self.period_window_s)
        {
            return bad(
                "need 0 < stride_min_s < stride_max_s < 0.8 × period_window_s (the \
                 autocorrelation needs overlap at the longest stride)",
            );
        }
        if !(pos(self.peak_window) && self.peak_window <= 1.0 && pos(self.amplitude_window_s)) {
            return bad("peak_window must lie in (0, 1], amplitude_window_s be positive");
        }
        if !(self.merge_gap >= 0.0 && self.merge_gap <= 1.0 && self.prominence_sd >= 0.0) {
            return bad("merge_gap must lie in [0, 1], prominence_sd be ≥ 0");
        }
        Ok(())
    }
}

/// One detected step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Step {
    /// Instant of the step's peak, s, on the recording's clock.
    pub t: f64,
    /// 1 / interval to the previous step; `None` for the first step after a pause.
    pub frequency_hz: Option<f64>,
    /// Amax − Amin of the filtered magnitude within the step (since the previous step), m/s².
    pub acc_range: f64,
    /// Length from a step-length model, m (filled in by [`crate::steps::length`]).
    pub length_m: Option<f64>,
    /// Walking direction over the step: azimuth, rad, clockwise from north (filled in by
    /// [`crate::steps::heading`]; `None` where the attitude does not cover the step).
    pub heading: Option<f64>,
}

/// A sample of the front end: time on the uniform grid, filtered magnitude, walking.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Sample {
    pub t: f64,
    pub x: f64,
    pub walking: bool,
}

/// A peak the picker confirmed, at the filtered signal's time.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Peak {
    pub t: f64,
}

/// What the peak picker saw at one sample.
#[derive(Clone, Copy, Debug)]
pub struct TraceRow {
    pub t: f64,
    /// The signal the picker works on (salvi: Gaussian-smoothed; periodic: the filtered one).
    pub smoothed: f64,
    /// salvi: the mean-difference score; periodic: the prominence over the preceding period.
    pub score: f64,
    /// The threshold the score must exceed (NaN while statistics warm up).
    pub threshold: f64,
    /// The sample was a step candidate (salvi) or an accepted peak (periodic).
    pub candidate: bool,
}

/// What each stage saw, for plots (thesis Fig. 3-1) and tests. `front` is per resampled
/// sample; `picker` per sample the picker judged (later, by its window delays).
#[derive(Clone, Debug, Default)]
pub struct Trace {
    pub t: Vec<f64>,
    pub magnitude: Vec<f64>,
    pub filtered: Vec<f64>,
    pub walking: Vec<bool>,
    pub picker: Vec<TraceRow>,
    /// Shift from the picker's time to step instants, s.
    pub shift_s: f64,
}

#[derive(Clone, Debug)]
enum Picker {
    Salvi(Box<Salvi>),
    Periodic(Box<Periodic>),
}

/// The streaming detector: feed accelerometer samples with [`StepDetector::push`], collect
/// steps as they are confirmed, and call [`StepDetector::finish`] at the end.
#[derive(Clone, Debug)]
pub struct StepDetector {
    s: DetectorSettings,
    resampler: Resampler<1>,
    resampled: Vec<(f64, [f64; 1])>,
    lowpass: SosFilter,
    settled: bool,
    shift_s: f64,
    walk: MovingStats,
    walk_n: usize,
    picker: Picker,
    peaks: Vec<Peak>,
    last_step: Option<f64>,
    /// Filtered magnitude since the last step, for the per-step range.
    segment: VecDeque<(f64, f64)>,
    gate: HandlingGate,
    handled: usize,
    last_handled: f64,
    /// The first gyroscope sample's time: a step whose gate window would begin before it
    /// waits until the window is full.
    gyro_start: Option<f64>,
    /// Steps (time, acceleration range) waiting for the gate's first full window.
    pending: VecDeque<(f64, f64)>,
    trace: Option<Trace>,
}

impl StepDetector {
    pub fn new(settings: DetectorSettings) -> Result<Self> {
        settings.check()?;
        let design = Butterworth::lowpass(
            settings.lowpass_order,
            settings.lowpass_hz,
            settings.rate_hz,
        );
        let shift_s = settings
            .instant_shift_s
            .unwrap_or_else(|| design.group_delay_s(2.0, settings.rate_hz));
        let walk_n = (settings.walk_window_s * settings.rate_hz).round().max(2.0) as usize;
        let picker = match settings.method {
            Method::Salvi => Picker::Salvi(Box::new(Salvi::new(&settings))),
            Method::Periodic => Picker::Periodic(Box::new(Periodic::new(&settings))),
        };
        Ok(StepDetector {
            resampler: Resampler::new(settings.rate_hz),
            resampled: Vec::with_capacity(8),
            lowpass: design.filter(),
            settled: false,
            shift_s,
            walk: MovingStats::new(walk_n),
            walk_n,
            picker,
            peaks: Vec::with_capacity(2),
            last_step: None,
            segment: VecDeque::new(),
            gate: HandlingGate::new(
                settings.handling_window_s,
                settings.handling_rate2,
                settings.handling_rate3,
            )
            .with_smooth(
                SmoothTest {
                    rate3: settings.handling_smooth_rate3,
                    tilt: settings.handling_smooth_tilt,
                    ratio: settings.handling_smooth_ratio,
                },
                settings.rate_hz,
            )
            .with_yaw(YawTest {
                sd: settings.handling_yaw_sd,
                share: settings.handling_yaw_share,
                axis: settings.handling_yaw_axis,
            }),
            handled: 0,
            last_handled: f64::NEG_INFINITY,
            gyro_start: None,
            pending: VecDeque::new(),
            trace: None,
            s: settings,
        })
    }

    /// Keep every stage's signal (for plots); costs memory proportional to the recording.
    pub fn with_trace(mut self) -> Self {
        self.trace = Some(Trace {
            shift_s: self.shift_s,
            ..Trace::default()
        });
        self
    }

    pub fn take_trace(&mut self) -> Option<Trace> {
        self.trace.take()
    }

    pub fn settings(&self) -> &DetectorSettings {
        &self.s
    }

    /// Feeds one gyroscope sample (rad/s) for the handling gate; push them in time order
    /// with the accelerometer's (a gyroscope sample at the same time first). Without any,
    /// every step counts.
    pub fn push_gyro(&mut self, t: f64, w: [f64; 3]) {
        if self.gyro_start.is_none() && t.is_finite() && self.gate.enabled() {
            self.gyro_start = Some(t);
        }
        self.gate.push(t, w);
    }

    /// When the gate's first full window ends (on the sensors' clock), if it has one.
    fn first_full(&self) -> Option<f64> {
        self.gyro_start.map(|g| g + self.s.handling_window_s)
    }

    /// Decides the steps that waited for the gate's first full window, once the sensors'
    /// clock has passed it (`now`; every one at the end).
    fn release(&mut self, now: f64, out: &mut Vec<Step>) {
        let Some(full) = self.first_full() else {
            return;
        };
        let look = self.s.handling_first_look_s;
        if now < full + look {
            return;
        }
        // The window a little later must pass too: a recording opens with the phone picked
        // up, the app started, a calibration begun, and the first window may not show it.
        let later = look > 0.0 && self.gate.handling(full + look);
        while let Some((t, range)) = self.pending.pop_front() {
            if later {
                self.handled += 1;
                continue;
            }
            self.decide(t, range, (t - self.shift_s).max(full), out);
        }
    }

    /// How many peaks the handling gate refused so far.
    pub fn handled(&self) -> usize {
        self.handled
    }

    /// Feeds one accelerometer sample (m/s², with gravity); appends confirmed steps to `out`.
    pub fn push(&mut self, t: f64, acc: [f64; 3], out: &mut Vec<Step>) {
        let m = (acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2]).sqrt();
        self.gate.push_accel(t, acc);
        let mut rs = std::mem::take(&mut self.resampled);
        self.resampler.push(t, [m], &mut rs);
        for &(tr, [v]) in &rs {
            self.gate.push_magnitude(tr, v);
            self.uniform(tr, v, out);
        }
        rs.clear();
        self.resampled = rs;
    }

    /// Flushes the last pending step.
    pub fn finish(&mut self, out: &mut Vec<Step>) {
        let mut rs = Vec::new();
        self.resampler.finish(&mut rs);
        for (tr, [v]) in rs {
            self.gate.push_magnitude(tr, v);
            self.uniform(tr, v, out);
        }
        let mut peaks = std::mem::take(&mut self.peaks);
        match &mut self.picker {
            Picker::Salvi(p) => peaks.extend(p.finish()),
            Picker::Periodic(p) => p.finish(&mut peaks),
        }
        for p in peaks.drain(..) {
            self.emit(p.t, out);
        }
        self.peaks = peaks;
        self.release(f64::INFINITY, out);
    }

    /// One sample on the uniform grid.
    fn uniform(&mut self, t: f64, m: f64, out: &mut Vec<Step>) {
        if !self.settled {
            self.lowpass.settle(m);
            self.settled = true;
        }
        let x = self.lowpass.push(m);
        // Walk detection; a window at least half full counts, so that the first steps
        // of a recording are not lost to the start-up.
        self.walk.push(x);
        let walking = 2 * self.walk.count() >= self.walk_n && self.walk.std() > self.s.walk_std;
        self.segment.push_back((t, x));
        // Bounded: keep at most max_interval_s + 2 s of samples (the pickers' delay).
        while self
            .segment
            .front()
            .is_some_and(|f| f.0 < t - self.s.max_interval_s - 2.0)
        {
            self.segment.pop_front();
        }
        let sample = Sample { t, x, walking };
        let trace = self.trace.as_mut().map(|tr| {
            tr.t.push(t);
            tr.magnitude.push(m);
            tr.filtered.push(x);
            tr.walking.push(walking);
            &mut tr.picker
        });
        let mut peaks = std::mem::take(&mut self.peaks);
        match &mut self.picker {
            Picker::Salvi(p) => p.push(sample, trace, &mut peaks),
            Picker::Periodic(p) => p.push(sample, trace, &mut peaks),
        }
        for p in peaks.drain(..) {
            self.emit(p.t, out);
        }
        self.peaks = peaks;
        self.release(t, out);
    }

    fn emit(&mut self, t: f64, out: &mut Vec<Step>) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let start = self.last_step.unwrap_or(f64::NEG_INFINITY);
        for &(ts, v) in &self.segment {
            if ts > start && ts <= t {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        while self.segment.front().is_some_and(|f| f.0 <= t) {
            self.segment.pop_front();
        }
        let range = if hi >= lo { hi - lo } else { 0.0 };
        let t_gate = t - self.shift_s;
        // A step in the recording's first seconds is judged on the gate's first full
        // window: the handling that opens a recording has not shown itself yet.
        if !self.pending.is_empty() || self.first_full().is_some_and(|f| t_gate < f) {
            self.pending.push_back((t, range));
            return;
        }
        self.decide(t, range, t_gate, out);
    }

    /// Whether the step at `t` counts, judged on the gate's window before `t_gate`.
    fn decide(&mut self, t: f64, range: f64, t_gate: f64, out: &mut Vec<Step>) {
        let handled = self.gate.handling(t_gate);
        if handled {
            // A handling episode lasts seconds: the steps right after a refused one are
            // part of it (the rate tests are surer than the smooth one, so hold longer).
            let hold = if self.gate.strong(t_gate) {
                self.s.handling_hold_s
            } else {
                self.s.handling_smooth_hold_s
            };
            self.last_handled = self.last_handled.max(t + hold);
        }
        // The hold lasts while the phone still turns about a third axis (a walk in the hand
        // stays below that, one in a pocket mostly).
        let held = t < self.last_handled
            && self
                .gate
                .rates(t_gate)
                .is_some_and(|r| r[2] > self.s.handling_hold_rate3);
        if handled || held {
            // Not a step: the next one's interval runs from the last real step (after a
            // long handling, a pause: no frequency).
            self.handled += 1;
            return;
        }
        let frequency_hz = match self.last_step {
            Some(l) if t - l <= self.s.max_interval_s && t > l => Some(1.0 / (t - l)),
            _ => None,
        };
        self.last_step = Some(t);
        out.push(Step {
            t: t - self.shift_s,
            frequency_hz,
            acc_range: range,
            length_m: None,
            heading: None,
        });
    }
}

/// Batch helper: runs the detector over the recording's accelerometer stream, with its
/// gyroscope (raw) for the handling gate when it has one.
pub fn detect_steps(rec: &Recording, settings: &DetectorSettings) -> Result<Vec<Step>> {
    let acc = rec.require(SensorKind::Accelerometer)?;
    detect_with_gyro(acc, rec.stream(SensorKind::Gyroscope), settings)
}

/// The detector over an accelerometer stream alone (no handling gate).
pub fn detect_in_stream(acc: &Stream, settings: &DetectorSettings) -> Result<Vec<Step>> {
    detect_with_gyro(acc, None, settings)
}

/// The detector over samples read as they come ([`crate::io::stream`]): the same steps
/// as [`detect_steps`] on the whole recording, keeping the steps, not the samples (see
/// [`detect_streamed_each`] to keep neither).
/// `kinds` are the sensors the source gives (a gyroscope among them is waited for).
pub fn detect_streamed(
    source: &mut dyn crate::io::stream::SampleSource,
    kinds: &[SensorKind],
    settings: &DetectorSettings,
) -> Result<Vec<Step>> {
    let mut steps = Vec::new();
    detect_streamed_each(source, kinds, settings, &mut |s| {
        steps.push(s);
        Ok(())
    })?;
    Ok(steps)
}

/// [`detect_streamed`] handing each step to `f` as it is found (in time order), keeping
/// none.
pub fn detect_streamed_each(
    source: &mut dyn crate::io::stream::SampleSource,
    kinds: &[SensorKind],
    settings: &DetectorSettings,
    f: &mut dyn FnMut(Step) -> Result<()>,
) -> Result<()> {
    use crate::io::stream::{MAX_WAIT_S, TimeMerge};
    let mut d = StepDetector::new(settings.clone())?;
    // The gyroscope first at equal times, as detect_with_gyro has it.
    let merged: Vec<SensorKind> = [SensorKind::Gyroscope, SensorKind::Accelerometer]
        .into_iter()
        .filter(|k| kinds.contains(k))
        .collect();
    let mut merge = TimeMerge::new(&merged, MAX_WAIT_S);
    let (mut row, mut out) = (Vec::new(), Vec::new());
    loop {
        row.clear();
        let more = source.next_row(&mut row)?;
        for s in row.drain(..) {
            merge.push(s);
        }
        while let Some(s) = merge.pop(!more) {
            match s.kind {
                SensorKind::Gyroscope => d.push_gyro(s.t, s.xyz()),
                _ => d.push(s.t, s.xyz(), &mut out),
            }
            for st in out.drain(..) {
                f(st)?;
            }
        }
        if !more {
            break;
        }
    }
    d.finish(&mut out);
    out.into_iter().try_for_each(f)
}

/// The detector over an accelerometer stream and, for the handling gate, a gyroscope
/// stream, merged in time order (a gyroscope sample first at equal times, as the streaming
/// tracker does).
pub fn detect_with_gyro(
    acc: &Stream,
    gyro: Option<&Stream>,
    settings: &DetectorSettings,
) -> Result<Vec<Step>> {
    let mut d = StepDetector::new(settings.clone())?;
    let mut out = Vec::new();
    let mut j = 0;
    for i in 0..acc.len() {
        if let Some(g) = gyro {
            while j < g.len() && g.t[j] <= acc.t[i] {
                let r = g.row(j);
                d.push_gyro(g.t[j], [r[0], r[1], r[2]]);
                j += 1;
            }
        }
        let r = acc.row(i);
        d.push(acc.t[i], [r[0], r[1], r[2]], &mut out);
    }
    d.finish(&mut out);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::steps::match_pairs;

    /// Small deterministic noise (sum of uniforms ≈ Gaussian, sd ≈ `sd`).
    struct Noise(u64);
    impl Noise {
        fn uniform(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn gauss(&mut self, sd: f64) -> f64 {
            let s: f64 = (0..12).map(|_| self.uniform()).sum();
            (s - 6.0) * sd
        }
    }

    /// A walker's |a|: gravity, an impact pulse (sd 50 ms, 3 m/s²) at every true step, a
    /// smaller rebound `echo` of the step period later (a loose bag's second bump) when
    /// set, and noise. The phone's attitude splits gravity over the axes.
    fn walker(steps: &[f64], dur: f64, fs: f64, echo: Option<(f64, f64)>, seed: u64) -> Stream {
        let mut n = Noise(seed);
        let mut s = Stream::xyz(SensorKind::Accelerometer);
        let count = (dur * fs) as usize;
        for i in 0..count {
            let t = i as f64 / fs;
            let mut a = 9.81;
            for (k, &tk) in steps.iter().enumerate() {
                if (t - tk).abs() < 0.5 {
                    a += 3.0 * (-0.5 * ((t - tk) / 0.05).powi(2)).exp();
                }
                if let Some((frac, amp)) = echo {
                    let period = steps.get(k + 1).map_or(0.55, |n| n - tk).min(1.0);
                    let te = tk + frac * period;
                    if (t - te).abs() < 0.5 {
                        a += amp * 3.0 * (-0.5 * ((t - te) / 0.05).powi(2)).exp();
                    }
                }
            }
            a += n.gauss(0.25);
            s.push(t, &[0.28 * a, 0.48 * a, 0.83 * a]);
        }
        s
    }

    fn steady(t0: f64, t1: f64, hz: f64) -> Vec<f64> {
        let mut v = Vec::new();
        let mut t = t0;
        while t < t1 {
            v.push(t);
            t += 1.0 / hz;
        }
        v
    }

    fn times(steps: &[Step]) -> Vec<f64> {
        steps.iter().map(|s| s.t).collect()
    }

    /// A recording that opens with a walk's one-axis swing and is waved from 0.8 s: the
    /// first steps' own windows are mostly calm (no verdict of handling), but they are
    /// judged on the gate's first full window (2 s), which holds the waving: none counts.
    /// A walk from the first second keeps its first steps.
    #[test]
    fn the_first_steps_wait_for_the_gates_first_full_window() {
        let tau = std::f64::consts::TAU;
        let truth = steady(0.4, 20.0, 1.8);
        let acc = walker(&truth, 21.0, 100.0, None, 5);
        let run = |wave_from: f64| {
            let mut gyro = Stream::xyz(SensorKind::Gyroscope);
            for i in 0..21 * 100 {
                let t = i as f64 / 100.0;
                let w = if t >= wave_from {
                    let (a, b) = ((tau * 0.9 * t).sin(), (tau * 1.3 * t).cos());
                    [5.0 * a, 4.5 * b, 4.0 * (tau * 1.7 * t).sin()]
                } else {
                    [2.5 * (tau * 0.9 * t).sin(), 0.2, 0.1]
                };
                gyro.push(t, &w);
            }
            detect_with_gyro(&acc, Some(&gyro), &DetectorSettings::default()).unwrap()
        };
        let waved = run(0.8);
        let early: Vec<f64> = waved.iter().filter(|s| s.t < 2.0).map(|s| s.t).collect();
        assert!(
            early.is_empty(),
            "steps counted in the waving's first second: {early:?}"
        );
        let walked = run(f64::INFINITY);
        let first = walked.iter().filter(|s| s.t < 2.0).count();
        let truth_first = truth.iter().filter(|&&t| t < 2.0).count();
        assert!(
            first + 1 >= truth_first,
            "{first} of {truth_first} steps in the walk's first 2 s"
        );
    }

    /// A recording whose first 2.2 s look like a walk (a leg's swing about one axis), then
    /// waving: the first steps wait for the window a second after the first full one
    /// (`handling_first_look_s`), which sees the waving, and do not count; judged on the
    /// first full window alone they would.
    #[test]
    fn the_first_steps_wait_for_a_second_look() {
        let tau = std::f64::consts::TAU;
        let truth = steady(0.4, 20.0, 1.8);
        let acc = walker(&truth, 21.0, 100.0, None, 5);
        let mut gyro = Stream::xyz(SensorKind::Gyroscope);
        for i in 0..21 * 100 {
            let t = i as f64 / 100.0;
            let w = if t >= 2.2 {
                let (a, b) = ((tau * 0.9 * t).sin(), (tau * 1.3 * t).cos());
                [5.0 * a, 4.5 * b, 4.0 * (tau * 1.7 * t).sin()]
            } else {
                [2.5 * (tau * 0.9 * t).sin(), 0.2, 0.1]
            };
            gyro.push(t, &w);
        }
        let early = |s: &DetectorSettings| {
            let steps = detect_with_gyro(&acc, Some(&gyro), s).unwrap();
            steps.iter().filter(|s| s.t < 2.2).count()
        };
        let s = DetectorSettings::default();
        assert_eq!(early(&s), 0, "steps before the waving counted");
        let once = DetectorSettings {
            handling_first_look_s: 0.0,
            ..s
        };
        assert!(
            early(&once) >= 2,
            "the first full window alone: {}",
            early(&once)
        );
    }

    /// 20 s of waving (the same impact rhythm as walking, the phone turned about changing
    /// axes at 3–4 rad/s), then 20 s of walking with a leg's swing about one axis: the gate
    /// drops the waving's peaks, keeps the walk (all of it once the window has left the
    /// waving, 2 s in), and the walk's first step has no frequency (the waving is not a
    /// step before it).
    #[test]
    fn the_handling_gate_drops_waving_and_keeps_the_walk() {
        let truth = steady(1.0, 41.0, 1.8);
        let acc = walker(&truth, 42.0, 100.0, None, 3);
        let tau = std::f64::consts::TAU;
        let mut gyro = Stream::xyz(SensorKind::Gyroscope);
        for i in 0..42 * 100 {
            let t = i as f64 / 100.0;
            let w = if t < 21.0 {
                let (a, b) = ((tau * 0.9 * t).sin(), (tau * 1.3 * t).cos());
                [4.0 * a, 3.5 * b, 3.0 * (tau * 1.7 * t).sin()]
            } else {
                [2.5 * (tau * 0.9 * t).sin(), 0.2, 0.1]
            };
            gyro.push(t, &w);
        }
        let s = DetectorSettings::default();
        let all = detect_in_stream(&acc, &s).unwrap();
        let gated = detect_with_gyro(&acc, Some(&gyro), &s).unwrap();
        let waving = gated.iter().filter(|s| s.t < 21.0).count();
        let walking: Vec<&Step> = gated.iter().filter(|s| s.t >= 21.0).collect();
        let truth_walk = truth.iter().filter(|&&t| t >= 21.0).count();
        assert!(waving <= 3, "{waving} steps while waving");
        assert!(
            all.iter().filter(|s| s.t < 21.0).count() > 30,
            "without the gyroscope the waving's peaks are steps"
        );
        assert!(
            (walking.len() as i64 - truth_walk as i64).abs() <= 5,
            "{} of {truth_walk} walking steps",
            walking.len()
        );
        // The hold after the waving ends once its window has left the waving (2 s): from
        // then on every step counts.
        let late = walking.iter().filter(|s| s.t >= 23.0).count();
        let truth_late = truth.iter().filter(|&&t| t >= 23.0).count();
        assert!(
            (late as i64 - truth_late as i64).abs() <= 1,
            "{late} of {truth_late} steps 2 s into the walk"
        );
        assert!(walking[0].frequency_hz.is_none() || waving > 0);
        let off = DetectorSettings {
            handling_rate2: 0.0,
            handling_rate3: 0.0,
            ..s
        };
        assert_eq!(
            detect_with_gyro(&acc, Some(&gyro), &off).unwrap().len(),
            all.len()
        );
    }

    #[test]
    fn periodic_walk_counts_and_instants() {
        let truth = steady(2.0, 62.0, 1.8);
        let acc = walker(&truth, 64.0, 100.0, None, 1);
        for (name, s) in [
            ("default", DetectorSettings::default()),
            ("thesis", DetectorSettings::thesis()),
        ] {
            let det = times(&detect_in_stream(&acc, &s).unwrap());
            let diff = det.len() as i64 - truth.len() as i64;
            assert!(
                diff.abs() <= 1,
                "{name}: {} vs {} steps",
                det.len(),
                truth.len()
            );
            let pairs = match_pairs(&det, &truth, 0.1);
            assert!(
                pairs.len() + 1 >= truth.len(),
                "{name}: {} of {} within ±0.1 s",
                pairs.len(),
                truth.len()
            );
        }
    }

    #[test]
    fn no_steps_while_standing_and_during_a_pause() {
        let quiet = walker(&[], 60.0, 100.0, None, 2);
        assert!(
            detect_in_stream(&quiet, &DetectorSettings::default())
                .unwrap()
                .is_empty()
        );
        let mut truth = steady(2.0, 22.0, 1.8);
        truth.extend(steady(32.0, 52.0, 1.8));
        let acc = walker(&truth, 54.0, 100.0, None, 3);
        let det = times(&detect_in_stream(&acc, &DetectorSettings::default()).unwrap());
        assert!(
            det.iter().all(|&t| !(22.6..31.6).contains(&t)),
            "steps in the pause: {det:?}"
        );
        assert!(
            (det.len() as i64 - truth.len() as i64).abs() <= 2,
            "{}",
            det.len()
        );
    }

    #[test]
    fn follows_a_change_of_cadence() {
        let mut truth = steady(2.0, 32.0, 1.6);
        truth.extend(steady(32.0 + 1.0 / 2.3, 62.0, 2.3));
        let acc = walker(&truth, 64.0, 100.0, None, 4);
        let det = times(&detect_in_stream(&acc, &DetectorSettings::default()).unwrap());
        for (lo, hi) in [(0.0, 32.0), (32.0, 64.0)] {
            let n_true = truth.iter().filter(|&&t| t >= lo && t < hi).count() as i64;
            let n_det = det.iter().filter(|&&t| t >= lo && t < hi).count() as i64;
            assert!(
                (n_det - n_true).abs() <= 2,
                "{lo}..{hi}: {n_det} vs {n_true}"
            );
        }
        let f: Vec<f64> = detect_in_stream(&acc, &DetectorSettings::default())
            .unwrap()
            .iter()
            .filter(|s| s.t > 40.0)
            .filter_map(|s| s.frequency_hz)
            .collect();
        let mean = f.iter().sum::<f64>() / f.len() as f64;
        assert!((mean - 2.3).abs() < 0.05, "frequency {mean}");
    }

    #[test]
    fn a_second_bump_within_the_step_counts_once() {
        // A loose bag: a rebound at 45 % of the period with 70 % of the impact.
        let truth = steady(2.0, 62.0, 1.8);
        let acc = walker(&truth, 64.0, 100.0, Some((0.45, 0.7)), 5);
        let det = detect_in_stream(&acc, &DetectorSettings::default()).unwrap();
        assert!(
            (det.len() as i64 - truth.len() as i64).abs() <= 2,
            "default: {} vs {}",
            det.len(),
            truth.len()
        );
        let thesis = detect_in_stream(&acc, &DetectorSettings::thesis()).unwrap();
        assert!(
            thesis.len() as f64 > 1.3 * truth.len() as f64,
            "the thesis pipeline counts the rebound: {} vs {}",
            thesis.len(),
            truth.len()
        );
    }

    #[test]
    fn streaming_equals_batch_with_bounded_latency() {
        let mut truth = steady(2.0, 30.0, 1.9);
        truth.extend(steady(36.0, 60.0, 1.7));
        let acc = walker(&truth, 62.0, 100.0, None, 6);
        let batch = detect_in_stream(&acc, &DetectorSettings::default()).unwrap();
        let mut d = StepDetector::new(DetectorSettings::default()).unwrap();
        let mut streamed = Vec::new();
        let mut latency = Vec::new();
        for i in 0..acc.len() {
            let r = acc.row(i);
            let before = streamed.len();
            d.push(acc.t[i], [r[0], r[1], r[2]], &mut streamed);
            for s in &streamed[before..] {
                latency.push((s.t, acc.t[i] - s.t));
            }
        }
        d.finish(&mut streamed);
        assert_eq!(streamed, batch);
        // Past the first seconds of each walk (the periodicity gate), a step is out within 1 s.
        for &(t, l) in &latency {
            if (6.0..30.0).contains(&t) || (40.0..60.0).contains(&t) {
                assert!(l <= 1.0, "step at {t:.2} s came out {l:.2} s late");
            }
            assert!(l <= 3.5, "step at {t:.2} s came out {l:.2} s late");
        }
    }

    #[test]
    fn irregular_sampling_gives_the_same_steps() {
        let truth = steady(2.0, 40.0, 1.8);
        let uniform = walker(&truth, 42.0, 100.0, None, 7);
        // The same walk at ~200 Hz with jitter and duplicated rows, as phones deliver it.
        let fine = walker(&truth, 42.0, 200.0, None, 7);
        let mut n = Noise(8);
        let mut jittered = Stream::xyz(SensorKind::Accelerometer);
        let mut last = f64::NEG_INFINITY;
        for i in 0..fine.len() {
            let t = (fine.t[i] + n.uniform() * 0.002).max(last);
            last = t;
            jittered.push(t, fine.row(i));
            if i % 97 == 0 {
                jittered.push(t, fine.row(i));
            }
        }
        let a = times(&detect_in_stream(&uniform, &DetectorSettings::default()).unwrap());
        let b = times(&detect_in_stream(&jittered, &DetectorSettings::default()).unwrap());
        assert!((a.len() as i64 - b.len() as i64).abs() <= 1);
        assert!(match_pairs(&a, &b, 0.03).len() + 1 >= a.len());
    }

    #[test]
    fn nonsense_settings_are_refused() {
        for bad in [
            DetectorSettings {
                rate_hz: 0.0,
                ..Default::default()
            },
            DetectorSettings {
                lowpass_hz: 60.0,
                ..Default::default()
            },
            DetectorSettings {
                stride_max_s: 5.0,
                ..Default::default()
            },
            DetectorSettings {
                merge_gap: 1.5,
                ..Default::default()
            },
        ] {
            assert!(matches!(StepDetector::new(bad), Err(Error::Settings(_))));
        }
        assert!(DetectorSettings::preset("nope").is_err());
        assert_eq!(
            DetectorSettings::preset("thesis").unwrap(),
            DetectorSettings::thesis()
        );
    }

    #[test]
    fn thesis_preset_is_the_thesis_pipeline() {
        let s = DetectorSettings::thesis();
        assert_eq!(s.method, Method::Salvi);
        assert_eq!((s.lowpass_hz, s.walk_window_s, s.walk_std), (5.0, 0.8, 0.6));
        assert_eq!((s.smooth_len, s.smooth_sd, s.score_len), (13, 0.35, 35));
        assert_eq!((s.threshold_sd, s.min_interval_s), (1.2, 0.2));
        assert_eq!(s.stats_window_s, None);
    }
}
