//! The windowed peak detector of Salvi et al. (2018), as the thesis uses it (van Ingen 2020,
//! §3-1), after the shared front end (magnitude, resampling, low-pass, walk detection):
//!
//! 3. **filtering**: Gaussian window of `smooth_len` samples, relative sd `smooth_sd`
//!    (the sample counts assume `rate_hz`, 100 Hz by default: 13 samples = 0.13 s);
//! 4. **scoring**: mean difference (thesis eq. 3-1), `score_len` samples:
//!    `s_i = (Σ_{k<c} (x_c − x_k) + Σ_{k>c} (x_c − x_k)) / (N − 1)` with `c` the centre;
//! 5. **detection**: running mean and std of the scores; a walking sample whose score
//!    exceeds the mean by `threshold_sd` std is a candidate. Salvi keeps the statistics since
//!    the start (`stats_window_s = None`); a moving window adapts to the walker;
//! 6. **post-processing**: of candidates closer than `min_interval_s` keep the largest.

use std::collections::VecDeque;

use super::detector::{DetectorSettings, Peak, Sample, TraceRow};
use crate::signal::{MovingStats, gaussian_kernel};

/// Running statistics of the scores: cumulative (Salvi) or over a moving window.
#[derive(Clone, Debug)]
enum ScoreStats {
    /// Since the start; trusted after `warm` scores.
    Cumulative {
        n: u64,
        mean: f64,
        m2: f64,
        warm: u64,
    },
    /// Over a window; trusted after `warm` scores.
    Window(MovingStats, usize),
}

/// Salvi waits for 15 scores (0.15 s at 100 Hz) before trusting the cumulative statistics.
const CUMULATIVE_WARM_S: f64 = 0.15;
/// While a window fills, its statistics so far count after 0.5 s: waiting for a full window
/// would miss the first steps of every walk.
const WINDOW_WARM_S: f64 = 0.5;

impl ScoreStats {
    fn push(&mut self, x: f64) -> Option<(f64, f64)> {
        match self {
            ScoreStats::Cumulative { n, mean, m2, warm } => {
                *n += 1;
                let d = x - *mean;
                *mean += d / *n as f64;
                *m2 += d * (x - *mean);
                (*n > *warm).then(|| (*mean, (*m2 / *n as f64).sqrt()))
            }
            ScoreStats::Window(m, warm) => {
                m.push(x);
                (m.count() >= *warm).then(|| (m.mean(), m.std()))
            }
        }
    }
}

#[derive(Clone, Debug)]
pub(crate) struct Salvi {
    taps: Vec<f64>,
    score_len: usize,
    threshold_sd: f64,
    min_interval_s: f64,
    smooth_win: VecDeque<Sample>,
    score_win: VecDeque<Sample>,
    stats: ScoreStats,
    /// The best candidate of the current cluster: (t, score).
    current: Option<(f64, f64)>,
    last_peak: Option<f64>,
}

impl Salvi {
    pub fn new(s: &DetectorSettings) -> Self {
        let stats = match s.stats_window_s {
            None => ScoreStats::Cumulative {
                n: 0,
                mean: 0.0,
                m2: 0.0,
                warm: (CUMULATIVE_WARM_S * s.rate_hz).round() as u64,
            },
            Some(w) => ScoreStats::Window(
                MovingStats::new((w * s.rate_hz).round().max(16.0) as usize),
                (WINDOW_WARM_S * s.rate_hz).round() as usize,
            ),
        };
        let score_len = s.score_len | 1;
        Salvi {
            taps: gaussian_kernel(s.smooth_len, s.smooth_sd),
            score_len,
            threshold_sd: s.threshold_sd,
            min_interval_s: s.min_interval_s,
            smooth_win: VecDeque::with_capacity(s.smooth_len),
            score_win: VecDeque::with_capacity(score_len),
            stats,
            current: None,
            last_peak: None,
        }
    }

    /// One sample of the front end; a confirmed peak is returned.
    pub fn push(&mut self, s: Sample, trace: Option<&mut Vec<TraceRow>>, out: &mut Vec<Peak>) {
        // Gaussian filter, centred: carries the centre sample's time and flags along.
        if self.smooth_win.len() == self.taps.len() {
            self.smooth_win.pop_front();
        }
        self.smooth_win.push_back(s);
        if self.smooth_win.len() < self.taps.len() {
            return;
        }
        let c = self.smooth_win[self.taps.len() / 2];
        let sm: f64 = self
            .smooth_win
            .iter()
            .zip(&self.taps)
            .map(|(s, w)| s.x * w)
            .sum();
        let smoothed = Sample { x: sm, ..c };
        // Mean-difference score of the centre of the scoring window (eq. 3-1).
        if self.score_win.len() == self.score_len {
            self.score_win.pop_front();
        }
        self.score_win.push_back(smoothed);
        if self.score_win.len() < self.score_len {
            return;
        }
        let n = self.score_len;
        let mid = self.score_win[n / 2];
        let sum: f64 = self.score_win.iter().map(|s| s.x).sum();
        let score = (n as f64 * mid.x - sum) / (n - 1) as f64;
        if let Some(p) = self.detect(mid, score, trace) {
            out.push(p);
        }
    }

    fn detect(&mut self, s: Sample, score: f64, trace: Option<&mut Vec<TraceRow>>) -> Option<Peak> {
        let stats = self.stats.push(score);
        let threshold = stats.map(|(mean, sd)| mean + self.threshold_sd * sd);
        let candidate = s.walking && threshold.is_some_and(|th| score > th) && score > 0.0;
        if let Some(tr) = trace {
            tr.push(TraceRow {
                t: s.t,
                smoothed: s.x,
                score,
                threshold: threshold.unwrap_or(f64::NAN),
                candidate,
            });
        }
        let gap = self.min_interval_s;
        let mut out = None;
        // Post-processing: a cluster ends when `gap` has passed since its best candidate.
        if let Some((tc, _)) = self.current
            && s.t - tc > gap
        {
            self.current = None;
            self.last_peak = Some(tc);
            out = Some(Peak { t: tc });
        }
        if candidate {
            // A new peak too soon after the last one belongs to it: drop it.
            let too_soon = self.last_peak.is_some_and(|l| s.t - l <= gap);
            if !too_soon {
                match self.current {
                    Some((_, best)) if best >= score => {}
                    _ => self.current = Some((s.t, score)),
                }
            }
        }
        out
    }

    pub fn finish(&mut self) -> Option<Peak> {
        self.current.take().map(|(t, _)| Peak { t })
    }
}
