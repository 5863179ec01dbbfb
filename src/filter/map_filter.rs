//! The particle filter as a stage of the pipeline: steps (with length and heading) and
//! landmark events in, poses out, one per step as soon as the step is known. Holds the
//! map, the landmarks and the events not yet due; the batch run
//! ([`crate::pipeline::StepsAndHeadings::filter`]) and the streaming
//! [`crate::tracker::Tracker`] both drive it.

use std::collections::VecDeque;
use std::sync::Arc;

use crate::error::Result;
use crate::events::Event;
use crate::events::FloorChange;
use crate::map::{Building, FloorMap, Landmark};
use crate::pose::Pose;
use crate::steps::Step;

use super::particle::{Climb, Estimate, ParticleFilter, PfSettings, Start};
use super::smoother::Smoothing;

/// What the filter said besides its poses, at any time (final after
/// [`MapFilter::finish`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FilterSummary {
    /// How often every particle died and the cloud was re-seeded.
    pub recoveries: usize,
    /// How many steps the whole cloud crossed a wall and was let through.
    pub wall_passes: usize,
    /// The per-walk unknowns (weighted mean, sd): heading offset in degrees (added to the
    /// measured heading) and step-length scale.
    pub offset_deg: [f64; 2],
    pub scale: [f64; 2],
    /// Landmark events that reweighted the cloud, and those that did not (with why).
    pub events_used: usize,
    pub events_ignored: Vec<String>,
    /// Particles per step, on average (less than the maximum with KLD-sampling).
    pub mean_particles: f64,
    /// The times (s) of the steps at which the cloud was let through a wall, and of those
    /// at which it was re-seeded (for `pdr eval track --explain`).
    pub wall_pass_times: Vec<f64>,
    pub reseed_times: Vec<f64>,
    /// With a building: each floor change of the cloud (when, from, to, how).
    pub floor_notes: Vec<String>,
}

/// The particle filter over a walk, step by step.
pub struct MapFilter {
    f: ParticleFilter,
    /// The plans the particles walk on (one per floor of the building, or the one map),
    /// and the floor index of each.
    plans: Vec<Arc<FloorMap>>,
    floors: Vec<i32>,
    landmarks: Vec<Landmark>,
    events: VecDeque<Event>,
    smoothing: Smoothing,
    t0: f64,
    heading: f64,
    /// (t, heading) of filter steps not yet smoothed, with the first step's index.
    unsmoothed: VecDeque<(f64, f64, Option<i32>)>,
    first_unsmoothed: usize,
    steps: usize,
    particle_steps: usize,
    used: usize,
    ignored: Vec<String>,
    snapshot: usize,
    wall_pass_times: Vec<f64>,
    reseed_times: Vec<f64>,
    /// With a building: it, the barometer's changes not yet due, and what happened at
    /// those applied.
    building: Option<Arc<Building>>,
    floor_changes: VecDeque<FloorChange>,
    floor_notes: Vec<String>,
}

/// A pose from the filter's estimate.
fn pose(t: f64, heading: f64, e: &Estimate) -> Pose {
    Pose {
        t,
        x: e.x,
        y: e.y,
        heading,
        std: Some([e.std_x, e.std_y]),
        floor: None,
    }
}

impl MapFilter {
    /// The filter at `start` (time `t0`); `first_heading` is the walk's first measured
    /// heading (azimuth, rad), which a known start heading turns into the offset's prior.
    /// `landmarks` are those events are matched to (the map's own plus any extra).
    /// Returns the filter and its first pose (the start).
    pub fn new(
        pf: PfSettings,
        start: &Start,
        t0: f64,
        first_heading: f64,
        map: Arc<FloorMap>,
        landmarks: Vec<Landmark>,
    ) -> Result<(MapFilter, Pose)> {
        let smoothing = pf.smoothing;
        let f = ParticleFilter::start(pf, start, first_heading, &map.grid)?;
        let first = pose(t0, first_heading, &f.current());
        Ok((
            MapFilter {
                f,
                plans: vec![map],
                floors: vec![0],
                landmarks,
                events: VecDeque::new(),
                smoothing,
                t0,
                heading: first_heading,
                unsmoothed: VecDeque::new(),
                first_unsmoothed: 0,
                steps: 0,
                particle_steps: 0,
                used: 0,
                ignored: Vec::new(),
                snapshot: 0,
                wall_pass_times: Vec::new(),
                reseed_times: Vec::new(),
                building: None,
                floor_changes: VecDeque::new(),
                floor_notes: Vec::new(),
            },
            first,
        ))
    }

    /// Tracking through a building: the particles start on floor `start` (the filter's map
    /// must be that floor's) and each walks on its own floor's plan. Each of the
    /// barometer's `changes` (in time order; more with [`MapFilter::push_floor_change`])
    /// is a climb at the change's middle: a particle changes floor only near a connector
    /// between its floor and the one the climb leads to that the climb could use (stairs or
    /// escalators for stairs, lifts for a lift; sd: the connector's radius), see
    /// [`ParticleFilter::climb`]. The estimate is on the most probable floor, and the
    /// poses carry it.
    pub fn with_building(
        mut self,
        building: Arc<Building>,
        start: i32,
        changes: &[FloorChange],
    ) -> Self {
        let map = self.plans[0].clone();
        self.plans = building.floors.iter().map(|f| f.map.clone()).collect();
        self.floors = building.floors.iter().map(|f| f.index).collect();
        match self.floors.iter().position(|&f| f == start) {
            Some(l) => {
                // The start floor walks on the map the filter was started on.
                self.plans[l] = map;
                self.f.set_level(l as u16);
            }
            None => {
                self.plans.push(map);
                self.floors.push(start);
                self.f.set_level((self.plans.len() - 1) as u16);
            }
        }
        self.floor_changes = changes.iter().copied().collect();
        self.building = Some(building);
        self
    }

    /// A floor change from the barometer, after those given so far (streaming): it moves
    /// the particles before the next step.
    pub fn push_floor_change(&mut self, c: FloorChange) {
        self.floor_changes.push_back(c);
    }

    /// The most probable floor (with a building).
    pub fn floor(&self) -> Option<i32> {
        self.building
            .as_ref()
            .map(|_| self.floors[self.f.level() as usize])
    }

    /// A floor change at `now` (the step's time; later than the change in streaming).
    fn change_floor(&mut self, c: &FloorChange, now: f64) {
        let Some(b) = self.building.clone() else {
            return;
        };
        let before = self.floor().unwrap_or(0);
        let mut climbs = Vec::new();
        let mut sd = 1.0f64;
        let mut missing = Vec::new();
        let mut levels: Vec<u16> = self.f.particles().iter().map(|p| p.level).collect();
        levels.sort_unstable();
        levels.dedup();
        for from in levels {
            let floor = self.floors[from as usize];
            let to = b.destination(floor, c.height_m, c.floors);
            let Some(to_level) = self.floors.iter().position(|&f| f == to) else {
                missing.push(to);
                continue;
            };
            let mut ways = b.connectors_between(floor, to, c.via);
            if ways.is_empty() {
                ways = b.connectors_between(floor, to, None);
            }
            sd = ways.iter().map(|w| w.radius_m).fold(sd, f64::max);
            climbs.push(Climb {
                from,
                to: to_level as u16,
                points: ways.iter().map(|w| [w.x, w.y]).collect(),
            });
        }
        // A change known late (streaming: the new level is certain seconds after the
        // climb) finds the walker further from the connector: the Gaussian widens by a
        // walking speed of 1 m/s times the delay.
        sd += (now - c.t_end).max(0.0);
        let any_points = climbs.iter().any(|c| !c.points.is_empty());
        // The floor tracker's changes are rarely false (a level held 8 s, 0.6 storeys
        // away): 1 in 1000.
        let near = self.f.climb(&climbs, sd, 0.95, 1e-3);
        let after = self.floor().unwrap_or(0);
        let mut note = format!(
            "{:.1} s: floor {before} → {after} ({})",
            c.t(),
            c.via.unwrap_or("?")
        );
        if !missing.is_empty() {
            note.push_str(&format!(
                "; the barometer says floor {missing:?}, which the building does not have"
            ));
        }
        if climbs.is_empty() {
            note.push_str("; the cloud stays");
        } else if !any_points {
            note.push_str("; no connector joins them, the cloud moves as it is");
        } else if !near {
            note.push_str("; no particle near a connector, the cloud moves as it is");
        }
        self.floor_notes.push(note);
    }

    /// Keep up to `n` particles' positions per step (for reports, [`MapFilter::particles`]).
    pub fn with_snapshots(mut self, n: usize) -> Self {
        self.snapshot = n;
        self
    }

    /// A landmark event (in time order): it reweights the cloud before the first step that
    /// ends after it.
    pub fn push_event(&mut self, e: Event) {
        self.events.push_back(e);
    }

    fn apply(&mut self, e: &Event) {
        let points = crate::map::landmarks::of_kind(&self.landmarks, &e.kind);
        if points.is_empty() {
            self.ignored.push(format!(
                "{:.2} s {}: no landmark of that type on the map",
                e.t, e.kind
            ));
        } else if self.f.landmark(&points, e.confidence) {
            self.used += 1;
        } else {
            self.ignored.push(format!(
                "{:.2} s {}: no particle near any {}",
                e.t, e.kind, e.kind
            ));
        }
    }

    /// One step: the pose after it, or `None` for a step without a length (the first
    /// after a pause, which does not move the filter). A step without a heading keeps the
    /// previous one.
    pub fn step(&mut self, s: &Step) -> Option<Pose> {
        if let Some(h) = s.heading {
            self.heading = h;
        }
        let l = s.length_m?;
        // Floor changes that happened before this step's end move the cloud first.
        while let Some(c) = self.floor_changes.front() {
            if c.t() > s.t {
                break;
            }
            let c = self.floor_changes.pop_front().expect("front");
            self.change_floor(&c, s.t);
        }
        // Events that happened before this step's end reweight the cloud first.
        while let Some(e) = self.events.front() {
            if e.t > s.t {
                break;
            }
            let e = self.events.pop_front().expect("front");
            self.apply(&e);
        }
        let (passes, reseeds) = (self.f.wall_passes(), self.f.recoveries());
        let e = if self.plans.len() == 1 {
            self.f.step(l, self.heading, &self.plans[0].grid)
        } else {
            let plans: Vec<&crate::map::Grid> = self.plans.iter().map(|m| &m.grid).collect();
            self.f.step_on(l, self.heading, &plans)
        };
        self.steps += 1;
        self.particle_steps += self.f.particles().len();
        let t = s.t.max(self.t0);
        if self.f.wall_passes() > passes {
            self.wall_pass_times.push(t);
        }
        if self.f.recoveries() > reseeds {
            self.reseed_times.push(t);
        }
        let mut out = pose(t, self.heading + self.offset(), &e);
        out.floor = self.floor();
        if self.smoothing != Smoothing::Off {
            self.unsmoothed.push_back((out.t, out.heading, out.floor));
        }
        Some(out)
    }

    /// The cloud's heading offset: the weighted circular mean (killed particles, weight 0,
    /// do not count).
    fn offset(&self) -> f64 {
        let (so, co) = self.f.particles().iter().fold((0.0, 0.0), |(s, c), p| {
            (s + p.w * p.sin_off, c + p.w * p.cos_off)
        });
        if so == 0.0 && co == 0.0 {
            0.0
        } else {
            so.atan2(co)
        }
    }

    /// A subsample of the particles' positions (up to the snapshot count; empty without).
    pub fn particles(&self) -> Vec<[f32; 2]> {
        if self.snapshot == 0 {
            return Vec::new();
        }
        let ps = self.f.particles();
        let every = ps.len().div_ceil(self.snapshot).max(1);
        ps.iter()
            .step_by(every)
            .map(|p| [p.x as f32, p.y as f32])
            .collect()
    }

    /// Smoothed poses that became ready (fixed lag), in order; each at its step's time
    /// and with its step's heading.
    pub fn take_smoothed(&mut self) -> Vec<Pose> {
        let ready = self.f.take_smoothed();
        self.smoothed_poses(ready)
    }

    fn smoothed_poses(&mut self, ready: Vec<(usize, Estimate)>) -> Vec<Pose> {
        let mut out = Vec::with_capacity(ready.len());
        for (k, e) in ready {
            while self.first_unsmoothed < k && !self.unsmoothed.is_empty() {
                self.unsmoothed.pop_front();
                self.first_unsmoothed += 1;
            }
            if let Some(&(t, h, fl)) = self.unsmoothed.front()
                && self.first_unsmoothed == k
            {
                let mut p = pose(t, h, &e);
                p.floor = fl;
                out.push(p);
            }
        }
        out
    }

    /// The end of the walk: the events still due reweight the cloud, and the smoothed
    /// poses not yet given come out.
    pub fn finish(&mut self) -> Vec<Pose> {
        while let Some(e) = self.events.pop_front() {
            self.apply(&e);
        }
        let plans: Vec<&crate::map::Grid> = self.plans.iter().map(|m| &m.grid).collect();
        let ready = self.f.finish_on(&plans);
        self.smoothed_poses(ready)
    }

    pub fn summary(&self) -> FilterSummary {
        let (offset_deg, scale) = self.f.unknowns();
        FilterSummary {
            recoveries: self.f.recoveries(),
            wall_passes: self.f.wall_passes(),
            offset_deg,
            scale,
            events_used: self.used,
            events_ignored: self.ignored.clone(),
            mean_particles: self.particle_steps as f64 / self.steps.max(1) as f64,
            wall_pass_times: self.wall_pass_times.clone(),
            reseed_times: self.reseed_times.clone(),
            floor_notes: self.floor_notes.clone(),
        }
    }
}
