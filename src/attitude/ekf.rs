//! Orientation EKF with quaternion states (Kok, Hol & Schön 2017, §4.3.1; van Ingen 2020
//! §3-3-3, §3-3-5), streaming: each sensor sample updates the filter on arrival.
//!
//! - State: `q`, body → East-North-Up, with covariance `P` (4×4).
//! - Time update on each gyroscope sample (thesis eq. 3-23, Kok eq. 4.39):
//!   `q ← q ⊙ exp_q(T/2 · ω)`, `P ← F P Fᵀ + G Q Gᵀ`, `F = exp_q(T/2 ω)^R`,
//!   `G = T/2 · q^L [0; I₃]`, `Q = σ_ω² I₃`.
//! - Accelerometer update (eq. 3-25): `y_a = R(q)ᵀ g⁺ + e_a`, `g⁺ = (0, 0, g)` (at rest an
//!   accelerometer reads +g up), when `| |y_a| − g | < acc_gate`.
//! - Magnetometer update (eqs. 3-26, 3-27) on the unit field direction:
//!   `y_m/|y_m| = R(q)ᵀ m̂ⁿ + e_m`, `m̂ⁿ = (0, cos δ, −sin δ)` (δ the dip), when the field's
//!   magnitude and dip are near the reference (gates).
//! - Renormalisation after each update (eq. 3-28): `q ← q/|q|`, `P ← J P Jᵀ` with
//!   `J = (|q|² I − q qᵀ)/|q|³`, the derivative of the normalisation.
//!
//! pdr's default adds what the thesis planned but did not do (Michel et al. 2018):
//! - a heading-only magnetometer update: the measured field, rotated to the earth frame by the
//!   current estimate, contributes only its horizontal direction, so a disturbed dip cannot
//!   tilt the estimate;
//! - disturbance rejection on the innovation: an update whose Mahalanobis distance exceeds
//!   `mag_innovation_gate` (χ², 3 dof) disagrees with the gyroscope-propagated heading and is
//!   skipped; the gate widens by itself while the filter runs on the gyroscope alone, as `P`
//!   grows;
//! - the local field reference (magnitude and dip) is tracked indoors, slowly, from the
//!   samples that pass every gate, instead of assuming the first one forever.

use nalgebra::{Matrix3, Matrix4, Matrix4x3, UnitQuaternion, Vector3, Vector4};
use serde::{Deserialize, Serialize};

use super::core::Core;
use super::quat;
use crate::error::{Error, Result};

/// Every noise level and gate of the filter. `Default` is pdr's; [`EkfSettings::thesis`]
/// the thesis filter.
/// Which filter runs: the quaternion-state EKF (the thesis) or the orientation-deviation
/// EKF ([`super::mekf`], pdr's default).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FilterKind {
    Quaternion,
    Deviation,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EkfSettings {
    /// The filter.
    pub filter: FilterKind,
    /// Gyroscope noise σ_ω, rad/s per axis and sample (process noise).
    pub gyro_noise: f64,
    /// Orientation random walk beyond the white gyroscope noise (bias instability, scale
    /// errors), rad/√s; it sets how fast the filter trusts new magnetometer headings
    /// (deviation filter only; 0 = none).
    pub drift_noise: f64,
    /// Accelerometer noise σ_a, m/s² per axis; covers the walker's own accelerations.
    pub acc_noise: f64,
    /// Noise of the unit field direction σ_m (dimensionless, ≈ rad).
    pub mag_noise: f64,
    /// Gravity, m/s².
    pub gravity: f64,
    /// Accelerometer update only when `| |a| − g | <` this, m/s².
    pub acc_gate: f64,
    /// Magnetometer update only when `| |m| − B | <` this fraction of the reference B.
    pub mag_norm_gate: f64,
    /// ... and when the dip differs from the reference dip by less than this, degrees.
    pub mag_dip_gate_deg: f64,
    /// Use only the horizontal direction of the field (heading-only update).
    pub heading_only_mag: bool,
    /// Skip a magnetometer update whose innovation's Mahalanobis distance² exceeds this
    /// (χ²; 16.3 ≈ 99.9 % for 3 dof, 10.8 for the 1-dof heading); 0 = no innovation gate.
    pub mag_innovation_gate: f64,
    /// Track the field reference (magnitude, dip) with this time constant, s; 0 keeps
    /// the initial reference.
    pub field_tracking_s: f64,
    /// Soft gating: the magnetometer noise variance grows by `(Δ|m|/(soft·B))²`, so a field
    /// that differs from the reference counts less (0: no inflation).
    pub mag_soft_norm: f64,
    /// ... and by `(Δdip/soft)²`, degrees.
    pub mag_soft_dip_deg: f64,
    /// ... and by `(σ_B/soft)²`, σ_B the std of |m| over the last second, µT: a field that
    /// changes as the walker moves is disturbed (a quasi-static field test; deviation
    /// filter only).
    pub mag_soft_stability_ut: f64,
    /// ... and by `(ψ/soft)²`, ψ the heading innovation, degrees: a heading far from the
    /// gyroscope-propagated one counts less (a soft version of the innovation gate;
    /// deviation filter only).
    pub mag_soft_innovation_deg: f64,
    /// Initial attitude from the accelerometer and magnetometer averaged over this long, s.
    pub init_window_s: f64,
    /// Initial standard deviation of each quaternion component.
    pub init_sd: f64,
    /// Learn the gyroscope's bias while the phone is still (every axis steady within
    /// 0.035 rad/s and |a| within 0.2 m/s² over 1 s, the mean rate under 0.15 rad/s) and
    /// subtract it.
    pub still_gyro_bias: bool,
    /// Learn it too while the walker stands holding the phone in a swaying hand (8 s without
    /// walking, every axis within 0.3 rad/s and |a| within 0.4 m/s² per second, a mean
    /// rate under 0.12 rad/s that gravity did not follow).
    pub standing_gyro_bias: bool,
    /// A field that differs from the reference beyond the gates for this long, its
    /// magnitude steady over the last 10 s (sd under 15 %), becomes the reference, and the heading is let go
    /// to follow it (a phone that recalibrates its magnetometer while a recording starts,
    /// as the figure-eight waving at the start of the IPIN logfiles makes Android do),
    /// deviation filter only, s; 0: never.
    pub field_reset_s: f64,
    /// The gyroscope's bias as a state of the filter (deviation filter only): its initial
    /// sd, rad/s per axis; 0: no bias state. Gravity makes the horizontal part observable,
    /// the magnetometer the vertical part.
    pub gyro_bias_sd: f64,
    /// ... and its random walk, rad/s per √s.
    pub gyro_bias_walk: f64,
    /// The share of the accelerometer's correction the bias state takes (1: the Kalman
    /// gain). A walker's accelerations are coloured noise (periodic at the step rate)
    /// that the white `acc_noise` model over-trusts, and the bias integrates what it is
    /// taught; a share of 0.3 halves what the bias state costs on clean walks (ILC,
    /// IPIN) and learns an injected bias as well.
    pub gyro_bias_acc_gain: f64,
    /// Without a bias state (`gyro_bias_sd` 0, deviation filter only): a second filter with
    /// one (the `uncalibrated` preset's) runs alongside, and its attitude is the one given
    /// while it has found a bias of more than this, rad/s (beyond what rest and standing
    /// taught), learnt to an sd of a quarter of it; back to the filter without once it is
    /// under half. 0: no second filter.
    pub gyro_bias_switch: f64,
    /// Batch runs (the recording read whole) smooth the attitude, the heading most: the
    /// filter also runs backward in time and the two estimates are combined by their
    /// covariances ([`super::smooth`]; deviation filter with a magnetometer only). The streaming
    /// tracker and `pdr live` cannot look ahead and give the forward filter's; `pdr track`
    /// and `pdr attitude` read the recording whole while this is on, up to
    /// [`crate::io::stream::WHOLE_MAX_BYTES`] on disk (false, or larger: they stream in
    /// bounded memory).
    pub smooth_heading: bool,
}

impl Default for EkfSettings {
    /// pdr's filter. The values were chosen on the six shipped Inria walks (see README):
    /// σ_a = 1.5 m/s² covers a walker's own accelerations, so the accelerometer is used
    /// almost always (gate 5 m/s²) but gently; the magnetometer sets the heading only, with
    /// σ = 0.15 rad inflated while |m| changes (σ_B over 1 s, soft 0.5 µT), and the heading
    /// random walk of 0.005 rad/√s makes the filter follow the magnetometer with a time
    /// constant of tens of seconds, which averages out local disturbances.
    fn default() -> Self {
        EkfSettings {
            filter: FilterKind::Deviation,
            gyro_noise: 0.01,
            drift_noise: 0.005,
            acc_noise: 1.5,
            mag_noise: 0.15,
            gravity: 9.81,
            acc_gate: 5.0,
            mag_norm_gate: 0.5,
            mag_dip_gate_deg: 30.0,
            heading_only_mag: true,
            mag_innovation_gate: 0.0,
            field_tracking_s: 30.0,
            mag_soft_norm: 0.0,
            mag_soft_dip_deg: 0.0,
            mag_soft_stability_ut: 0.5,
            mag_soft_innovation_deg: 0.0,
            init_window_s: 0.5,
            init_sd: 0.3,
            still_gyro_bias: true,
            standing_gyro_bias: true,
            field_reset_s: 30.0,
            gyro_bias_sd: 0.0,
            gyro_bias_walk: 0.0,
            gyro_bias_acc_gain: 0.3,
            gyro_bias_switch: 0.06,
            smooth_heading: true,
        }
    }
}

impl EkfSettings {
    /// The thesis filter: Kok et al.'s EKF with quaternion states, full 3-D magnetometer
    /// update, magnitude gates only, the initial field as the reference.
    pub fn thesis() -> Self {
        EkfSettings {
            filter: FilterKind::Quaternion,
            gyro_noise: 0.01,
            drift_noise: 0.0,
            acc_noise: 0.5,
            mag_noise: 0.1,
            gravity: 9.81,
            acc_gate: 1.0,
            mag_norm_gate: 0.2,
            mag_dip_gate_deg: 180.0,
            heading_only_mag: false,
            mag_innovation_gate: 0.0,
            field_tracking_s: 0.0,
            mag_soft_norm: 0.0,
            mag_soft_dip_deg: 0.0,
            mag_soft_stability_ut: 0.0,
            mag_soft_innovation_deg: 0.0,
            init_window_s: 0.5,
            init_sd: 0.1,
            still_gyro_bias: false,
            standing_gyro_bias: false,
            field_reset_s: 0.0,
            gyro_bias_sd: 0.0,
            gyro_bias_walk: 0.0,
            gyro_bias_acc_gain: 1.0,
            gyro_bias_switch: 0.06,
            // The thesis's filter runs forward only.
            smooth_heading: false,
        }
    }

    /// pdr's filter with the gyroscope's bias as a state (initial sd 0.05 rad/s, random
    /// walk 1e-5 rad/s/√s), for phones whose gyroscope the platform does not calibrate:
    /// it learns a bias while walking, through gravity and the magnetometer, from the
    /// first sample. On the six Inria walks with 0.05 rad/s added to every axis the mean
    /// angle error is 7.34° (7.43° clean; the default, which takes this filter's attitude
    /// only once it has found a bias (`gyro_bias_switch`), 7.85°, 7.29° clean; without
    /// that, 35.1°); on calibrated phones indoors it costs (ILC site1 filter mean 3.15 m
    /// against 2.86, docs/results.md).
    pub fn uncalibrated() -> Self {
        Self::uncalibrated_from(&Self::default())
    }

    /// These settings with the `uncalibrated` preset's bias state (and no second filter).
    pub fn uncalibrated_from(s: &EkfSettings) -> Self {
        EkfSettings {
            gyro_bias_sd: 0.05,
            gyro_bias_walk: 1e-5,
            gyro_bias_switch: 0.06,
            ..s.clone()
        }
    }

    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "default" | "pdr" => Ok(Self::default()),
            "thesis" => Ok(Self::thesis()),
            "uncalibrated" => Ok(Self::uncalibrated()),
            _ => Err(Error::Settings(format!(
                "unknown attitude preset '{name}'; use default, uncalibrated or thesis"
            ))),
        }
    }

    /// The magnetometer gates (Michel et al. 2018): `None` when the field's magnitude or
    /// dip is too far from the reference (hard gates), else the factor the measurement
    /// variance grows by (soft gates: magnitude, dip, and `stability_ut`, the std of |m|
    /// over the last second when known).
    pub(crate) fn mag_gates(
        &self,
        field: FieldRef,
        norm: f64,
        dip: f64,
        stability_ut: Option<f64>,
    ) -> Option<f64> {
        let dnorm = norm - field.magnitude;
        let ddip = dip - field.dip;
        if dnorm.abs() >= self.mag_norm_gate * field.magnitude
            || ddip.abs() >= self.mag_dip_gate_deg.to_radians()
        {
            return None;
        }
        let mut inflate = 1.0;
        if self.mag_soft_norm > 0.0 {
            inflate += (dnorm / (self.mag_soft_norm * field.magnitude)).powi(2);
        }
        if self.mag_soft_dip_deg > 0.0 {
            inflate += (ddip.to_degrees() / self.mag_soft_dip_deg).powi(2);
        }
        if let Some(sd) = stability_ut
            && self.mag_soft_stability_ut > 0.0
        {
            inflate += (sd / self.mag_soft_stability_ut).powi(2);
        }
        Some(inflate)
    }

    pub(crate) fn check(&self) -> Result<()> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !(self.drift_noise >= 0.0
            && pos(self.gyro_noise)
            && pos(self.acc_noise)
            && pos(self.mag_noise)
            && pos(self.gravity)
            && pos(self.acc_gate)
            && pos(self.mag_norm_gate)
            && pos(self.mag_dip_gate_deg)
            && pos(self.init_window_s)
            && pos(self.init_sd))
        {
            return Err(Error::Settings(
                "attitude settings: noises, gates, gravity and init_* must be positive".into(),
            ));
        }
        Ok(())
    }
}

/// The local magnetic field reference: magnitude (µT) and dip (rad, positive down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldRef {
    pub magnitude: f64,
    pub dip: f64,
}

/// Counts of what the filter did, for reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct EkfStats {
    pub gyro_updates: u64,
    pub acc_updates: u64,
    pub acc_gated: u64,
    pub mag_updates: u64,
    /// Rejected by the magnitude or dip gate.
    pub mag_gated: u64,
    /// Rejected by the innovation gate (disagrees with the gyroscope heading).
    pub mag_rejected: u64,
    /// The heading is relative to the start (six-axis: no magnetometer yet).
    pub relative_heading: bool,
    /// Started six-axis, then a magnetometer sample turned the heading to magnetic north.
    pub mag_aligned: bool,
    /// Times the bias-learning second filter's attitude was taken (`gyro_bias_switch`).
    pub bias_switches: u64,
}

/// The filter. Feed samples in time order with [`AttitudeEkf::gyro`], [`AttitudeEkf::acc`]
/// and [`AttitudeEkf::mag`]; read [`AttitudeEkf::attitude`] after any of them.
#[derive(Clone, Debug)]
pub struct AttitudeEkf {
    q: Vector4<f64>,
    p: Matrix4<f64>,
    /// Initialisation, clocks, gates and the field reference (shared with the other filter).
    core: Core,
}

impl AttitudeEkf {
    pub fn new(settings: EkfSettings) -> Result<Self> {
        let core = Core::new(settings.clone())?;
        Ok(AttitudeEkf {
            q: Vector4::new(1.0, 0.0, 0.0, 0.0),
            p: Matrix4::identity() * settings.init_sd.powi(2),
            core,
        })
    }

    /// Starts from a known attitude and field instead of the initial averaging.
    pub fn with_initial(mut self, q: UnitQuaternion<f64>, field: FieldRef) -> Self {
        self.q = quat::from_unit(&q);
        self.core.start_with(field);
        self
    }

    /// The current estimate; `None` until initialised.
    pub fn attitude(&self) -> Option<UnitQuaternion<f64>> {
        self.core.initialised().then(|| quat::to_unit(&self.q))
    }

    pub fn field(&self) -> FieldRef {
        self.core.field
    }

    /// Says that no magnetometer samples will come: the filter starts from gravity alone
    /// (heading relative to the start) as soon as its averaging window is full, instead of
    /// waiting for a field sample. Without this call it waits [`super::init::MAG_WAIT_S`]
    /// past the window, then does the same; a magnetometer sample that comes later turns
    /// the heading to magnetic north once.
    pub fn six_axis(&mut self) {
        self.core.six_axis();
    }

    pub fn stats(&self) -> EkfStats {
        self.core.stats
    }

    pub fn covariance(&self) -> &Matrix4<f64> {
        &self.p
    }

    /// A gyroscope sample (rad/s, bias removed): the time update.
    pub fn gyro(&mut self, t: f64, w: [f64; 3]) {
        let w = self.core.unbias(t, w);
        let Some(dt) = self.core.gyro_dt(t) else {
            return;
        };
        let half = 0.5 * dt;
        let w = Vector3::new(w[0], w[1], w[2]);
        let dq = quat::exp(&(half * w));
        let f = quat::right(&dq);
        let l = quat::left(&self.q);
        let g: Matrix4x3<f64> = half * l.fixed_view::<4, 3>(0, 1).into_owned();
        self.q = f * self.q;
        self.p = f * self.p * f.transpose()
            + g * g.transpose() * (self.core.s.gyro_noise * self.core.s.gyro_noise);
        self.normalise();
    }

    /// An accelerometer sample (m/s², with gravity).
    pub fn acc(&mut self, t: f64, a: [f64; 3]) {
        let a = Vector3::new(a[0], a[1], a[2]);
        self.core.note_acc(t, &a);
        if self.initialising(t, Some(a), None) {
            return;
        }
        if !self.core.acc_passes(&a) {
            return;
        }
        let up = Vector3::new(0.0, 0.0, self.core.s.gravity);
        let (h, j) = quat::to_body_with_jacobian(&self.q, &up);
        let r = Matrix3::identity() * self.core.s.acc_noise.powi(2);
        if self.update(&(a - h), &j, &r, None) {
            self.core.stats.acc_updates += 1;
        }
    }

    /// A magnetometer sample (µT, calibrated).
    pub fn mag(&mut self, t: f64, m: [f64; 3]) {
        let m = Vector3::new(m[0], m[1], m[2]);
        if self.initialising(t, None, Some(m)) || self.core.align_heading(&m, &mut self.q) {
            return;
        }
        let norm = m.norm();
        if norm <= 0.0 {
            return;
        }
        let (dt, _) = self.core.mag_sample(t, norm);
        let r_nb = quat::rotation(&self.q);
        let m_n = r_nb * m;
        let dip = (-m_n[2] / norm).clamp(-1.0, 1.0).asin();
        let f = self.core.field;
        let Some(inflate) = self.core.s.mag_gates(f, norm, dip, None) else {
            self.core.stats.mag_gated += 1;
            return;
        };
        let (y, reference) = if self.core.s.heading_only_mag {
            // The horizontal direction of the field, seen in the body frame through the
            // current tilt; the reference is magnetic north.
            let horiz = Vector3::new(m_n[0], m_n[1], 0.0);
            let Some(hd) = horiz.try_normalize(1e-6) else {
                return;
            };
            (r_nb.transpose() * hd, Vector3::new(0.0, 1.0, 0.0))
        } else {
            (m / norm, Vector3::new(0.0, f.dip.cos(), -f.dip.sin()))
        };
        let (h, j) = quat::to_body_with_jacobian(&self.q, &reference);
        let r = Matrix3::identity() * (self.core.s.mag_noise.powi(2) * inflate);
        let gate =
            (self.core.s.mag_innovation_gate > 0.0).then_some(self.core.s.mag_innovation_gate);
        if self.update(&(y - h), &j, &r, gate) {
            self.core.stats.mag_updates += 1;
            self.core.track_field(norm, dip, dt);
        } else {
            self.core.stats.mag_rejected += 1;
        }
    }

    /// The EKF measurement update; `false` when the innovation gate refused it.
    fn update(
        &mut self,
        innovation: &Vector3<f64>,
        h: &nalgebra::Matrix3x4<f64>,
        r: &Matrix3<f64>,
        gate: Option<f64>,
    ) -> bool {
        let ph = self.p * h.transpose();
        let s = h * ph + r;
        let Some(s_inv) = s.try_inverse() else {
            return false;
        };
        if let Some(g) = gate
            && (innovation.transpose() * s_inv * innovation)[0] > g
        {
            return false;
        }
        let k = ph * s_inv;
        self.q += k * innovation;
        self.p -= k * s * k.transpose();
        self.normalise();
        true
    }

    /// Eq. 3-28: back to the unit sphere, with the covariance through the normalisation.
    fn normalise(&mut self) {
        let n2 = self.q.norm_squared();
        let n = n2.sqrt();
        let j = (Matrix4::identity() * n2 - self.q * self.q.transpose()) / (n2 * n);
        self.q /= n;
        self.p = j * self.p * j.transpose();
        // Keep P symmetric against round-off.
        self.p = 0.5 * (self.p + self.p.transpose());
        // The normalisation removes the radial direction; a small floor keeps S invertible.
        self.p += Matrix4::identity() * 1e-12;
    }

    /// Collects the initial averages; `true` while still initialising.
    /// Feeds the initial averaging; `true` while it lasts (the sample is used up).
    fn initialising(&mut self, t: f64, a: Option<Vector3<f64>>, m: Option<Vector3<f64>>) -> bool {
        self.core.initialising(t, a, m, &mut self.q)
    }
}
