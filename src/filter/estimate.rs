//! The filter's position estimate from the cloud: the weighted mean (MMSE, thesis eq.
//! 3-31), the mean of the dominant cluster, or the mode.

use serde::{Deserialize, Serialize};

use super::particle::Particle;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EstimateKind {
    Mmse,
    Cluster,
    /// The mode: the weighted mean of the particles in the heaviest 1 m cell. (The
    /// heaviest particle alone is no mode: after resampling all weights are equal.)
    Map,
}

/// The estimate after a step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    pub x: f64,
    pub y: f64,
    pub std_x: f64,
    pub std_y: f64,
    /// Effective sample size before resampling.
    pub n_eff: f64,
}

/// Running weighted sums for the estimate, fused into the particle loop.
#[derive(Clone, Copy, Default)]
pub(crate) struct Moments {
    pub(crate) w: f64,
    pub(crate) w2: f64,
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) xx: f64,
    pub(crate) yy: f64,
}

impl Moments {
    #[inline]
    pub(crate) fn add(&mut self, w: f64, x: f64, y: f64) {
        self.w += w;
        self.w2 += w * w;
        self.x += w * x;
        self.y += w * y;
        self.xx += w * x * x;
        self.yy += w * y * y;
    }
}

/// Weighted sums over the particles, positions relative to (rx, ry).
pub(crate) fn moments(particles: &[Particle], rx: f64, ry: f64) -> Moments {
    let mut m = Moments::default();
    for p in particles {
        m.add(p.w.max(0.0), p.x - rx, p.y - ry);
    }
    m
}

/// The MMSE estimate (thesis eq. 3-31) and spread from the sums, or the cluster mean.
pub(crate) fn estimate(
    particles: &[Particle],
    kind: EstimateKind,
    cluster_radius_m: f64,
    m: &Moments,
    (rx, ry): (f64, f64),
    n_eff: f64,
) -> Estimate {
    let (mx, my) = (m.x / m.w, m.y / m.w);
    let (mut x, mut y) = (rx + mx, ry + my);
    let vx = (m.xx / m.w - mx * mx).max(0.0);
    let vy = (m.yy / m.w - my * my).max(0.0);
    let mode = match kind {
        EstimateKind::Mmse => None,
        // A cloud whose spread (√(σx² + σy²)) is within 1/√2 of the radius has one
        // cluster: its mean, and the hash map's cost is saved (at half the radius the
        // cluster took 8 % of the filter bench's time and cost it 12 %; site1 and the
        // simulated walks score the same either way, within 0.02 m).
        EstimateKind::Cluster if vx + vy <= 0.5 * cluster_radius_m * cluster_radius_m => None,
        EstimateKind::Cluster => dominant_cluster(particles, 2.0, cluster_radius_m, m.w),
        EstimateKind::Map => dominant_cluster(particles, 1.0, 0.0, m.w),
    };
    if let Some((cx, cy)) = mode {
        x = cx;
        y = cy;
    }
    Estimate {
        x,
        y,
        std_x: vx.sqrt(),
        std_y: vy.sqrt(),
        n_eff,
    }
}

/// The weighted mean of the particles in the heaviest `cell` m square, then (radius >
/// 0) of those within `radius` of it, refined twice; `None` (the mean) when those hold
/// under 40 % of the `total` weight (the particles' Σ max(w, 0)).
fn dominant_cluster(
    particles: &[Particle],
    cell: f64,
    radius: f64,
    total: f64,
) -> Option<(f64, f64)> {
    let mut cells: rustc_hash::FxHashMap<(i64, i64), (f64, f64, f64)> =
        rustc_hash::FxHashMap::default();
    // The heaviest cell from a systematic subsample of about 500 particles (the
    // refinement below uses them all): the hash map is the estimate's only real cost.
    let stride = (particles.len() / 500).max(1);
    for p in particles.iter().step_by(stride).filter(|p| p.w > 0.0) {
        let e = cells
            .entry(((p.x / cell).floor() as i64, (p.y / cell).floor() as i64))
            .or_default();
        e.0 += p.w;
        e.1 += p.w * p.x;
        e.2 += p.w * p.y;
    }
    // Ties (equal weights after resampling) go to the lowest cell, not to the hash map's
    // iteration order, which changes from run to run.
    let (_, &(sw, sx, sy)) = cells
        .iter()
        .max_by(|a, b| a.1.0.total_cmp(&b.1.0).then(b.0.cmp(a.0)))?;
    let (mut cx, mut cy) = (sx / sw, sy / sw);
    let r2 = radius * radius;
    let mut last_share = f64::INFINITY;
    for pass in 0..2 {
        if radius <= 0.0 {
            break;
        }
        // The first refinement moves the centre from the cell's to the cluster's: the
        // subsample places it as well; the last, which gives the estimate, takes all.
        let every = if pass == 0 { stride } else { 1 };
        let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
        for p in particles.iter().step_by(every) {
            if p.w > 0.0 && (p.x - cx).powi(2) + (p.y - cy).powi(2) <= r2 {
                sx += p.w * p.x;
                sy += p.w * p.y;
                sw += p.w;
            }
        }
        if sw <= 0.0 {
            break;
        }
        cx = sx / sw;
        cy = sy / sw;
        last_share = sw;
    }
    // A cluster with under 40 % of the weight is no mode but a slice of a wide cloud (an
    // open hall): its centre is then the mean's (site1 p75 3.48 m with this test, 3.46
    // without, 3.56 for the mean; unit test: the climb into the hall).
    if radius > 0.0 && last_share < 0.4 * total {
        return None;
    }
    Some((cx, cy))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn particle(x: f64, y: f64) -> Particle {
        Particle {
            x,
            y,
            offset: 0.0,
            cos_off: 1.0,
            sin_off: 0.0,
            scale: 1.0,
            w: 0.25,
            level: 0,
        }
    }

    #[test]
    fn the_mode_of_tied_cells_is_the_same_every_time() {
        // Four cells of equal weight (as after resampling): the answer must not depend
        // on a hash map's iteration order, which changes with every map.
        let ps: Vec<Particle> = [(0.5, 0.5), (5.5, 0.5), (0.5, 5.5), (5.5, 5.5)]
            .iter()
            .map(|&(x, y)| particle(x, y))
            .collect();
        for _ in 0..50 {
            assert_eq!(dominant_cluster(&ps, 1.0, 0.0, 1.0), Some((0.5, 0.5)));
        }
        let m = moments(&ps, 0.0, 0.0);
        let e = estimate(&ps, EstimateKind::Mmse, 3.0, &m, (0.0, 0.0), 4.0);
        assert!((e.x - 3.0).abs() < 1e-12 && (e.std_x - 2.5).abs() < 1e-12);
    }
}
