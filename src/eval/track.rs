//! Trajectories against surveyed waypoints (the ILC scorer's way): the error at every
//! waypoint but the first, the estimate interpolated linearly at the waypoint's time, with
//! the distance walked to it along the waypoint polyline.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::{Num, Stats};
use crate::error::{Error, Result};
use crate::pipeline::TrackRun;
use crate::pose::Pose;
use crate::recording::{Recording, Waypoint};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WaypointError {
    pub t: f64,
    pub error_m: f64,
    /// Length of the waypoint polyline from the first waypoint, m.
    pub walked_m: f64,
    /// The estimate's floor minus the waypoint's, where both are known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor_error: Option<i32>,
}

/// The errors at waypoints ([`waypoint_errors`]) from poses and waypoints that come in time
/// order, neither kept: each waypoint is scored when the first pose at or after its time
/// arrives (the estimate interpolated linearly between that pose and the one before, the
/// floor the nearer one's), those after the last pose at the end (the last pose's). The
/// scorer pulls the waypoints it needs from `next`.
#[derive(Default)]
pub struct WaypointScorer {
    prev_wp: Option<Waypoint>,
    walked: f64,
    /// The next waypoint to score (after the last pose), with the distance to it.
    pending: Option<(Waypoint, f64)>,
    last: Option<Pose>,
}

/// Where a [`WaypointScorer`] takes its waypoints from, in time order.
pub type NextWaypoint<'a> = dyn FnMut() -> Result<Option<Waypoint>> + 'a;

impl WaypointScorer {
    pub fn new() -> Self {
        Self::default()
    }

    /// The next waypoint to score, pulled when none waits (the first is the origin of the
    /// distance walked, not scored).
    fn pull(&mut self, next: &mut NextWaypoint<'_>) -> Result<Option<(Waypoint, f64)>> {
        while self.pending.is_none() {
            let Some(w) = next()? else { return Ok(None) };
            if let Some(a) = self.prev_wp.replace(w) {
                self.walked += (w.x - a.x).hypot(w.y - a.y);
                self.pending = Some((w, self.walked));
            }
        }
        Ok(self.pending)
    }

    /// The next pose in time order.
    pub fn push_pose(
        &mut self,
        p: &Pose,
        next: &mut NextWaypoint<'_>,
        out: &mut Vec<WaypointError>,
    ) -> Result<()> {
        while let Some((w, walked)) = self.pull(next)? {
            if w.t > p.t {
                break;
            }
            self.pending = None;
            out.push(match &self.last {
                // At or before the first pose: its position.
                None => error_at(&w, walked, [p.x, p.y], p.floor),
                Some(a) => {
                    let f = if p.t > a.t {
                        (w.t - a.t) / (p.t - a.t)
                    } else {
                        1.0
                    };
                    let near = if w.t - a.t <= p.t - w.t { a } else { p };
                    let at = [a.x + f * (p.x - a.x), a.y + f * (p.y - a.y)];
                    error_at(&w, walked, at, near.floor)
                }
            });
        }
        self.last = Some(*p);
        Ok(())
    }

    /// The end of the poses: the waypoints after the last pose take its position (none is
    /// scored without poses).
    pub fn finish(
        &mut self,
        next: &mut NextWaypoint<'_>,
        out: &mut Vec<WaypointError>,
    ) -> Result<()> {
        while let Some((w, walked)) = self.pull(next)? {
            self.pending = None;
            if let Some(l) = &self.last {
                out.push(error_at(&w, walked, [l.x, l.y], l.floor));
            }
        }
        Ok(())
    }
}

/// The errors at every waypoint but the first (see [`WaypointScorer`]), in time order (the
/// readers sort waypoints by time; others are sorted here).
pub fn waypoint_errors(track: &[Pose], waypoints: &[Waypoint]) -> Vec<WaypointError> {
    let mut out = Vec::new();
    let mut sorted = std::borrow::Cow::Borrowed(waypoints);
    if !waypoints.is_sorted_by(|a, b| a.t <= b.t) {
        sorted.to_mut().sort_by(|a, b| a.t.total_cmp(&b.t));
    }
    let mut wps = sorted.iter().copied();
    let mut next = || Ok(wps.next());
    let mut s = WaypointScorer::new();
    for p in track {
        s.push_pose(p, &mut next, &mut out)
            .expect("waypoints in memory");
    }
    s.finish(&mut next, &mut out).expect("waypoints in memory");
    out
}

fn error_at(w: &Waypoint, walked: f64, p: [f64; 2], floor: Option<i32>) -> WaypointError {
    WaypointError {
        t: w.t,
        error_m: (p[0] - w.x).hypot(p[1] - w.y),
        walked_m: walked,
        floor_error: floor.zip(w.floor).map(|(est, truth)| est - truth),
    }
}

/// What a user wants after a run: steps, time, distance, and the errors at the
/// recording's waypoints when it has them.
pub fn headline(rec: &Recording, run: &TrackRun) -> Option<String> {
    let mut h = Headline::default();
    run.best().iter().for_each(|p| h.push(p));
    let errors = rec
        .truth
        .waypoints
        .as_deref()
        .filter(|w| w.len() >= 2)
        .map(|w| {
            let e = waypoint_errors(run.best(), w);
            e.iter().map(|e| e.error_m).collect::<Vec<_>>()
        });
    h.text(&rec.name, run.filter.is_some(), errors)
}

/// [`headline`]'s figures from poses that come one at a time.
#[derive(Default)]
pub struct Headline {
    poses: usize,
    first_t: f64,
    last: Option<Pose>,
    walked: f64,
}

impl Headline {
    pub fn push(&mut self, p: &Pose) {
        match &self.last {
            Some(l) => self.walked += (p.x - l.x).hypot(p.y - l.y),
            None => self.first_t = p.t,
        }
        self.poses += 1;
        self.last = Some(*p);
    }

    /// The text: `None` without poses; the line of the errors at the waypoints (m) when
    /// given (a recording with at least two waypoints).
    pub fn text(&self, name: &str, filtered: bool, errors: Option<Vec<f64>>) -> Option<String> {
        let last = self.last.as_ref()?;
        let mut s = format!(
            "{}: {} steps over {:.1} s, {:.1} m walked ({})",
            name,
            self.poses - 1,
            last.t - self.first_t,
            self.walked,
            if filtered {
                "particle filter on the map"
            } else {
                "step-and-heading, no map"
            }
        );
        if let Some(e) = errors {
            let st = Stats::of_owned(e);
            s.push_str(&format!(
                "\nerror at the {} later waypoints: mean {:.2} m, median {:.2} m, max {:.2} m",
                st.n,
                Num(st.mean),
                Num(st.median),
                Num(st.max)
            ));
        }
        Some(s)
    }
}

/// [`crate::pipeline::track_each`] with its headline (as [`headline`] says it): the poses
/// scored against `waypoints` (a folder's true positions, read as they are needed) as they
/// go to `each`; one number per waypoint is kept (the median needs them all).
pub fn track_each_scored(
    streamed: crate::io::stream::Streamed,
    mut waypoints: Option<crate::io::folder::WaypointStream>,
    job: &crate::pipeline::TrackJob,
    map: Option<std::sync::Arc<crate::map::FloorMap>>,
    each: &mut dyn FnMut(&Pose) -> Result<()>,
) -> Result<(crate::pipeline::StreamedRun, Option<String>)> {
    let name = streamed.rec.name.clone();
    let filtered = map.is_some();
    let first = waypoints.as_ref().and_then(|w| w.first);
    let scored = waypoints.as_ref().is_some_and(|w| w.count >= 2);
    let mut errors = Vec::with_capacity(if scored {
        waypoints.as_ref().map_or(0, |w| w.count)
    } else {
        0
    });
    let (mut h, mut scorer, mut now) = (Headline::default(), WaypointScorer::new(), Vec::new());
    let mut next = || match &mut waypoints {
        Some(w) => w.next_waypoint(),
        None => Ok(None),
    };
    let run = crate::pipeline::track_each(streamed, first, job, map, &mut |p| {
        h.push(p);
        if scored {
            scorer.push_pose(p, &mut next, &mut now)?;
            errors.extend(now.drain(..).map(|e| e.error_m));
        }
        each(p)
    })?;
    if scored {
        scorer.finish(&mut next, &mut now)?;
        errors.extend(now.drain(..).map(|e| e.error_m));
    }
    let text = h.text(&name, filtered, scored.then_some(errors));
    Ok((run, text))
}

/// Floors at the waypoints that have one (IPIN's scoring).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FloorStats {
    /// Waypoints with a known floor.
    pub n: usize,
    /// The share of them on the right floor.
    pub hit_rate: f64,
    /// How many are on a wrong floor.
    pub floor_errors: usize,
    /// The IPIN competition's score: the 75th percentile of horizontal error + 15 m per
    /// floor of error.
    pub ipin_p75: f64,
}

impl FloorStats {
    /// `None` when no waypoint has a floor to compare.
    pub fn of(errors: &[&WaypointError]) -> Option<FloorStats> {
        let with: Vec<(&WaypointError, i32)> = errors
            .iter()
            .filter_map(|e| e.floor_error.map(|f| (*e, f)))
            .collect();
        if with.is_empty() {
            return None;
        }
        let wrong = with.iter().filter(|(_, f)| *f != 0).count();
        let scores: Vec<f64> = with
            .iter()
            .map(|(e, f)| e.error_m + 15.0 * f.abs() as f64)
            .collect();
        Some(FloorStats {
            n: with.len(),
            hit_rate: 1.0 - wrong as f64 / with.len() as f64,
            floor_errors: wrong,
            ipin_p75: Stats::of(&scores).p75,
        })
    }
}

/// The trajectories compared, in table order: key and column heading.
pub const METHODS: [(&str, &str); 3] = [("shs", "SHS"), ("filter", "PF"), ("smoothed", "smooth")];

/// One recording's errors at its waypoints, per trajectory of [`METHODS`] it has.
#[derive(Clone, Debug, Serialize)]
pub struct RecordingScore {
    pub name: String,
    pub floor: Option<String>,
    /// Per method key, its errors' statistics.
    pub stats: BTreeMap<&'static str, Stats>,
    /// Per method key, its floors at the waypoints (where the waypoints have floors).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub floors: BTreeMap<&'static str, FloorStats>,
    pub recoveries: usize,
    pub wall_passes: usize,
    /// The filter's heading offset (degrees) and step-length scale at the end: mean, sd.
    pub offset_deg: Option<[f64; 2]>,
    pub scale: Option<[f64; 2]>,
    pub mean_particles: Option<f64>,
    /// The barometer's floor changes (up or down) over the walk.
    pub floor_changes: usize,
    /// Per method, the error at each waypoint.
    #[serde(skip)]
    pub errors: Vec<Vec<WaypointError>>,
}

/// The waypoints of `rec` to score against: an error that batch runs skip (not fail on)
/// when there are fewer than two.
pub fn waypoints_of(rec: &Recording) -> Result<&[Waypoint]> {
    match rec.truth.waypoints.as_deref() {
        Some(w) if w.len() >= 2 => Ok(w),
        _ => Err(Error::no_truth(
            &rec.source,
            "has fewer than two waypoints or positions to evaluate against",
        )),
    }
}

/// Scores a run of [`crate::pipeline::track`] on its recording's waypoints.
pub fn score_run(rec: &Recording, run: &TrackRun) -> Result<RecordingScore> {
    let wps = waypoints_of(rec)?;
    let mut errors = vec![waypoint_errors(&run.shs, wps)];
    if let Some(f) = &run.filter {
        errors.push(waypoint_errors(&f.track, wps));
        if let Some(sm) = &f.smoothed {
            errors.push(waypoint_errors(sm, wps));
        }
    }
    let stats = method_stats(&errors);
    let s = run.filter.as_ref().map(|f| &f.summary);
    Ok(RecordingScore {
        name: rec.name.clone(),
        floor: rec.meta.extra.get("floor").cloned(),
        stats,
        floors: method_floors(&errors),
        floor_changes: run.floors.as_ref().map_or(0, |f| f.changes.len()),
        recoveries: s.map_or(0, |s| s.recoveries),
        wall_passes: s.map_or(0, |s| s.wall_passes),
        offset_deg: s.map(|s| s.offset_deg),
        scale: s.map(|s| s.scale),
        mean_particles: s.map(|s| s.mean_particles),
        errors,
    })
}

/// Per method of [`METHODS`], the statistics of its errors.
fn method_stats(errors: &[Vec<WaypointError>]) -> BTreeMap<&'static str, Stats> {
    errors
        .iter()
        .zip(METHODS)
        .map(|(e, (k, _))| {
            (
                k,
                Stats::of(&e.iter().map(|e| e.error_m).collect::<Vec<_>>()),
            )
        })
        .collect()
}

/// Per method of [`METHODS`], its floor statistics (methods without floors left out).
fn method_floors(errors: &[Vec<WaypointError>]) -> BTreeMap<&'static str, FloorStats> {
    errors
        .iter()
        .zip(METHODS)
        .filter_map(|(e, (k, _))| FloorStats::of(&e.iter().collect::<Vec<_>>()).map(|f| (k, f)))
        .collect()
}

/// A [`RecordingScore`] as it travels between processes (a Dask worker to the client):
/// everything but the statistics, which [`RecordingScore::from_wire`] recomputes from the
/// errors, so pooling on the far side gives the same figures to the last bit.
#[derive(Serialize, Deserialize)]
struct ScoreWire {
    name: String,
    floor: Option<String>,
    recoveries: usize,
    wall_passes: usize,
    offset_deg: Option<[f64; 2]>,
    scale: Option<[f64; 2]>,
    mean_particles: Option<f64>,
    #[serde(default)]
    floor_changes: usize,
    errors: Vec<Vec<WaypointError>>,
}

impl RecordingScore {
    /// This score as JSON with its per-waypoint errors (floats round-trip exactly).
    pub fn to_wire(&self) -> String {
        serde_json::to_string(&ScoreWire {
            name: self.name.clone(),
            floor: self.floor.clone(),
            recoveries: self.recoveries,
            wall_passes: self.wall_passes,
            offset_deg: self.offset_deg,
            scale: self.scale,
            mean_particles: self.mean_particles,
            floor_changes: self.floor_changes,
            errors: self.errors.clone(),
        })
        .expect("a score serialises")
    }

    /// The score [`RecordingScore::to_wire`] wrote.
    pub fn from_wire(text: &str) -> Result<RecordingScore> {
        let w: ScoreWire = serde_json::from_str(text)
            .map_err(|e| Error::Settings(format!("not a pdr recording score: {e}")))?;
        Ok(RecordingScore {
            name: w.name,
            floor: w.floor,
            stats: method_stats(&w.errors),
            floors: method_floors(&w.errors),
            recoveries: w.recoveries,
            wall_passes: w.wall_passes,
            offset_deg: w.offset_deg,
            scale: w.scale,
            mean_particles: w.mean_particles,
            floor_changes: w.floor_changes,
            errors: w.errors,
        })
    }
}

/// What `pdr eval track --json` prints: the recordings' scores, the pooled statistics,
/// the filter's recoveries and wall passes, and the failed and skipped recordings.
pub fn report_json(
    rows: &[RecordingScore],
    failures: &[super::batch::Failure],
) -> serde_json::Value {
    let pooled = pool(rows);
    let (failed, skipped) = super::batch::failure_lists(failures);
    serde_json::json!({
        "recordings": rows,
        "pooled": pooled.json(),
        "pooled_floors": pooled.floors_json(),
        "recoveries": pooled.recoveries,
        "wall_passes": pooled.wall_passes,
        "failed": failed,
        "skipped": skipped,
    })
}

/// Errors pooled over recordings: all, per floor, and by distance walked.
#[derive(Clone, Debug)]
pub struct Pooled {
    /// How many of [`METHODS`] the recordings have.
    pub methods: usize,
    /// Group name and, per method, the statistics of its errors.
    pub groups: Vec<(String, Vec<Stats>)>,
    /// Per group (as `groups`) and method, the floors at the waypoints that have one.
    pub floors: Vec<Vec<Option<FloorStats>>>,
    pub recoveries: usize,
    pub wall_passes: usize,
    /// The barometer's floor changes over all recordings, and the recordings with any.
    pub floor_changes: usize,
    pub recordings_with_floor_changes: usize,
}

/// The distance-walked groups: label, from, to (m along the waypoint polyline).
pub const WALKED: [(&str, f64, f64); 3] = [
    ("walked 0-20 m", 0.0, 20.0),
    ("walked 20-50 m", 20.0, 50.0),
    ("walked > 50 m", 50.0, f64::INFINITY),
];

pub fn pool(rows: &[RecordingScore]) -> Pooled {
    let methods = rows.iter().map(|r| r.errors.len()).max().unwrap_or(1);
    let pooled = |m: usize, f: &dyn Fn(&RecordingScore, &WaypointError) -> bool| {
        Stats::of(
            &rows
                .iter()
                .flat_map(|r| {
                    r.errors
                        .get(m)
                        .into_iter()
                        .flatten()
                        .filter(|e| f(r, e))
                        .map(|e| e.error_m)
                })
                .collect::<Vec<_>>(),
        )
    };
    type Select<'a> = Box<dyn Fn(&RecordingScore, &WaypointError) -> bool + 'a>;
    let mut selections: Vec<(String, Select)> = vec![("all".into(), Box::new(|_, _| true))];
    let mut floors: Vec<String> = rows.iter().filter_map(|r| r.floor.clone()).collect();
    floors.sort();
    floors.dedup();
    for fl in floors {
        let name = format!("floor {fl}");
        selections.push((
            name,
            Box::new(move |r, _| r.floor.as_deref() == Some(fl.as_str())),
        ));
    }
    for (label, lo, hi) in WALKED {
        selections.push((
            label.into(),
            Box::new(move |_, e| e.walked_m >= lo && e.walked_m < hi),
        ));
    }
    let floors = selections
        .iter()
        .map(|(_, f)| {
            (0..methods)
                .map(|m| {
                    let e: Vec<&WaypointError> = rows
                        .iter()
                        .flat_map(|r| r.errors.get(m).into_iter().flatten().filter(|e| f(r, e)))
                        .collect();
                    FloorStats::of(&e)
                })
                .collect()
        })
        .collect();
    Pooled {
        methods,
        floors,
        groups: selections
            .iter()
            .map(|(k, f)| {
                (
                    k.clone(),
                    (0..methods).map(|m| pooled(m, f.as_ref())).collect(),
                )
            })
            .collect(),
        recoveries: rows.iter().map(|r| r.recoveries).sum(),
        wall_passes: rows.iter().map(|r| r.wall_passes).sum(),
        floor_changes: rows.iter().map(|r| r.floor_changes).sum(),
        recordings_with_floor_changes: rows.iter().filter(|r| r.floor_changes > 0).count(),
    }
}

impl Pooled {
    /// `{method: {group: stats}}`.
    pub fn json(&self) -> serde_json::Value {
        let mut pooled = serde_json::Map::new();
        for (m, (key, _)) in METHODS.iter().enumerate().take(self.methods) {
            let g: BTreeMap<_, _> = self.groups.iter().map(|(k, s)| (k.clone(), s[m])).collect();
            pooled.insert((*key).into(), serde_json::to_value(g).expect("json"));
        }
        serde_json::Value::Object(pooled)
    }

    /// `{method: {group: floor stats}}` for the groups whose waypoints have floors; `None`
    /// when none has.
    pub fn floors_json(&self) -> Option<serde_json::Value> {
        let mut out = serde_json::Map::new();
        for (m, (key, _)) in METHODS.iter().enumerate().take(self.methods) {
            let g: BTreeMap<_, _> = self
                .groups
                .iter()
                .zip(&self.floors)
                .filter_map(|((k, _), f)| f.get(m).copied().flatten().map(|f| (k.clone(), f)))
                .collect();
            if !g.is_empty() {
                out.insert((*key).into(), serde_json::to_value(g).expect("json"));
            }
        }
        (!out.is_empty()).then_some(serde_json::Value::Object(out))
    }

    /// Each method's pooled errors, for a CDF plot.
    pub fn curves(&self, rows: &[RecordingScore]) -> Vec<(&'static str, Vec<f64>)> {
        METHODS
            .iter()
            .take(self.methods)
            .enumerate()
            .map(|(m, (_, name))| {
                let e = rows
                    .iter()
                    .flat_map(|r| r.errors.get(m).into_iter().flatten().map(|e| e.error_m))
                    .collect();
                (*name, e)
            })
            .collect()
    }

    /// The waypoints pooled (of the first method).
    pub fn n(&self) -> usize {
        self.groups.first().map_or(0, |g| g.1[0].n)
    }

    /// One CSV row per recording: name, floor, n, and mean/median/p75/p90/max per method.
    pub fn rows_csv(&self, rows: &[RecordingScore]) -> String {
        let mut text = String::from("name,floor,n");
        for (k, _) in METHODS.iter().take(self.methods) {
            for q in ["mean", "median", "p75", "p90", "max"] {
                text.push_str(&format!(",{k}_{q}"));
            }
        }
        text.push('\n');
        for r in rows {
            let n = r.errors.first().map_or(0, |e| e.len());
            text.push_str(&format!(
                "{},{},{n}",
                r.name,
                r.floor.as_deref().unwrap_or("")
            ));
            for (k, _) in METHODS.iter().take(self.methods) {
                match r.stats.get(k) {
                    Some(s) => text.push_str(&format!(
                        ",{:.3},{:.3},{:.3},{:.3},{:.3}",
                        s.mean, s.median, s.p75, s.p90, s.max
                    )),
                    None => text.push_str(",,,,,"),
                }
            }
            text.push('\n');
        }
        text
    }

    /// The tables `pdr eval track` prints: one row per recording (n and each method's
    /// mean), then the pooled statistics per group.
    pub fn table(&self, rows: &[RecordingScore]) -> String {
        use std::fmt::Write;
        let mut o = String::new();
        let methods = &METHODS[..self.methods];
        let captions = [
            "SHS: step-and-heading, no map",
            "PF: particle filter on the map",
            "smooth: the filter's smoothed trajectory",
        ];
        let _ = writeln!(
            o,
            "error at waypoints, metres ({})",
            captions[..self.methods].join("; ")
        );
        let w = rows
            .iter()
            .map(|r| r.name.chars().count())
            .max()
            .unwrap_or(9)
            .max(9);
        let _ = write!(o, "{:<w$} {:<6} {:>4}", "recording", "floor", "n");
        for (_, name) in methods {
            let _ = write!(o, " {:>11}", format!("{name} mean"));
        }
        o.push('\n');
        for r in rows {
            let _ = write!(
                o,
                "{:<w$} {:<6} {:>4}",
                r.name,
                r.floor.as_deref().unwrap_or("-"),
                r.errors.first().map_or(0, |e| e.len())
            );
            for (k, _) in methods {
                let _ = write!(
                    o,
                    " {:>11.2}",
                    Num(r.stats.get(k).map_or(f64::NAN, |s| s.mean))
                );
            }
            o.push('\n');
        }
        o.push('\n');
        let _ = write!(o, "{:<18} {:>5}", "pooled", "");
        for (_, name) in methods {
            let _ = write!(o, " | {name:<34}");
        }
        o.push('\n');
        let _ = write!(o, "{:<18} {:>5}", "", "n");
        for _ in methods {
            let _ = write!(
                o,
                " | {:>6} {:>6} {:>6} {:>6} {:>6}",
                "mean", "median", "p75", "p90", "max"
            );
        }
        o.push('\n');
        for (k, st) in &self.groups {
            let _ = write!(o, "{:<18} {:>5}", k, st[0].n);
            for s in st {
                let _ = write!(
                    o,
                    " | {:>6.2} {:>6.2} {:>6.2} {:>6.2} {:>6.2}",
                    Num(s.mean),
                    Num(s.median),
                    Num(s.p75),
                    Num(s.p90),
                    Num(s.max)
                );
            }
            o.push('\n');
        }
        if self.floors.iter().flatten().any(|f| f.is_some()) {
            let _ = write!(o, "\n{:<18} {:>5}", "floors", "");
            for (_, name) in methods {
                let _ = write!(o, " | {name:<34}");
            }
            o.push('\n');
            let _ = write!(o, "{:<18} {:>5}", "", "n");
            for _ in methods {
                let _ = write!(
                    o,
                    " | {:>8} {:>8} {:>16}",
                    "hit rate", "wrong", "IPIN score p75"
                );
            }
            o.push('\n');
            for ((k, _), fl) in self.groups.iter().zip(&self.floors) {
                let Some(n) = fl.iter().flatten().map(|f| f.n).next() else {
                    continue;
                };
                let _ = write!(o, "{k:<18} {n:>5}");
                for f in fl {
                    match f {
                        Some(f) => {
                            let _ = write!(
                                o,
                                " | {:>8.3} {:>8} {:>16.2}",
                                f.hit_rate,
                                f.floor_errors,
                                Num(f.ipin_p75)
                            );
                        }
                        None => {
                            let _ = write!(o, " | {:>34}", "-");
                        }
                    }
                }
                o.push('\n');
            }
        }
        if self.floor_changes > 0 {
            let _ = writeln!(
                o,
                "the barometer changed floor {} time(s) in {} recording(s)",
                self.floor_changes, self.recordings_with_floor_changes
            );
        }
        if self.wall_passes > 0 {
            let _ = writeln!(
                o,
                "every particle's step crossed a wall at {} step(s): the cloud was let through",
                self.wall_passes
            );
        }
        if self.recoveries > 0 {
            let _ = writeln!(
                o,
                "the cloud was stuck against walls and re-seeded {} time(s)",
                self.recoveries
            );
        }
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wp(t: f64, x: f64, floor: Option<i32>) -> Waypoint {
        Waypoint {
            t,
            x,
            y: 0.0,
            floor,
        }
    }

    /// Known answers: before the first pose its position, between poses the linear
    /// interpolation and the nearer pose's floor, after the last its position; the first
    /// waypoint is the origin of the distance, not scored; out of order is sorted.
    #[test]
    fn waypoint_errors_interpolate_hold_and_take_the_nearer_floor() {
        let mut poses: Vec<Pose> = [(1.0, 0.0), (2.0, 4.0), (2.0, 6.0), (4.0, 10.0)]
            .iter()
            .map(|&(t, x)| Pose::new(t, x, 0.0, 0.0))
            .collect();
        for (p, f) in poses.iter_mut().zip([0, 1, 2, 3]) {
            p.floor = Some(f);
        }
        let wps = [
            wp(0.0, 5.0, None),
            wp(0.5, 1.0, Some(0)),
            wp(1.25, 0.0, Some(1)),
            wp(2.0, 4.0, Some(1)),
            wp(3.5, 9.0, Some(3)),
            wp(9.0, 0.0, None),
        ];
        let e = waypoint_errors(&poses, &wps);
        let got: Vec<(f64, f64, Option<i32>)> = e
            .iter()
            .map(|e| (e.error_m, e.walked_m, e.floor_error))
            .collect();
        assert_eq!(
            got,
            vec![
                // The first pose's x = 0.
                (1.0, 4.0, Some(0)),
                // 1/4 of the way to x = 4; floor 0 nearer.
                (1.0, 5.0, Some(-1)),
                // The first pose at t = 2 (x = 4), the earlier one nearer on a tie.
                (0.0, 9.0, Some(0)),
                // Between x = 6 at t = 2 and 10 at t = 4: 9, floor 3 nearer.
                (0.0, 14.0, Some(0)),
                // After the last: x = 10.
                (10.0, 23.0, None),
            ]
        );
        let mut shuffled = wps;
        shuffled.swap(1, 4);
        assert_eq!(waypoint_errors(&poses, &shuffled), e);
        assert!(waypoint_errors(&[], &wps).is_empty());
    }
}
