//! The map-aided particle filter (thesis §3-4), one update per step.
//!
//! State per particle: position (x, y), and two per-walk unknowns the thesis had to fix by
//! hand: a heading offset between the measured heading and the map's axes, and a
//! step-length scale (the walker's own K). Time update per step (thesis eq. 3-34) with noise
//! on length and heading; map measurement: a particle whose step crosses an obstacle gets
//! weight 0. Systematic resampling when N_eff < `resample_below` · N (eqs. 3-32, 3-33).
//! When every particle dies, the cloud is re-seeded around the last estimate with a radius
//! that grows with each failure, and the event is counted ([`ParticleFilter::recoveries`]).
//! Deterministic for a given seed.

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use super::backward::{BackwardParams, History, Link};
pub use super::estimate::{Estimate, EstimateKind};
use super::estimate::{Moments, estimate, moments};
pub use super::resampling::Resampling;
use super::smoother::{Lineage, Node, Smoother, Smoothing};
use crate::error::{Error, Result};
use crate::map::Grid;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PfSettings {
    /// Particles at the start and at most (with `adaptive`), or always.
    pub particles: usize,
    /// KLD-sampling (Fox 2003): at each resampling keep just enough particles that the
    /// cloud's histogram (bins of `kld_bin_m` × `kld_bin_m` × `kld_bin_deg` of offset) is
    /// within `kld_epsilon` (KL divergence) of the true one with probability 0.99, between
    /// `min_particles` and `particles`.
    pub adaptive: bool,
    /// KLD-sampling: the fewest particles kept.
    pub min_particles: usize,
    /// KLD-sampling: the KL divergence bound ε.
    pub kld_epsilon: f64,
    /// KLD-sampling: histogram bin size in x and y, m.
    pub kld_bin_m: f64,
    /// KLD-sampling: histogram bin size of the heading offset, degrees.
    pub kld_bin_deg: f64,
    /// Radius of the start disc, m.
    pub start_radius_m: f64,
    /// Per-step length noise, fraction of the step.
    pub length_sd: f64,
    /// Per-step heading noise, degrees (a straight step's; see `turn_heading_sd`).
    pub heading_sd_deg: f64,
    /// Heading noise that grows with the step's measured turn: the step's sd is
    /// `hypot(heading_sd_deg, turn_heading_sd · |turn|)`, the turn being the change of
    /// the measured heading since the step before (0 = a constant sd). Where a walker
    /// turns, the step's direction is the least sure (the phone turns ahead of or behind
    /// the body, and the turn falls between two steps); a wider cloud there lets the walls
    /// say where the turn was.
    pub turn_heading_sd: f64,
    /// Initial spread of the heading offset, degrees.
    pub offset_sd_deg: f64,
    /// Random walk of the heading offset per step, degrees.
    pub offset_walk_deg: f64,
    /// Spread of the step-length scale around 1, at the start and (with `scale_revert`)
    /// at every step after.
    pub scale_sd: f64,
    /// The scale's random increment per step (sd). With `scale_revert` ρ > 0 the scale's
    /// spread stays at `scale_walk / √(ρ(2 − ρ))`: the default 0.0195 keeps it at 0.08.
    pub scale_walk: f64,
    /// The scale's pull back toward 1 per step, ρ: an AR(1) (Ornstein-Uhlenbeck) prior,
    /// `scale ← scale + ρ(1 − scale) + walk`, instead of a free random walk (ρ = 0). The
    /// walls favour short steps whatever the walker's (a shrunken path strays less and
    /// never overshoots a corridor's end), so a free walk sinks: on the simulated walks
    /// (true scale 0.97) the cloud's scale ended at 0.78 ± 0.12, with ρ = 0.03 at 0.95.
    pub scale_revert: f64,
    /// Resample when N_eff falls below this fraction of N (thesis: 2/3).
    pub resample_below: f64,
    /// The resampling scheme: systematic (thesis), stratified, multinomial or residual.
    pub resampling: Resampling,
    /// Random seed: runs are deterministic for a seed.
    pub seed: u64,
    /// The estimate: `mmse` (the weighted mean, thesis eq. 3-31) or `cluster` (the weighted
    /// mean of the dominant cluster: the particles within `cluster_radius_m` of the heaviest
    /// 2 m cell, refined twice), which does not fall between two modes; it is the mean
    /// where the cloud's spread √(σx² + σy²) is under 1/√2 of the radius or the cluster
    /// holds under 40 % of the weight (a wide one-mode cloud).
    pub estimate: EstimateKind,
    /// `cluster` estimate: radius of the dominant cluster, m.
    pub cluster_radius_m: f64,
    /// A smoothed trajectory besides the filter's (see [`Smoothing`]).
    pub smoothing: Smoothing,
    /// How the smoothed trajectory is made: `viterbi` (the backward paths around the most
    /// probable path, Godsill, Doucet & West 2001), `backward` (the mean of backward
    /// simulation with the motion model, Godsill, Doucet & West 2004) or `ancestry` (the
    /// particles' genealogy).
    pub smoother: Smoother,
    /// Backward smoother: paths drawn back through the clouds (the smoothed estimate is
    /// their mean), and the particles per step the `viterbi` smoother's path chooses from.
    pub backward_paths: usize,
    /// Backward smoother: Metropolis-Hastings moves per path and step (from its ancestor).
    pub backward_moves: usize,
    /// Backward smoother: the widening of the offset's and scale's random walks in the
    /// backward density (1: the forward model's; wider lets paths change particles).
    pub backward_widen: f64,
    /// `viterbi` smoother: the smoothed estimate is the mean of the backward paths within
    /// this distance of the most probable path, m.
    pub mode_radius_m: f64,
    /// When every particle's step crosses a wall, let the cloud pass (keep the weights of
    /// the step before) up to this many steps in a row before re-seeding around the last
    /// estimate: one wrong heading should not throw the cloud away.
    pub max_wall_passes: usize,
    /// The spread of a landmark event's position around its mapped landmark, m (the
    /// Gaussian of thesis Fig. 3-4b).
    pub landmark_sd_m: f64,
    /// The measured headings are relative to an unknown start direction (a six-axis
    /// attitude): the offset starts uniform; set by [`PfSettings::with_unknown_heading`],
    /// not a setting.
    #[serde(skip)]
    pub unknown_heading: bool,
}

impl Default for PfSettings {
    fn default() -> Self {
        PfSettings {
            particles: 2000,
            // On ILC site1 KLD-sampling with these bins keeps 1350 particles per step on
            // average (of 2000) at the same accuracy (mean 2.88 vs 2.89 m, seed 1).
            adaptive: true,
            min_particles: 600,
            kld_epsilon: 0.05,
            kld_bin_m: 1.0,
            kld_bin_deg: 10.0,
            start_radius_m: 2.0,
            // Wide: with the scale held near 1 the along-track error is corrected only by
            // this spread meeting corridor ends and turns (0.3 / 0.4 / 0.6: site1 filter
            // 2.85 / 2.79 / 2.77 m mean over seeds 1-6, 0.5: 2.78; the simulated walks
            // 2.39 / 2.31 / 2.21, 0.5: 2.04).
            length_sd: 0.5,
            // Turning steps noisier, straight ones a little less so (8 and a constant
            // sd before): site1 seeds 1-6 filter 2.77 / 3.47 -> 2.62 / 3.25, smoothed
            // 2.50 / 3.10 -> 2.36 / 2.94; the simulated walks 2.07 / 2.47 -> 1.89 / 2.37,
            // 1.74 / 2.07 -> 1.56 / 1.96.
            heading_sd_deg: 6.0,
            turn_heading_sd: 0.8,
            offset_sd_deg: 10.0,
            offset_walk_deg: 1.0,
            // Narrow on purpose: wall kills favour particles with short steps (they reach
            // walls later), and with sd 0.15 the cloud's scale sank to 0.81 on ILC site1
            // while the SHS path is only 8 % longer than the waypoint polyline.
            scale_sd: 0.08,
            // 0.08 · √(ρ(2 − ρ)) with ρ = 0.03: the spread stays at scale_sd.
            scale_walk: 0.0195,
            scale_revert: 0.03,
            resample_below: 2.0 / 3.0,
            resampling: Resampling::Systematic,
            seed: 1,
            // The dominant cluster, not the mean, which between two corridors lies in the
            // wall: site1 2.75 / 3.48 m mean / p75 over seeds 1-6 against 2.78 / 3.56, the
            // simulated walks 2.07 / 2.45 against 2.04 / 2.54.
            estimate: EstimateKind::Cluster,
            cluster_radius_m: 3.0,
            smoothing: Smoothing::Off,
            smoother: Smoother::Viterbi,
            backward_paths: 100,
            backward_moves: 10,
            backward_widen: 5.0,
            mode_radius_m: 3.0,
            max_wall_passes: 3,
            landmark_sd_m: 1.5,
            unknown_heading: false,
        }
    }
}

/// Where the walk starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// A known point, within `start_radius_m`.
    Point([f64; 2]),
    /// A known point and heading (azimuth, rad, clockwise from the map's north).
    Pose([f64; 2], f64),
    /// Nowhere known: particles over all free space (global localisation).
    Anywhere,
}

/// One hypothesis of the walker's state (the filter's own; read the cloud through
/// [`crate::filter::MapFilter::particles`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    pub(crate) x: f64,
    pub(crate) y: f64,
    /// Heading offset, rad.
    pub(crate) offset: f64,
    /// cos and sin of `offset`, carried along so that a step needs no trigonometric call.
    pub(crate) cos_off: f64,
    pub(crate) sin_off: f64,
    /// Step-length scale.
    pub(crate) scale: f64,
    pub(crate) w: f64,
    /// The floor plan it walks on: an index into the plans the filter is stepped with
    /// (always 0 on one floor).
    pub(crate) level: u16,
}

pub struct ParticleFilter {
    s: PfSettings,
    rng: SmallRng,
    particles: Vec<Particle>,
    scratch: Vec<Particle>,
    recoveries: usize,
    wall_passes: usize,
    passes_in_a_row: usize,
    last: Estimate,
    /// Scratch: this step's weights for the lineage.
    prev_w: Vec<f64>,
    /// The last step's measured heading (for the turn's heading noise).
    prev_heading: Option<f64>,
    /// For each particle, its index in the lineage's last record.
    origin: Vec<u32>,
    lineage: Option<Lineage>,
    /// The backward smoother's clouds, the ancestors of the cloud now in the last of
    /// them, and how the next cloud comes from the last.
    history: Option<History>,
    hist_origin: Vec<u32>,
    link: Link,
    smoothed: Vec<(usize, Estimate)>,
    steps: usize,
    /// Scratch for KLD-sampling's bin keys and resampling's pointers.
    bins: Vec<u64>,
    pointers: Vec<f64>,
    /// The floor plan of the last estimate (the most probable one), where a re-seeded cloud
    /// goes; and whether the particles are on more than one plan.
    level: u16,
    mixed: bool,
}

/// A floor change for the particles on one plan (see [`ParticleFilter::climb`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Climb {
    /// The plan the particles are on and the one they climb to (indices into the plans).
    pub from: u16,
    pub to: u16,
    /// The connectors (centres, m) a climb from `from` to `to` can use; none: every
    /// particle climbs.
    pub points: Vec<[f64; 2]>,
}

impl PfSettings {
    /// The settings for headings relative to an unknown start direction (a six-axis
    /// attitude): the heading offset starts uniform (a wrapped normal of σ = 180° is flat to
    /// 0.7 %), unless the start gives a heading; a re-seeded cloud keeps the offset it had.
    pub fn with_unknown_heading(mut self) -> Self {
        self.unknown_heading = true;
        self
    }

    /// The initial spread of the offset, degrees.
    fn start_offset_sd(&self) -> f64 {
        if self.unknown_heading {
            180.0
        } else {
            self.offset_sd_deg
        }
    }
}

/// The backward smoother's parameters from the filter's: its own motion model, the
/// unknowns' walks widened by `backward_widen`.
fn backward_params(s: &PfSettings) -> BackwardParams {
    let widen = s.backward_widen.max(1.0);
    BackwardParams {
        paths: s.backward_paths.max(1),
        moves: s.backward_moves,
        length_sd: s.length_sd.max(1e-3),
        offset_sd: (s.offset_walk_deg.to_radians() * widen).max(1e-4),
        scale_sd: (s.scale_walk * widen).max(1e-5),
        scale_revert: s.scale_revert.clamp(0.0, 1.0),
        mode_radius: s.mode_radius_m.max(0.0),
        seed: s.seed,
    }
}

impl ParticleFilter {
    /// Particles on free cells within `start_radius_m` of `start`.
    pub fn new(settings: PfSettings, start: [f64; 2], grid: &Grid) -> Result<Self> {
        Self::start(settings, &Start::Point(start), 0.0, grid)
    }

    /// A filter from any [`Start`]; `first_heading` is the first measured heading (azimuth,
    /// rad), which a known start heading turns into the offset's prior.
    pub fn start(
        settings: PfSettings,
        start: &Start,
        first_heading: f64,
        grid: &Grid,
    ) -> Result<Self> {
        let centre = match start {
            Start::Point(c) | Start::Pose(c, _) => {
                super::check_on_map(*c, grid)?;
                *c
            }
            Start::Anywhere => {
                let (w, h) = grid.size_m();
                [grid.origin[0] + w / 2.0, grid.origin[1] + h / 2.0]
            }
        };
        let mut pf = Self::empty(settings, centre)?;
        match start {
            Start::Point(c) => pf.seed_start(*c, pf.s.start_radius_m, grid),
            Start::Pose(c, heading) => {
                // The offset that turns the measured heading into the known one, known to
                // a few degrees.
                let d = heading - first_heading;
                let mean = d.sin().atan2(d.cos());
                let sd = pf.s.offset_sd_deg.min(5.0);
                pf.seed(*c, pf.s.start_radius_m, mean, sd, grid);
            }
            Start::Anywhere => {
                if grid.free_fraction() <= 0.0 {
                    return Err(Error::Settings(
                        "the map has no free cell to start the particles on".into(),
                    ));
                }
                pf.seed_uniform(grid);
            }
        }
        Ok(pf)
    }

    fn empty(settings: PfSettings, start: [f64; 2]) -> Result<Self> {
        if settings.particles == 0 {
            return Err(Error::Settings(
                "the particle filter needs at least one particle".into(),
            ));
        }
        let pf = ParticleFilter {
            rng: SmallRng::seed_from_u64(settings.seed),
            particles: Vec::with_capacity(settings.particles),
            scratch: Vec::with_capacity(settings.particles),
            recoveries: 0,
            wall_passes: 0,
            passes_in_a_row: 0,
            prev_w: Vec::with_capacity(settings.particles),
            prev_heading: None,
            origin: Vec::with_capacity(settings.particles),
            lineage: match settings.smoother {
                Smoother::Ancestry => Lineage::new(settings.smoothing),
                Smoother::Backward | Smoother::Viterbi => None,
            },
            history: {
                let lag = match settings.smoothing {
                    Smoothing::Off => None,
                    Smoothing::Lag(l) => Some(Some(l)),
                    Smoothing::All => Some(None),
                };
                match (settings.smoother, lag) {
                    // The most probable path needs the whole walk to tell which mode wins:
                    // with a fixed lag it is the backward paths' mean.
                    (Smoother::Viterbi, Some(None)) => {
                        Some(History::new(None, backward_params(&settings)).with_map_path())
                    }
                    (Smoother::Backward | Smoother::Viterbi, Some(lag)) => {
                        Some(History::new(lag, backward_params(&settings)))
                    }
                    _ => None,
                }
            },
            hist_origin: Vec::new(),
            link: Link::None,
            smoothed: Vec::new(),
            steps: 0,
            bins: Vec::new(),
            pointers: Vec::new(),
            level: 0,
            mixed: false,
            last: Estimate {
                x: start[0],
                y: start[1],
                std_x: 0.0,
                std_y: 0.0,
                n_eff: settings.particles as f64,
            },
            s: settings,
        };
        Ok(pf)
    }

    pub fn particles(&self) -> &[Particle] {
        &self.particles
    }

    /// How often every particle died and the cloud was re-seeded.
    pub fn recoveries(&self) -> usize {
        self.recoveries
    }

    /// The estimate of the cloud as it is now.
    pub fn current(&self) -> Estimate {
        let m = moments(&self.particles, 0.0, 0.0);
        let n_eff = m.w * m.w / m.w2.max(1e-300);
        self.estimate_on_level(&m, (0.0, 0.0), n_eff).0
    }

    /// The plan of the last estimate: the most probable one when the particles are on
    /// several (0 on one floor).
    pub fn level(&self) -> u16 {
        self.level
    }

    /// Puts every particle on plan `level` (the start floor of a walk through a building).
    pub fn set_level(&mut self, level: u16) {
        self.level = level;
        self.mixed = false;
        for p in &mut self.particles {
            p.level = level;
        }
    }

    /// The estimate from the sums `m` (relative to `r`); with particles on several plans,
    /// that of the most probable plan (the most weight), from its particles alone.
    fn estimate_on_level(&self, m: &Moments, r: (f64, f64), n_eff: f64) -> (Estimate, u16) {
        let (kind, radius) = (self.s.estimate, self.s.cluster_radius_m);
        if !self.mixed {
            return (
                estimate(&self.particles, kind, radius, m, r, n_eff),
                self.level,
            );
        }
        let mut per_level: Vec<f64> = Vec::new();
        for p in &self.particles {
            let l = p.level as usize;
            if per_level.len() <= l {
                per_level.resize(l + 1, 0.0);
            }
            per_level[l] += p.w.max(0.0);
        }
        let level = (0..per_level.len())
            .max_by(|&a, &b| per_level[a].total_cmp(&per_level[b]).then(b.cmp(&a)))
            .unwrap_or(0) as u16;
        let on: Vec<Particle> = self
            .particles
            .iter()
            .filter(|p| p.level == level)
            .copied()
            .collect();
        let mo = moments(&on, r.0, r.1);
        if mo.w <= 0.0 {
            return (estimate(&self.particles, kind, radius, m, r, n_eff), level);
        }
        (estimate(&on, kind, radius, &mo, r, n_eff), level)
    }

    /// Whether the particles are on more than one plan, after they changed.
    fn check_mixed(&mut self) {
        let first = self.particles.first().map_or(self.level, |p| p.level);
        self.mixed = self.particles.iter().any(|p| p.level != first);
        if !self.mixed {
            self.level = first;
        }
    }

    /// How many steps the whole cloud crossed a wall (and was let through).
    pub fn wall_passes(&self) -> usize {
        self.wall_passes
    }

    /// The cloud's heading offset (degrees) and step-length scale: weighted mean and sd.
    pub fn unknowns(&self) -> ([f64; 2], [f64; 2]) {
        let sw: f64 = self.particles.iter().map(|p| p.w).sum::<f64>().max(1e-300);
        let mean = |f: &dyn Fn(&Particle) -> f64| {
            let m = self.particles.iter().map(|p| p.w * f(p)).sum::<f64>() / sw;
            let v = self
                .particles
                .iter()
                .map(|p| p.w * (f(p) - m).powi(2))
                .sum::<f64>()
                / sw;
            [m, v.sqrt()]
        };
        let o = mean(&|p| p.offset.to_degrees());
        (o, mean(&|p| p.scale))
    }

    /// Smoothed estimates that became ready, as (step index from 0, estimate), in order.
    pub fn take_smoothed(&mut self) -> Vec<(usize, Estimate)> {
        std::mem::take(&mut self.smoothed)
    }

    /// The end of the walk: every smoothed estimate not yet taken.
    pub fn finish(&mut self, grid: &Grid) -> Vec<(usize, Estimate)> {
        self.finish_on(&[grid])
    }

    /// [`ParticleFilter::finish`] in a building (the plans of [`ParticleFilter::step_on`]).
    pub fn finish_on(&mut self, plans: &[&Grid]) -> Vec<(usize, Estimate)> {
        let mut out = self.take_smoothed();
        if let Some(l) = &mut self.lineage {
            out.extend(l.finish());
        }
        if let Some(h) = &mut self.history {
            out.extend(h.finish(plans));
        }
        out
    }

    /// The start: a disc around `c`.
    fn seed_start(&mut self, c: [f64; 2], radius: f64, grid: &Grid) {
        self.seed(c, radius, 0.0, self.s.start_offset_sd(), grid);
    }

    /// A re-seed around `c`: with an unknown start heading, around the offset the cloud has
    /// learnt (its circular mean), else around 0 as at the start.
    fn seed_around(&mut self, c: [f64; 2], radius: f64, grid: &Grid) {
        let mean = if self.s.unknown_heading {
            let (s, c) = self.particles.iter().fold((0.0, 0.0), |(s, c), p| {
                (s + p.w.abs() * p.sin_off, c + p.w.abs() * p.cos_off)
            });
            if s == 0.0 && c == 0.0 {
                0.0
            } else {
                s.atan2(c)
            }
        } else {
            0.0
        };
        self.seed(c, radius, mean, self.s.offset_sd_deg, grid);
    }

    /// Particles uniformly over the free cells of the whole map (global localisation).
    fn seed_uniform(&mut self, grid: &Grid) {
        let (w, h) = grid.size_m();
        let o = grid.origin;
        self.seed_with(
            |rng| {
                [
                    o[0] + w * rng.random::<f64>(),
                    o[1] + h * rng.random::<f64>(),
                ]
            },
            0.0,
            self.s.start_offset_sd(),
            grid,
        );
    }

    /// Particles on free cells of a disc, offsets N(`offset_mean`, `offset_sd_deg`°).
    fn seed(&mut self, c: [f64; 2], radius: f64, offset_mean: f64, offset_sd: f64, grid: &Grid) {
        self.seed_with(
            |rng| {
                let r = radius * rng.random::<f64>().sqrt();
                let a = rng.random::<f64>() * std::f64::consts::TAU;
                [c[0] + r * a.cos(), c[1] + r * a.sin()]
            },
            offset_mean,
            offset_sd,
            grid,
        );
    }

    fn seed_with(
        &mut self,
        mut draw: impl FnMut(&mut SmallRng) -> [f64; 2],
        offset_mean: f64,
        offset_sd_deg: f64,
        grid: &Grid,
    ) {
        let n = self.s.particles;
        let off = Normal::new(offset_mean, offset_sd_deg.to_radians().max(1e-9)).expect("sd > 0");
        let sc = Normal::new(1.0, self.s.scale_sd.max(1e-9)).expect("sd > 0");
        self.particles.clear();
        let mut tries = 0;
        while self.particles.len() < n && tries < 200 * n {
            tries += 1;
            let [x, y] = draw(&mut self.rng);
            // Free cells only; after many misses (a disc inside a wall), anywhere.
            if tries < 150 * n && !grid.is_free(x, y) {
                continue;
            }
            self.particles.push(Particle {
                x,
                y,
                offset: 0.0,
                cos_off: 1.0,
                sin_off: 0.0,
                scale: sc.sample(&mut self.rng).max(0.3),
                w: 1.0 / n as f64,
                level: self.level,
            });
            let o: f64 = off.sample(&mut self.rng);
            let p = self.particles.last_mut().expect("pushed");
            (p.offset, p.sin_off, p.cos_off) = (o, o.sin(), o.cos());
        }
        let w = 1.0 / self.particles.len().max(1) as f64;
        for p in &mut self.particles {
            p.w = w;
        }
        // A new cloud has no ancestors; tie it to the old one evenly so that smoothing
        // stays defined (the lineage before a re-seed says little either way).
        let m = self.origin.len().max(1);
        let k = self.particles.len();
        self.origin.clear();
        self.origin.extend((0..k).map(|i| (i % m) as u32));
        // Nor for the backward smoother: no motion model ties it to the cloud before.
        let m = self.hist_origin.len().max(1);
        self.hist_origin.clear();
        self.hist_origin.extend((0..k).map(|i| (i % m) as u32));
        self.link = Link::None;
    }

    /// One step of measured `length` (m) and `heading` (azimuth, rad, clockwise from
    /// north); returns the estimate after it.
    pub fn step(&mut self, length: f64, heading: f64, grid: &Grid) -> Estimate {
        self.step_on(length, heading, &[grid])
    }

    /// [`ParticleFilter::step`] in a building: each particle walks on its own floor's plan,
    /// `plans[level]`.
    pub fn step_on(&mut self, length: f64, heading: f64, plans: &[&Grid]) -> Estimate {
        if let Some(h) = &mut self.history
            && h.is_empty()
        {
            // The start cloud (after any events before the first step).
            self.hist_origin.clear();
            self.hist_origin.extend(0..self.particles.len() as u32);
            h.push(&self.particles, &self.hist_origin, Link::None, plans);
            self.hist_origin.clear();
            self.hist_origin.extend(0..self.particles.len() as u32);
        }
        // A turning step's direction is less sure than a straight one's (the phone turns
        // ahead of or behind the body): its heading noise grows with the measured turn.
        let turn = self
            .prev_heading
            .map_or(0.0, |h| crate::math::wrap(heading - h).abs());
        self.prev_heading = Some(heading);
        let heading_sd = self
            .s
            .heading_sd_deg
            .to_radians()
            .hypot(self.s.turn_heading_sd * turn)
            .max(1e-4);
        self.link = Link::Step {
            length,
            heading,
            heading_sd,
            walls: true,
            climb: false,
        };
        let (rx, ry) = (self.last.x, self.last.y);
        let walls: Vec<_> = plans.iter().map(|g| g.collider()).collect();
        let mut m = super::motion::move_particles(
            &mut self.particles,
            &self.s,
            &mut self.rng,
            (length, heading),
            heading_sd,
            &walls,
            (rx, ry),
        );
        let mut total = m.w;
        if total <= 0.0 || total.is_nan() {
            if self.passes_in_a_row < self.s.max_wall_passes {
                // Every step crossed a wall: let this one pass with the weights before it.
                self.passes_in_a_row += 1;
                self.wall_passes += 1;
                if let Link::Step { walls, .. } = &mut self.link {
                    *walls = false;
                }
                for p in &mut self.particles {
                    p.w = p.w.abs();
                }
                m = moments(&self.particles, rx, ry);
                total = m.w;
            } else {
                // Still against walls: start again around the last estimate, wider each
                // time this happens.
                self.passes_in_a_row = 0;
                self.recoveries += 1;
                let c = [self.last.x, self.last.y];
                let radius =
                    self.s.start_radius_m.max(1.0) * (1.0 + self.recoveries as f64).min(10.0);
                let grid = plans.get(self.level as usize).unwrap_or(&plans[0]);
                self.seed_around(c, radius, grid);
                self.mixed = false;
                m = moments(&self.particles, rx, ry);
                total = m.w;
            }
        } else {
            self.passes_in_a_row = 0;
        }
        let n_eff = total * total / m.w2;
        let (est, level) = self.estimate_on_level(&m, (rx, ry), n_eff);
        self.level = level;
        let resample = n_eff < self.s.resample_below * self.particles.len() as f64;
        if !resample || self.lineage.is_some() || self.history.is_some() {
            // Normalised weights (killed ones 0); resampling alone does not need them.
            for p in &mut self.particles {
                p.w = p.w.max(0.0) / total;
            }
            total = 1.0;
        }
        self.record();
        // From here on, particle i descends from node i of the record just made.
        self.origin.clear();
        self.origin.extend(0..self.particles.len() as u32);
        if resample {
            self.resample(total);
            if self.mixed {
                self.check_mixed();
            }
        }
        self.record_cloud(plans);
        self.steps += 1;
        self.last = est;
        est
    }

    /// A landmark event (a door opened, ...): reweights each particle by a Gaussian of its
    /// distance to the nearest of `points` (thesis Fig. 3-4b), mixed with a uniform part of
    /// weight 1 − `confidence` for a recognised (not logged) event. Returns false, changing
    /// nothing, when no particle is near any of them (the event is then not believed).
    pub fn landmark(&mut self, points: &[[f64; 2]], confidence: f64) -> bool {
        self.landmark_within(points, self.s.landmark_sd_m, confidence)
    }

    /// [`ParticleFilter::landmark`] with the Gaussian's sd given (m), e.g. a connector's
    /// radius.
    pub fn landmark_within(&mut self, points: &[[f64; 2]], sd_m: f64, confidence: f64) -> bool {
        if points.is_empty() || self.particles.is_empty() {
            return false;
        }
        let k = -0.5 / sd_m.max(1e-3).powi(2);
        let c = confidence.clamp(0.0, 1.0);
        let mut lik = Vec::with_capacity(self.particles.len());
        let mut best = 0.0f64;
        for p in &self.particles {
            let d2 = points
                .iter()
                .map(|q| (p.x - q[0]).powi(2) + (p.y - q[1]).powi(2))
                .fold(f64::INFINITY, f64::min);
            let l = (k * d2).exp();
            best = best.max(l * p.w.max(0.0));
            lik.push(c * l + (1.0 - c));
        }
        // Beyond ~4 sd of every landmark: the event contradicts the whole cloud.
        if best <= 0.0 || best < 1e-4 / self.particles.len() as f64 {
            return false;
        }
        let mut m = Moments::default();
        for (p, l) in self.particles.iter_mut().zip(&lik) {
            p.w = p.w.max(0.0) * l;
            m.add(p.w, 0.0, 0.0);
        }
        let n = self.particles.len() as f64;
        for p in &mut self.particles {
            p.w /= m.w;
        }
        if m.w * m.w / m.w2 < self.s.resample_below * n {
            // Not down to the KLD count: a landmark concentrates the cloud, and the steps
            // after it need the diversity (on simulated door walks KLD here doubled the
            // error of some walks).
            self.resample_to(1.0, self.particles.len().max(self.s.particles));
        }
        if let Some(h) = &mut self.history {
            h.replace_last(&self.particles, &self.hist_origin);
            self.hist_origin.clear();
            self.hist_origin.extend(0..self.particles.len() as u32);
        }
        true
    }

    /// A floor change the barometer saw, for the particles on each `from` plan of `climbs`.
    /// A particle climbs to `to` (weight c·g + 1 − c, g the Gaussian of sd `sd_m` of its
    /// distance to the nearest of the climb's connectors, c the `confidence` that the
    /// walker was at one: the change moves the cloud toward the connectors as a landmark
    /// does) or stays on its floor (weight `p_false`, the chance that the barometer's change
    /// is false), drawn in proportion, its weight multiplied by their sum. So the cloud
    /// follows the barometer, and the particles left behind hedge against a false change
    /// (those few die at the next resampling unless the plans say otherwise). A climb
    /// without connectors takes all its particles. Particles on a plan no climb starts from
    /// are weighted `p_false`. Returns whether any particle was near a connector.
    pub fn climb(&mut self, climbs: &[Climb], sd_m: f64, confidence: f64, p_false: f64) -> bool {
        if self.particles.is_empty() || climbs.is_empty() {
            return false;
        }
        let k = -0.5 / sd_m.max(1e-3).powi(2);
        let c = confidence.clamp(0.0, 1.0);
        // g for each particle (None: no climb from its plan).
        let g: Vec<Option<f64>> = self
            .particles
            .iter()
            .map(|p| {
                let cl = climbs.iter().find(|cl| cl.from == p.level)?;
                if cl.points.is_empty() {
                    return Some(1.0);
                }
                let d2 = cl
                    .points
                    .iter()
                    .map(|q| (p.x - q[0]).powi(2) + (p.y - q[1]).powi(2))
                    .fold(f64::INFINITY, f64::min);
                Some((k * d2).exp())
            })
            .collect();
        let best = self
            .particles
            .iter()
            .zip(&g)
            .map(|(p, g)| g.unwrap_or(0.0) * p.w.max(0.0))
            .fold(0.0, f64::max);
        let near = best > 0.0 && best >= 1e-4 / self.particles.len() as f64;
        let stay = p_false.clamp(0.0, 1.0);
        let mut total = 0.0;
        for (p, g) in self.particles.iter_mut().zip(&g) {
            let cl = climbs.iter().find(|cl| cl.from == p.level);
            match (cl, g) {
                (Some(cl), _) if cl.points.is_empty() => p.level = cl.to,
                (Some(cl), Some(g)) => {
                    let a = c * g + 1.0 - c;
                    if self.rng.random::<f64>() * (a + stay) < a {
                        p.level = cl.to;
                    }
                    p.w = p.w.max(0.0) * (a + stay);
                }
                _ => p.w = p.w.max(0.0) * stay,
            }
            total += p.w.max(0.0);
        }
        if total <= 0.0 {
            // Every particle was on a plan without a climb and p_false = 0: keep them.
            for p in &mut self.particles {
                p.w = 1.0;
            }
            total = self.particles.len() as f64;
        }
        let mut m = Moments::default();
        for p in &mut self.particles {
            p.w = p.w.max(0.0) / total;
            m.add(p.w, 0.0, 0.0);
        }
        self.check_mixed();
        if m.w * m.w / m.w2 < self.s.resample_below * self.particles.len() as f64 {
            self.resample_to(1.0, self.particles.len().max(self.s.particles));
            self.check_mixed();
        }
        if let Some(h) = &mut self.history {
            h.replace_last(&self.particles, &self.hist_origin);
            h.mark_climb();
            self.hist_origin.clear();
            self.hist_origin.extend(0..self.particles.len() as u32);
        }
        let m = moments(&self.particles, 0.0, 0.0);
        let n_eff = m.w * m.w / m.w2.max(1e-300);
        self.level = self.estimate_on_level(&m, (0.0, 0.0), n_eff).1;
        near
    }

    /// This step's cloud (after resampling) into the backward smoother's history.
    fn record_cloud(&mut self, plans: &[&Grid]) {
        let Some(h) = &mut self.history else { return };
        if self.hist_origin.len() != self.particles.len() {
            self.hist_origin.clear();
            self.hist_origin.extend(0..self.particles.len() as u32);
        }
        if let Some(e) = h.push(&self.particles, &self.hist_origin, self.link, plans) {
            self.smoothed.push(e);
        }
        self.hist_origin.clear();
        self.hist_origin.extend(0..self.particles.len() as u32);
    }

    /// This step's particles into the lineage (before resampling, with their weights).
    fn record(&mut self) {
        let Some(l) = &mut self.lineage else { return };
        if self.origin.len() != self.particles.len() {
            self.origin.clear();
            self.origin.extend(0..self.particles.len() as u32);
        }
        let nodes = self
            .particles
            .iter()
            .zip(&self.origin)
            .map(|(p, &o)| Node {
                x: p.x as f32,
                y: p.y as f32,
                parent: o,
            })
            .collect();
        self.prev_w.clear();
        self.prev_w.extend(self.particles.iter().map(|p| p.w));
        if let Some(e) = l.push(nodes, &self.prev_w) {
            self.smoothed.push(e);
        }
    }

    /// Resampling by `resampling` (systematic by default: one uniform offset, N evenly
    /// spaced pointers into the cumulative weights; the last index is clamped) to the
    /// KLD-sampling count when adaptive, else the same count.
    /// Weights need not be normalised: `total` is their sum (negative ones count as 0).
    fn resample(&mut self, total: f64) {
        let n = if self.s.adaptive {
            super::kld::kld_count(&self.particles, &self.s, &mut self.bins)
        } else {
            self.particles.len()
        };
        self.resample_to(total, n);
    }

    /// Resampling to `n` particles.
    fn resample_to(&mut self, total: f64, n: usize) {
        let m = self.particles.len();
        if m == 0 || n == 0 || total.is_nan() || total <= 0.0 {
            return;
        }
        // Pointers u_j into the cumulative weights, in increasing order (Douc, Cappé &
        // Moulines 2005 compare the schemes).
        let mut pointers = std::mem::take(&mut self.pointers);
        pointers.clear();
        super::resampling::pointers(
            self.s.resampling,
            &mut self.rng,
            &self.particles,
            n,
            total,
            &mut pointers,
        );
        let mut cum = self.particles[0].w.max(0.0);
        let mut i = 0;
        self.scratch.clear();
        let old = std::mem::take(&mut self.origin);
        let old_h = std::mem::take(&mut self.hist_origin);
        let w = 1.0 / pointers.len().max(1) as f64;
        for &u in &pointers {
            while u > cum && i + 1 < m {
                i += 1;
                cum += self.particles[i].w.max(0.0);
            }
            let mut p = self.particles[i];
            p.w = w;
            self.scratch.push(p);
            // Ancestry composes: the copy descends from what particle i descended from.
            self.origin.push(old.get(i).copied().unwrap_or(i as u32));
            self.hist_origin
                .push(old_h.get(i).copied().unwrap_or(i as u32));
        }
        self.pointers = pointers;
        std::mem::swap(&mut self.particles, &mut self.scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::Cell;

    /// A 2 m wide corridor along y (x in 4..6) in a 10 × 40 m hall of walls.
    fn corridor() -> Grid {
        let mut g = Grid::new(100, 400, 0.1);
        g.fill_rect(0.0, 0.0, 3.99, 40.0, Cell::Obstacle);
        g.fill_rect(6.0, 0.0, 10.0, 40.0, Cell::Obstacle);
        g
    }

    #[test]
    fn stays_in_the_corridor_while_dead_reckoning_drifts_through_the_wall() {
        let g = corridor();
        let mut pf = ParticleFilter::new(PfSettings::default(), [5.0, 1.0], &g).unwrap();
        // The heading is biased 8° east: dead reckoning leaves the corridor after ~7 m.
        let bias = 8f64.to_radians();
        let mut dx = 5.0;
        let mut left_corridor = false;
        let mut est = None;
        for _ in 0..45 {
            dx += 0.7 * bias.sin();
            left_corridor |= !(4.0..6.0).contains(&dx);
            est = Some(pf.step(0.7, bias, &g));
        }
        let e = est.unwrap();
        assert!(left_corridor, "the test's dead reckoning should drift out");
        assert!((4.0..6.0).contains(&e.x), "estimate x = {}", e.x);
        assert!((e.y - 32.5).abs() < 4.0, "estimate y = {}", e.y);
        assert_eq!(pf.recoveries(), 0);
    }

    /// On an open floor, a step that turns 90° spreads the cloud sideways by its heading
    /// noise hypot(6°, 0.8 · 90°) = 72°; a straight step by 6°; with `turn_heading_sd` 0
    /// both by 6°. The backward link keeps the step's own sd.
    #[test]
    fn a_turning_step_has_the_wider_heading_noise() {
        let g = Grid::new(400, 400, 0.25);
        // The cloud's spread across a step of 1 m at `turn_deg` (azimuth), after a first
        // step north.
        let across = |s: PfSettings, turn_deg: f64| {
            let mut pf = ParticleFilter::new(s, [50.0, 50.0], &g).unwrap();
            pf.step(1e-6, 0.0, &g);
            let before: Vec<(f64, f64)> = pf.particles().iter().map(|p| (p.x, p.y)).collect();
            let h = turn_deg.to_radians();
            pf.step(1.0, h, &g);
            let Link::Step { heading_sd, .. } = pf.link else {
                panic!("a step's link");
            };
            let d: Vec<f64> = pf
                .particles()
                .iter()
                .zip(&before)
                .map(|(p, b)| (p.x - b.0) * h.cos() - (p.y - b.1) * h.sin())
                .collect();
            let n = d.len() as f64;
            let mean = d.iter().sum::<f64>() / n;
            let sd = (d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
            (sd, heading_sd.to_degrees())
        };
        let (straight, sd0) = across(PfSettings::default(), 0.0);
        let (turned, sd90) = across(PfSettings::default(), 90.0);
        assert!(
            (sd0 - 6.0).abs() < 1e-9 && (sd90 - 72.25).abs() < 0.1,
            "{sd0} {sd90}"
        );
        // The sideways spread: the length times the heading noise and the offset's 10°.
        assert!(straight < 0.3 && turned > 0.6, "{straight} {turned}");
        let flat = PfSettings {
            turn_heading_sd: 0.0,
            ..PfSettings::default()
        };
        let (_, sd_flat) = across(flat, 90.0);
        assert!((sd_flat - 6.0).abs() < 1e-9);
    }

    #[test]
    fn the_step_scale_does_not_sink_in_a_room_walked_to_and_fro() {
        // A closed 10 × 6 m room; the walker paces 7.7 m east and back, turning 1 m short
        // of the walls, with exact steps (true scale 1) and a slow ±5° heading error. The
        // walls kill only overshooting particles, and a shrunken path strays less: under a
        // free random walk the cloud's scale sinks, the AR(1) prior holds it.
        let mut g = Grid::new(120, 80, 0.1);
        g.fill_rect(0.0, 0.0, 12.0, 0.99, Cell::Obstacle);
        g.fill_rect(0.0, 7.0, 12.0, 8.0, Cell::Obstacle);
        g.fill_rect(0.0, 0.0, 0.99, 8.0, Cell::Obstacle);
        g.fill_rect(11.0, 0.0, 12.0, 8.0, Cell::Obstacle);
        let scale_after = |s: PfSettings| {
            let mut pf = ParticleFilter::new(s, [2.0, 4.0], &g).unwrap();
            let mut k = 0;
            for leg in 0..16 {
                let dir = if leg % 2 == 0 { 90f64 } else { 270.0 };
                for _ in 0..11 {
                    let err = 5.0 * (k as f64 * 0.05).sin();
                    pf.step(0.7, (dir + err).to_radians(), &g);
                    k += 1;
                }
            }
            let (w, ws) = pf
                .particles()
                .iter()
                .fold((0.0, 0.0), |(w, ws), p| (w + p.w, ws + p.w * p.scale));
            ws / w
        };
        let held = scale_after(PfSettings::default());
        let free = scale_after(PfSettings {
            scale_revert: 0.0,
            scale_walk: 0.005,
            ..PfSettings::default()
        });
        assert!(held > 0.93, "AR(1) prior: scale {held}");
        assert!(free < held - 0.05, "free walk {free}, AR(1) {held}");
    }

    #[test]
    fn door_events_pull_the_cloud_along_the_corridor() {
        let g = corridor();
        // The walker's steps are 0.7 m, but they are measured as 0.55 m (scale 0.79,
        // beyond the prior's sd): without events the estimate falls behind.
        let doors = [[5.0, 10.0], [5.0, 20.0], [5.0, 30.0]];
        let run = |events: bool| {
            let mut pf = ParticleFilter::new(PfSettings::default(), [5.0, 1.0], &g).unwrap();
            let mut y: f64 = 1.0;
            let mut used = 0;
            let mut e = None;
            for _ in 0..44 {
                y += 0.7;
                e = Some(pf.step(0.55, 0.0, &g));
                if events && doors.iter().any(|d| (d[1] - y).abs() < 0.35) {
                    used += pf.landmark(&doors, 1.0) as usize;
                }
            }
            ((e.unwrap().y - y).abs(), used)
        };
        let (without, _) = run(false);
        let (with, used) = run(true);
        assert_eq!(used, 3);
        assert!(
            without > 3.0,
            "without events the estimate lags by {without} m"
        );
        assert!(with < 0.5 * without, "with {with} m, without {without} m");
        // An event far from every landmark is not believed.
        let mut pf = ParticleFilter::new(PfSettings::default(), [5.0, 1.0], &g).unwrap();
        assert!(!pf.landmark(&[[5.0, 39.0]], 1.0));
        assert!(!pf.landmark(&[], 1.0));
    }

    #[test]
    fn known_heading_and_global_starts() {
        let g = corridor();
        // Measured heading 30° off; the start pose says the walker faces north.
        let mut pf = ParticleFilter::start(
            PfSettings::default(),
            &Start::Pose([5.0, 1.0], 0.0),
            30f64.to_radians(),
            &g,
        )
        .unwrap();
        let (off, _) = pf.unknowns();
        assert!((off[0] + 30.0).abs() < 1.0, "offset {off:?}");
        let e = (0..20).fold(None, |_, _| Some(pf.step(0.7, 30f64.to_radians(), &g)));
        assert!((e.unwrap().y - 15.0).abs() < 2.0 && pf.recoveries() == 0);
        // Anywhere: every particle on a free cell, spread over the corridor.
        let pf = ParticleFilter::start(PfSettings::default(), &Start::Anywhere, 0.0, &g).unwrap();
        assert!(pf.particles().iter().all(|p| g.is_free(p.x, p.y)));
        let e = pf.current();
        assert!((e.x - 5.0).abs() < 0.2 && (e.y - 20.0).abs() < 1.0 && e.std_y > 10.0);
    }

    #[test]
    fn kld_sampling_shrinks_a_tight_cloud_and_keeps_a_wide_one() {
        let g = Grid::new(400, 400, 0.25);
        let s = PfSettings {
            particles: 5000,
            ..Default::default()
        };
        // A cloud within a 2 m disc and ±10° of offset: few bins, few particles.
        let mut pf = ParticleFilter::new(s.clone(), [50.0, 50.0], &g).unwrap();
        let tight = super::super::kld::kld_count(&pf.particles, &pf.s, &mut pf.bins);
        // The whole 100 m × 100 m map: as many as allowed.
        let mut wide = ParticleFilter::start(s, &Start::Anywhere, 0.0, &g).unwrap();
        assert_eq!(
            super::super::kld::kld_count(&wide.particles, &wide.s, &mut wide.bins),
            5000
        );
        assert!((600..2500).contains(&tight), "tight cloud: {tight}");
        // Resampling adopts the count; weights stay normalised.
        pf.resample(1.0);
        assert_eq!(pf.particles().len(), tight);
        let sum: f64 = pf.particles().iter().map(|p| p.w).sum();
        assert!((sum - 1.0).abs() < 1e-9);
    }

    #[test]
    fn every_resampling_scheme_keeps_counts_and_follows_the_weights() {
        let g = Grid::new(50, 50, 1.0);
        for scheme in [
            Resampling::Systematic,
            Resampling::Stratified,
            Resampling::Multinomial,
            Resampling::Residual,
        ] {
            let s = PfSettings {
                particles: 1000,
                adaptive: false,
                resampling: scheme,
                ..Default::default()
            };
            let mut pf = ParticleFilter::new(s, [25.0, 25.0], &g).unwrap();
            // Weight 0.7 on particle 0, the rest spread evenly.
            let n = pf.particles.len();
            for (i, p) in pf.particles.iter_mut().enumerate() {
                p.w = if i == 0 { 0.7 } else { 0.3 / (n - 1) as f64 };
            }
            let first = pf.particles[0];
            pf.resample(1.0);
            assert_eq!(pf.particles.len(), 1000, "{scheme:?}");
            let copies = pf
                .particles
                .iter()
                .filter(|p| **p == Particle { w: p.w, ..first })
                .count();
            assert!((600..800).contains(&copies), "{scheme:?}: {copies} copies");
            let sum: f64 = pf.particles.iter().map(|p| p.w).sum();
            assert!((sum - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn series_sin_cos_is_accurate() {
        for k in -200..=200 {
            let a = k as f64 * 0.005;
            let (s, c) = super::super::motion::small_sin_cos(a);
            assert!(
                (s - a.sin()).abs() < 2e-7 && (c - a.cos()).abs() < 2e-7,
                "{a}"
            );
        }
    }

    #[test]
    fn resampling_keeps_weights_normalised() {
        let g = Grid::new(50, 50, 1.0);
        let mut pf = ParticleFilter::new(
            PfSettings {
                particles: 7,
                ..Default::default()
            },
            [25.0, 25.0],
            &g,
        )
        .unwrap();
        for (i, p) in pf.particles.iter_mut().enumerate() {
            p.w = if i == 6 { 1.0 } else { 0.0 };
        }
        pf.resample(1.0);
        assert_eq!(pf.particles.len(), 7);
        let s: f64 = pf.particles.iter().map(|p| p.w).sum();
        assert!((s - 1.0).abs() < 1e-12);
        // Skewed weights with rounding: the pointer never runs past the end.
        for (i, p) in pf.particles.iter_mut().enumerate() {
            p.w = if i < 6 { 1e-17 } else { 1.0 - 6e-17 };
        }
        pf.resample(1.0);
        assert_eq!(pf.particles.len(), 7);
    }

    /// Smoothed estimates of a straight walk north at 0.7 m a step in the corridor.
    fn smoothed_walk(smoother: Smoother, smoothing: Smoothing) -> Vec<(usize, Estimate)> {
        let g = corridor();
        let s = PfSettings {
            smoother,
            smoothing,
            ..Default::default()
        };
        let mut pf = ParticleFilter::new(s, [5.0, 1.0], &g).unwrap();
        let mut out = Vec::new();
        // The heading is 8° east of the corridor: the cloud keeps meeting the east wall,
        // so it resamples often.
        for _ in 0..50 {
            pf.step(0.7, 8f64.to_radians(), &g);
            out.extend(pf.take_smoothed());
        }
        out.extend(pf.finish(&g));
        out
    }

    #[test]
    fn backward_simulation_keeps_many_lineages_where_the_ancestry_has_one() {
        let back = smoothed_walk(Smoother::Backward, Smoothing::All);
        let anc = smoothed_walk(Smoother::Ancestry, Smoothing::All);
        assert_eq!(back.len(), 50);
        assert_eq!(anc.len(), 50);
        for (k, (i, e)) in back.iter().enumerate() {
            assert_eq!(*i, k);
            let y = 1.0 + 0.7 * (k + 1) as f64;
            assert!((4.0..6.0).contains(&e.x), "step {k}: x {}", e.x);
            assert!((e.y - y).abs() < 1.5, "step {k}: y {} for {y}", e.y);
        }
        // Early in the walk the backward paths run through many particles, not one
        // lineage, and both smoothers agree on where the walker was.
        let (b, a) = (&back[2].1, &anc[2].1);
        assert!(
            b.n_eff >= 30.0,
            "backward paths through {} particles",
            b.n_eff
        );
        assert!((b.y - a.y).abs() < 0.5, "backward {b:?} ancestry {a:?}");
    }

    /// An L of two corridors (north and east of the start) and a start heading that is
    /// unknown: walking straight ahead, the cloud holds both corridors. The backward paths'
    /// mean falls between them (into the wall); the Viterbi estimate keeps to one.
    #[test]
    fn the_viterbi_estimate_keeps_to_one_corridor_where_the_mean_falls_between() {
        let mut g = Grid::new(400, 400, 0.1);
        g.fill_rect(0.0, 0.0, 40.0, 40.0, Cell::Obstacle);
        g.fill_rect(19.0, 19.0, 21.0, 39.9, Cell::Free);
        g.fill_rect(19.0, 19.0, 39.9, 21.0, Cell::Free);
        let run = |smoother: Smoother| {
            let s = PfSettings {
                smoother,
                smoothing: Smoothing::All,
                start_radius_m: 0.5,
                offset_sd_deg: 180.0,
                ..Default::default()
            };
            let mut pf = ParticleFilter::new(s, [20.0, 20.0], &g).unwrap();
            for _ in 0..25 {
                pf.step(0.7, 0.0, &g);
            }
            pf.finish(&g)
        };
        let in_north = |e: &Estimate| (e.x - 20.0).abs() < 1.2 && e.y > 19.0;
        let in_east = |e: &Estimate| (e.y - 20.0).abs() < 1.2 && e.x > 19.0;
        let vit = run(Smoother::Viterbi);
        assert_eq!(vit.len(), 25);
        let late = &vit[8..];
        assert!(
            late.iter().all(|(_, e)| in_north(e)) || late.iter().all(|(_, e)| in_east(e)),
            "{:?}",
            late.iter().map(|(_, e)| (e.x, e.y)).collect::<Vec<_>>()
        );
        let back = run(Smoother::Backward);
        assert!(
            back[8..].iter().any(|(_, e)| !in_north(e) && !in_east(e)),
            "the backward mean stayed in a corridor: both modes were not kept"
        );
    }

    #[test]
    fn fixed_lag_backward_smoothing_emits_every_step_once_in_order() {
        let lagged = smoothed_walk(Smoother::Backward, Smoothing::Lag(5));
        let idx: Vec<usize> = lagged.iter().map(|(i, _)| *i).collect();
        assert_eq!(idx, (0..50).collect::<Vec<_>>());
        let y = 1.0 + 0.7 * 20.0;
        assert!((lagged[19].1.y - y).abs() < 1.5, "{:?}", lagged[19].1);
    }

    #[test]
    fn a_climb_moves_the_cloud_to_the_other_plan_whose_walls_it_then_walks_by() {
        // Floor 0: the corridor; floor 1: an open hall (x from -20 to 30 m). The heading is
        // biased 8° east: on floor 0 the walls hold the cloud in the corridor, on floor 1
        // nothing does.
        let corr = corridor();
        let mut hall = Grid::new(500, 400, 0.1);
        hall.origin = [-20.0, 0.0];
        let plans = [&corr, &hall];
        let walk = |climb: Option<[f64; 2]>| {
            let mut pf = ParticleFilter::new(PfSettings::default(), [5.0, 1.0], &corr).unwrap();
            let mut near = None;
            if let Some(at) = climb {
                let c = Climb {
                    from: 0,
                    to: 1,
                    points: vec![at],
                };
                near = Some(pf.climb(&[c], 2.0, 0.95, 1e-3));
            }
            let on_hall = pf.particles().iter().filter(|p| p.level == 1).count();
            let e = (0..45).fold(None, |_, _| {
                Some(pf.step_on(0.7, 8f64.to_radians(), &plans))
            });
            (e.unwrap(), pf.level(), near, on_hall, pf.particles().len())
        };
        let (stay, level, _, _, _) = walk(None);
        assert_eq!(level, 0);
        assert!((4.0..6.0).contains(&stay.x), "floor 0: x {}", stay.x);
        // At the connector: (almost) every particle climbs.
        let (up, level, near, on_hall, n) = walk(Some([5.0, 1.0]));
        assert_eq!((level, near), (1, Some(true)));
        assert!(
            on_hall as f64 >= 0.99 * n as f64,
            "{on_hall} of {n} climbed"
        );
        let drift = 5.0 + 0.7 * 45.0 * 8f64.to_radians().sin();
        assert!(
            (up.x - drift).abs() < 1.5,
            "floor 1: x {} for {drift}",
            up.x
        );
        // Far from every connector the barometer is still believed: the cloud climbs as it
        // is, and says no particle was near.
        let (_, level, near, on_hall, n) = walk(Some([5.0, 39.0]));
        assert_eq!((level, near), (1, Some(false)));
        assert!(
            on_hall as f64 >= 0.95 * n as f64,
            "{on_hall} of {n} climbed"
        );
    }

    #[test]
    fn the_estimate_is_on_the_most_probable_floor() {
        let g = corridor();
        let mut pf = ParticleFilter::new(PfSettings::default(), [5.0, 1.0], &g).unwrap();
        // A third of the weight on plan 1, far north: the estimate ignores it.
        let n = pf.particles.len();
        for (i, p) in pf.particles.iter_mut().enumerate() {
            if i % 3 == 0 {
                (p.level, p.y) = (1, 30.0);
            }
        }
        pf.check_mixed();
        let e = pf.current();
        assert!(pf.mixed && e.y < 4.0, "{e:?}");
        // Two thirds up there: it is on plan 1 now.
        for (i, p) in pf.particles.iter_mut().enumerate() {
            if i % 3 != 2 {
                (p.level, p.y) = (1, 30.0);
            }
        }
        let m = moments(&pf.particles, 0.0, 0.0);
        let (e, level) = pf.estimate_on_level(&m, (0.0, 0.0), n as f64);
        assert_eq!(level, 1);
        assert!((e.y - 30.0).abs() < 1e-9 && e.std_y < 1e-9, "{e:?}");
    }

    #[test]
    fn recovers_when_every_particle_dies_and_is_deterministic() {
        let g = corridor();
        let run = || {
            let mut pf = ParticleFilter::new(PfSettings::default(), [5.0, 1.0], &g).unwrap();
            // Walk straight into the west wall.
            let mut last = None;
            for _ in 0..30 {
                last = Some(pf.step(0.7, -std::f64::consts::FRAC_PI_2, &g));
            }
            (last.unwrap(), pf.recoveries())
        };
        let (a, ra) = run();
        let (b, rb) = run();
        assert!(ra > 0, "the cloud must have died and been re-seeded");
        assert!(a.x.is_finite() && a.y.is_finite());
        assert_eq!((a.x, a.y, ra), (b.x, b.y, rb), "same seed, same answer");
    }
}
