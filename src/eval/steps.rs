//! Step-detection metrics: count error, and one-to-one matching of detected to true step
//! instants within a tolerance (greedy, nearest pairs first) for precision, recall and F1.

use std::collections::BTreeMap;
use std::fmt::Write;

use serde::Serialize;

use super::{Num, Stats};
use crate::error::{Error, Result};
use crate::recording::Recording;
use crate::steps::{DetectorSettings, detect_steps};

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
    let median_offset_s = crate::math::median(&mut offsets);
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

/// One recording's step detection against its true steps.
#[derive(Clone, Debug, Serialize)]
pub struct StepRow {
    pub name: String,
    pub path: String,
    pub carrying_mode: Option<String>,
    #[serde(flatten)]
    pub score: StepScore,
}

/// Detects the steps of `rec` and scores them against its true steps (debounced at
/// `debounce_s`) within `tolerance_s`.
pub fn score_recording(
    rec: &Recording,
    settings: &DetectorSettings,
    tolerance_s: f64,
    debounce_s: f64,
) -> Result<StepRow> {
    let truth = rec.truth.steps.as_deref().ok_or_else(|| {
        Error::no_truth(&rec.source, "has no ground-truth steps to evaluate against")
    })?;
    let truth = debounce(truth, debounce_s);
    let det: Vec<f64> = detect_steps(rec, settings)?.iter().map(|s| s.t).collect();
    Ok(StepRow {
        name: rec.name.clone(),
        path: rec.source.display().to_string(),
        carrying_mode: rec.meta.carrying_mode.clone(),
        score: score(&det, &truth, tolerance_s),
    })
}

/// The summary of a group of recordings.
#[derive(Clone, Debug, Serialize)]
pub struct StepGroup {
    pub recordings: usize,
    pub abs_count_error_pct: Stats,
    pub mean_signed_count_error_pct: f64,
    pub worst: Option<String>,
    pub pooled_f1: f64,
}

pub fn group(rows: &[&StepRow]) -> StepGroup {
    let abs: Vec<f64> = rows.iter().map(|r| r.score.count_error_pct.abs()).collect();
    let worst = rows
        .iter()
        .max_by(|a, b| {
            a.score
                .count_error_pct
                .abs()
                .total_cmp(&b.score.count_error_pct.abs())
        })
        .map(|r| r.name.clone());
    let scores: Vec<_> = rows.iter().map(|r| r.score).collect();
    StepGroup {
        recordings: rows.len(),
        abs_count_error_pct: Stats::of(&abs),
        mean_signed_count_error_pct: super::mean(rows.iter().map(|r| r.score.count_error_pct)),
        worst,
        pooled_f1: pooled_f1(&scores),
    }
}

/// All recordings' summary and one per carrying mode.
pub fn summaries(rows: &[StepRow]) -> (StepGroup, BTreeMap<String, StepGroup>) {
    let all: Vec<&StepRow> = rows.iter().collect();
    let modes = super::by_carrying_mode(rows, |r| r.carrying_mode.as_deref());
    (
        group(&all),
        modes.iter().map(|(k, v)| (k.clone(), group(v))).collect(),
    )
}

/// What `pdr eval steps --json` prints: the setup, each recording's row, the summaries,
/// and the failed and skipped recordings. `preset` names the settings' preset.
pub fn report_json(
    rows: &[StepRow],
    failures: &[(std::path::PathBuf, Error)],
    preset: &str,
    settings: &DetectorSettings,
    tolerance_s: f64,
    debounce_s: f64,
) -> serde_json::Value {
    let (summary, modes) = summaries(rows);
    serde_json::json!({
        "preset": preset,
        "tolerance_s": tolerance_s,
        "truth_debounce_s": debounce_s,
        "settings": settings,
        "recordings": rows,
        "summary": summary,
        "per_carrying_mode": modes,
        "failed": super::batch::failures_json(failures),
        "skipped": super::batch::skipped_json(failures),
    })
}

/// The table `pdr eval steps` prints; `setup` says the preset, tolerance and debounce.
pub fn table(rows: &[StepRow], setup: &str) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<36} {:<13} {:>6} {:>8} {:>8} {:>6} {:>6} {:>6}",
        "recording", "mode", "true", "detected", "error %", "P", "R", "F1"
    );
    for r in rows {
        let s = &r.score;
        let _ = writeln!(
            o,
            "{:<36} {:<13} {:>6} {:>8} {:>8.2} {:>6.3} {:>6.3} {:>6.3}",
            r.name,
            r.carrying_mode.as_deref().unwrap_or("-"),
            s.truth,
            s.detected,
            s.count_error_pct,
            s.precision,
            s.recall,
            s.f1
        );
    }
    let line = |o: &mut String, label: &str, g: &StepGroup| {
        let _ = writeln!(
            o,
            "{:<24} {:>3} rec  |count error| mean {:>5.2} %  median {:>5.2} %  max {:>6.2} %  signed mean {:>+6.2} %  pooled F1 {:.3}",
            label,
            g.recordings,
            Num(g.abs_count_error_pct.mean),
            Num(g.abs_count_error_pct.median),
            Num(g.abs_count_error_pct.max),
            Num(g.mean_signed_count_error_pct),
            Num(g.pooled_f1)
        );
    };
    let (all, modes) = summaries(rows);
    let _ = writeln!(o, "\n{setup}");
    line(&mut o, "all", &all);
    for (m, g) in &modes {
        line(&mut o, m, g);
    }
    if let Some(w) = all.worst {
        let _ = writeln!(o, "worst: {w}");
    }
    o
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
