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
