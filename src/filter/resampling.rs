//! Resampling (thesis eq. 3-33): pointers into the particles' cumulative weights, in
//! increasing order, by one of four schemes (Douc, Cappé & Moulines 2005 compare them);
//! the filter then copies the particle each pointer falls on.

use rand::Rng;
use rand::rngs::SmallRng;
use serde::{Deserialize, Serialize};

use super::particle::Particle;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Resampling {
    Systematic,
    Stratified,
    Multinomial,
    Residual,
}

/// The `n` pointers of `scheme` on [0, `total`), `total` the particles' weight sum
/// (negative weights count as 0), appended to `out` in increasing order.
pub(crate) fn pointers(
    scheme: Resampling,
    rng: &mut SmallRng,
    particles: &[Particle],
    n: usize,
    total: f64,
    out: &mut Vec<f64>,
) {
    let step = total / n as f64;
    match scheme {
        Resampling::Systematic => systematic(rng, n, step, out),
        Resampling::Stratified => stratified(rng, n, step, out),
        Resampling::Multinomial => multinomial(rng, n, total, out),
        Resampling::Residual => residual(rng, particles, n, step, out),
    }
}

/// One uniform offset, `n` evenly spaced pointers (the thesis's scheme).
fn systematic(rng: &mut SmallRng, n: usize, step: f64, out: &mut Vec<f64>) {
    let u = rng.random::<f64>();
    out.extend((0..n).map(|j| (j as f64 + u) * step));
}

/// One uniform pointer in each of `n` equal strata.
fn stratified(rng: &mut SmallRng, n: usize, step: f64, out: &mut Vec<f64>) {
    for j in 0..n {
        out.push((j as f64 + rng.random::<f64>()) * step);
    }
}

/// `n` sorted uniforms on [0, total) in O(n), from normalised exponential spacings.
fn multinomial(rng: &mut SmallRng, n: usize, total: f64, out: &mut Vec<f64>) {
    let mut acc = 0.0;
    for _ in 0..n {
        acc += -(1.0 - rng.random::<f64>()).ln();
        out.push(acc);
    }
    let end = acc - (1.0 - rng.random::<f64>()).ln();
    for v in out.iter_mut() {
        *v *= total / end;
    }
}

/// floor(n·w_i) copies of each particle, the rest multinomial on the remainders: placed as
/// pointers at each particle's middle.
fn residual(rng: &mut SmallRng, particles: &[Particle], n: usize, step: f64, out: &mut Vec<f64>) {
    let m = particles.len();
    let mut cum = 0.0;
    let mut rest = Vec::with_capacity(m);
    for p in particles {
        let w = p.w.max(0.0);
        let k = (w / step).floor();
        for _ in 0..k as usize {
            out.push(cum + 0.5 * w);
        }
        rest.push(w - k * step);
        cum += w;
    }
    let left = n.saturating_sub(out.len());
    let rest_total: f64 = rest.iter().sum();
    if left > 0 && rest_total > 0.0 {
        let mut u = Vec::with_capacity(left);
        multinomial(rng, left, rest_total, &mut u);
        // Map each remainder pointer back onto the full cumulative weights.
        let (mut i, mut rc, mut c) = (0, rest[0], 0.0);
        for v in u {
            while v > rc && i + 1 < m {
                c += particles[i].w.max(0.0);
                i += 1;
                rc += rest[i];
            }
            out.push(c + 0.5 * particles[i].w.max(0.0));
        }
    }
    out.sort_by(f64::total_cmp);
}
