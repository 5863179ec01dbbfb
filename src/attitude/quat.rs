//! The quaternion algebra the EKF needs as matrices (Kok, Hol & Schön 2017, §3.2):
//! Hamilton convention, scalar first, `q` rotates body vectors into the earth frame
//! (`v_n = R(q) v_b`). Everything else (slerp, angles, conversions) is nalgebra's.

use nalgebra::{Matrix3, Matrix3x4, Matrix4, Quaternion, UnitQuaternion, Vector3, Vector4};

/// `q ⊙ p = q^L p`.
#[inline]
pub fn left(q: &Vector4<f64>) -> Matrix4<f64> {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    Matrix4::new(w, -x, -y, -z, x, w, -z, y, y, z, w, -x, z, -y, x, w)
}

/// `q ⊙ p = p^R q`.
#[inline]
pub fn right(p: &Vector4<f64>) -> Matrix4<f64> {
    let (w, x, y, z) = (p[0], p[1], p[2], p[3]);
    Matrix4::new(w, -x, -y, -z, x, w, z, -y, y, -z, w, x, z, y, -x, w)
}

/// The quaternion exponential of a rotation vector's half: `exp_q(v) = (cos|v|, sin|v| v/|v|)`.
#[inline]
pub fn exp(v: &Vector3<f64>) -> Vector4<f64> {
    let a = v.norm();
    if a < 1e-12 {
        return Vector4::new(1.0, v[0], v[1], v[2]);
    }
    let s = a.sin() / a;
    Vector4::new(a.cos(), s * v[0], s * v[1], s * v[2])
}

/// `R(q)` for a unit quaternion (body → earth).
#[inline]
pub fn rotation(q: &Vector4<f64>) -> Matrix3<f64> {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    Matrix3::new(
        w * w + x * x - y * y - z * z,
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        w * w - x * x + y * y - z * z,
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        w * w - x * x - y * y + z * z,
    )
}

/// `h(q) = R(q)ᵀ v` (an earth vector seen in the body frame) and its Jacobian ∂h/∂q, with
/// R(q) the quadratic form above (so the Jacobian holds off the unit sphere too).
#[inline]
pub fn to_body_with_jacobian(q: &Vector4<f64>, v: &Vector3<f64>) -> (Vector3<f64>, Matrix3x4<f64>) {
    let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
    let (a, b, c) = (v[0], v[1], v[2]);
    let h = rotation(q).transpose() * v;
    let j = 2.0
        * Matrix3x4::new(
            w * a + z * b - y * c,
            x * a + y * b + z * c,
            -y * a + x * b - w * c,
            -z * a + w * b + x * c,
            -z * a + w * b + x * c,
            y * a - x * b + w * c,
            x * a + y * b + z * c,
            -w * a - z * b + y * c,
            y * a - x * b + w * c,
            z * a - w * b - x * c,
            w * a + z * b - y * c,
            x * a + y * b + z * c,
        );
    (h, j)
}

pub fn to_unit(q: &Vector4<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

pub fn from_unit(q: &UnitQuaternion<f64>) -> Vector4<f64> {
    Vector4::new(q.w, q.i, q.j, q.k)
}

/// The attitude whose earth-frame Up is `up_b` and North lies in the plane of `up_b` and
/// `north_hint_b` (both in the body frame): TRIAD with the accelerometer (up) and the
/// magnetometer (north, tilted by the dip). `None` when they are parallel.
pub fn from_up_and_north(
    up_b: &Vector3<f64>,
    north_hint_b: &Vector3<f64>,
) -> Option<UnitQuaternion<f64>> {
    let up = up_b.try_normalize(1e-9)?;
    let east = north_hint_b.cross(&up).try_normalize(1e-9)?;
    let north = up.cross(&east);
    // Rows of R(q) are the earth axes in body coordinates.
    let r = Matrix3::from_rows(&[east.transpose(), north.transpose(), up.transpose()]);
    Some(UnitQuaternion::from_rotation_matrix(
        &nalgebra::Rotation3::from_matrix_unchecked(r),
    ))
}

/// A rotation about Up (earth z) by `a` radians.
pub fn about_up(a: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)
}

/// Total angle between two attitudes, rad: `2 acos |⟨q1, q2⟩|`.
pub fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let d = a.coords.dot(&b.coords).abs().min(1.0);
    2.0 * d.acos()
}

/// Heading error, rad: the twist about Up of the earth-frame error `dq = a ⊙ b⁻¹`
/// (swing-twist decomposition), `2 atan2(|dq_z|, |dq_w|)`. Meaningful with the phone
/// vertical, unlike Euler-yaw differences.
pub fn yaw_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let dq = a * b.inverse();
    2.0 * dq.k.abs().atan2(dq.w.abs())
}

/// Heading of the body vector `v_b` in the earth frame: azimuth from North, clockwise
/// (towards East), rad.
pub fn azimuth_of(q: &UnitQuaternion<f64>, v_b: &Vector3<f64>) -> f64 {
    let v = q * v_b;
    v[0].atan2(v[1])
}

/// The estimate at `t` by slerp between its neighbours; `None` outside its span or when
/// the neighbours are more than `max_gap` apart.
pub fn interpolate(
    t_est: &[f64],
    q_est: &[UnitQuaternion<f64>],
    t: f64,
    max_gap: f64,
) -> Option<UnitQuaternion<f64>> {
    let i = t_est.partition_point(|&x| x < t);
    if i == 0 {
        return (t_est.first() == Some(&t)).then(|| q_est[0]);
    }
    if i >= t_est.len() {
        return None;
    }
    let (t0, t1) = (t_est[i - 1], t_est[i]);
    if t1 - t0 > max_gap {
        return None;
    }
    let f = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
    Some(q_est[i - 1].slerp(&q_est[i], f))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(v: [f64; 4]) -> Vector4<f64> {
        Vector4::from(v).normalize()
    }

    #[test]
    fn matrices_agree_with_nalgebra() {
        let a = q([0.3, -0.5, 0.7, 0.2]);
        let b = q([0.9, 0.1, -0.2, 0.4]);
        let prod = to_unit(&a) * to_unit(&b);
        let l = left(&a) * b;
        let r = right(&b) * a;
        for v in [l, r] {
            assert!((v - from_unit(&prod)).norm() < 1e-12);
        }
        let v = Vector3::new(0.3, -1.2, 2.0);
        assert!((rotation(&a) * v - to_unit(&a) * v).norm() < 1e-12);
        // exp of half a rotation vector is that rotation.
        let w = Vector3::new(0.2, -0.4, 0.9);
        let e = to_unit(&exp(&(0.5 * w)));
        let n = UnitQuaternion::from_scaled_axis(w);
        assert!(angle_between(&e, &n) < 1e-12);
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let q0 = Vector4::new(0.6, -0.3, 0.5, 0.2);
        let v = Vector3::new(0.1, 0.8, -0.6);
        let (h, j) = to_body_with_jacobian(&q0, &v);
        assert!((h - rotation(&q0).transpose() * v).norm() < 1e-12);
        for k in 0..4 {
            let mut d = Vector4::zeros();
            d[k] = 1e-6;
            let (hp, _) = to_body_with_jacobian(&(q0 + d), &v);
            let (hm, _) = to_body_with_jacobian(&(q0 - d), &v);
            let num = (hp - hm) / 2e-6;
            assert!((num - j.column(k)).norm() < 1e-8, "column {k}");
        }
    }

    #[test]
    fn triad_and_errors() {
        // Phone flat, screen up, top pointing east: body y = east, body x = south.
        let up = Vector3::new(0.0, 0.0, 9.81);
        let dip = 60f64.to_radians();
        // The field points north and down; north is body −x.
        let m = Vector3::new(-dip.cos(), 0.0, -dip.sin()) * 45.0;
        let a = from_up_and_north(&up, &m).unwrap();
        let y_axis = a * Vector3::y();
        assert!((y_axis - Vector3::x()).norm() < 1e-12, "{y_axis}");
        assert!((azimuth_of(&a, &Vector3::y()) - 90f64.to_radians()).abs() < 1e-12);
        let b = about_up(0.1) * a;
        assert!((yaw_between(&b, &a) - 0.1).abs() < 1e-12);
        assert!((angle_between(&b, &a) - 0.1).abs() < 1e-9);
        // A tilt is no heading error.
        let c = a * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.3);
        assert!(yaw_between(&c, &a) < 0.03);
    }
}
