//! The whole chain for one recording, as the commands run it: steps → lengths → attitude →
//! headings → step-and-heading trajectory.

use nalgebra::UnitQuaternion;
use serde::{Deserialize, Serialize};

use crate::attitude::{self, Calibration, EkfSettings, quat};
use crate::error::{Error, Result};
use crate::events::Event;
use crate::filter::{TrackPoint, dead_reckon};
use crate::recording::{Recording, SensorKind};
use crate::steps::heading::{HeadingMethod, forward_hint, step_headings};
use crate::steps::{DetectorSettings, LengthModel, Profile, Step, detect_steps};

/// Where headings come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HeadingSource {
    /// pdr's attitude filter.
    Ekf,
    /// The phone's rotation vector (Android's own fusion).
    RotationVector,
}

impl std::str::FromStr for HeadingSource {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "ekf" => Ok(HeadingSource::Ekf),
            "rotation-vector" | "rv" => Ok(HeadingSource::RotationVector),
            _ => Err(format!(
                "unknown heading source '{s}'; use ekf or rotation-vector"
            )),
        }
    }
}

/// The default step-length profile when none is given: Tian's model with the K fitted on
/// the 180 SLE test_path1 walks (`pdr fit-steps`), for a walker of 1.75 m unless the
/// recording or `--height` says otherwise.
pub fn default_profile() -> Profile {
    Profile {
        model: LengthModel::Tian,
        k: 0.3076,
        height_m: Some(1.75),
        walks: 180,
        residual_rms_m: 2.05,
        mean_abs_error_pct: 9.2,
        per_person: Default::default(),
    }
}

#[derive(Clone, Debug)]
pub struct Options {
    pub detector: DetectorSettings,
    pub profile: Profile,
    /// Overrides the recording's and the profile's height.
    pub height_m: Option<f64>,
    pub ekf: EkfSettings,
    pub calibs: Vec<Calibration>,
    pub heading_source: HeadingSource,
    pub heading_method: HeadingMethod,
    /// Degrees east; the map's north is taken as true north when set.
    pub declination_deg: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            detector: DetectorSettings::default(),
            profile: default_profile(),
            height_m: None,
            ekf: EkfSettings::default(),
            calibs: Vec::new(),
            heading_source: HeadingSource::Ekf,
            heading_method: HeadingMethod::Auto,
            declination_deg: 0.0,
        }
    }
}

/// Steps with lengths and one heading per step.
pub struct StepsAndHeadings {
    pub steps: Vec<Step>,
    pub headings: Vec<Option<f64>>,
    pub notes: Vec<String>,
    /// The attitude the headings came from (body → map-north ENU), for reports.
    pub attitude_t: Vec<f64>,
    pub attitude_q: Vec<UnitQuaternion<f64>>,
}

pub fn steps_and_headings(rec: &Recording, o: &Options) -> Result<StepsAndHeadings> {
    let mut steps = detect_steps(rec, &o.detector)?;
    let person = rec.meta.extra.get("person").map(String::as_str);
    o.profile
        .apply(&mut steps, o.height_m.or(rec.meta.person_height_m), person)?;
    let corr = quat::about_up(-o.declination_deg.to_radians());
    let mut notes = Vec::new();
    let (t_att, q_att): (Vec<f64>, Vec<UnitQuaternion<f64>>) = match o.heading_source {
        HeadingSource::Ekf => {
            let inputs = attitude::inputs(rec, &o.calibs)?;
            notes.extend(inputs.notes.iter().cloned());
            let tr = attitude::estimate(&inputs, &o.ekf)?;
            (tr.t, tr.q.iter().map(|q| corr * q).collect())
        }
        HeadingSource::RotationVector => {
            let s = rec.require(SensorKind::RotationVector)?;
            let q = (0..s.len())
                .map(|i| {
                    let r = s.row(i);
                    corr * UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                        r[0], r[1], r[2], r[3],
                    ))
                })
                .collect();
            notes.push("headings from the rotation vector".into());
            (s.t.clone(), q)
        }
    };
    let mode = rec.meta.carrying_mode.as_deref();
    let method = o.heading_method.resolve(mode);
    let acc = rec.require(SensorKind::Accelerometer)?;
    let headings = step_headings(&steps, &t_att, &q_att, acc, method, forward_hint(mode))?;
    Ok(StepsAndHeadings {
        steps,
        headings,
        notes,
        attitude_t: t_att,
        attitude_q: q_att,
    })
}

impl StepsAndHeadings {
    /// The step-and-heading trajectory from `start` at `t0`.
    pub fn dead_reckon(&self, start: [f64; 2], t0: f64) -> Vec<TrackPoint> {
        dead_reckon(start, t0, &self.steps, &self.headings)
    }

    /// The map-aided particle filter over these steps: its estimate after each step and,
    /// when `pf.smoothing` asks for one, the smoothed trajectory. `events` (in time order)
    /// reweight the cloud by the `landmarks` of their type when they happen.
    pub fn filter(&self, input: &FilterInput) -> Result<FilterRun> {
        let (grid, pf) = (input.grid, input.pf);
        let t0 = input.t0;
        let first_heading = self
            .headings
            .iter()
            .flatten()
            .next()
            .copied()
            .unwrap_or(0.0);
        let mut f =
            crate::filter::ParticleFilter::start(pf.clone(), &input.start, first_heading, grid)?;
        let e0 = f.current();
        let first = FilterPoint {
            t: t0,
            x: e0.x,
            y: e0.y,
            heading: first_heading,
            std_x: e0.std_x,
            std_y: e0.std_y,
        };
        let mut out = vec![first];
        let mut heading = first_heading;
        let mut smoothed = Vec::new();
        let point = |t: f64, heading: f64, e: &crate::filter::Estimate| FilterPoint {
            t,
            x: e.x,
            y: e.y,
            heading,
            std_x: e.std_x,
            std_y: e.std_y,
        };
        let mut particle_steps = 0usize;
        let mut snapshots: Vec<Vec<[f32; 2]>> = Vec::new();
        let mut events = input.events.iter().peekable();
        let (mut used, mut ignored) = (0, Vec::new());
        let mut apply = |f: &mut crate::filter::ParticleFilter, e: &Event| {
            let points = crate::map::landmarks::of_kind(input.landmarks, &e.kind);
            if points.is_empty() {
                ignored.push(format!(
                    "{:.2} s {}: no landmark of that type on the map",
                    e.t, e.kind
                ));
            } else if f.landmark(&points, e.confidence) {
                used += 1;
            } else {
                ignored.push(format!(
                    "{:.2} s {}: no particle near any {}",
                    e.t, e.kind, e.kind
                ));
            }
        };
        for (s, h) in self.steps.iter().zip(&self.headings) {
            if let Some(h) = h {
                heading = *h;
            }
            let Some(l) = s.length_m else { continue };
            // Events that happened before this step's end reweight the cloud first.
            while let Some(e) = events.next_if(|e| e.t <= s.t) {
                apply(&mut f, e);
            }
            let e = f.step(l, heading, grid);
            particle_steps += f.particles().len();
            // The cloud's heading offset: the weighted circular mean (killed particles,
            // weight 0, do not count).
            let (so, co) = f.particles().iter().fold((0.0, 0.0), |(s, c), p| {
                (s + p.w * p.sin_off, c + p.w * p.cos_off)
            });
            let offset = if so == 0.0 && co == 0.0 {
                0.0
            } else {
                so.atan2(co)
            };
            out.push(point(s.t.max(t0), heading + offset, &e));
            smoothed.extend(f.take_smoothed());
            if input.snapshot > 0 {
                let ps = f.particles();
                let every = ps.len().div_ceil(input.snapshot).max(1);
                snapshots.push(
                    ps.iter()
                        .step_by(every)
                        .map(|p| [p.x as f32, p.y as f32])
                        .collect(),
                );
            }
        }
        for e in events {
            apply(&mut f, e);
        }
        smoothed.extend(f.finish());
        let smoothed = (pf.smoothing != crate::filter::Smoothing::Off).then(|| {
            std::iter::once(first)
                .chain(smoothed.iter().filter_map(|(k, e)| {
                    // Step k of the filter is point k + 1 of its track.
                    out.get(k + 1).map(|p| point(p.t, p.heading, e))
                }))
                .collect()
        });
        let (offset_deg, scale) = f.unknowns();
        let mean_particles = particle_steps as f64 / (out.len() - 1).max(1) as f64;
        Ok(FilterRun {
            track: out,
            smoothed,
            recoveries: f.recoveries(),
            wall_passes: f.wall_passes(),
            offset_deg,
            scale,
            events_used: used,
            events_ignored: ignored,
            mean_particles,
            snapshots,
        })
    }
}

/// What the particle filter runs on besides the steps.
pub struct FilterInput<'a> {
    pub start: crate::filter::Start,
    /// Time of the start, s.
    pub t0: f64,
    pub grid: &'a crate::map::Grid,
    pub landmarks: &'a [crate::map::Landmark],
    pub events: &'a [Event],
    pub pf: &'a crate::filter::PfSettings,
    /// Keep up to this many particles' positions per step (for reports); 0: none.
    pub snapshot: usize,
}

/// What [`StepsAndHeadings::filter`] produced.
#[derive(Clone, Debug)]
pub struct FilterRun {
    /// The filter's estimate: the start, then one point per step.
    pub track: Vec<FilterPoint>,
    /// The smoothed trajectory, same points, when smoothing was asked for.
    pub smoothed: Option<Vec<FilterPoint>>,
    /// How often every particle died and the cloud was re-seeded.
    pub recoveries: usize,
    /// How many steps the whole cloud crossed a wall and was let through.
    pub wall_passes: usize,
    /// The per-walk unknowns at the end (weighted mean, sd): heading offset in degrees
    /// (added to the measured heading) and step-length scale.
    pub offset_deg: [f64; 2],
    pub scale: [f64; 2],
    /// Landmark events that reweighted the cloud, and those that did not (with why).
    pub events_used: usize,
    pub events_ignored: Vec<String>,
    /// Particles per step, on average (less than the maximum with KLD-sampling).
    pub mean_particles: f64,
    /// Per step (point k + 1 of `track`), a subsample of the particles' positions, when
    /// asked for.
    pub snapshots: Vec<Vec<[f32; 2]>>,
}

impl FilterRun {
    /// The smoothed trajectory when there is one, else the filter's.
    pub fn best(&self) -> &[FilterPoint] {
        self.smoothed.as_deref().unwrap_or(&self.track)
    }
}

/// The recording's first waypoint (position and time), for `--start first-waypoint`.
pub fn first_waypoint(rec: &Recording) -> Result<([f64; 2], f64)> {
    let r = crate::filter::StartSpec::FirstWaypoint.resolve(rec)?;
    Ok((r.point, r.t0))
}

/// The filter's trajectory: one point at the start, then one per step with its spread.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FilterPoint {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    /// Heading of the step (measured heading plus the cloud's mean offset), rad.
    pub heading: f64,
    pub std_x: f64,
    pub std_y: f64,
}

impl FilterPoint {
    /// The position and heading alone, for scoring and drawing like any trajectory.
    pub fn track_point(&self) -> TrackPoint {
        TrackPoint {
            t: self.t,
            x: self.x,
            y: self.y,
            heading: self.heading,
        }
    }
}

/// Where the map of a recording is: `spec`, or with `auto` the recording folder's own
/// `map.toml` (a simulation's) or the ILC floor folder the trace sits in
/// (`<floor>/path_data_files/<trace>`), with `auto:geojson` that floor's vector plan.
pub fn map_path(rec: &Recording, spec: &std::path::Path) -> Result<std::path::PathBuf> {
    let vector = spec.as_os_str() == "auto:geojson";
    // A recording folder that carries its map (`pdr simulate` writes map.toml).
    if spec.as_os_str() == "auto" && rec.source.join("map.toml").is_file() {
        return Ok(rec.source.join("map.toml"));
    }
    if spec.as_os_str() == "auto" || vector {
        // An ILC trace in <floor>/path_data_files/, or beside its floor's files.
        let parent = rec.source.parent();
        let floor = [parent, parent.and_then(|p| p.parent())]
            .into_iter()
            .flatten()
            .find(|d| d.join("floor_info.json").is_file())
            .ok_or_else(|| {
                Error::invalid(
                    &rec.source,
                    "the floor plan is found automatically only for an ILC trace inside <floor>/path_data_files/ or beside floor_info.json (or a simulated walk); name the map spec instead",
                )
            })?;
        return Ok(if vector {
            floor.join("geojson_map.json")
        } else {
            floor.to_path_buf()
        });
    }
    Ok(spec.to_path_buf())
}

/// The map for a recording (see [`map_path`]).
pub fn map_for(rec: &Recording, spec: &std::path::Path) -> Result<crate::map::FloorMap> {
    crate::map::load(&map_path(rec, spec)?)
}

/// A warning when the recording says it was made on another floor than the map's (an ILC
/// trace names its floor; an ILC floor folder is named after its floor), e.g. a B1 walk
/// tracked on the F1 plan. `None` when they agree or either does not say.
pub fn floor_mismatch(rec: &Recording, map: &crate::map::FloorMap) -> Option<String> {
    let floor = rec.meta.extra.get("floor")?;
    let is_floor_folder = map.source.join("floor_info.json").is_file();
    // The folder's name holds the floor as a token ("F2", "ilc-F2", "site1_F2").
    let same = map
        .name
        .split(|c: char| !c.is_ascii_alphanumeric())
        .any(|t| t.eq_ignore_ascii_case(floor));
    if !is_floor_folder || map.name.is_empty() || same {
        return None;
    }
    Some(format!(
        "{}: the recording says it was made on floor {floor}, but the map is floor {} ({}); the track is likely wrong",
        rec.source.display(),
        map.name,
        map.source.display()
    ))
}

/// Maps loaded once per path and shared between threads (a batch of traces on a few floors).
#[derive(Default)]
pub struct MapCache {
    maps: std::sync::Mutex<
        std::collections::HashMap<std::path::PathBuf, std::sync::Arc<crate::map::FloorMap>>,
    >,
}

impl MapCache {
    pub fn get(
        &self,
        rec: &Recording,
        spec: &std::path::Path,
    ) -> Result<std::sync::Arc<crate::map::FloorMap>> {
        let path = map_path(rec, spec)?;
        if let Some(m) = self.maps.lock().ok().and_then(|m| m.get(&path).cloned()) {
            return Ok(m);
        }
        let m = std::sync::Arc::new(crate::map::load(&path)?);
        if let Ok(mut maps) = self.maps.lock() {
            maps.insert(path, m.clone());
        }
        Ok(m)
    }
}
