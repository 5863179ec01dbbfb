//! Step-detection metrics: count error, and one-to-one matching of detected to true step
//! instants within a tolerance (greedy, nearest pairs first) for precision, recall and F1.

use serde::Serialize;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StepScore {
    pub detected: usize,
    pub truth: usize,
    /// (detected − true) / true, %.
    pub count_error_pct: f64,
    pub matched: usize,
    pub precision: f64,
    pub recall: f64,
    pub f1: f64,
    /// Median of detected − true over the matched pairs, s (timing bias).
    pub median_offset_s: Option<f64>,
}

/// Matches sorted `detected` to sorted `truth` one to one within `tol` seconds: all pairs
/// closer than `tol`, nearest first, each instant used at most once. Returns the number of
/// matches.
pub fn match_instants(detected: &[f64], truth: &[f64], tol: f64) -> usize {
    match_pairs(detected, truth, tol).len()
}

/// The matched pairs `(detected index, true index)` of [`match_instants`].
pub fn match_pairs(detected: &[f64], truth: &[f64], tol: f64) -> Vec<(usize, usize)> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    let mut lo = 0;
    for (i, &d) in detected.iter().enumerate() {
        while lo < truth.len() && truth[lo] < d - tol {
            lo += 1;
        }
        let mut j = lo;
        while j < truth.len() && truth[j] <= d + tol {
            pairs.push(((d - truth[j]).abs(), i, j));
            j += 1;
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut used_d = vec![false; detected.len()];
    let mut used_t = vec![false; truth.len()];
    let mut out = Vec::new();
    for (_, i, j) in pairs {
        if !used_d[i] && !used_t[j] {
            used_d[i] = true;
            used_t[j] = true;
            out.push((i, j));
        }
    }
    out
}

pub fn score(detected: &[f64], truth: &[f64], tol: f64) -> StepScore {
    let pairs = match_pairs(detected, truth, tol);
    let matched = pairs.len();
    let mut offsets: Vec<f64> = pairs.iter().map(|&(i, j)| detected[i] - truth[j]).collect();
    let median_offset_s = crate::summary::median(&mut offsets);
    let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    let precision = ratio(matched, detected.len());
    let recall = ratio(matched, truth.len());
    StepScore {
        detected: detected.len(),
        truth: truth.len(),
        count_error_pct: if truth.is_empty() {
            f64::NAN
        } else {
            100.0 * (detected.len() as f64 - truth.len() as f64) / truth.len() as f64
        },
        matched,
        precision,
        recall,
        f1: if precision + recall > 0.0 {
            2.0 * precision * recall / (precision + recall)
        } else {
            0.0
        },
        median_offset_s,
    }
}

/// F1 over all recordings together (matches and counts summed).
pub fn pooled_f1(scores: &[StepScore]) -> f64 {
    let m: usize = scores.iter().map(|s| s.matched).sum();
    let d: usize = scores.iter().map(|s| s.detected).sum();
    let t: usize = scores.iter().map(|s| s.truth).sum();
    if d + t == 0 {
        f64::NAN
    } else {
        2.0 * m as f64 / (d + t) as f64
    }
}

/// Ground truth with contact bounce removed: a true step closer than `min_gap_s` to the
/// previous kept one is dropped. Foot switches bounce (the Oxford pads sometimes register
/// 0→1→0→1 within 0.27 s on one foot), and nobody takes two steps 0.3 s apart while
/// walking; `min_gap_s = 0` keeps the truth as recorded.
pub fn debounce(truth: &[f64], min_gap_s: f64) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(truth.len());
    for &t in truth {
        if out.last().is_none_or(|&l| t - l >= min_gap_s) {
            out.push(t);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greedy_nearest_matching() {
        // 1.0 could take 1.15 or 0.9; nearest first gives 1.0-0.9 (0.1)... and 1.2-1.15.
        let det = [1.0, 1.2, 3.0];
        let tru = [0.9, 1.15, 2.0];
        assert_eq!(match_instants(&det, &tru, 0.2), 2);
        let s = score(&det, &tru, 0.2);
        assert!((s.precision - 2.0 / 3.0).abs() < 1e-12 && (s.recall - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(s.count_error_pct, 0.0);
        // One true step cannot match two detections.
        assert_eq!(match_instants(&[1.0, 1.05], &[1.02], 0.2), 1);
        assert_eq!(match_instants(&[1.0], &[1.3], 0.2), 0);
        assert!((pooled_f1(&[s]) - 2.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn debounce_drops_bounces_only() {
        let t = [1.0, 1.5, 1.6, 2.0, 2.2, 2.5];
        assert_eq!(debounce(&t, 0.25), vec![1.0, 1.5, 2.0, 2.5]);
        assert_eq!(debounce(&t, 0.0), t.to_vec());
    }
}
