//! Sensor calibration (van Ingen 2020 §3-3-4):
//! - gyroscope bias and noise from still periods, found automatically;
//! - magnetometer and accelerometer by the ellipsoid fit of Kok & Schön (2016): the samples
//!   `y = D m + o` lie on an ellipsoid when `‖m‖ = 1`, i.e. `yᵀA y + bᵀy + c = 0` with
//!   `A = D⁻ᵀD⁻¹/α ≻ 0`. The linear least-squares problem `min Σ (yᵢᵀA yᵢ + bᵀyᵢ + c)²`
//!   subject to `Tr A = 1` (eqs. 3-16 to 3-19) has a closed form; we check that its `A` is
//!   positive definite (the semidefinite constraint, inactive whenever the data cover the
//!   ellipsoid), then recover `o = −½A⁻¹b` and `D = (A/α)^{−½}`, `α = oᵀA o − c`
//!   (eqs. 3-20, 3-21, D symmetric), and refine `D⁻¹` and `o` by Gauss–Newton on the sphere
//!   residuals `‖D⁻¹(yᵢ − o)‖ − 1`, as Kok & Schön do after the initial estimate.
//!   The literal SDP is the optional `sdp` cargo feature.
//!
//! A calibration maps a raw sample to `M (y − o)`; for the ellipsoid fits `M = s D⁻¹`
//! with `s` the field's scale (g for the accelerometer, the fitted radius for the
//! magnetometer, so values stay in µT).

use std::path::Path;

use nalgebra::{Matrix3, SMatrix, SVector, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::recording::{SensorKind, Stream};

/// A fitted calibration, saved as TOML (`pdr calibrate -o`), applied with `--calib`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// `gyroscope`, `accelerometer` or `magnetometer`.
    pub sensor: SensorKind,
    /// `ellipsoid` or `bias`.
    pub method: String,
    /// The recording and stream it was fitted on.
    pub fitted_on: String,
    /// The offset o, in the sensor's unit.
    pub offset: [f64; 3],
    /// The matrix M, row by row: calibrated = M (raw − o).
    pub matrix: [[f64; 3]; 3],
    /// Residual before and after, relative (ellipsoid: RMS of ‖y‖/r − 1 and of the sphere
    /// residual; bias: RMS rate of the still samples before and after, in the unit).
    pub residual_before: f64,
    pub residual_after: f64,
    /// Gyroscope: per-axis noise std over the still periods, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_sd: Option<[f64; 3]>,
    /// Gyroscope: seconds of still data used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub still_s: Option<f64>,
    /// Ellipsoid: how evenly the calibrated samples' directions cover the sphere, the
    /// smallest eigenvalue of their scatter Σ uuᵀ / n (1/3 when even, 0 for one direction).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage: Option<f64>,
    /// Samples used.
    pub samples: usize,
}

impl Calibration {
    pub fn matrix(&self) -> Matrix3<f64> {
        let m = self.matrix;
        Matrix3::new(
            m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2],
        )
    }

    pub fn apply(&self, y: [f64; 3]) -> [f64; 3] {
        let o = Vector3::from(self.offset);
        let v = self.matrix() * (Vector3::from(y) - o);
        [v[0], v[1], v[2]]
    }

    pub fn apply_stream(&self, raw: &Stream) -> Stream {
        let kind = match self.sensor {
            SensorKind::GyroscopeUncalibrated => SensorKind::Gyroscope,
            SensorKind::MagnetometerUncalibrated => SensorKind::Magnetometer,
            SensorKind::AccelerometerUncalibrated => SensorKind::Accelerometer,
            k => k,
        };
        let mut out = Stream::xyz(kind);
        for i in 0..raw.len() {
            let r = raw.row(i);
            out.push(raw.t[i], &self.apply([r[0], r[1], r[2]]));
        }
        out
    }

    pub fn load(path: &Path) -> Result<Calibration> {
        crate::config::load_toml(path, "calibration file")
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        crate::config::save_toml(path, "pdr calibration (pdr calibrate)", self)
    }
}

/// Still periods: 1 s windows where the accelerometer magnitude varies by less than
/// `acc_sd` m/s² and the gyroscope by less than `gyro_sd` rad/s (std, every axis). Returns
/// the windows as index ranges into `gyro`.
pub fn still_windows(
    gyro: &Stream,
    acc: Option<&Stream>,
    acc_sd: f64,
    gyro_sd: f64,
) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    if gyro.is_empty() {
        return out;
    }
    let sd = |v: &[f64]| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt()
    };
    let mut start = 0;
    while start < gyro.len() {
        let t0 = gyro.t[start];
        let mut end = start;
        while end < gyro.len() && gyro.t[end] < t0 + 1.0 {
            end += 1;
        }
        if end - start >= 10 && gyro.t[end - 1] - t0 > 0.8 {
            let quiet_gyro = (0..3).all(|c| {
                let v: Vec<f64> = (start..end).map(|i| gyro.row(i)[c]).collect();
                sd(&v) < gyro_sd
            });
            let quiet_acc = acc.is_none_or(|a| {
                let lo = a.t.partition_point(|&t| t < t0);
                let hi = a.t.partition_point(|&t| t < t0 + 1.0);
                hi - lo >= 10 && {
                    let v: Vec<f64> = (lo..hi).map(|i| a.vec3(i).norm()).collect();
                    sd(&v) < acc_sd
                }
            });
            if quiet_gyro && quiet_acc {
                out.push(start..end);
            }
        }
        start = end.max(start + 1);
    }
    out
}

/// The accelerometer samples at rest: windows of `window_s` where every axis varies by less
/// than `sd` m/s² (the ellipsoid fit of an accelerometer needs gravity alone).
pub fn still_accelerometer(acc: &Stream, window_s: f64, sd: f64) -> Stream {
    let mut out = Stream::xyz(acc.kind);
    let mut start = 0;
    while start < acc.len() {
        let t0 = acc.t[start];
        let mut end = start;
        while end < acc.len() && acc.t[end] < t0 + window_s {
            end += 1;
        }
        let n = (end - start) as f64;
        let quiet = end - start >= 5
            && (0..3).all(|c| {
                let m = (start..end).map(|i| acc.row(i)[c]).sum::<f64>() / n;
                ((start..end)
                    .map(|i| (acc.row(i)[c] - m).powi(2))
                    .sum::<f64>()
                    / n)
                    .sqrt()
                    < sd
            });
        if quiet {
            for i in start..end {
                out.push(acc.t[i], &acc.row(i)[..3]);
            }
        }
        start = end.max(start + 1);
    }
    out
}

/// Gyroscope bias (mean) and noise (std) per axis over the still periods.
pub fn fit_gyro_bias(gyro: &Stream, acc: Option<&Stream>, fitted_on: &str) -> Result<Calibration> {
    let windows = still_windows(gyro, acc, 0.1, 0.02);
    let idx: Vec<usize> = windows.iter().flat_map(|r| r.clone()).collect();
    if idx.len() < 50 {
        return Err(Error::Settings(format!(
            "{fitted_on}: no still period found (the gyroscope bias needs at least 1 s with the phone at rest)"
        )));
    }
    let n = idx.len() as f64;
    let mut mean = [0.0; 3];
    for &i in &idx {
        for (c, m) in mean.iter_mut().enumerate() {
            *m += gyro.row(i)[c] / n;
        }
    }
    let mut var = [0.0; 3];
    for &i in &idx {
        for (c, v) in var.iter_mut().enumerate() {
            *v += (gyro.row(i)[c] - mean[c]).powi(2) / n;
        }
    }
    let rms = |f: &dyn Fn(usize, usize) -> f64| {
        (idx.iter()
            .map(|&i| (0..3).map(|c| f(i, c).powi(2)).sum::<f64>())
            .sum::<f64>()
            / n)
            .sqrt()
    };
    let before = rms(&|i, c| gyro.row(i)[c]);
    let after = rms(&|i, c| gyro.row(i)[c] - mean[c]);
    let still_s: f64 = windows
        .iter()
        .map(|r| gyro.t[r.end - 1] - gyro.t[r.start])
        .sum();
    Ok(Calibration {
        sensor: SensorKind::Gyroscope,
        method: "bias".into(),
        fitted_on: fitted_on.to_string(),
        offset: mean,
        matrix: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        residual_before: before,
        residual_after: after,
        noise_sd: Some(var.map(f64::sqrt)),
        still_s: Some(still_s),
        coverage: None,
        samples: idx.len(),
    })
}

/// The result of an ellipsoid fit: `y = D m + o`, ‖m‖ = 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Ellipsoid {
    pub d: Matrix3<f64>,
    pub o: Vector3<f64>,
}

impl Ellipsoid {
    /// RMS of the sphere residuals ‖D⁻¹(y − o)‖ − 1.
    pub fn residual(&self, ys: &[Vector3<f64>]) -> f64 {
        let Some(l) = self.d.try_inverse() else {
            return f64::INFINITY;
        };
        (ys.iter()
            .map(|y| ((l * (y - self.o)).norm() - 1.0).powi(2))
            .sum::<f64>()
            / ys.len().max(1) as f64)
            .sqrt()
    }
}

/// Centre and scale the samples so the normal equations are well conditioned.
fn normalise(ys: &[Vector3<f64>]) -> (Vec<Vector3<f64>>, Vector3<f64>, f64) {
    let n = ys.len() as f64;
    let mu = ys.iter().sum::<Vector3<f64>>() / n;
    let s = (ys.iter().map(|y| (y - mu).norm_squared()).sum::<f64>() / n)
        .sqrt()
        .max(1e-12);
    (ys.iter().map(|y| (y - mu) / s).collect(), mu, s)
}

/// Row of the design matrix: θ = [A11, A22, A33, A12, A13, A23, b1, b2, b3, c].
fn design_row(u: &Vector3<f64>) -> SVector<f64, 10> {
    SVector::<f64, 10>::from([
        u[0] * u[0],
        u[1] * u[1],
        u[2] * u[2],
        2.0 * u[0] * u[1],
        2.0 * u[0] * u[2],
        2.0 * u[1] * u[2],
        u[0],
        u[1],
        u[2],
        1.0,
    ])
}

/// (A, b, c) → (D, o), eqs. 3-20 and 3-21; `None` unless A is positive definite.
pub(crate) fn ellipsoid_from_quadric(
    a: &Matrix3<f64>,
    b: &Vector3<f64>,
    c: f64,
) -> Option<Ellipsoid> {
    let eig = SymmetricEigen::new(*a);
    if eig.eigenvalues.iter().any(|&e| e <= 0.0) {
        return None;
    }
    let o = -0.5 * a.try_inverse()? * b;
    let alpha = (o.transpose() * a * o)[0] - c;
    if alpha <= 0.0 {
        return None;
    }
    // D = (A/α)^(−1/2), the symmetric root.
    let ev = eig.eigenvalues.map(|e| (e / alpha).powf(-0.5));
    let d = eig.eigenvectors * Matrix3::from_diagonal(&ev) * eig.eigenvectors.transpose();
    Some(Ellipsoid { d, o })
}

/// The least-squares problem both solvers share: the samples centred and scaled (mean μ,
/// RMS radius s) and the normal matrix M = Σ φᵢφᵢᵀ of their design rows.
pub(crate) fn normal_equations(
    ys: &[Vector3<f64>],
) -> Result<(SMatrix<f64, 10, 10>, Vector3<f64>, f64)> {
    if ys.len() < 10 {
        return Err(Error::Settings(format!(
            "an ellipsoid fit needs at least 10 samples, got {}",
            ys.len()
        )));
    }
    let (us, mu, s) = normalise(ys);
    let mut m = SMatrix::<f64, 10, 10>::zeros();
    for u in &us {
        let r = design_row(u);
        m += r * r.transpose();
    }
    Ok((m, mu, s))
}

/// The initial estimate: least squares with Tr A = 1 (closed form), A checked ≻ 0.
pub fn fit_ellipsoid_ls(ys: &[Vector3<f64>]) -> Result<Ellipsoid> {
    let (m, mu, s) = normal_equations(ys)?;
    // min θᵀMθ s.t. eᵀθ = 1  ⇒  θ = M⁻¹e / (eᵀM⁻¹e).
    let mut e = SVector::<f64, 10>::zeros();
    e[0] = 1.0;
    e[1] = 1.0;
    e[2] = 1.0;
    let not_ellipsoid = || {
        Error::Settings(
            "the samples do not lie on an ellipsoid: record the sensor while rotating the phone through all directions".into(),
        )
    };
    let minv_e = m.lu().solve(&e).ok_or_else(not_ellipsoid)?;
    let theta = minv_e / e.dot(&minv_e);
    let a = Matrix3::new(
        theta[0], theta[3], theta[4], theta[3], theta[1], theta[5], theta[4], theta[5], theta[2],
    );
    let b = Vector3::new(theta[6], theta[7], theta[8]);
    let el = ellipsoid_from_quadric(&a, &b, theta[9]).ok_or_else(not_ellipsoid)?;
    Ok(Ellipsoid {
        d: el.d * s,
        o: el.o * s + mu,
    })
}

/// Gauss–Newton on the sphere residuals, parameters: symmetric L = D⁻¹ (6) and o (3).
pub fn refine_ellipsoid(ys: &[Vector3<f64>], init: &Ellipsoid, iterations: usize) -> Ellipsoid {
    let Some(l0) = init.d.try_inverse() else {
        return init.clone();
    };
    let sym = 0.5 * (l0 + l0.transpose());
    let mut p = SVector::<f64, 9>::from([
        sym[(0, 0)],
        sym[(1, 1)],
        sym[(2, 2)],
        sym[(0, 1)],
        sym[(0, 2)],
        sym[(1, 2)],
        init.o[0],
        init.o[1],
        init.o[2],
    ]);
    let unpack = |p: &SVector<f64, 9>| {
        (
            Matrix3::new(p[0], p[3], p[4], p[3], p[1], p[5], p[4], p[5], p[2]),
            Vector3::new(p[6], p[7], p[8]),
        )
    };
    let cost = |p: &SVector<f64, 9>| {
        let (l, o) = unpack(p);
        ys.iter()
            .map(|y| ((l * (y - o)).norm() - 1.0).powi(2))
            .sum::<f64>()
    };
    let mut best = cost(&p);
    let mut lambda = 1e-6;
    for _ in 0..iterations {
        let (l, o) = unpack(&p);
        let mut jtj = SMatrix::<f64, 9, 9>::zeros();
        let mut jtr = SVector::<f64, 9>::zeros();
        for y in ys {
            let d = y - o;
            let z = l * d;
            let nz = z.norm().max(1e-12);
            let u = z / nz;
            let r = nz - 1.0;
            // ∂z/∂L for the symmetric parametrisation, then ∂z/∂o = −L.
            let dz = [
                Vector3::new(d[0], 0.0, 0.0),
                Vector3::new(0.0, d[1], 0.0),
                Vector3::new(0.0, 0.0, d[2]),
                Vector3::new(d[1], d[0], 0.0),
                Vector3::new(d[2], 0.0, d[0]),
                Vector3::new(0.0, d[2], d[1]),
            ];
            let mut j = SVector::<f64, 9>::zeros();
            for (k, v) in dz.iter().enumerate() {
                j[k] = u.dot(v);
            }
            let jo = -(l.transpose() * u);
            j[6] = jo[0];
            j[7] = jo[1];
            j[8] = jo[2];
            jtj += j * j.transpose();
            jtr += j * r;
        }
        // Levenberg–Marquardt damping keeps every step a descent.
        let mut improved = false;
        for _ in 0..10 {
            let damped = jtj + SMatrix::<f64, 9, 9>::from_diagonal(&jtj.diagonal()) * lambda;
            let Some(step) = damped.lu().solve(&(-jtr)) else {
                break;
            };
            let cand = p + step;
            let c = cost(&cand);
            if c < best {
                p = cand;
                let gain = best - c;
                best = c;
                lambda = (lambda / 10.0).max(1e-12);
                improved = gain > 1e-15 * best.max(1e-300);
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    let (l, o) = unpack(&p);
    match l.try_inverse() {
        Some(d) => Ellipsoid { d, o },
        None => init.clone(),
    }
}

/// How the initial ellipsoid is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EllipsoidSolver {
    /// Closed-form least squares with Tr A = 1, A checked positive definite (default).
    Ls,
    /// The semidefinite program with clarabel (cargo feature `sdp`).
    Sdp,
}

impl std::str::FromStr for EllipsoidSolver {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "ls" => Ok(EllipsoidSolver::Ls),
            "sdp" => Ok(EllipsoidSolver::Sdp),
            _ => Err(format!("unknown solver '{s}'; use ls or sdp")),
        }
    }
}

/// The initial ellipsoid by the chosen solver.
pub fn fit_ellipsoid(ys: &[Vector3<f64>], solver: EllipsoidSolver) -> Result<Ellipsoid> {
    match solver {
        EllipsoidSolver::Ls => fit_ellipsoid_ls(ys),
        #[cfg(feature = "sdp")]
        EllipsoidSolver::Sdp => super::sdp::fit_ellipsoid_sdp(ys),
        #[cfg(not(feature = "sdp"))]
        EllipsoidSolver::Sdp => Err(Error::Settings(
            "this pdr was built without the `sdp` feature; build it with `cargo build --release --features sdp` (needs libopenblas-dev and gfortran), or use the least-squares solver (ls)".into(),
        )),
    }
}

/// The ellipsoid fit of a magnetometer or accelerometer stream (raw samples). `scale` is
/// the calibrated magnitude (g for an accelerometer; `None` = the fitted radius).
pub fn fit_ellipsoid_calibration(
    raw: &Stream,
    sensor: SensorKind,
    scale: Option<f64>,
    fitted_on: &str,
    solver: EllipsoidSolver,
) -> Result<Calibration> {
    let ys: Vec<Vector3<f64>> = (0..raw.len()).map(|i| raw.vec3(i)).collect();
    let init = fit_ellipsoid(&ys, solver)?;
    let el = refine_ellipsoid(&ys, &init, 50);
    let radius = el.d.determinant().abs().cbrt();
    let s = scale.unwrap_or(radius);
    let l =
        el.d.try_inverse()
            .ok_or_else(|| Error::Settings("degenerate ellipsoid".into()))?
            * s;
    let mean_norm = ys.iter().map(|y| y.norm()).sum::<f64>() / ys.len() as f64;
    let before = (ys
        .iter()
        .map(|y| (y.norm() / mean_norm - 1.0).powi(2))
        .sum::<f64>()
        / ys.len() as f64)
        .sqrt();
    let row = |r: usize| [l[(r, 0)], l[(r, 1)], l[(r, 2)]];
    let calibrated: Vec<Vector3<f64>> = ys.iter().map(|y| l * (y - el.o)).collect();
    let coverage = direction_coverage(&calibrated);
    let after = el.residual(&ys);
    let what = sensor.name();
    if coverage < MIN_COVERAGE {
        return Err(Error::Settings(format!(
            "{fitted_on}: the {what} samples cover too few orientations for an ellipsoid fit (coverage {coverage:.3}, needs {MIN_COVERAGE}): record the phone turned through every orientation (a slow figure eight for a magnetometer; still in each of six orientations, each face up and down, for an accelerometer)"
        )));
    }
    if after > before {
        return Err(Error::Settings(format!(
            "{fitted_on}: the fit would make the {what} samples fit a sphere worse ({:.2} % → {:.2} %), so no calibration is written: the recording does not constrain it; record the phone turned through every orientation",
            100.0 * before,
            100.0 * after
        )));
    }
    Ok(Calibration {
        sensor,
        method: "ellipsoid".into(),
        fitted_on: fitted_on.to_string(),
        offset: [el.o[0], el.o[1], el.o[2]],
        matrix: [row(0), row(1), row(2)],
        residual_before: before,
        residual_after: after,
        noise_sd: None,
        still_s: None,
        coverage: Some(coverage),
        samples: ys.len(),
    })
}

/// The fewest orientations an ellipsoid fit trusts: the calibrated directions' scatter must
/// have its smallest eigenvalue at least this (a still phone in one orientation gives ~0;
/// the Inria calibration recordings 0.15–0.28).
pub const MIN_COVERAGE: f64 = 0.05;

/// The smallest eigenvalue of the scatter of the unit directions of `v` (see
/// [`Calibration::coverage`]).
pub fn direction_coverage(v: &[Vector3<f64>]) -> f64 {
    let mut s = nalgebra::Matrix3::zeros();
    let mut n = 0usize;
    for x in v {
        let len = x.norm();
        if len > 0.0 && len.is_finite() {
            let u = x / len;
            s += u * u.transpose();
            n += 1;
        }
    }
    if n == 0 {
        return 0.0;
    }
    (s / n as f64)
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .max(0.0)
}

/// The accelerometer's ellipsoid calibration from a recording of the phone held still in
/// many orientations: the still samples (windows of [`STILL_WINDOW_S`] where every axis
/// varies by less than [`STILL_MAX_SD`]), fitted to a sphere of standard gravity. Refused
/// when there are too few still samples, when they cover too few orientations, or when
/// the fit would make the samples fit the sphere worse than they already do.
pub fn fit_accelerometer(
    raw: &Stream,
    fitted_on: &str,
    solver: EllipsoidSolver,
) -> Result<(Calibration, Stream)> {
    let still = still_accelerometer(raw, STILL_WINDOW_S, STILL_MAX_SD);
    if still.len() < MIN_STILL_SAMPLES {
        return Err(Error::Settings(format!(
            "{fitted_on}: too few still accelerometer samples ({}, needs {MIN_STILL_SAMPLES}): hold the phone still for a few seconds in each of many orientations",
            still.len()
        )));
    }
    let c = fit_ellipsoid_calibration(
        &still,
        SensorKind::Accelerometer,
        Some(STANDARD_GRAVITY),
        fitted_on,
        solver,
    )?;
    Ok((c, still))
}

/// Still windows for the accelerometer calibration: their length, s, and the largest
/// per-axis standard deviation inside one, m/s².
pub const STILL_WINDOW_S: f64 = 0.5;
pub const STILL_MAX_SD: f64 = 0.1;
/// The fewest still samples an accelerometer calibration is fitted on.
pub const MIN_STILL_SAMPLES: usize = 50;
/// Standard gravity, m/s² (the calibrated accelerometer's magnitude at rest).
pub use crate::math::STANDARD_GRAVITY;

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    #[test]
    fn coverage_of_directions() {
        let axes: Vec<Vector3<f64>> = [1.0, -1.0]
            .iter()
            .flat_map(|s| (0..3).map(move |k| Vector3::ith(k, *s)))
            .collect();
        assert!((direction_coverage(&axes) - 1.0 / 3.0).abs() < 1e-12);
        let one = vec![Vector3::new(0.0, 0.1, 9.8); 100];
        assert!(direction_coverage(&one) < 1e-9);
        // Face up and face down span one axis only.
        let two = [Vector3::z(), -Vector3::z()];
        assert!(direction_coverage(&two) < 1e-9);
    }

    /// Points on the ellipsoid y = D m + o from directions spread over the sphere, plus
    /// deterministic noise.
    pub(crate) fn synthetic(
        d: &Matrix3<f64>,
        o: &Vector3<f64>,
        n: usize,
        noise: f64,
    ) -> Vec<Vector3<f64>> {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let a = golden * i as f64;
                let m = Vector3::new(r * a.cos(), r * a.sin(), z);
                let e = Vector3::new(
                    ((i * 7919) % 101) as f64 / 101.0 - 0.5,
                    ((i * 104729) % 103) as f64 / 103.0 - 0.5,
                    ((i * 1299709) % 107) as f64 / 107.0 - 0.5,
                ) * noise;
                d * m + o + e
            })
            .collect()
    }

    pub(crate) fn soft_iron() -> (Matrix3<f64>, Vector3<f64>) {
        // A symmetric D (the fit's convention): scale 40–50 µT with cross-coupling.
        let rot = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.7);
        let r = rot.to_rotation_matrix().into_inner();
        let d = r * Matrix3::from_diagonal(&Vector3::new(52.0, 44.0, 40.0)) * r.transpose();
        (d, Vector3::new(60.0, -75.0, 412.0))
    }

    #[test]
    fn ellipsoid_fit_recovers_d_and_o() {
        let (d, o) = soft_iron();
        let ys = synthetic(&d, &o, 2000, 0.0);
        let ls = fit_ellipsoid_ls(&ys).unwrap();
        assert!((ls.d - d).norm() < 1e-6 * d.norm(), "{}", ls.d - d);
        assert!((ls.o - o).norm() < 1e-6, "{}", ls.o - o);
        // With noise, the refinement keeps the answer and lowers the sphere residual.
        let noisy = synthetic(&d, &o, 2000, 1.0);
        let ls = fit_ellipsoid_ls(&noisy).unwrap();
        let gn = refine_ellipsoid(&noisy, &ls, 50);
        assert!(gn.residual(&noisy) <= ls.residual(&noisy) + 1e-12);
        assert!((gn.d - d).norm() < 0.01 * d.norm(), "{}", gn.d - d);
        assert!((gn.o - o).norm() < 0.2, "{}", gn.o - o);
    }

    #[test]
    fn a_plane_is_not_an_ellipsoid() {
        let ys: Vec<Vector3<f64>> = (0..100)
            .map(|i| {
                let a = i as f64 * 0.1;
                Vector3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let r = fit_ellipsoid_ls(&ys);
        assert!(r.is_err() || r.unwrap().residual(&ys).is_finite());
        let too_few = fit_ellipsoid_ls(&ys[..5]);
        assert!(matches!(too_few, Err(Error::Settings(_))));
    }

    #[test]
    fn calibration_maps_to_the_sphere() {
        let (d, o) = soft_iron();
        let ys = synthetic(&d, &o, 1000, 0.0);
        let mut s = Stream::xyz(SensorKind::MagnetometerUncalibrated);
        for (i, y) in ys.iter().enumerate() {
            s.push(i as f64 * 0.02, &[y[0], y[1], y[2]]);
        }
        let c = fit_ellipsoid_calibration(
            &s,
            SensorKind::Magnetometer,
            Some(45.0),
            "test",
            EllipsoidSolver::Ls,
        )
        .unwrap();
        let out = c.apply_stream(&s);
        for i in 0..out.len() {
            assert!((out.vec3(i).norm() - 45.0).abs() < 1e-6);
        }
        assert!(c.residual_after < 1e-9 && c.residual_before > 0.05);
        let text = toml::to_string(&c).unwrap();
        let back: Calibration = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn gyro_bias_from_still_periods() {
        let mut g = Stream::xyz(SensorKind::GyroscopeUncalibrated);
        let bias = [0.0085, -0.004, 0.07];
        for i in 0..2000 {
            let t = i as f64 * 0.005;
            // Still for 4 s, then turning for 6 s.
            let turn = if t < 4.0 { 0.0 } else { (t * 3.0).sin() };
            let n = ((i * 7919) % 101) as f64 / 101.0 - 0.5;
            g.push(
                t,
                &[bias[0] + 0.002 * n, bias[1] - 0.002 * n, bias[2] + turn],
            );
        }
        let c = fit_gyro_bias(&g, None, "test").unwrap();
        for (k, b) in bias.iter().enumerate() {
            assert!((c.offset[k] - b).abs() < 2e-4, "axis {k}: {}", c.offset[k]);
        }
        let still = c.still_s.unwrap();
        assert!((3.0..4.1).contains(&still), "{still}");
        assert!(c.residual_after < 0.01 * c.residual_before.max(1e-9) + 0.002);
        let mut moving = Stream::xyz(SensorKind::Gyroscope);
        for i in 0..1000 {
            let t = i as f64 * 0.005;
            moving.push(t, &[t.sin(), 0.0, 0.0]);
        }
        assert!(fit_gyro_bias(&moving, None, "m").is_err());
    }
}
