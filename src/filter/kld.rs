//! KLD-sampling (Fox 2003): the number of particles the cloud needs.

use super::particle::{Particle, PfSettings};

/// The KLD-sampling particle count for the current cloud (Fox 2003, eq. 13): with k
/// occupied bins, n = (k − 1)/(2ε) · (1 − 2/(9(k − 1)) + √(2/(9(k − 1))) · z)³, z the
/// 0.99 quantile of N(0, 1).
pub(crate) fn kld_count(particles: &[Particle], s: &PfSettings, bins: &mut Vec<u64>) -> usize {
    let (bm, bo) = (
        1.0 / s.kld_bin_m.max(1e-3),
        1.0 / s.kld_bin_deg.max(1e-3).to_radians(),
    );
    bins.clear();
    bins.extend(particles.iter().filter(|p| p.w > 0.0).map(|p| {
        let (i, j, k) = (
            (p.x * bm).floor() as i64 & 0x1f_ffff,
            (p.y * bm).floor() as i64 & 0x1f_ffff,
            (p.offset * bo).floor() as i64 & 0x1f_ffff,
        );
        // Another floor is another bin (level 0 adds nothing).
        (((i << 42) | (j << 21) | k) as u64)
            .wrapping_add((p.level as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15))
    }));
    bins.sort_unstable();
    bins.dedup();
    let k = bins.len();
    let max = s.particles.max(1);
    let min = s.min_particles.clamp(1, max);
    if k < 2 {
        return min;
    }
    let (k1, z) = ((k - 1) as f64, 2.326_347_874);
    let a = 2.0 / (9.0 * k1);
    let n = k1 / (2.0 * s.kld_epsilon.max(1e-6)) * (1.0 - a + a.sqrt() * z).powi(3);
    (n.ceil() as usize).clamp(min, max)
}
