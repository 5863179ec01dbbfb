//! pdr's default peak picker: peaks of the low-passed magnitude judged against the walker's
//! own step period, which the signal's autocorrelation gives.
//!
//! Why: Salvi's fixed 200 ms minimum interval and global score threshold count the second
//! bump that a loose pocket or a bag adds within each step (the thesis's back-pocket walk:
//! +46 %). Every stride (two steps) repeats, so the autocorrelation of the magnitude over the
//! last few seconds has its highest peak at the stride; half of it is the step period T.
//! With T known, a step is a local maximum that is
//! - the largest sample within ±`peak_window`·T (one peak per step),
//! - prominent: it rises above the lowest sample of the preceding T by more than
//!   `prominence_sd` × the std of the signal over the last `amplitude_window_s`
//!   (an adaptive threshold, no per-recording constants),
//! - in a walking period (the shared front end's walk detection),
//!
//! and of two steps closer than `merge_gap`·T the larger is kept.
//!
//! The period is re-estimated every 0.2 s on a 12.5 Hz copy of the signal (the
//! autocorrelation is the only costly part; the signal is low-passed at 3 Hz, so the copy
//! loses nothing the period needs) and is the median of the last five estimates, so one bad
//! window cannot move it.
//!
//! Periodicity gate: handling the phone before and after a walk (taking it out, putting it
//! in a bag) makes peaks that pass every test above but do not repeat. Steps count only while
//! the autocorrelation at the stride, over its overlap, reaches `periodicity_min`; a step
//! found while the gate is closed waits up to `hold_s` for it to open (the first steps of a
//! walk, before the window has seen two strides) and is dropped otherwise.
//!
//! Memory is bounded (a few seconds of samples). Latency while walking: `merge_gap`·T after
//! the peak (at most about 0.7 s) plus the low-pass delay; at the start of a walk, up to
//! `hold_s`.

use std::collections::VecDeque;

use super::detector::{DetectorSettings, Peak, Sample, TraceRow};
use crate::signal::MovingStats;

/// Rate of the copy the autocorrelation runs on, Hz (the signal is low-passed well below).
const ACF_RATE_HZ: f64 = 12.5;
/// How often the period is re-estimated, s.
const ACF_EVERY_S: f64 = 0.2;
/// Estimates the period is the median of.
const ACF_MEDIAN_OF: usize = 5;
/// Step periods outside this range are clamped, s (cadence 55–240 steps/min).
const PERIOD_RANGE_S: (f64, f64) = (0.25, 1.1);
/// Step period assumed before the first estimate, s (a typical 110 steps/min).
const PERIOD_START_S: f64 = 0.55;

/// A burst starts from standing: at least this long without walking before it, s.
const BURST_STAND_S: f64 = 1.0;
/// ... and its first step within this long of the walking's onset, s.
const BURST_ONSET_S: f64 = 2.5;
/// Step intervals a burst may have, s (cadence 65–200 steps/min).
const BURST_INTERVAL_S: (f64, f64) = (0.3, 0.92);

fn interval_ok(dt: f64) -> bool {
    (BURST_INTERVAL_S.0..=BURST_INTERVAL_S.1).contains(&dt)
}

/// Does an interval continue a burst whose interval was `dt`?
fn in_rhythm(gap: f64, dt: f64, ratio: f64) -> bool {
    interval_ok(gap) && gap.max(dt) / gap.min(dt) <= ratio
}

/// The mean interval of the last `n` peaks when they keep a walking rhythm.
fn regular_burst(peaks: &VecDeque<Peak>, n: usize, ratio: f64) -> Option<f64> {
    if n < 2 || peaks.len() < n {
        return None;
    }
    let last: Vec<f64> = peaks.iter().rev().take(n).map(|p| p.t).collect();
    let dts: Vec<f64> = last.windows(2).map(|w| w[0] - w[1]).collect();
    let (lo, hi) = dts
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &d| (a.min(d), b.max(d)));
    (dts.iter().all(|&d| interval_ok(d)) && hi / lo <= ratio)
        .then(|| dts.iter().sum::<f64>() / dts.len() as f64)
}

#[derive(Clone, Debug)]
pub(crate) struct Periodic {
    fs: f64,
    peak_window: f64,
    prominence_sd: f64,
    merge_gap: f64,
    stride_s: (f64, f64),
    /// Recent samples at the full rate, for peak checks and prominence.
    buf: VecDeque<Sample>,
    buf_cap: usize,
    /// Absolute index of `buf[0]`, and of the next sample to check.
    first: u64,
    next_check: u64,
    amplitude: MovingStats,
    /// The decimated copy for the autocorrelation: (x, walking).
    acf: VecDeque<(f64, bool)>,
    acf_cap: usize,
    decimate: usize,
    phase: usize,
    since_estimate: usize,
    estimate_every: usize,
    estimates: VecDeque<f64>,
    period: f64,
    pending: Option<Sample>,
    /// Periodicity gate: the last autocorrelation window was periodic enough.
    periodicity_min: f64,
    hold_s: f64,
    periodic: bool,
    /// Confirmed peaks waiting for the gate (at most `hold_s` old).
    tentative: VecDeque<Peak>,
    /// The last peak let through by the burst rule and the burst's step interval, s: later
    /// peaks at that rhythm continue the burst.
    burst: Option<(f64, f64)>,
    burst_steps: usize,
    burst_ratio: f64,
    walk_lookahead: bool,
    /// When the walk detector last turned off, and the last onset of walking after at
    /// least `BURST_STAND_S` of standing.
    stood_since: Option<f64>,
    onset: Option<f64>,
    was_walking: bool,
    scratch: Vec<f64>,
}

impl Periodic {
    pub fn new(s: &DetectorSettings) -> Self {
        let fs = s.rate_hz;
        let decimate = ((fs / ACF_RATE_HZ).round() as usize).max(1);
        let acf_fs = fs / decimate as f64;
        let acf_cap = (s.period_window_s * acf_fs).round().max(8.0) as usize;
        // Prominence looks back one period, the peak check ±peak_window periods ahead.
        let buf_cap = ((PERIOD_RANGE_S.1 * (1.0 + s.peak_window) + 0.5) * fs).ceil() as usize;
        Periodic {
            fs,
            peak_window: s.peak_window,
            prominence_sd: s.prominence_sd,
            merge_gap: s.merge_gap,
            stride_s: (s.stride_min_s, s.stride_max_s),
            buf: VecDeque::with_capacity(buf_cap),
            buf_cap,
            first: 0,
            next_check: 0,
            amplitude: MovingStats::new((s.amplitude_window_s * fs).round().max(2.0) as usize),
            acf: VecDeque::with_capacity(acf_cap),
            acf_cap,
            decimate,
            phase: 0,
            since_estimate: 0,
            estimate_every: ((ACF_EVERY_S * acf_fs).round() as usize).max(1),
            estimates: VecDeque::with_capacity(ACF_MEDIAN_OF),
            period: PERIOD_START_S,
            pending: None,
            periodicity_min: s.periodicity_min,
            hold_s: s.hold_s,
            periodic: s.periodicity_min <= 0.0,
            tentative: VecDeque::new(),
            burst: None,
            burst_steps: s.burst_steps,
            burst_ratio: s.burst_ratio,
            walk_lookahead: s.walk_lookahead,
            stood_since: None,
            onset: None,
            was_walking: false,
            scratch: Vec::with_capacity(acf_cap),
        }
    }

    pub fn push(&mut self, s: Sample, mut trace: Option<&mut Vec<TraceRow>>, out: &mut Vec<Peak>) {
        if self.buf.len() == self.buf_cap {
            self.buf.pop_front();
            self.first += 1;
        }
        self.buf.push_back(s);
        self.amplitude.push(s.x);
        match (self.was_walking, s.walking) {
            (true, false) => self.stood_since = Some(s.t),
            (false, true) => {
                self.onset = self
                    .stood_since
                    .filter(|&t| s.t - t >= BURST_STAND_S)
                    .map(|_| s.t);
            }
            _ => {}
        }
        self.was_walking = s.walking;
        if self.phase == 0 {
            self.push_acf(s.x, s.walking);
        }
        self.phase = (self.phase + 1) % self.decimate;

        let newest = self.first + self.buf.len() as u64 - 1;
        let half = (self.peak_window * self.period * self.fs).round().max(1.0) as u64;
        while self.next_check + half <= newest {
            let c = self.next_check;
            self.next_check += 1;
            if c < self.first + 1 {
                continue;
            }
            if let Some(p) = self.check(c, half, trace.as_deref_mut()) {
                self.gate(p, s.t, out);
            }
        }
        if self.periodic {
            out.extend(self.tentative.drain(..));
        }
    }

    /// Emits a peak while the signal is periodic; otherwise holds it for `hold_s`, in case
    /// periodicity is confirmed soon (the first steps of a walk), then drops it. A short
    /// burst between pauses (three steps, too short for the autocorrelation's window) is let
    /// through when its own peaks keep a walking rhythm: intervals within the step periods
    /// and within `burst_ratio` of each other. Handling the phone does not keep a rhythm.
    fn gate(&mut self, p: Peak, now: f64, out: &mut Vec<Peak>) {
        if self.periodic {
            self.burst = None;
            out.extend(self.tentative.drain(..));
            out.push(p);
        } else if let Some((last, dt)) = self.burst
            && self.tentative.is_empty()
            && in_rhythm(p.t - last, dt, self.burst_ratio)
        {
            self.burst = Some((p.t, dt));
            out.push(p);
        } else {
            self.tentative.push_back(p);
            // A burst starts from standing (not from the phone being handled while walking,
            // nor at the recording's start).
            let from_standing = self.onset.is_some_and(|o| {
                self.tentative
                    .iter()
                    .rev()
                    .nth(self.burst_steps.saturating_sub(1))
                    .is_some_and(|first| first.t >= o - 0.5 && first.t - o <= BURST_ONSET_S)
            });
            if let Some(dt) = regular_burst(&self.tentative, self.burst_steps, self.burst_ratio)
                .filter(|_| from_standing)
            {
                self.burst = self.tentative.back().map(|q| (q.t, dt));
                out.extend(self.tentative.drain(..));
            }
        }
        while self
            .tentative
            .front()
            .is_some_and(|q| q.t < now - self.hold_s)
        {
            self.tentative.pop_front();
        }
    }

    pub fn finish(&mut self, out: &mut Vec<Peak>) {
        if let Some(p) = self.pending.take() {
            let now = p.t;
            self.gate(Peak { t: p.t }, now, out);
        }
    }

    /// Is the sample at absolute index `c` a step peak? Also confirms the pending peak once
    /// `merge_gap`·T has passed without a larger one.
    fn check(&mut self, c: u64, half: u64, trace: Option<&mut Vec<TraceRow>>) -> Option<Peak> {
        let i = (c - self.first) as usize;
        let s = self.buf[i];
        let merge = self.merge_gap * self.period;
        let mut out = None;
        if let Some(p) = self.pending
            && s.t - p.t >= merge
        {
            self.pending = None;
            out = Some(Peak { t: p.t });
        }
        let threshold = self.prominence_sd * self.amplitude.std();
        let local = s.x > self.buf[i - 1].x && s.x >= self.buf[i + 1].x;
        let mut accepted = false;
        let mut prominence = f64::NAN;
        if local || trace.is_some() {
            let back = (self.period * self.fs).round() as usize;
            let lo = i.saturating_sub(back);
            prominence = s.x
                - self
                    .buf
                    .range(lo..i)
                    .map(|v| v.x)
                    .fold(f64::INFINITY, f64::min);
        }
        // The walk detector's window trails: at the first step after standing it has not
        // yet seen the step. The peak check looks `half` ahead anyway, so the walking flag
        // there counts too (a window nearer to centred on the peak).
        let h = half as usize;
        let walking =
            s.walking || (self.walk_lookahead && self.buf.get(i + h).is_some_and(|v| v.walking));
        if local && walking && prominence > threshold {
            let before = self.buf.range(i.saturating_sub(h)..i).all(|v| v.x < s.x);
            let after = self.buf.range(i + 1..=i + h).all(|v| v.x <= s.x);
            if before && after {
                accepted = true;
                match self.pending {
                    Some(p) if p.x >= s.x => {}
                    _ => self.pending = Some(s),
                }
            }
        }
        if let Some(tr) = trace {
            tr.push(TraceRow {
                t: s.t,
                smoothed: s.x,
                score: prominence,
                threshold,
                candidate: accepted,
            });
        }
        out
    }

    fn push_acf(&mut self, x: f64, walking: bool) {
        if self.acf.len() == self.acf_cap {
            self.acf.pop_front();
        }
        self.acf.push_back((x, walking));
        self.since_estimate += 1;
        if self.since_estimate < self.estimate_every || self.acf.len() < self.acf_cap {
            return;
        }
        self.since_estimate = 0;
        // Only windows that are mostly walking say anything about the cadence.
        let walking = self.acf.iter().filter(|v| v.1).count();
        if 2 * walking < self.acf.len() {
            self.periodic = self.periodicity_min <= 0.0;
            return;
        }
        let estimate = self.estimate();
        self.periodic =
            self.periodicity_min <= 0.0 || estimate.is_some_and(|(_, r)| r >= self.periodicity_min);
        if let Some((t, _)) = estimate {
            if self.estimates.len() == ACF_MEDIAN_OF {
                self.estimates.pop_front();
            }
            self.estimates.push_back(t);
            let mut v: Vec<f64> = self.estimates.iter().copied().collect();
            v.sort_by(f64::total_cmp);
            self.period = v[v.len() / 2];
        }
    }

    /// The step period from the autocorrelation of the decimated window, s, and the
    /// autocorrelation at the stride (how periodic the window is).
    fn estimate(&mut self) -> Option<(f64, f64)> {
        let fs = self.fs / self.decimate as f64;
        let n = self.acf.len();
        let mean = self.acf.iter().map(|v| v.0).sum::<f64>() / n as f64;
        self.scratch.clear();
        self.scratch.extend(self.acf.iter().map(|v| v.0 - mean));
        let y = &self.scratch;
        let var = y.iter().map(|v| v * v).sum::<f64>() / n as f64;
        if var <= 1e-12 {
            return None;
        }
        // Normalised autocorrelation, biased (divided by n, not by the overlap): long lags
        // are damped, so a two-stride lag cannot beat the stride on noise.
        let r = |lag: usize| -> f64 {
            let s: f64 = y[lag..].iter().zip(&y[..n - lag]).map(|(a, b)| a * b).sum();
            s / n as f64 / var
        };
        let lo = ((self.stride_s.0 * fs).floor() as usize).max(2);
        let hi = ((self.stride_s.1 * fs).ceil() as usize).min(n - n / 4);
        if hi <= lo + 1 {
            return None;
        }
        let rs: Vec<f64> = (lo - 1..=hi + 1).map(r).collect();
        let at = |lag: usize| rs[lag + 1 - lo];
        let mut best = lo;
        for lag in lo..=hi {
            if at(lag) > at(best) {
                best = lag;
            }
        }
        if at(best) <= 0.0 {
            return None;
        }
        // Sub-sample lag by a parabola through the neighbours.
        let (a, b, c) = (at(best - 1), at(best), at(best + 1));
        let den = a - 2.0 * b + c;
        let offset = if den < 0.0 {
            (0.5 * (a - c) / den).clamp(-0.5, 0.5)
        } else {
            0.0
        };
        let stride = (best as f64 + offset) / fs;
        // The highest peak is the stride when left and right steps differ; then the half
        // lag shows a (lower) peak too. A lag above 1 s is a stride in any case: nobody
        // walks below 60 steps/min.
        let half_lo = ((0.4 * stride * fs).floor() as usize).max(1);
        let half_hi = (0.6 * stride * fs).ceil() as usize;
        let half_peak = (half_lo.max(2)..=half_hi).any(|l| {
            let (p, q, s) = (r(l - 1), r(l), r(l + 1));
            q > 0.0 && q >= p && q >= s
        });
        let period = if half_peak || stride > 1.0 {
            stride / 2.0
        } else {
            stride
        };
        // The gate compares the correlation over the overlap (unbiased), which does not
        // shrink with the lag.
        let strength = b * n as f64 / (n - best) as f64;
        Some((period.clamp(PERIOD_RANGE_S.0, PERIOD_RANGE_S.1), strength))
    }
}
