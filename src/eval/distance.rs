//! Walked-distance metrics: estimated (sum of step lengths) against the true distance.

use std::collections::BTreeMap;
use std::fmt::Write;

use serde::Serialize;

use super::{Num, Stats};
use crate::error::{Error, Result};
use crate::recording::Recording;
use crate::steps::{DetectorSettings, KnownDistance, Profile, detect_steps};

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DistanceScore {
    pub estimated_m: f64,
    pub true_m: f64,
    /// (estimated − true) / true, %.
    pub error_pct: f64,
}

pub fn score(estimated_m: f64, true_m: f64) -> DistanceScore {
    DistanceScore {
        estimated_m,
        true_m,
        error_pct: 100.0 * (estimated_m - true_m) / true_m,
    }
}

/// One walk's distance: the sum of its step lengths against the true distance.
#[derive(Clone, Debug, Serialize)]
pub struct DistRow {
    pub name: String,
    pub path: String,
    pub carrying_mode: Option<String>,
    pub person: Option<String>,
    /// The walking speed the recording states (SLE: slow, normal, fast).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub walking_speed: Option<String>,
    pub steps: usize,
    #[serde(flatten)]
    pub score: DistanceScore,
}

/// Detects the steps of `rec`, sizes them with `profile` (its per-person K unless
/// `global_k`) and scores the sum against the recording's true distance: a stated total,
/// else the lines between its waypoints on one floor over the steps between them
/// ([`KnownDistance`]).
pub fn score_recording(
    rec: &Recording,
    settings: &DetectorSettings,
    profile: &Profile,
    global_k: bool,
) -> Result<DistRow> {
    let known = KnownDistance::of(rec).ok_or_else(|| {
        Error::no_truth(
            &rec.source,
            "has no true walked distance (nor two waypoints on one floor) to evaluate against",
        )
    })?;
    let mut st = known.steps(&detect_steps(rec, settings)?);
    let person = rec.meta.extra.get("person").cloned();
    let who = if global_k { None } else { person.as_deref() };
    profile
        .apply(&mut st, rec.meta.person_height_m, who)
        .map_err(|e| match e {
            Error::Settings(m) => Error::invalid(&rec.source, m),
            e => e,
        })?;
    let est: f64 = st.iter().filter_map(|s| s.length_m).sum();
    Ok(DistRow {
        name: rec.name.clone(),
        path: rec.source.display().to_string(),
        carrying_mode: rec.meta.carrying_mode.clone(),
        person,
        walking_speed: rec.meta.extra.get("walking_speed").cloned(),
        steps: st.len(),
        score: score(est, known.distance_m),
    })
}

fn abs_stats(rows: &[&DistRow]) -> Stats {
    Stats::of(
        &rows
            .iter()
            .map(|r| r.score.error_pct.abs())
            .collect::<Vec<_>>(),
    )
}

fn signed_mean(rows: &[&DistRow]) -> f64 {
    super::mean(rows.iter().map(|r| r.score.error_pct))
}

/// The walks grouped by their stated walking speed (none when no walk states one).
fn by_speed(rows: &[DistRow]) -> BTreeMap<String, Vec<&DistRow>> {
    if rows.iter().all(|r| r.walking_speed.is_none()) {
        return BTreeMap::new();
    }
    super::by_carrying_mode(rows, |r| r.walking_speed.as_deref())
}

/// `{summary, per_carrying_mode, per_walking_speed}` for JSON (the last only when the walks
/// state their speed: a model that does not follow speed shows as a trend of the signed
/// error).
pub fn summary_json(rows: &[DistRow]) -> serde_json::Value {
    let all: Vec<&DistRow> = rows.iter().collect();
    let modes = super::by_carrying_mode(rows, |r| r.carrying_mode.as_deref());
    let group = |g: &BTreeMap<String, Vec<&DistRow>>| {
        g.iter()
            .map(|(k, v)| {
                (
                    k.clone(),
                    serde_json::json!({"abs_error_pct": abs_stats(v), "mean_signed_error_pct": signed_mean(v)}),
                )
            })
            .collect::<BTreeMap<_, _>>()
    };
    serde_json::json!({
        "summary": {
            "abs_error_pct": abs_stats(&all),
            "mean_signed_error_pct": signed_mean(&all),
        },
        "per_carrying_mode": group(&modes),
        "per_walking_speed": group(&by_speed(rows)),
    })
}

/// The table `pdr eval distance` prints; `profile_line` describes the profile used.
pub fn table(rows: &[DistRow], profile_line: &str) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<10} {:<48} {:>6} {:>9} {:>9} {:>8}",
        "person", "walk", "steps", "est. m", "true m", "error %"
    );
    for r in rows {
        let _ = writeln!(
            o,
            "{:<10} {:<48} {:>6} {:>9.2} {:>9.2} {:>8.2}",
            r.person.as_deref().unwrap_or("-"),
            r.name,
            r.steps,
            r.score.estimated_m,
            r.score.true_m,
            r.score.error_pct
        );
    }
    let _ = writeln!(o, "\n{profile_line}");
    let all: Vec<&DistRow> = rows.iter().collect();
    let groups = std::iter::once(("all".to_string(), all))
        .chain(super::by_carrying_mode(rows, |r| {
            r.carrying_mode.as_deref()
        }))
        .chain(
            by_speed(rows)
                .into_iter()
                .map(|(k, v)| (format!("{k} speed"), v)),
        );
    for (m, v) in groups {
        let s = abs_stats(&v);
        let _ = writeln!(
            o,
            "{:<16} {:>3} walks  |error| mean {:>5.2} %  median {:>5.2} %  p90 {:>5.2} %  max {:>5.2} %  signed mean {:>+6.2} %",
            m,
            s.n,
            Num(s.mean),
            Num(s.median),
            Num(s.p90),
            Num(s.max),
            signed_mean(&v)
        );
    }
    o
}
