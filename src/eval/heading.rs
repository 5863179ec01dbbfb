//! Step headings against the walking direction of a reference trajectory (motion capture):
//! the azimuth of the horizontal displacement over the same window the heading was estimated
//! on (the last stride before the step: over a stride the body's sway cancels), used only
//! while the reference moves faster than `min_speed` and has no gap.

use serde::Serialize;

use super::Stats;
use crate::error::{Error, Result};
use crate::recording::{PoseSample, Recording};
use crate::steps::heading::{HeadingMethod, wrap};

/// The reference walking direction over `[t0, t1]`: azimuth (clockwise from north, rad) of
/// the displacement; `None` across gaps (> 0.1 s between frames), outside the reference, or
/// slower than `min_speed` m/s.
pub fn walking_direction(
    reference: &[PoseSample],
    t0: f64,
    t1: f64,
    min_speed: f64,
) -> Option<f64> {
    let at = |x: f64| -> Option<[f64; 3]> {
        let i = reference.partition_point(|r| r.t < x);
        if i == 0 || i >= reference.len() {
            return None;
        }
        let (a, b) = (&reference[i - 1], &reference[i]);
        if b.t - a.t > 0.1 {
            return None;
        }
        let (pa, pb) = (a.position?, b.position?);
        let f = (x - a.t) / (b.t - a.t);
        Some([
            pa[0] + f * (pb[0] - pa[0]),
            pa[1] + f * (pb[1] - pa[1]),
            pa[2] + f * (pb[2] - pa[2]),
        ])
    };
    // No gap anywhere in the window.
    let lo = reference.partition_point(|r| r.t < t0);
    let hi = reference.partition_point(|r| r.t <= t1);
    if t1 <= t0 || hi <= lo + 1 || reference[lo..hi].windows(2).any(|w| w[1].t - w[0].t > 0.1) {
        return None;
    }
    let (p0, p1) = (at(t0)?, at(t1)?);
    let (de, dn) = (p1[0] - p0[0], p1[1] - p0[1]);
    let speed = de.hypot(dn) / (t1 - t0);
    (speed >= min_speed).then(|| de.atan2(dn))
}

#[derive(Clone, Debug, Serialize)]
pub struct HeadingScore {
    /// Steps with a heading and a reference direction.
    pub steps: usize,
    /// |estimated − reference|, degrees.
    pub abs_error_deg: Stats,
    /// Mean signed error (estimated − reference), degrees: a constant offset between the
    /// phone's axis and the walking direction shows here.
    pub mean_signed_deg: f64,
}

/// Errors of step headings (rad) against the reference direction over each heading's
/// window `(t0, t1)`.
pub fn score(
    windows: &[(f64, f64)],
    headings: &[Option<f64>],
    reference: &[PoseSample],
) -> HeadingScore {
    let mut abs = Vec::new();
    let mut signed = Vec::new();
    for (&(t0, t1), h) in windows.iter().zip(headings) {
        let (Some(h), Some(r)) = (h, walking_direction(reference, t0, t1, 0.3)) else {
            continue;
        };
        let e = wrap(h - r).to_degrees();
        abs.push(e.abs());
        signed.push(e);
    }
    HeadingScore {
        steps: abs.len(),
        abs_error_deg: Stats::of(&abs),
        mean_signed_deg: if signed.is_empty() {
            0.0
        } else {
            signed.iter().sum::<f64>() / signed.len() as f64
        },
    }
}

/// One recording's step headings against its reference walking direction.
#[derive(Clone, Debug, Serialize)]
pub struct HeadingRow {
    pub name: String,
    pub carrying_mode: Option<String>,
    pub method: HeadingMethod,
    #[serde(flatten)]
    pub score: HeadingScore,
}

/// Steps and headings of `rec` by the pipeline with `o` (as `pdr track` computes them),
/// scored against the recording's reference trajectory.
pub fn score_recording(rec: &Recording, o: &crate::pipeline::Options) -> Result<HeadingRow> {
    let reference = rec.truth.orientation.as_deref().ok_or_else(|| {
        Error::no_truth(
            &rec.source,
            "has no reference trajectory to evaluate headings against",
        )
    })?;
    let sh = crate::pipeline::steps_and_headings(rec, o)?;
    let w: Vec<(f64, f64)> = sh.steps.iter().map(crate::steps::heading::window).collect();
    let h: Vec<Option<f64>> = sh.steps.iter().map(|s| s.heading).collect();
    Ok(HeadingRow {
        name: rec.name.clone(),
        carrying_mode: rec.meta.carrying_mode.clone(),
        method: o
            .settings
            .heading
            .method
            .resolve(rec.meta.carrying_mode.as_deref()),
        score: score(&w, &h, reference),
    })
}

/// The table `pdr eval headings` prints.
pub fn table(rows: &[HeadingRow]) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<36} {:<13} {:<6} {:>6} {:>8} {:>8} {:>6} {:>8}",
        "recording", "mode", "method", "steps", "mean", "median", "p90", "signed"
    );
    for r in rows {
        let s = &r.score;
        let _ = writeln!(
            o,
            "{:<36} {:<13} {:<6} {:>6} {:>8.1} {:>8.1} {:>6.1} {:>+8.1}",
            r.name,
            r.carrying_mode.as_deref().unwrap_or("-"),
            format!("{:?}", r.method).to_lowercase(),
            s.steps,
            s.abs_error_deg.mean,
            s.abs_error_deg.median,
            s.abs_error_deg.p90,
            s.mean_signed_deg
        );
    }
    let _ = writeln!(
        o,
        "\nstep heading error against the reference walking direction, degrees"
    );
    o
}
