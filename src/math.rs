//! Small numeric helpers every stage uses, each defined once.

use nalgebra::{Matrix3, Vector3};

/// Standard gravity, m/s² (the unit "g" in which some apps record acceleration).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The median of `v` (reorders it); `None` when empty.
pub fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let n = v.len();
    let (_, m, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
    let hi = *m;
    if n % 2 == 1 {
        Some(hi)
    } else {
        let lo = v[..n / 2].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Some(0.5 * (lo + hi))
    }
}

/// The exact median of a stream of numbers from how often each value came: memory grows
/// with the distinct values, not the count (a step frequency takes a few dozen). The same
/// answer as [`median`] over them all.
#[derive(Clone, Debug, Default)]
pub struct MedianCount {
    counts: std::collections::BTreeMap<i64, usize>,
    n: usize,
}

impl MedianCount {
    /// `f64::total_cmp`'s order as an integer's.
    fn key(x: f64) -> i64 {
        let b = x.to_bits() as i64;
        b ^ ((((b >> 63) as u64) >> 1) as i64)
    }

    fn value(k: i64) -> f64 {
        f64::from_bits((k ^ ((((k >> 63) as u64) >> 1) as i64)) as u64)
    }

    pub fn push(&mut self, x: f64) {
        *self.counts.entry(Self::key(x)).or_default() += 1;
        self.n += 1;
    }

    /// The value at rank `i` (0-based) in sorted order.
    fn rank(&self, i: usize) -> f64 {
        let mut seen = 0;
        for (&k, &c) in &self.counts {
            seen += c;
            if seen > i {
                return Self::value(k);
            }
        }
        unreachable!("rank within the count")
    }

    /// `None` when nothing came.
    pub fn median(&self) -> Option<f64> {
        let n = self.n;
        if n == 0 {
            return None;
        }
        let hi = self.rank(n / 2);
        Some(if n % 2 == 1 {
            hi
        } else {
            0.5 * (self.rank(n / 2 - 1) + hi)
        })
    }
}

/// Wraps an angle to (−π, π].
pub fn wrap(a: f64) -> f64 {
    let mut x = a % std::f64::consts::TAU;
    if x > std::f64::consts::PI {
        x -= std::f64::consts::TAU;
    } else if x <= -std::f64::consts::PI {
        x += std::f64::consts::TAU;
    }
    x
}

/// The cross-product matrix: `skew(v) · w = v × w`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_counts_agree_with_the_median() {
        let mut v = vec![2.5, -1.0, 2.5, 7.0, -0.0, 0.0, 3.25, 1e-9, 2.5, -7.5];
        for n in 0..=v.len() {
            let mut m = MedianCount::default();
            v[..n].iter().for_each(|&x| m.push(x));
            let mut w = v[..n].to_vec();
            assert_eq!(
                m.median().map(f64::to_bits),
                median(&mut w).map(f64::to_bits),
                "{n}"
            );
        }
        v.reverse();
        let mut m = MedianCount::default();
        v.iter().for_each(|&x| m.push(x));
        assert_eq!(m.median(), Some(0.5 * (1e-9 + 2.5)));
    }

    #[test]
    fn median_wrap_skew() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&mut []), None);
        let pi = std::f64::consts::PI;
        assert!((wrap(3.5 * pi) + 0.5 * pi).abs() < 1e-12);
        assert_eq!(wrap(pi), pi);
        assert!((wrap(-pi) - pi).abs() < 1e-12);
        let (v, w) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(-2.0, 0.5, 4.0));
        assert!((skew(&v) * w - v.cross(&w)).norm() < 1e-12);
    }
}
