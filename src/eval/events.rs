//! Detected events against the true ones: per type, one-to-one matching within a
//! tolerance (nearest first), precision, recall and detections per minute; for simulated
//! walks also the error of the estimated watch clock offset.
//!
//! Recordings with labelled activity segments (an activity data set) are scored against the
//! segments: a detection matches a segment of its type when its time falls inside it, give
//! or take [`SEGMENT_SLACK_S`], one detection per segment (the first); a second detection in
//! the same segment is a false one. Turns (`turn_left`, `turn_right`) count as one type
//! `turn` against `turning` segments, with the direction checked where the labels give it;
//! `stand_up` against `standing_up`, `sit_down` against `sitting_down`, `still` against
//! `seated`.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;

use serde::Serialize;

use crate::error::Result;
use crate::recording::{Recording, SensorKind};
use crate::settings::EventSettings;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Counts {
    pub truth: usize,
    pub detected: usize,
    pub matched: usize,
    /// Turns against labelled segments: matched turns whose direction was labelled, and
    /// of those the ones detected in the right direction.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direction: Option<[usize; 2]>,
}

/// How far outside a labelled segment a detection still matches it, s.
pub const SEGMENT_SLACK_S: f64 = 0.5;

/// A detected event type → the type it is scored as and the activity label it matches.
pub fn segment_type(kind: &str) -> Option<(&'static str, &'static str)> {
    Some(match kind {
        "turn_left" | "turn_right" => ("turn", "turning"),
        "stand_up" => ("stand_up", "standing_up"),
        "sit_down" => ("sit_down", "sitting_down"),
        "still" => ("still", "seated"),
        _ => return None,
    })
}

/// Detections against labelled segments, per scored type (see the module docs).
pub fn score_segments(
    activities: &[crate::recording::Activity],
    detected: &[crate::recording::Event],
) -> BTreeMap<String, Counts> {
    let mut out: BTreeMap<String, Counts> = BTreeMap::new();
    for (ty, label) in [
        ("turn", "turning"),
        ("stand_up", "standing_up"),
        ("sit_down", "sitting_down"),
        ("still", "seated"),
    ] {
        let segs: Vec<_> = activities.iter().filter(|a| a.label == label).collect();
        let dets: Vec<_> = detected
            .iter()
            .filter(|e| segment_type(&e.kind).is_some_and(|(t, _)| t == ty))
            .collect();
        if segs.is_empty() && dets.is_empty() {
            continue;
        }
        let mut used = vec![false; segs.len()];
        let mut c = Counts {
            truth: segs.len(),
            detected: dets.len(),
            ..Default::default()
        };
        let mut dir = [0usize; 2];
        for e in &dets {
            let hit = segs.iter().enumerate().find(|(i, s)| {
                !used[*i] && e.t >= s.start - SEGMENT_SLACK_S && e.t <= s.end + SEGMENT_SLACK_S
            });
            if let Some((i, s)) = hit {
                used[i] = true;
                c.matched += 1;
                if let Some(d) = &s.direction {
                    dir[0] += 1;
                    if e.kind.strip_prefix("turn_") == Some(d.as_str()) {
                        dir[1] += 1;
                    }
                }
            }
        }
        if ty == "turn" {
            c.direction = Some(dir);
        }
        out.insert(ty.to_string(), c);
    }
    out
}

impl Counts {
    /// matched / detected; unknown (NaN) without any truth of the type (a data set that
    /// does not label it), as recall is.
    pub fn precision(&self) -> f64 {
        if self.truth == 0 {
            f64::NAN
        } else {
            ratio(self.matched, self.detected)
        }
    }

    pub fn recall(&self) -> f64 {
        ratio(self.matched, self.truth)
    }
}

fn ratio(a: usize, b: usize) -> f64 {
    if b == 0 {
        f64::NAN
    } else {
        a as f64 / b as f64
    }
}

/// One recording's events.
#[derive(Clone, Debug, Serialize)]
pub struct EventRow {
    pub name: String,
    pub minutes: f64,
    pub per_type: BTreeMap<String, Counts>,
    /// Estimated − true watch clock offset, s (simulated walks: `sim.toml` beside them;
    /// devices on one clock: the reader says so).
    pub offset_error_s: Option<f64>,
    /// Scored against labelled activity segments.
    pub segments: bool,
}

/// Detects the events of `rec` (steps and headings from the default pipeline) and
/// matches them to its true events within `tolerance_s`.
pub fn score_recording(
    rec: &Recording,
    settings: &EventSettings,
    tolerance_s: f64,
) -> Result<EventRow> {
    let sh = crate::pipeline::steps_and_headings(rec, &Default::default())?;
    let d = crate::events::detect(rec, &sh.steps, settings)?;
    let truth = rec.truth.events.clone().unwrap_or_default();
    let segments = rec.truth.activities.as_deref();
    let mut per_type = segments
        .map(|a| score_segments(a, &d.events))
        .unwrap_or_default();
    // With segments, the types they score are done; the others match point events.
    let scored = |k: &str| segments.is_some() && segment_type(k).is_some();
    let kinds: BTreeSet<&str> = truth
        .iter()
        .map(|e| e.kind.as_str())
        .chain(d.events.iter().map(|e| e.kind.as_str()))
        .filter(|k| !scored(k))
        .collect();
    for k in kinds {
        let tt: Vec<f64> = truth.iter().filter(|e| e.kind == k).map(|e| e.t).collect();
        let dd: Vec<f64> = d
            .events
            .iter()
            .filter(|e| e.kind == k)
            .map(|e| e.t)
            .collect();
        let pairs = super::steps::match_pairs(&tt, &dd, tolerance_s);
        per_type.insert(
            k.to_string(),
            Counts {
                truth: tt.len(),
                detected: dd.len(),
                matched: pairs.len(),
                direction: None,
            },
        );
    }
    let acc = rec.require(SensorKind::Accelerometer)?;
    let minutes = (acc.t[acc.len() - 1] - acc.t[0]) / 60.0;
    // The true offset: a simulated walk's sim.toml, or what the reader knows (devices that
    // share a clock).
    let true_offset = std::fs::read_to_string(rec.source.join("sim.toml"))
        .ok()
        .and_then(|s| s.parse::<toml::Table>().ok())
        .and_then(|t| t.get("watch_offset_s").and_then(|v| v.as_float()))
        .or_else(|| {
            rec.meta
                .extra
                .get("watch_offset_s")
                .and_then(|v| v.parse().ok())
        })
        .map(|o: f64| {
            // Plus any shift applied to the watch's timestamps since.
            o + rec
                .meta
                .extra
                .get("watch_shift_s")
                .and_then(|v| v.parse::<f64>().ok())
                .unwrap_or(0.0)
        });
    Ok(EventRow {
        name: rec.name.clone(),
        minutes,
        per_type,
        offset_error_s: match (d.watch_offset_s, true_offset) {
            (Some(e), Some(t)) => Some(e - t),
            _ => None,
        },
        segments: segments.is_some(),
    })
}

/// Counts summed over recordings, per type, and the minutes they span.
pub fn pool(rows: &[EventRow]) -> (BTreeMap<String, Counts>, f64) {
    let mut pooled: BTreeMap<String, Counts> = BTreeMap::new();
    for r in rows {
        for (k, c) in &r.per_type {
            let p = pooled.entry(k.clone()).or_default();
            p.truth += c.truth;
            p.detected += c.detected;
            p.matched += c.matched;
            if let Some([n, ok]) = c.direction {
                let d = p.direction.get_or_insert([0, 0]);
                d[0] += n;
                d[1] += ok;
            }
        }
    }
    (pooled, rows.iter().map(|r| r.minutes).sum())
}

/// `{pooled, minutes, max_abs_offset_error_s}` for JSON.
pub fn summary_json(rows: &[EventRow]) -> serde_json::Value {
    let (pooled, minutes) = pool(rows);
    let worst = rows
        .iter()
        .filter_map(|r| r.offset_error_s.map(f64::abs))
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
    serde_json::json!({
        "pooled": pooled.iter().map(|(k, c)| (k.clone(), serde_json::json!({
            "truth": c.truth, "detected": c.detected, "matched": c.matched,
            "precision": c.precision(), "recall": c.recall(),
            "direction_right": c.direction.map(|[n, ok]| ok as f64 / n.max(1) as f64),
            "per_minute": c.detected as f64 / minutes.max(1e-9),
        }))).collect::<serde_json::Map<_, _>>(),
        "minutes": minutes,
        "max_abs_offset_error_s": worst,
    })
}

/// The table `pdr eval events` prints.
pub fn table(rows: &[EventRow], tolerance_s: f64) -> String {
    let (pooled, minutes) = pool(rows);
    let mut o = String::new();
    let _ = writeln!(
        o,
        "events of {} recording(s), {:.1} minutes, tolerance ±{} s",
        rows.len(),
        minutes,
        tolerance_s
    );
    let _ = writeln!(
        o,
        "{:<14} {:>6} {:>8} {:>8} {:>9} {:>8} {:>8}",
        "type", "truth", "detected", "matched", "precision", "recall", "per min"
    );
    // Precision needs detections, recall needs truth: say which is missing.
    let cell = |x: f64, none: &str| {
        if x.is_finite() {
            format!("{x:.3}")
        } else {
            none.to_string()
        }
    };
    for (k, c) in &pooled {
        let _ = writeln!(
            o,
            "{:<14} {:>6} {:>8} {:>8} {:>9} {:>8} {:>8.2}",
            k,
            c.truth,
            c.detected,
            c.matched,
            cell(
                c.precision(),
                if c.truth == 0 { "no truth" } else { "none" }
            ),
            cell(c.recall(), "no truth"),
            c.detected as f64 / minutes.max(1e-9)
        );
    }
    if let Some([n, ok]) = pooled.get("turn").and_then(|c| c.direction) {
        let _ = writeln!(
            o,
            "turn direction right on {ok} of {n} matched turns with a labelled direction ({:.3})",
            ok as f64 / n.max(1) as f64
        );
    }
    if rows.iter().any(|r| r.segments) {
        let _ = writeln!(
            o,
            "labelled segments: a detection inside its segment ±{SEGMENT_SLACK_S} s matches it (turn: turning, stand_up: standing_up, sit_down: sitting_down, still: seated)"
        );
    }
    let offsets: Vec<f64> = rows.iter().filter_map(|r| r.offset_error_s).collect();
    if !offsets.is_empty() {
        let worst = offsets.iter().map(|o| o.abs()).fold(0.0, f64::max);
        let _ = writeln!(
            o,
            "watch clock offset: worst error {:.1} ms over {} recording(s)",
            worst * 1000.0,
            offsets.len()
        );
    }
    o
}
