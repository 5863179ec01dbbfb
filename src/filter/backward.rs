//! The backward-simulation smoother: forward filtering, backward simulation (Godsill, Doucet
//! & West 2004), each backward draw by a few Metropolis-Hastings moves started from the
//! particle's own ancestor (Bunch & Godsill 2013, §3), so that a level costs
//! O(paths × moves) instead of O(paths × particles).
//!
//! The forward filter keeps, per step, its cloud after the update (positions, heading
//! offset, step scale, weights, and each particle's ancestor in the cloud before). A
//! backward path at step k + 1 in state x' picks its state at step k from that cloud with
//! probability ∝ w_k^j · f(x' | x_k^j) (Godsill et al. 2004, eq. 5), where f is the motion
//! model's transition density: the step from x_k^j to x' must have the length
//! L · scale_j · (1 + ε_l) and the azimuth H + offset_j + ε_h of the measured step
//! (L, H), with ε_l ~ N(0, σ_l²), ε_h ~ N(0, σ_h²); in the plane
//!
//! f(x' | x^j) = N(r / λ_j − 1; 0, σ_l²) · N(α − H − o_j; 0, σ_h²) / (λ_j r),
//! r = |x' − x^j|, α its azimuth, λ_j = L · scale_j,
//!
//! times the random walk of the offset and the AR(1) step of the scale (mean
//! scale_j + ρ(1 − scale_j)), and zero when the segment crosses a wall (the wall constraint
//! holds backwards too). The offset and scale walks are narrow (1°, 0.02 a step): taken at
//! face value almost no other particle could precede a path, and backward
//! simulation would fall back to the ancestry. Their densities are widened by
//! `backward_widen` (a kernel on the per-walk unknowns, as in regularised particle filters).
//!
//! The smoothed estimate at step k is the mean of the paths. Fixed lag L: each step runs the
//! paths back L levels (bounded memory: L + 1 clouds); `All`: once at the end over the whole
//! walk.

use std::collections::VecDeque;

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

use super::particle::{Estimate, Particle};
use crate::map::{Collider, Grid};

/// How one cloud came from the one before.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Link {
    /// The first cloud (or one no model ties to the one before: a re-seed).
    None,
    /// One step of the motion model: the measured length and heading; `walls` false when
    /// the whole cloud was let through a wall at this step; `climb` true when the cloud
    /// changed floor after it (a path may then change plan: no wall check across plans).
    Step {
        length: f64,
        heading: f64,
        /// The step's heading noise, rad (the forward model's for this step).
        heading_sd: f64,
        walls: bool,
        climb: bool,
    },
}

/// One particle as the smoother keeps it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Snap {
    pub(super) x: f32,
    pub(super) y: f32,
    sin_off: f32,
    cos_off: f32,
    pub(super) scale: f32,
    pub(super) level: u16,
}

pub(super) struct Level {
    pub(super) snaps: Vec<Snap>,
    /// Cumulative normalised weights (for drawing by weight).
    pub(super) cum: Vec<f64>,
    /// Each particle's ancestor in the level before.
    parent: Vec<u32>,
    pub(super) link: Link,
}

/// The backward smoother's parameters (from the filter's settings).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BackwardParams {
    pub paths: usize,
    pub moves: usize,
    pub length_sd: f64,
    /// The offset's and scale's random walk per step (sd), already widened.
    pub offset_sd: f64,
    pub scale_sd: f64,
    /// The scale's pull toward 1 per step (the forward model's).
    pub scale_revert: f64,
    /// The Viterbi estimate: the paths within this distance of the most probable one, m.
    pub mode_radius: f64,
    pub seed: u64,
}

pub(crate) struct History {
    lag: Option<usize>,
    pub(super) levels: VecDeque<Level>,
    /// Level index of `levels[0]` (level 0: the start, level k: after step k).
    first: usize,
    pub(super) p: BackwardParams,
    pub(super) rng: SmallRng,
    /// The most probable path (`super::map_path`) instead of the backward paths' mean.
    map_path: bool,
}

impl History {
    pub fn new(lag: Option<usize>, p: BackwardParams) -> Self {
        History {
            lag,
            levels: VecDeque::new(),
            first: 0,
            rng: SmallRng::seed_from_u64(p.seed ^ 0x5eed_bac4_a11d),
            p,
            map_path: false,
        }
    }

    /// Estimates by the most probable path through the clouds (Viterbi) instead.
    pub fn with_map_path(mut self) -> Self {
        self.map_path = true;
        self
    }

    /// The paths from the last level down to `lo`, by the chosen estimator.
    fn smooth(&mut self, lo: usize, plans: &[&Grid], emit: impl FnMut(usize, Estimate)) {
        if self.map_path {
            // The most probable path picks the mode; the backward paths near it give the
            // estimate (one path alone zigzags with the per-step noise).
            let mut at = vec![(0.0f64, 0.0f64); self.levels.len()];
            self.viterbi(lo, plans, |d, e| at[d] = (e.x, e.y));
            let r2 = self.p.mode_radius.powi(2);
            let mut emit = emit;
            let mut near = Vec::with_capacity(self.p.paths);
            self.simulate_paths(lo, plans, |d, snaps, paths| {
                let (x, y) = at[d];
                near.clear();
                near.extend(paths.iter().copied().filter(|&i| {
                    let s = snaps[i as usize];
                    (s.x as f64 - x).powi(2) + (s.y as f64 - y).powi(2) <= r2
                }));
                emit(
                    d,
                    mean_of(snaps, if near.is_empty() { paths } else { &near }),
                );
            });
        } else {
            self.simulate(lo, plans, emit);
        }
    }

    pub fn is_empty(&self) -> bool {
        self.levels.is_empty()
    }

    fn level(particles: &[Particle], parents: &[u32], link: Link) -> Level {
        let mut cum = Vec::with_capacity(particles.len());
        let mut s = 0.0;
        for p in particles {
            s += p.w.max(0.0);
            cum.push(s);
        }
        if s > 0.0 {
            for c in &mut cum {
                *c /= s;
            }
        } else {
            // No weight anywhere (cannot happen after a normalised update): uniform.
            let n = cum.len() as f64;
            for (i, c) in cum.iter_mut().enumerate() {
                *c = (i + 1) as f64 / n;
            }
        }
        let snaps = particles
            .iter()
            .map(|p| Snap {
                x: p.x as f32,
                y: p.y as f32,
                sin_off: p.sin_off as f32,
                cos_off: p.cos_off as f32,
                scale: p.scale as f32,
                level: p.level,
            })
            .collect();
        Level {
            snaps,
            cum,
            parent: parents.to_vec(),
            link,
        }
    }

    /// Records the cloud after a step; with a fixed lag, returns the smoothed estimate of
    /// the step `lag` steps back once there is one, as (step index from 0, estimate).
    pub fn push(
        &mut self,
        particles: &[Particle],
        parents: &[u32],
        link: Link,
        plans: &[&Grid],
    ) -> Option<(usize, Estimate)> {
        self.levels.push_back(Self::level(particles, parents, link));
        let lag = self.lag?;
        let n = self.first + self.levels.len() - 1;
        if n < lag + 1 {
            return None;
        }
        let m = n - lag;
        let lo = m - self.first;
        let mut out = None;
        self.smooth(lo, plans, |d, e| {
            if d == lo {
                out = Some(e);
            }
        });
        while self.first <= m && !self.levels.is_empty() {
            self.levels.pop_front();
            self.first += 1;
        }
        out.map(|e| (m - 1, e))
    }

    /// The last cloud changed (a landmark event reweighted or resampled it): `parents`
    /// maps each new particle to its index in the cloud recorded last.
    pub fn replace_last(&mut self, particles: &[Particle], parents: &[u32]) {
        let Some(last) = self.levels.back() else {
            return;
        };
        let n = last.parent.len().max(1);
        let composed: Vec<u32> = parents
            .iter()
            .map(|&i| {
                last.parent
                    .get(i as usize)
                    .copied()
                    .unwrap_or((i as usize % n) as u32)
            })
            .collect();
        let link = last.link;
        *self.levels.back_mut().expect("checked") = Self::level(particles, &composed, link);
    }

    /// The cloud recorded last changed floor after its step ([`Link::Step::climb`]).
    pub fn mark_climb(&mut self) {
        if let Some(Link::Step { climb, .. }) = self.levels.back_mut().map(|l| &mut l.link) {
            *climb = true;
        }
    }

    /// Every step not emitted yet (the start, level 0, is not a step), oldest first.
    pub fn finish(&mut self, plans: &[&Grid]) -> Vec<(usize, Estimate)> {
        if self.levels.is_empty() {
            return Vec::new();
        }
        let first = self.first;
        let mut out = Vec::with_capacity(self.levels.len());
        self.smooth(0, plans, |d, e| {
            if first + d >= 1 {
                out.push((first + d - 1, e));
            }
        });
        out.reverse();
        self.first += self.levels.len();
        self.levels.clear();
        out
    }

    /// Runs the paths from the last level down to level `lo` (deque index), calling
    /// `emit(index, estimate)` at each, last level first.
    fn simulate(&mut self, lo: usize, plans: &[&Grid], mut emit: impl FnMut(usize, Estimate)) {
        self.simulate_paths(lo, plans, |d, snaps, paths| emit(d, mean_of(snaps, paths)));
    }

    /// [`History::simulate`] handing each level's paths (indices into its snaps) to `visit`.
    pub(super) fn simulate_paths(
        &mut self,
        lo: usize,
        plans: &[&Grid],
        mut emit: impl FnMut(usize, &[Snap], &[u32]),
    ) {
        let top = self.levels.len() - 1;
        let m = self.p.paths.max(1);
        // Systematic draw of the paths' last states by the final weights.
        let u0: f64 = self.rng.random();
        let mut paths = systematic(&self.levels[top].cum, m, u0);
        emit(top, &self.levels[top].snaps, &paths);
        let walls: Vec<_> = plans.iter().map(|g| g.collider()).collect();
        let q = self.p;
        for d in (lo..top).rev() {
            let (upper, lower) = (&self.levels[d + 1], &self.levels[d]);
            let n_low = lower.snaps.len();
            for path in paths.iter_mut() {
                let i = *path as usize;
                *path = match upper.link {
                    Link::None => draw(&lower.cum, &mut self.rng) as u32,
                    Link::Step {
                        length,
                        heading,
                        heading_sd,
                        walls: check,
                        climb,
                    } => {
                        let s = upper.snaps[i];
                        let (sh, ch) = heading.sin_cos();
                        let lf = |j: usize| {
                            log_density(&s, &lower.snaps[j], length, (sh, ch), heading_sd, &q)
                        };
                        let mut j = (upper.parent.get(i).copied().unwrap_or(0) as usize)
                            .min(n_low.saturating_sub(1));
                        let mut fj = lf(j);
                        for _ in 0..q.moves {
                            let c = draw(&lower.cum, &mut self.rng);
                            if c == j {
                                continue;
                            }
                            let fc = lf(c);
                            // Independence sampler with the weights as proposal: accept
                            // with min(1, f(x'|c) / f(x'|j)).
                            let accept = fc >= fj || self.rng.random::<f64>().ln() < fc - fj;
                            if accept {
                                let from = lower.snaps[c];
                                // A path keeps its floor but where the cloud climbed.
                                if from.level != s.level && !climb {
                                    continue;
                                }
                                if check && crosses_wall(&walls, &from, &s) {
                                    continue;
                                }
                                j = c;
                                fj = fc;
                            }
                        }
                        j as u32
                    }
                };
            }
            emit(d, &self.levels[d].snaps, &paths);
        }
    }
}

/// Whether the step from `from` to `to` on one floor crosses a wall of that floor's plan
/// (a step between floors is a climb: no wall check across plans).
pub(super) fn crosses_wall(walls: &[Collider<'_>], from: &Snap, to: &Snap) -> bool {
    from.level == to.level
        && walls[to.level as usize].blocked(from.x as f64, from.y as f64, to.x as f64, to.y as f64)
}

/// `m` indices drawn systematically by cumulative weights `cum` from the offset `u0` in
/// [0, 1), in increasing order (repeats where a weight covers several draws).
pub(super) fn systematic(cum: &[f64], m: usize, u0: f64) -> Vec<u32> {
    let mut out = Vec::with_capacity(m);
    let mut i = 0;
    for k in 0..m {
        let u = (k as f64 + u0) / m as f64;
        while i + 1 < cum.len() && cum[i] < u {
            i += 1;
        }
        out.push(i as u32);
    }
    out
}

/// Draws an index by cumulative weights.
fn draw(cum: &[f64], rng: &mut SmallRng) -> usize {
    let u: f64 = rng.random();
    cum.partition_point(|&c| c < u)
        .min(cum.len().saturating_sub(1))
}

/// log f(s | q): the motion model's transition density from `q` to `s` for a measured step
/// of `length` at the heading with sine and cosine `(sh, ch)` and heading noise
/// `heading_sd` (rad, the step's own; see the module's formula).
pub(super) fn log_density(
    s: &Snap,
    q: &Snap,
    length: f64,
    (sh, ch): (f64, f64),
    heading_sd: f64,
    p: &BackwardParams,
) -> f64 {
    let (so, co) = (q.sin_off as f64, q.cos_off as f64);
    // The azimuth H + o_q by angle addition.
    let (st, ct) = (sh * co + ch * so, ch * co - sh * so);
    let (dx, dy) = (s.x as f64 - q.x as f64, s.y as f64 - q.y as f64);
    let r = dx.hypot(dy);
    let lambda = length * q.scale as f64;
    if r < 1e-9 || lambda <= 0.0 {
        return f64::NEG_INFINITY;
    }
    let along = dx * st + dy * ct;
    let cross = dx * ct - dy * st;
    let da = cross.atan2(along);
    let dl = (r / lambda - 1.0) / p.length_sd;
    let dh = da / heading_sd;
    // The offset's change by its sine (the walk is small), the scale's directly.
    let d_off = (s.sin_off * q.cos_off - s.cos_off * q.sin_off) as f64 / p.offset_sd;
    let q_sc = q.scale as f64;
    let d_sc = (s.scale as f64 - q_sc - p.scale_revert * (1.0 - q_sc)) / p.scale_sd;
    -0.5 * (dl * dl + dh * dh + d_off * d_off + d_sc * d_sc) - (lambda * r).ln()
}

/// The mean and spread of the paths' positions at one level.
pub(super) fn mean_of(snaps: &[Snap], paths: &[u32]) -> Estimate {
    // Paths on several floors: those on the floor most of them are on.
    let first = paths.first().map_or(0, |&i| snaps[i as usize].level);
    if paths.iter().any(|&i| snaps[i as usize].level != first) {
        let mut levels: Vec<u16> = paths.iter().map(|&i| snaps[i as usize].level).collect();
        levels.sort_unstable();
        let mut best = (0, first);
        for chunk in levels.chunk_by(|a, b| a == b) {
            if chunk.len() > best.0 {
                best = (chunk.len(), chunk[0]);
            }
        }
        let on: Vec<u32> = paths
            .iter()
            .copied()
            .filter(|&i| snaps[i as usize].level == best.1)
            .collect();
        return mean_of(snaps, &on);
    }
    let n = paths.len().max(1) as f64;
    let (mut x, mut y) = (0.0, 0.0);
    for &i in paths {
        let s = snaps[i as usize];
        x += s.x as f64;
        y += s.y as f64;
    }
    let (x, y) = (x / n, y / n);
    let (mut vx, mut vy) = (0.0, 0.0);
    let mut distinct = paths.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    for &i in paths {
        let s = snaps[i as usize];
        vx += (s.x as f64 - x).powi(2);
        vy += (s.y as f64 - y).powi(2);
    }
    Estimate {
        x,
        y,
        std_x: (vx / n).sqrt(),
        std_y: (vy / n).sqrt(),
        // The paths through distinct particles: how far the smoother is from one lineage.
        n_eff: distinct.len() as f64,
    }
}
