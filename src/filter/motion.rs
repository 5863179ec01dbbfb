//! The motion model (thesis eq. 3-34): each particle takes the measured step scaled by its
//! own step-length scale, with noise on the length and the heading, turned by its heading
//! offset; the per-walk unknowns random-walk; a step through a wall kills the particle.

use rand::Rng;
use rand::rngs::SmallRng;
use rand_distr::{Distribution, Normal};

use super::estimate::Moments;
use super::particle::{Particle, PfSettings};
use crate::map::collision::Collider;

/// Moves every particle by one step of `length` (m) and `heading` (azimuth, rad), against
/// the walls of its own floor's plan (`walls[level]`); returns the weighted sums of the new
/// positions relative to `r` (killed particles count 0).
pub(crate) fn move_particles(
    particles: &mut [Particle],
    s: &PfSettings,
    rng: &mut SmallRng,
    step: (f64, f64),
    heading_sd: f64,
    walls: &[Collider<'_>],
    r: (f64, f64),
) -> Moments {
    // One plan (every walk but those through a building): the loop without the lookup.
    match walls {
        [one] => move_with(particles, s, rng, step, heading_sd, |_| one, r),
        _ => move_with(
            particles,
            s,
            rng,
            step,
            heading_sd,
            |l| &walls[l as usize],
            r,
        ),
    }
}

#[inline(always)]
fn move_with<'a, 'b: 'a>(
    particles: &mut [Particle],
    s: &PfSettings,
    rng: &mut SmallRng,
    (length, heading): (f64, f64),
    heading_sd: f64,
    walls: impl Fn(u16) -> &'a Collider<'b>,
    (rx, ry): (f64, f64),
) -> Moments {
    let len_noise = Normal::new(0.0, s.length_sd.max(1e-9)).expect("sd > 0");
    let head_noise = Normal::new(0.0, heading_sd.max(1e-9)).expect("sd > 0");
    // The slow unknowns random-walk with uniform increments of the same sd (a random
    // walk's sum is Gaussian all the same, and a uniform draw costs a fifth of a
    // normal one in this loop).
    let off_walk = 3f64.sqrt() * s.offset_walk_deg.to_radians();
    let sc_walk = 3f64.sqrt() * s.scale_walk;
    let revert = s.scale_revert.clamp(0.0, 1.0);
    let (sh, ch) = heading.sin_cos();
    let mut m = Moments::default();
    for p in particles.iter_mut() {
        // Never backwards: a negative draw would let particles dodge walls by stepping
        // to and fro.
        let l = length * p.scale * (1.0 + len_noise.sample(rng)).max(0.1);
        // sin/cos of heading + offset + noise by angle addition: the step's heading
        // once, the offset carried, the small noise by its series.
        let (sn, cn) = small_sin_cos(head_noise.sample(rng));
        let s1 = sh * p.cos_off + ch * p.sin_off;
        let c1 = ch * p.cos_off - sh * p.sin_off;
        let (sin_th, cos_th) = (s1 * cn + c1 * sn, c1 * cn - s1 * sn);
        let (nx, ny) = (p.x + l * sin_th, p.y + l * cos_th);
        // A killed particle keeps its weight negated, in case the whole cloud must be
        // let through (below); it counts as zero everywhere else.
        if p.w > 0.0 && walls(p.level).blocked(p.x, p.y, nx, ny) {
            p.w = -p.w;
        }
        p.x = nx;
        p.y = ny;
        let w = off_walk * (2.0 * rng.random::<f64>() - 1.0);
        p.offset += w;
        let (sw, cw) = small_sin_cos(w);
        let (so, co) = (
            p.sin_off * cw + p.cos_off * sw,
            p.cos_off * cw - p.sin_off * sw,
        );
        // Keep (cos, sin) on the unit circle (one Newton step for 1/√(c² + s²)).
        let k = 1.5 - 0.5 * (so * so + co * co);
        (p.sin_off, p.cos_off) = (so * k, co * k);
        p.scale =
            (p.scale + revert * (1.0 - p.scale) + sc_walk * (2.0 * rng.random::<f64>() - 1.0))
                .clamp(0.3, 3.0);
        m.add(p.w.max(0.0), nx - rx, ny - ry);
    }
    m
}

/// sin and cos of an angle, by their Taylor series when it is small (|a| < 0.6 rad:
/// error below 2e-7), else by the library.
#[inline]
pub(crate) fn small_sin_cos(a: f64) -> (f64, f64) {
    if a.abs() < 0.6 {
        let a2 = a * a;
        // Multiplications by reciprocals: a division by 6.0 stays a division in the binary.
        const S: [f64; 3] = [1.0 / 6.0, 1.0 / 20.0, 1.0 / 42.0];
        const C: [f64; 4] = [0.5, 1.0 / 12.0, 1.0 / 30.0, 1.0 / 56.0];
        let s = a * (1.0 - a2 * S[0] * (1.0 - a2 * S[1] * (1.0 - a2 * S[2])));
        let c = 1.0 - a2 * C[0] * (1.0 - a2 * C[1] * (1.0 - a2 * C[2] * (1.0 - a2 * C[3])));
        (s, c)
    } else {
        a.sin_cos()
    }
}
