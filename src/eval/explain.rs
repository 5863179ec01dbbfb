//! Why a trajectory is wrong where it is (`pdr eval track --explain`): at each waypoint the
//! error split along and across the true direction of travel, the heading of the steps
//! against that direction, the distance walked against the waypoint polyline, and flags for
//! the events behind big errors; pooled, how much of the 75th percentile each part carries.
//!
//! The direction of travel at waypoint k is that of the polyline segment from waypoint
//! k − 1 to k. Along-track error (positive: the estimate is ahead) mostly comes from the
//! step length (the scale) or a turn taken at the wrong time; cross-track error from the
//! heading or from the cloud choosing the wrong corridor.

use serde::Serialize;

use super::track::METHODS;
use crate::error::Result;
use crate::pipeline::TrackRun;
use crate::pose::{Pose, position_at};
use crate::recording::{Recording, Waypoint};

/// Thresholds of the flags (documented in `docs/evaluation.md`).
/// A turn at a waypoint is a true turn above this (degrees) ...
const TURN_DEG: f64 = 60.0;
/// ... and missed (or phantom) when the estimate's turn differs by more than this.
const TURN_MISS_DEG: f64 = 45.0;
/// Below this the true path goes straight at the waypoint.
const STRAIGHT_DEG: f64 = 30.0;
/// Segments shorter than this (m) have no reliable direction.
const MIN_SEGMENT_M: f64 = 2.0;
/// A cloud wider than this (m, the radius √(σx² + σy²)) is ambiguous on the map.
const SPREAD_M: f64 = 3.0;

/// One waypoint's error, taken apart.
#[derive(Clone, Debug, Serialize)]
pub struct WaypointWhy {
    pub t: f64,
    pub error_m: f64,
    /// Along the true direction of travel (positive: the estimate is ahead), m.
    pub along_m: f64,
    /// Across it (positive: the estimate is to the right), m.
    pub cross_m: f64,
    /// The steps' mean heading since the last waypoint minus the segment's azimuth,
    /// degrees (none on a segment under 2 m).
    pub heading_error_deg: Option<f64>,
    /// The estimate's path length since the first waypoint over the polyline's, minus 1.
    pub scale_error: Option<f64>,
    /// The events around this waypoint: `missed_turn`, `phantom_turn`, `wall_pass`,
    /// `reseed`, `cloud_spread`.
    pub flags: Vec<&'static str>,
}

/// One trajectory of one walk.
#[derive(Clone, Debug, Serialize)]
pub struct WalkWhy {
    pub name: String,
    pub method: &'static str,
    pub waypoints: Vec<WaypointWhy>,
    /// The whole walk's path length over the polyline's, minus 1.
    pub scale_error: Option<f64>,
    /// The mean heading error, degrees (a constant offset shows here).
    pub heading_bias_deg: Option<f64>,
}

/// Every trajectory of a run ([`METHODS`] order), explained at the recording's waypoints.
pub fn explain_run(rec: &Recording, run: &TrackRun) -> Result<Vec<WalkWhy>> {
    let wps = super::track::waypoints_of(rec)?;
    let (passes, reseeds) = run.filter.as_ref().map_or((&[][..], &[][..]), |f| {
        (&f.summary.wall_pass_times[..], &f.summary.reseed_times[..])
    });
    let mut tracks: Vec<&[Pose]> = vec![&run.shs];
    if let Some(f) = &run.filter {
        tracks.push(&f.track);
        if let Some(s) = &f.smoothed {
            tracks.push(s);
        }
    }
    Ok(tracks
        .iter()
        .zip(METHODS)
        .map(|(t, (key, _))| {
            let (p, r) = if key == "shs" {
                (&[][..], &[][..])
            } else {
                (passes, reseeds)
            };
            explain(&rec.name, key, t, wps, p, r)
        })
        .collect())
}

/// Azimuth of a vector (x east, y north), rad.
fn azimuth(dx: f64, dy: f64) -> f64 {
    dx.atan2(dy)
}

fn wrap(a: f64) -> f64 {
    a.sin().atan2(a.cos())
}

/// The circular mean of the poses' headings in (t0, t1].
fn mean_heading(track: &[Pose], t0: f64, t1: f64) -> Option<f64> {
    let (mut s, mut c) = (0.0, 0.0);
    for p in track.iter().filter(|p| p.t > t0 && p.t <= t1) {
        s += p.heading.sin();
        c += p.heading.cos();
    }
    (s != 0.0 || c != 0.0).then(|| s.atan2(c))
}

/// The estimate's path length over [t0, t1].
fn path_length(track: &[Pose], t0: f64, t1: f64) -> f64 {
    let mut pts: Vec<[f64; 2]> = position_at(track, t0).into_iter().collect();
    pts.extend(
        track
            .iter()
            .filter(|p| p.t > t0 && p.t < t1)
            .map(|p| [p.x, p.y]),
    );
    pts.extend(position_at(track, t1));
    pts.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

fn explain(
    name: &str,
    method: &'static str,
    track: &[Pose],
    wps: &[Waypoint],
    passes: &[f64],
    reseeds: &[f64],
) -> WalkWhy {
    let mut out = Vec::new();
    let (mut true_len, mut est_len) = (0.0, 0.0);
    let mut heading_errors = Vec::new();
    // The previous segment's true azimuth and the estimate's mean heading on it.
    let mut prev: Option<(f64, Option<f64>)> = None;
    for k in 1..wps.len() {
        let (a, b) = (&wps[k - 1], &wps[k]);
        let Some(p) = position_at(track, b.t) else {
            continue;
        };
        let (sx, sy) = (b.x - a.x, b.y - a.y);
        let seg = sx.hypot(sy);
        true_len += seg;
        est_len += path_length(track, a.t, b.t);
        let (ex, ey) = (p[0] - b.x, p[1] - b.y);
        let (along, cross) = if seg > 1e-6 {
            let (ux, uy) = (sx / seg, sy / seg);
            // Right of the direction (x east, y north): (uy, −ux).
            (ex * ux + ey * uy, ex * uy - ey * ux)
        } else {
            (f64::NAN, f64::NAN)
        };
        let az = azimuth(sx, sy);
        let est = mean_heading(track, a.t, b.t);
        let heading_error = (seg >= MIN_SEGMENT_M)
            .then_some(est)
            .flatten()
            .map(|h| wrap(h - az).to_degrees());
        if let Some(h) = heading_error {
            heading_errors.push(h);
        }
        let mut flags = Vec::new();
        if let (Some((paz, pest)), true) = (prev, seg >= MIN_SEGMENT_M) {
            let true_turn = wrap(az - paz).to_degrees();
            if let (Some(pe), Some(e)) = (pest, est) {
                let est_turn = wrap(e - pe).to_degrees();
                if true_turn.abs() >= TURN_DEG && (est_turn - true_turn).abs() >= TURN_MISS_DEG {
                    flags.push("missed_turn");
                } else if true_turn.abs() < STRAIGHT_DEG && est_turn.abs() >= TURN_DEG {
                    flags.push("phantom_turn");
                }
            }
        }
        let within = |ts: &[f64]| ts.iter().any(|&t| t > a.t && t <= b.t);
        if within(passes) {
            flags.push("wall_pass");
        }
        if within(reseeds) {
            flags.push("reseed");
        }
        let spread = track
            .iter()
            .filter(|q| q.t > a.t && q.t <= b.t)
            .filter_map(|q| q.std)
            .any(|s| s[0].hypot(s[1]) > SPREAD_M);
        if spread {
            flags.push("cloud_spread");
        }
        out.push(WaypointWhy {
            t: b.t,
            error_m: ex.hypot(ey),
            along_m: along,
            cross_m: cross,
            heading_error_deg: heading_error,
            scale_error: (true_len > 1e-6).then(|| est_len / true_len - 1.0),
            flags,
        });
        if seg >= MIN_SEGMENT_M {
            prev = Some((az, est));
        }
    }
    let heading_bias_deg = (!heading_errors.is_empty())
        .then(|| heading_errors.iter().sum::<f64>() / heading_errors.len() as f64);
    WalkWhy {
        name: name.to_string(),
        method,
        scale_error: (true_len > 1e-6).then(|| est_len / true_len - 1.0),
        heading_bias_deg,
        waypoints: out,
    }
}

/// What the waypoints in the worst quarter are blamed on (each on one cause, in this
/// order): `map` (a wall pass, a re-seed or a spread cloud since the last waypoint),
/// `turn` (a missed or phantom turn), `heading` (steps more than 15° off the true
/// direction), `scale` (the distance walked more than 10 % off), else `other`.
pub const CAUSES: [&str; 5] = ["map", "turn", "heading", "scale", "other"];

fn cause(w: &WaypointWhy) -> &'static str {
    let has = |f: &str| w.flags.contains(&f);
    if has("wall_pass") || has("reseed") || has("cloud_spread") {
        "map"
    } else if has("missed_turn") || has("phantom_turn") {
        "turn"
    } else if w.heading_error_deg.is_some_and(|h| h.abs() > 15.0) {
        "heading"
    } else if w.scale_error.is_some_and(|s| s.abs() > 0.10) {
        "scale"
    } else {
        "other"
    }
}

/// One method's breakdown pooled over walks.
#[derive(Clone, Debug, Serialize)]
pub struct Breakdown {
    pub method: &'static str,
    pub n: usize,
    pub p75_m: f64,
    /// The p75 with only the along-track part (as if the heading and the corridor were
    /// right), and with only the cross-track part (as if the scale and timing were).
    pub p75_along_only_m: f64,
    pub p75_cross_only_m: f64,
    /// In the worst quarter (error ≥ p75): the share of the squared error along the track
    /// (the rest is across it).
    pub tail_along_share: f64,
    /// In the worst quarter: the share of waypoints blamed on each of [`CAUSES`].
    pub tail_causes: Vec<(&'static str, f64)>,
    /// Over all waypoints: the mean |heading error| (degrees) and |scale error|.
    pub mean_abs_heading_error_deg: f64,
    pub mean_abs_scale_error: f64,
    /// The median over walks of each walk's scale error (its path's length against the
    /// lines between its waypoints, − 1); NaN without one.
    pub median_walk_scale_error: f64,
    /// The walks that have a scale error.
    pub walks_scaled: usize,
}

/// The linear-interpolation quantile of sorted values (as [`super::Stats`]).
fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let x = q * (v.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    if i + 1 < v.len() {
        v[i] * (1.0 - f) + v[i + 1] * f
    } else {
        v[i]
    }
}

/// Per method (in [`METHODS`] order), the breakdown pooled over `walks`.
pub fn breakdown(walks: &[Vec<WalkWhy>]) -> Vec<Breakdown> {
    let mut out = Vec::new();
    for (m, (key, _)) in METHODS.iter().enumerate() {
        let pts: Vec<&WaypointWhy> = walks
            .iter()
            .filter_map(|w| w.get(m))
            .flat_map(|w| &w.waypoints)
            .filter(|w| w.along_m.is_finite())
            .collect();
        if pts.is_empty() {
            continue;
        }
        let mut e: Vec<f64> = pts.iter().map(|w| w.error_m).collect();
        let p75 = quantile(&mut e, 0.75);
        let mut al: Vec<f64> = pts.iter().map(|w| w.along_m.abs()).collect();
        let mut cr: Vec<f64> = pts.iter().map(|w| w.cross_m.abs()).collect();
        let tail: Vec<&&WaypointWhy> = pts.iter().filter(|w| w.error_m >= p75).collect();
        let sq: f64 = tail.iter().map(|w| w.error_m.powi(2)).sum();
        let along_sq: f64 = tail.iter().map(|w| w.along_m.powi(2)).sum();
        let causes = CAUSES
            .iter()
            .map(|c| {
                let k = tail.iter().filter(|w| cause(w) == *c).count();
                (*c, k as f64 / tail.len().max(1) as f64)
            })
            .collect();
        let mut walk_scales: Vec<f64> =
            walks.iter().filter_map(|w| w.get(m)?.scale_error).collect();
        let hs: Vec<f64> = pts.iter().filter_map(|w| w.heading_error_deg).collect();
        let ss: Vec<f64> = pts.iter().filter_map(|w| w.scale_error).collect();
        let mean_abs = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>() / v.len().max(1) as f64;
        out.push(Breakdown {
            method: key,
            n: pts.len(),
            p75_m: p75,
            p75_along_only_m: quantile(&mut al, 0.75),
            p75_cross_only_m: quantile(&mut cr, 0.75),
            tail_along_share: if sq > 0.0 { along_sq / sq } else { f64::NAN },
            tail_causes: causes,
            mean_abs_heading_error_deg: mean_abs(&hs),
            mean_abs_scale_error: mean_abs(&ss),
            median_walk_scale_error: quantile(&mut walk_scales, 0.5),
            walks_scaled: walk_scales.len(),
        });
    }
    out
}

/// A hint when the step-and-heading paths of three or more walks are 5 % or more too long
/// or too short (median) against their waypoints: the steps are not these walkers', and
/// `pdr fit-steps` on their recordings calibrates them.
pub fn scale_hint(b: &[Breakdown]) -> Option<String> {
    let r = b.iter().find(|r| r.method == "shs")?;
    let s = r.median_walk_scale_error;
    (r.walks_scaled >= 3 && s.abs() >= 0.05).then(|| {
        format!(
            "hint: the step-and-heading paths are {:.0} % {} than the lines between the waypoints (median of {} walks): the steps are not these walkers'; `pdr fit-steps` on their recordings (waypoints make walks of known length) fits a profile to give with --profile",
            100.0 * s.abs(),
            if s > 0.0 { "longer" } else { "shorter" },
            r.walks_scaled
        )
    })
}

/// The breakdown as the table `pdr eval track --explain` prints.
pub fn breakdown_table(b: &[Breakdown]) -> String {
    use std::fmt::Write;
    let mut o = String::from(
        "error breakdown (--explain): p75 with only the along-track / cross-track part; in the worst quarter, the along-track share of the squared error and the causes\n",
    );
    let _ = write!(
        o,
        "{:<9} {:>5} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}",
        "method", "n", "p75", "along", "cross", "tail∥", "|hdg|°", "|scale|"
    );
    for c in CAUSES {
        let _ = write!(o, " {c:>7}");
    }
    o.push('\n');
    for r in b {
        let name = METHODS
            .iter()
            .find(|(k, _)| *k == r.method)
            .map_or(r.method, |(_, n)| n);
        let _ = write!(
            o,
            "{:<9} {:>5} {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.1} {:>7.3}",
            name,
            r.n,
            r.p75_m,
            r.p75_along_only_m,
            r.p75_cross_only_m,
            r.tail_along_share,
            r.mean_abs_heading_error_deg,
            r.mean_abs_scale_error
        );
        for (_, s) in &r.tail_causes {
            let _ = write!(o, " {:>6.0}%", 100.0 * s);
        }
        o.push('\n');
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(t: f64, x: f64, y: f64, heading_deg: f64) -> Pose {
        Pose::new(t, x, y, heading_deg.to_radians())
    }

    fn wp(t: f64, x: f64, y: f64) -> Waypoint {
        Waypoint {
            t,
            x,
            y,
            floor: None,
        }
    }

    #[test]
    fn along_and_cross_track_parts_and_a_missed_turn() {
        // Truth: 10 m north, then 10 m east. The estimate walks 12 m north (20 % long,
        // 2 m ahead at the corner) and keeps going north (the turn is missed).
        let wps = [wp(0.0, 0.0, 0.0), wp(10.0, 0.0, 10.0), wp(20.0, 10.0, 10.0)];
        let track: Vec<Pose> = (0..=20)
            .map(|i| pose(i as f64, 0.0, 1.2 * i as f64, 0.0))
            .collect();
        let w = explain("w", "filter", &track, &wps, &[], &[5.0]);
        let a = &w.waypoints[0];
        assert!(
            (a.along_m - 2.0).abs() < 1e-9 && a.cross_m.abs() < 1e-9,
            "{a:?}"
        );
        assert!((a.scale_error.unwrap() - 0.2).abs() < 1e-9);
        assert_eq!(a.heading_error_deg, Some(0.0));
        assert_eq!(a.flags, vec!["reseed"]);
        // At (0, 24) against (10, 10) heading east: 10 m behind, 14 m to the left.
        let b = &w.waypoints[1];
        assert!(
            (b.along_m + 10.0).abs() < 1e-9 && (b.cross_m + 14.0).abs() < 1e-9,
            "{b:?}"
        );
        assert!((b.heading_error_deg.unwrap() + 90.0).abs() < 1e-9);
        assert_eq!(b.flags, vec!["missed_turn"]);
        assert_eq!(cause(b), "turn");
        // One walk with one trajectory (the first method's slot): the worst quarter is the
        // second waypoint, 10 m behind and 14 m aside.
        let bd = breakdown(&[vec![w]]);
        assert_eq!(bd.len(), 1);
        assert_eq!(bd[0].n, 2);
        assert_eq!(bd[0].tail_causes[1], ("turn", 1.0));
        assert!((bd[0].tail_along_share - 100.0 / 296.0).abs() < 1e-9);
    }

    #[test]
    fn steps_long_against_the_waypoints_get_a_hint() {
        let walk = |scale: f64| {
            vec![WalkWhy {
                name: "w".into(),
                method: "shs",
                waypoints: vec![WaypointWhy {
                    t: 1.0,
                    error_m: 1.0,
                    along_m: 1.0,
                    cross_m: 0.0,
                    heading_error_deg: None,
                    scale_error: Some(scale),
                    flags: vec![],
                }],
                scale_error: Some(scale),
                heading_bias_deg: None,
            }]
        };
        let walks: Vec<Vec<WalkWhy>> = [0.20, 0.12, -0.3].map(walk).to_vec();
        let b = breakdown(&walks);
        assert!((b[0].median_walk_scale_error - 0.12).abs() < 1e-12);
        let h = scale_hint(&b).unwrap();
        assert!(
            h.contains("12 % longer") && h.contains("median of 3 walks"),
            "{h}"
        );
        let walks: Vec<Vec<WalkWhy>> = [-0.20, -0.12, 0.3].map(walk).to_vec();
        let h = scale_hint(&breakdown(&walks)).unwrap();
        assert!(h.contains("12 % shorter"), "{h}");
        // Within 5 %, or fewer than three walks: nothing to say.
        let walks: Vec<Vec<WalkWhy>> = [0.20, 0.04, -0.3].map(walk).to_vec();
        assert_eq!(scale_hint(&breakdown(&walks)), None);
        assert_eq!(scale_hint(&breakdown(&walks[..2])), None);
    }
}
