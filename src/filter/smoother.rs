//! Smoothing by the particles' ancestry: the estimate at step k from the particles alive
//! at a later step, each weighted by its descendants' current weight (the genealogy-tracing
//! smoother of Kitagawa 1996; Doucet & Johansen 2009, §4.1). On a floor plan this is what
//! makes the estimate jump back out of a dead end: the particles that went in die, and the
//! lineages that survive say where the walker was.
//!
//! Fixed lag L keeps L + 1 steps of (x, y, parent) and emits step k − L after step k
//! (bounded memory, L steps of delay); `All` keeps the whole walk and emits everything at
//! the end (offline).

use std::collections::VecDeque;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::particle::Estimate;

/// Which smoothed trajectory to produce besides the filter's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Smoothing {
    /// None: the filter estimate only.
    #[default]
    Off,
    /// Fixed lag: step k is estimated from the particles alive L steps later.
    Lag(usize),
    /// The whole walk, from the particles alive at its end (offline).
    All,
}

impl FromStr for Smoothing {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "off" => Ok(Smoothing::Off),
            "all" => Ok(Smoothing::All),
            n => match n.parse::<usize>() {
                Ok(0) => Ok(Smoothing::Off),
                Ok(l) => Ok(Smoothing::Lag(l)),
                Err(_) => Err(format!(
                    "smoothing `{s}`: expected off, all, or a lag in steps (e.g. 10)"
                )),
            },
        }
    }
}

impl TryFrom<String> for Smoothing {
    type Error = String;
    fn try_from(s: String) -> std::result::Result<Self, String> {
        s.parse()
    }
}

impl From<Smoothing> for String {
    fn from(s: Smoothing) -> String {
        match s {
            Smoothing::Off => "off".into(),
            Smoothing::All => "all".into(),
            Smoothing::Lag(l) => l.to_string(),
        }
    }
}

/// How the smoothed trajectory is made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Smoother {
    /// Backward simulation through the stored clouds with the motion model's density
    /// (Godsill, Doucet & West 2004; see `filter::backward`).
    Backward,
    /// The particles' ancestry (Kitagawa 1996): cheap, but after a few resamplings every
    /// survivor shares one ancestor, so the early walk is one particle's path.
    Ancestry,
    /// The mean of the backward paths within `mode_radius_m` of the most probable path
    /// through the stored clouds (Viterbi over `backward_paths` particles per step;
    /// Godsill, Doucet & West 2001; see `filter::map_path`): the estimate keeps to one
    /// corridor where the mean of all paths would fall between two. Offline (the whole
    /// walk) only: with a fixed lag it is [`Smoother::Backward`].
    #[default]
    Viterbi,
}

/// One particle at one step: where it was, and which particle of the step before it
/// descends from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Node {
    pub x: f32,
    pub y: f32,
    pub parent: u32,
}

/// The recorded genealogy.
pub(crate) struct Lineage {
    lag: Option<usize>,
    records: VecDeque<Vec<Node>>,
    /// Step index of `records[0]`.
    first: usize,
    /// Weights of the last record's particles.
    last_w: Vec<f64>,
    cur: Vec<f64>,
    prev: Vec<f64>,
}

impl Lineage {
    /// `None` for smoothing off.
    pub fn new(s: Smoothing) -> Option<Self> {
        let lag = match s {
            Smoothing::Off => return None,
            Smoothing::Lag(l) => Some(l),
            Smoothing::All => None,
        };
        Some(Lineage {
            lag,
            records: VecDeque::new(),
            first: 0,
            last_w: Vec::new(),
            cur: Vec::new(),
            prev: Vec::new(),
        })
    }

    /// Records one step (nodes and their normalised weights); with a fixed lag, returns the
    /// smoothed estimate of the step `lag` steps back once there is one.
    pub fn push(&mut self, nodes: Vec<Node>, w: &[f64]) -> Option<(usize, Estimate)> {
        self.records.push_back(nodes);
        self.last_w.clear();
        self.last_w.extend_from_slice(w);
        let lag = self.lag?;
        if self.records.len() <= lag {
            return None;
        }
        let mut out = None;
        let target = self.records.len() - 1 - lag;
        self.trace(|level, e| {
            if level == target {
                out = Some(e);
            }
            level > target
        });
        self.records.pop_front();
        let k = self.first;
        self.first += 1;
        out.map(|e| (k, e))
    }

    /// Every step not emitted yet, from the last weights, oldest first.
    pub fn finish(&mut self) -> Vec<(usize, Estimate)> {
        let mut out = Vec::with_capacity(self.records.len());
        let first = self.first;
        self.trace(|level, e| {
            out.push((first + level, e));
            true
        });
        out.reverse();
        self.first += self.records.len();
        self.records.clear();
        out
    }

    /// Walks back from the last record, calling `emit(level, estimate)` at each level
    /// until it returns false.
    fn trace(&mut self, mut emit: impl FnMut(usize, Estimate) -> bool) {
        let mut cur = std::mem::take(&mut self.cur);
        let mut prev = std::mem::take(&mut self.prev);
        cur.clear();
        cur.extend_from_slice(&self.last_w);
        for level in (0..self.records.len()).rev() {
            let nodes = &self.records[level];
            if !emit(level, weighted(nodes, &cur)) || level == 0 {
                break;
            }
            prev.clear();
            prev.resize(self.records[level - 1].len(), 0.0);
            let n = prev.len();
            for (node, &w) in nodes.iter().zip(&cur) {
                if let Some(p) = prev.get_mut(node.parent as usize) {
                    *p += w;
                } else if n > 0 {
                    prev[node.parent as usize % n] += w;
                }
            }
            std::mem::swap(&mut cur, &mut prev);
        }
        self.cur = cur;
        self.prev = prev;
    }
}

/// Weighted mean and spread of one step's nodes (weights renormalised).
fn weighted(nodes: &[Node], w: &[f64]) -> Estimate {
    let (mut sw, mut sw2, mut x, mut y) = (0.0, 0.0, 0.0, 0.0);
    for (n, &w) in nodes.iter().zip(w) {
        sw += w;
        sw2 += w * w;
        x += w * n.x as f64;
        y += w * n.y as f64;
    }
    if sw <= 0.0 {
        // No weight reaches this step (cannot happen with normalised weights); the plain
        // mean keeps the output finite.
        let n = nodes.len().max(1) as f64;
        let x = nodes.iter().map(|n| n.x as f64).sum::<f64>() / n;
        let y = nodes.iter().map(|n| n.y as f64).sum::<f64>() / n;
        return Estimate {
            x,
            y,
            std_x: 0.0,
            std_y: 0.0,
            n_eff: 0.0,
        };
    }
    let (x, y) = (x / sw, y / sw);
    let (mut vx, mut vy) = (0.0, 0.0);
    for (n, &w) in nodes.iter().zip(w) {
        vx += w * (n.x as f64 - x).powi(2);
        vy += w * (n.y as f64 - y).powi(2);
    }
    Estimate {
        x,
        y,
        std_x: (vx / sw).sqrt(),
        std_y: (vy / sw).sqrt(),
        n_eff: sw * sw / sw2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(x: f32, parent: u32) -> Node {
        Node { x, y: 0.0, parent }
    }

    /// Two particles split at step 0; at step 2 only the descendants of particle 1 carry
    /// weight, so the smoothed step 0 is particle 1's position.
    fn walk(l: &mut Lineage) -> Vec<(usize, Estimate)> {
        let mut out = vec![];
        out.extend(l.push(vec![node(0.0, 0), node(10.0, 1)], &[0.5, 0.5]));
        // Resampled: both descend from particle 1.
        out.extend(l.push(vec![node(11.0, 1), node(12.0, 1)], &[0.5, 0.5]));
        out.extend(l.push(vec![node(13.0, 0), node(14.0, 1)], &[0.25, 0.75]));
        out.extend(l.finish());
        out
    }

    #[test]
    fn all_traces_back_to_the_surviving_lineage() {
        let mut l = Lineage::new(Smoothing::All).unwrap();
        let out = walk(&mut l);
        let idx: Vec<usize> = out.iter().map(|o| o.0).collect();
        assert_eq!(idx, [0, 1, 2]);
        assert!((out[0].1.x - 10.0).abs() < 1e-9, "{:?}", out[0]);
        assert!((out[1].1.x - (0.25 * 11.0 + 0.75 * 12.0)).abs() < 1e-6);
        assert!((out[2].1.x - (0.25 * 13.0 + 0.75 * 14.0)).abs() < 1e-6);
        // The filter's estimate at step 0 was 5: smoothing moved it.
    }

    #[test]
    fn fixed_lag_emits_in_order_and_agrees_with_all_at_the_end() {
        let mut l = Lineage::new(Smoothing::Lag(1)).unwrap();
        let out = walk(&mut l);
        let idx: Vec<usize> = out.iter().map(|o| o.0).collect();
        assert_eq!(idx, [0, 1, 2]);
        // Step 0 seen from step 1 (both descend from particle 1).
        assert!((out[0].1.x - 10.0).abs() < 1e-9);
        assert!(l.records.len() <= 2);
        assert_eq!("12".parse::<Smoothing>().unwrap(), Smoothing::Lag(12));
        assert!("soon".parse::<Smoothing>().is_err());
    }
}
