//! The most probable path through the stored particle clouds: maximum a posteriori
//! sequence estimation by the Viterbi algorithm over the particles (Godsill, Doucet & West
//! 2001, "Maximum a posteriori sequence estimation using Monte Carlo particle filters",
//! Ann. Inst. Statist. Math. 53, §3).
//!
//! The clouds of the forward filter are a grid of states, `M` per step drawn by weight
//! (a sample of the filtering density at that step). With the wall constraint the only
//! measurement, a particle's likelihood is 1 where it lives and the path's probability is
//! the product of the motion model's transition densities (the backward smoother's `f`,
//! `super::backward`, walls included):
//!
//! δ₀(j) = 0,  δₖ(j) = max_i [δₖ₋₁(i) + log f(xₖʲ | xₖ₋₁ⁱ)],
//!
//! and the path ends at the best `δ` and runs back through the maximising `i`. Where the
//! mean of the backward paths falls between two corridors that the cloud still holds, this
//! path keeps to one of them for the whole walk. Cost O(M²) density evaluations per step.

use super::backward::{History, Link, Snap, crosses_wall, log_density, systematic};
use super::particle::Estimate;
use crate::map::Grid;

/// How many best predecessors are tried against the walls before a state is unreachable.
const WALL_TRIES: usize = 8;

impl History {
    /// Runs the Viterbi recursion over levels `lo..=top` (deque indices) and calls
    /// `emit(index, estimate)` for each, last level first, like the backward simulation.
    pub(crate) fn viterbi(
        &mut self,
        lo: usize,
        plans: &[&Grid],
        mut emit: impl FnMut(usize, Estimate),
    ) {
        let top = self.levels.len() - 1;
        let m = self.p.paths.max(1);
        let cands: Vec<Vec<u32>> = (lo..=top).map(|d| self.draw_distinct(d, m)).collect();
        let walls: Vec<_> = plans.iter().map(|g| g.collider()).collect();
        let q = self.p;
        // δ of the candidates of the level before, and each level's back pointers.
        let mut delta = vec![0.0; cands[0].len()];
        let mut back: Vec<Vec<u32>> = Vec::with_capacity(top - lo);
        let mut scores: Vec<(f64, u32)> = Vec::with_capacity(m);
        for d in lo + 1..=top {
            let (lower, upper) = (&self.levels[d - 1], &self.levels[d]);
            let (cl, cu) = (&cands[d - 1 - lo], &cands[d - lo]);
            let mut next = vec![f64::NEG_INFINITY; cu.len()];
            let mut ptr = vec![0u32; cu.len()];
            match upper.link {
                Link::None => {
                    // Nothing ties the clouds: every state follows the best one.
                    let best = argmax(&delta);
                    next.iter_mut().for_each(|v| *v = delta[best]);
                    ptr.iter_mut().for_each(|p| *p = best as u32);
                }
                Link::Step {
                    length,
                    heading,
                    heading_sd,
                    walls: check,
                    climb,
                } => {
                    let (sh, ch) = heading.sin_cos();
                    // Beyond 6 sd of the step length the density is nil (e^-18): skipped
                    // before its logarithms and angles.
                    let reach = 1.0 + 6.0 * q.length_sd;
                    for (u, &j) in cu.iter().enumerate() {
                        let s = upper.snaps[j as usize];
                        scores.clear();
                        for (l, &i) in cl.iter().enumerate() {
                            if delta[l] == f64::NEG_INFINITY {
                                continue;
                            }
                            let from = lower.snaps[i as usize];
                            if from.level != s.level && !climb {
                                continue;
                            }
                            let (dx, dy) = ((s.x - from.x) as f64, (s.y - from.y) as f64);
                            let lambda = length * from.scale as f64 * reach;
                            if dx * dx + dy * dy > lambda * lambda {
                                continue;
                            }
                            let v =
                                delta[l] + log_density(&s, &from, length, (sh, ch), heading_sd, &q);
                            if v > f64::NEG_INFINITY {
                                scores.push((v, l as u32));
                            }
                        }
                        // The best predecessors first; the first whose step does not cross
                        // a wall wins.
                        for _ in 0..WALL_TRIES.min(scores.len()) {
                            let k = argmax_by(&scores);
                            let (v, l) = scores.swap_remove(k);
                            let from = lower.snaps[cl[l as usize] as usize];
                            if check && crosses_wall(&walls, &from, &s) {
                                continue;
                            }
                            next[u] = v;
                            ptr[u] = l;
                            break;
                        }
                    }
                }
            }
            // A level no state of which is reachable: start the path afresh there (a
            // re-seed or a cloud let through the walls breaks every tie).
            if next.iter().all(|v| *v == f64::NEG_INFINITY) {
                let best = argmax(&delta);
                next.iter_mut().for_each(|v| *v = 0.0);
                ptr.iter_mut().for_each(|p| *p = best as u32);
            }
            delta = next;
            back.push(ptr);
        }
        let mut at = argmax(&delta);
        for d in (lo..=top).rev() {
            let level = &self.levels[d];
            let c = &cands[d - lo];
            let s = level.snaps[c[at] as usize];
            emit(d, spread_at(level, c, s));
            if d > lo {
                at = back[d - lo - 1][at] as usize;
            }
        }
    }

    /// Up to `m` distinct particles of level `d`, drawn systematically by weight.
    fn draw_distinct(&mut self, d: usize, m: usize) -> Vec<u32> {
        let u0: f64 = rand::Rng::random(&mut self.rng);
        let mut out = systematic(&self.levels[d].cum, m, u0);
        out.dedup();
        out
    }
}

fn argmax(v: &[f64]) -> usize {
    v.iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(i, _)| i)
}

fn argmax_by(v: &[(f64, u32)]) -> usize {
    v.iter()
        .enumerate()
        .max_by(|a, b| a.1.0.total_cmp(&b.1.0))
        .map_or(0, |(i, _)| i)
}

/// The path's state at one level, with the spread of that level's candidates.
fn spread_at(level: &super::backward::Level, cands: &[u32], s: Snap) -> Estimate {
    let n = cands.len().max(1) as f64;
    let (mut mx, mut my) = (0.0, 0.0);
    for &i in cands {
        mx += level.snaps[i as usize].x as f64;
        my += level.snaps[i as usize].y as f64;
    }
    let (mx, my) = (mx / n, my / n);
    let (mut vx, mut vy) = (0.0, 0.0);
    for &i in cands {
        vx += (level.snaps[i as usize].x as f64 - mx).powi(2);
        vy += (level.snaps[i as usize].y as f64 - my).powi(2);
    }
    Estimate {
        x: s.x as f64,
        y: s.y as f64,
        std_x: (vx / n).sqrt(),
        std_y: (vy / n).sqrt(),
        n_eff: 1.0,
    }
}
