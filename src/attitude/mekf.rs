//! pdr's default attitude filter: the EKF with orientation deviation states (Kok, Hol &
//! Schön 2017, §4.3.2), streaming like [`super::ekf`] and sharing its settings.
//!
//! The attitude is `q = exp_q(η/2) ⊙ q̃`, with `q̃` the linearisation point (a unit
//! quaternion, body → ENU) and `η` a small rotation vector in the earth frame with
//! covariance `P` (3×3). Why not quaternion states: a 4-state filter lets an
//! accelerometer update leak into the heading through the linearisation and the
//! correlations of `P`, and with a weak magnetometer (indoors) nothing takes it back; here
//! the heading is `η_z`, which gravity does not observe at all (`H_a = R̃ᵀ[g×]` has a zero
//! third column).
//!
//! - Time update per gyroscope sample: `q̃ ← q̃ ⊙ exp_q(T/2 · ω)`,
//!   `P ← P + T² R̃ Σ_ω R̃ᵀ` (the deviation lives in the earth frame, so it does not rotate).
//! - Accelerometer: `y_a = R̃ᵀ(I − [η×]) g⁺`, so `H = R̃ᵀ[g⁺×]`, gated on `| |a| − g |`.
//! - Magnetometer, heading only: the field rotated into the earth frame by `q̃` has a
//!   horizontal direction at angle `ψ = atan2(m_E, m_N)` from north; that is a direct
//!   measurement of `η_z` (`H = [0 0 1]`) with noise `mag_noise` (rad), inflated when the
//!   field's magnitude or dip differ from the tracked reference (soft gates), skipped
//!   beyond the hard gates or, when set, an innovation gate. With the full 3-D option the
//!   update is `y_m/|y_m| = R̃ᵀ(I − [η×]) m̂ⁿ`, `H = R̃ᵀ[m̂ⁿ×]`.
//! - Reset after each update: `q̃ ← exp_q(η̂/2) ⊙ q̃`, `η̂ ← 0` (P kept, first order).

use nalgebra::{Matrix3, RowVector3, SMatrix, UnitQuaternion, Vector3, Vector4};

use super::core::Core;
use super::ekf::{EkfSettings, EkfStats, FieldRef};
use super::quat;
use crate::error::Result;

use crate::math::skew;

/// The bias the second filter found (`gyro_bias_switch`) must hold this long before its
/// attitude is given, s: on the ILC site1 traces (calibrated gyroscopes) the bias state
/// overshoots for a few seconds while the heading and the field reference settle.
const SWITCH_HOLD_S: f64 = 5.0;

#[derive(Clone, Debug)]
pub struct DeviationEkf {
    q: Vector4<f64>,
    p: Matrix3<f64>,
    /// With a bias state: the bias estimate (rad/s, body), the covariance between the
    /// deviation and the bias, and the bias's own (all zero without: the filter is then
    /// the 3-state one exactly).
    b: Vector3<f64>,
    p_eb: Matrix3<f64>,
    p_bb: Matrix3<f64>,
    bias_state: bool,
    /// The share of the current update's correction the bias takes.
    bias_share: f64,
    /// The filter with a bias state that runs alongside (`gyro_bias_switch`), and whether
    /// its attitude is the one given.
    learner: Option<Box<DeviationEkf>>,
    switched: bool,
    /// Since when the learner's bias has been over the threshold.
    found_since: Option<f64>,
    /// Initialisation, clocks, gates and the field reference (shared with the other filter).
    core: Core,
}

impl DeviationEkf {
    pub fn new(settings: EkfSettings) -> Result<Self> {
        let core = Core::new(settings.clone())?;
        let sd = settings.init_sd;
        Ok(DeviationEkf {
            q: Vector4::new(1.0, 0.0, 0.0, 0.0),
            // The initial heading comes from one field sample average: as uncertain as a
            // disturbed field can make it.
            p: Matrix3::from_diagonal(&Vector3::new(sd * sd, sd * sd, 1.0)),
            b: Vector3::zeros(),
            p_eb: Matrix3::zeros(),
            p_bb: Matrix3::identity() * settings.gyro_bias_sd.powi(2),
            bias_state: settings.gyro_bias_sd > 0.0,
            bias_share: 1.0,
            learner: (settings.gyro_bias_switch > 0.0 && settings.gyro_bias_sd <= 0.0)
                .then(|| DeviationEkf::new(EkfSettings::uncalibrated_from(&settings)).map(Box::new))
                .transpose()?,
            switched: false,
            found_since: None,
            core,
        })
    }

    /// Starts from a known attitude and field instead of the initial averaging.
    pub fn with_initial(mut self, q: UnitQuaternion<f64>, field: FieldRef) -> Self {
        self.q = quat::from_unit(&q);
        self.core.start_with(field);
        self.learner = self.learner.map(|l| Box::new(l.with_initial(q, field)));
        self
    }

    pub fn attitude(&self) -> Option<UnitQuaternion<f64>> {
        match &self.learner {
            Some(l) if self.switched => l.attitude(),
            _ => self.core.initialised().then(|| quat::to_unit(&self.q)),
        }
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
        if let Some(l) = &mut self.learner {
            l.six_axis();
        }
    }

    pub fn stats(&self) -> EkfStats {
        self.core.stats
    }

    /// The covariance of the orientation deviation given (rad², earth frame: its z term is
    /// the heading's), of the bias-learning filter while its attitude is the one given.
    pub fn deviation_cov(&self) -> Matrix3<f64> {
        match &self.learner {
            Some(l) if self.switched => l.deviation_cov(),
            _ => self.p,
        }
    }

    /// The whole gyroscope bias the given attitude assumes (rad/s, body axes): what rest
    /// and standing taught plus the bias state's estimate.
    pub fn total_gyro_bias(&self) -> Vector3<f64> {
        match &self.learner {
            Some(l) if self.switched => l.total_gyro_bias(),
            _ => {
                self.core.bias
                    + if self.bias_state {
                        self.b
                    } else {
                        Vector3::zeros()
                    }
            }
        }
    }

    /// With a bias state: its estimate (rad/s, body axes, beyond the bias learnt at rest)
    /// and its sd per axis.
    pub fn gyro_bias(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.bias_state
            .then(|| (self.b, self.p_bb.diagonal().map(|v| v.max(0.0).sqrt())))
    }

    /// Whether the bias state has found a bias that matters: over `threshold` (rad/s) with
    /// an sd under a quarter of it; once found, until it is under half the threshold.
    fn bias_found(&self, threshold: f64, found: bool) -> bool {
        let Some((b, sd)) = self.gyro_bias() else {
            return false;
        };
        let b = b.norm();
        if found {
            b > 0.5 * threshold
        } else {
            b > threshold && sd.norm() < 0.25 * threshold
        }
    }

    pub fn gyro(&mut self, t: f64, w: [f64; 3]) {
        if let Some(l) = &mut self.learner {
            l.gyro(t, w);
            let found = l.bias_found(self.core.s.gyro_bias_switch, self.switched);
            if found {
                let since = *self.found_since.get_or_insert(t);
                if !self.switched && t - since >= SWITCH_HOLD_S {
                    self.switched = true;
                    self.core.stats.bias_switches += 1;
                }
            } else {
                self.found_since = None;
                self.switched = false;
            }
        }
        let w = self.core.unbias(t, w);
        let Some(dt) = self.core.gyro_dt(t) else {
            return;
        };
        let w = Vector3::new(w[0], w[1], w[2]);
        if self.bias_state {
            // F = [[I, −T R̃], [0, I]]: a bias error turns the estimate in the earth frame.
            let tr = quat::rotation(&self.q) * dt;
            let cross = tr * self.p_eb.transpose();
            self.p += -cross - cross.transpose() + tr * self.p_bb * tr.transpose();
            self.p_eb -= tr * self.p_bb;
            self.p_bb += Matrix3::identity() * (self.core.s.gyro_bias_walk.powi(2) * dt);
        }
        let w = if self.bias_state { w - self.b } else { w };
        let dq = quat::exp(&(0.5 * dt * w));
        self.q = quat::right(&dq) * self.q;
        self.q /= self.q.norm();
        // Isotropic gyroscope noise stays isotropic in the earth frame: R Σ Rᵀ = σ² I.
        let var = (self.core.s.gyro_noise * dt).powi(2);
        self.p += Matrix3::identity() * var;
        // The drift that matters is the heading's: the accelerometer bounds the tilt.
        self.p[(2, 2)] += self.core.s.drift_noise.powi(2) * dt;
    }

    pub fn acc(&mut self, t: f64, a: [f64; 3]) {
        if let Some(l) = &mut self.learner {
            l.acc(t, a);
        }
        let a = Vector3::new(a[0], a[1], a[2]);
        self.core.note_acc(t, &a);
        if self.initialising(t, Some(a), None) {
            return;
        }
        if !self.core.acc_passes(&a) {
            return;
        }
        let g = Vector3::new(0.0, 0.0, self.core.s.gravity);
        let rt = quat::rotation(&self.q).transpose();
        let h = rt * g;
        let hm = rt * skew(&g);
        let r = Matrix3::identity() * self.core.s.acc_noise.powi(2);
        self.bias_share = self.core.s.gyro_bias_acc_gain;
        self.update3(&(a - h), &hm, &r);
        self.bias_share = 1.0;
        self.core.stats.acc_updates += 1;
    }

    pub fn mag(&mut self, t: f64, m: [f64; 3]) {
        if let Some(l) = &mut self.learner {
            l.mag(t, m);
        }
        let m = Vector3::new(m[0], m[1], m[2]);
        if self.initialising(t, None, Some(m)) {
            return;
        }
        if self.core.align_heading(&m, &mut self.q) {
            // The heading is now the magnetometer's, as uncertain as one sample.
            self.p[(2, 2)] = self.core.s.mag_noise.powi(2);
            return;
        }
        let norm = m.norm();
        if norm <= 0.0 {
            return;
        }
        let (dt, stability) = self.core.mag_sample(t, norm);
        let r_nb = quat::rotation(&self.q);
        let m_n = r_nb * m;
        let dip = (-m_n[2] / norm).clamp(-1.0, 1.0).asin();
        let f = self.core.field;
        let gates = self.core.s.mag_gates(f, norm, dip, stability);
        if let Some(field) = self.core.gated(t, gates.is_none(), norm, dip) {
            self.core.field = field;
            self.p[(2, 2)] = self.p[(2, 2)].max(1.0);
        }
        let Some(inflate) = gates else {
            self.core.stats.mag_gated += 1;
            return;
        };
        let var = self.core.s.mag_noise.powi(2) * inflate;
        let accepted = if self.core.s.heading_only_mag {
            if m_n[0].hypot(m_n[1]) < 1e-6 * norm {
                return;
            }
            let innovation = m_n[0].atan2(m_n[1]);
            let si = self.core.s.mag_soft_innovation_deg;
            let var = if si > 0.0 {
                var * (1.0 + (innovation.to_degrees() / si).powi(2))
            } else {
                var
            };
            self.update_heading(innovation, var)
        } else {
            let mref = Vector3::new(0.0, f.dip.cos(), -f.dip.sin());
            let rt = r_nb.transpose();
            let h = rt * mref;
            let hm = rt * skew(&mref);
            let r = Matrix3::identity() * var;
            self.gated_update3(&(m / norm - h), &hm, &r)
        };
        if accepted {
            self.core.stats.mag_updates += 1;
            self.core.track_field(norm, dip, dt);
        } else {
            self.core.stats.mag_rejected += 1;
        }
    }

    /// Scalar update of the heading deviation η_z.
    fn update_heading(&mut self, innovation: f64, var: f64) -> bool {
        let s = self.p[(2, 2)] + var;
        let g = self.core.s.mag_innovation_gate;
        if g > 0.0 && innovation * innovation / s > g {
            return false;
        }
        let k = self.p.column(2) / s;
        let eta = k * innovation;
        if self.bias_state {
            let kb: Vector3<f64> = self.p_eb.row(2).transpose() / s;
            self.b += kb * innovation;
            self.p_eb -= k * kb.transpose() * s;
            self.p_bb -= kb * kb.transpose() * s;
        }
        let hrow = RowVector3::new(0.0, 0.0, 1.0);
        self.p -= k * (hrow * self.p);
        self.reset(&eta);
        true
    }

    fn gated_update3(&mut self, nu: &Vector3<f64>, h: &Matrix3<f64>, r: &Matrix3<f64>) -> bool {
        let s = h * self.p * h.transpose() + r;
        let Some(s_inv) = s.try_inverse() else {
            return false;
        };
        let g = self.core.s.mag_innovation_gate;
        if g > 0.0 && (nu.transpose() * s_inv * nu)[0] > g {
            return false;
        }
        self.apply3(nu, h, &s, &s_inv);
        true
    }

    fn update3(&mut self, nu: &Vector3<f64>, h: &Matrix3<f64>, r: &Matrix3<f64>) {
        let s = h * self.p * h.transpose() + r;
        if let Some(s_inv) = s.try_inverse() {
            self.apply3(nu, h, &s, &s_inv);
        }
    }

    fn apply3(
        &mut self,
        nu: &Vector3<f64>,
        h: &Matrix3<f64>,
        s: &Matrix3<f64>,
        s_inv: &Matrix3<f64>,
    ) {
        let k: SMatrix<f64, 3, 3> = self.p * h.transpose() * s_inv;
        let eta = k * nu;
        if self.bias_state {
            let kb = self.p_eb.transpose() * h.transpose() * s_inv;
            // A share α of the gain (Joseph form: P_bb −= (2α − α²) K_b S K_bᵀ).
            let a = self.bias_share;
            self.b += kb * nu * a;
            self.p_eb -= k * s * kb.transpose();
            self.p_bb -= kb * s * kb.transpose() * (2.0 * a - a * a);
            self.p_bb = 0.5 * (self.p_bb + self.p_bb.transpose());
        }
        self.p -= k * s * k.transpose();
        self.p = 0.5 * (self.p + self.p.transpose());
        self.reset(&eta);
    }

    /// Moves the linearisation point by the estimated deviation.
    fn reset(&mut self, eta: &Vector3<f64>) {
        let dq = quat::exp(&(0.5 * eta));
        self.q = quat::left(&dq) * self.q;
        self.q /= self.q.norm();
    }

    /// Feeds the initial averaging; `true` while it lasts (the sample is used up).
    fn initialising(&mut self, t: f64, a: Option<Vector3<f64>>, m: Option<Vector3<f64>>) -> bool {
        self.core.initialising(t, a, m, &mut self.q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::ekf::{AttitudeEkf, EkfSettings};
    use crate::attitude::run::Filter;

    const DIP: f64 = 58.0;
    const B: f64 = 42.0;

    fn field() -> FieldRef {
        tests_field()
    }

    pub(super) fn tests_field() -> FieldRef {
        FieldRef {
            magnitude: B,
            dip: DIP.to_radians(),
        }
    }

    fn filters(q0: UnitQuaternion<f64>) -> Vec<(&'static str, Filter)> {
        vec![
            (
                "quaternion",
                Filter::Quaternion(Box::new(
                    AttitudeEkf::new(EkfSettings::thesis())
                        .unwrap()
                        .with_initial(q0, field()),
                )),
            ),
            (
                "deviation",
                Filter::Deviation(Box::new(
                    DeviationEkf::new(EkfSettings::default())
                        .unwrap()
                        .with_initial(q0, field()),
                )),
            ),
        ]
    }

    /// What a still phone with attitude `q` measures.
    fn still(q: &UnitQuaternion<f64>) -> ([f64; 3], [f64; 3]) {
        let g = q.inverse() * Vector3::new(0.0, 0.0, 9.81);
        let d = DIP.to_radians();
        let m = q.inverse() * Vector3::new(0.0, B * d.cos(), -B * d.sin());
        ([g[0], g[1], g[2]], [m[0], m[1], m[2]])
    }

    /// A phone whose magnetometer reads 90 µT in a wrong direction for its first 5 s (an
    /// offset Android has not yet calibrated away), then the true 42 µT field: after
    /// `field_reset_s` of refused samples the new field is the reference and the heading
    /// follows it to north; without the reset the filter never looks at it again.
    #[test]
    fn a_field_that_changes_for_good_becomes_the_reference() {
        let q = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.7);
        let (g, m) = still(&q);
        // The first field: 90 µT turned 150° about the vertical (the true one is over 50 %
        // off it: refused).
        let turn = UnitQuaternion::from_euler_angles(0.0, 0.0, 150f64.to_radians());
        let wrong = q.inverse() * (turn * (q * Vector3::from(m))) * (90.0 / B);
        for (reset, expect_north) in [(30.0, true), (0.0, false)] {
            let s = EkfSettings {
                field_reset_s: reset,
                ..EkfSettings::default()
            };
            let mut f = DeviationEkf::new(s).unwrap();
            for i in 0..(100 * 90) {
                let t = i as f64 * 0.01;
                f.gyro(t, [0.0; 3]);
                f.acc(t, g);
                let mm = if t < 5.0 {
                    [wrong[0], wrong[1], wrong[2]]
                } else {
                    m
                };
                f.mag(t, mm);
            }
            let yaw = quat::yaw_between(&f.attitude().unwrap(), &q).to_degrees();
            if expect_north {
                assert!(yaw < 2.0, "reset: {yaw}° from north");
                assert!((f.field().magnitude - B).abs() < 2.0, "{:?}", f.field());
            } else {
                assert!(yaw > 100.0, "no reset: {yaw}°");
            }
        }
    }

    #[test]
    fn constant_rotation_matches_the_closed_form() {
        let q0 = UnitQuaternion::from_euler_angles(0.2, -0.4, 1.0);
        for axis in 0..3 {
            let mut w = [0.0; 3];
            w[axis] = 0.7;
            for (name, mut f) in filters(q0) {
                // 10 s at 200 Hz, gyroscope only.
                for i in 0..=2000 {
                    f.gyro(i as f64 * 0.005, w);
                }
                let expect = q0 * UnitQuaternion::from_scaled_axis(Vector3::from(w) * 10.0);
                let err = quat::angle_between(&f.attitude().unwrap(), &expect);
                assert!(err < 1e-6, "{name}, axis {axis}: {err} rad");
            }
        }
    }

    #[test]
    fn a_still_phone_converges_to_gravity_and_north() {
        let truth = UnitQuaternion::from_euler_angles(0.3, -0.2, 2.0);
        // Start 25° off in heading and 8° in tilt.
        let wrong = UnitQuaternion::from_euler_angles(0.0, 0.14, 0.44) * truth;
        let (a, m) = still(&truth);
        for (name, mut f) in filters(wrong) {
            for i in 0..(200 * 120) {
                let t = i as f64 * 0.005;
                f.gyro(t, [0.0; 3]);
                f.acc(t, a);
                if i % 4 == 0 {
                    f.mag(t, m);
                }
            }
            let est = f.attitude().unwrap();
            let err = quat::angle_between(&est, &truth).to_degrees();
            assert!(err < 0.5, "{name}: {err}° after 120 s");
        }
    }

    #[test]
    fn the_gates_reject_a_magnetic_disturbance() {
        let truth = UnitQuaternion::from_euler_angles(0.1, 0.2, -0.5);
        let (a, m) = still(&truth);
        // A steel door: twice the field, turned 60° about Up, for 20 s.
        let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 60f64.to_radians());
        let md = truth.inverse() * (rot * (truth * Vector3::from(m))) * 2.0;
        for (name, mut f) in filters(truth) {
            for i in 0..(200 * 30) {
                let t = i as f64 * 0.005;
                f.gyro(t, [0.0; 3]);
                f.acc(t, a);
                if i % 4 == 0 {
                    let mm = if (5.0..25.0).contains(&t) {
                        [md[0], md[1], md[2]]
                    } else {
                        m
                    };
                    f.mag(t, mm);
                }
            }
            let est = f.attitude().unwrap();
            let yaw = quat::yaw_between(&est, &truth).to_degrees();
            assert!(yaw < 0.5, "{name}: heading moved {yaw}°");
            assert!(f.stats().mag_gated >= 900, "{name}: {:?}", f.stats());
        }
    }

    #[test]
    fn initial_attitude_from_still_samples() {
        let truth = UnitQuaternion::from_euler_angles(-0.3, 0.25, 2.5);
        let (a, m) = still(&truth);
        let mut f = Filter::new(&EkfSettings::default()).unwrap();
        let mut t = 0.0;
        while f.attitude().is_none() && t < 2.0 {
            f.acc(t, a);
            f.mag(t, m);
            f.gyro(t, [0.0; 3]);
            t += 0.005;
        }
        let err = quat::angle_between(&f.attitude().unwrap(), &truth).to_degrees();
        assert!(err < 1e-4, "{err}°");
        assert!((0.45..0.6).contains(&t), "initialised after {t} s");
    }
}

#[cfg(test)]
mod six_axis_tests {
    use super::*;
    const DIP: f64 = 58.0;
    const B: f64 = 42.0;
    use crate::attitude::ekf::EkfSettings;
    use crate::attitude::run::Filter;

    /// A phone tilted by `tilt` turning about Up at `rate` rad/s, 200 Hz, gyroscope and
    /// accelerometer only, for `secs`; returns the filter and the true attitude at the end.
    fn turn(f: &mut Filter, tilt: UnitQuaternion<f64>, rate: f64, secs: f64, t0: f64) {
        let n = (secs * 200.0) as usize;
        for i in 0..n {
            let t = t0 + i as f64 * 0.005;
            let q = quat::about_up(rate * (t - t0)) * tilt;
            // The body rate of a turn about earth Up.
            let w = q.inverse() * Vector3::new(0.0, 0.0, rate);
            let g = q.inverse() * Vector3::new(0.0, 0.0, 9.81);
            f.gyro(t, [w[0], w[1], w[2]]);
            f.acc(t, [g[0], g[1], g[2]]);
        }
    }

    #[test]
    fn six_axis_gets_the_tilt_and_follows_turns_from_a_relative_start() {
        let tilt = UnitQuaternion::from_euler_angles(0.4, -0.3, 0.0);
        for (name, settings) in [
            ("deviation", EkfSettings::default()),
            ("quaternion", EkfSettings::thesis()),
        ] {
            let mut f = Filter::new(&settings).unwrap();
            f.six_axis();
            // Still for 2 s: initialised at the window's end, from gravity alone.
            turn(&mut f, tilt, 0.0, 2.0, 0.0);
            let q0 = f.attitude().expect("initialised without a magnetometer");
            let up_err = (q0 * (tilt.inverse() * Vector3::z()) - Vector3::z()).norm();
            assert!(up_err < 1e-3, "{name}: tilt off by {up_err}");
            assert!(f.stats().relative_heading, "{name}");
            // A quarter turn at 45°/s: the relative heading follows it.
            turn(&mut f, tilt, std::f64::consts::FRAC_PI_4, 2.0, 2.0);
            let q1 = f.attitude().unwrap();
            let turned = quat::yaw_between(&q1, &q0).to_degrees();
            assert!((turned - 90.0).abs() < 1.0, "{name}: turned {turned}°");
            let up_err = (q1 * (tilt.inverse() * Vector3::z()) - Vector3::z()).norm();
            assert!(up_err < 0.01, "{name}: tilt after the turn {up_err}");
        }
    }

    #[test]
    fn a_late_magnetometer_turns_the_heading_to_north_once() {
        let truth = UnitQuaternion::from_euler_angles(0.2, 0.1, 1.3);
        let mut f = Filter::new(&EkfSettings::default()).unwrap();
        // No six_axis(): the filter waits for a magnetometer, then starts without one.
        turn(&mut f, truth, 0.0, 1.4, 0.0);
        assert!(f.attitude().is_none(), "still waiting for a magnetometer");
        turn(&mut f, truth, 0.0, 0.6, 1.4);
        assert!(f.attitude().is_some() && f.stats().relative_heading);
        let d = 58f64.to_radians();
        let m = truth.inverse() * Vector3::new(0.0, 42.0 * d.cos(), -42.0 * d.sin());
        f.mag(2.0, [m[0], m[1], m[2]]);
        let s = f.stats();
        assert!(!s.relative_heading && s.mag_aligned, "{s:?}");
        let yaw = quat::yaw_between(&f.attitude().unwrap(), &truth).to_degrees();
        assert!(yaw < 0.5, "heading {yaw}° from north after the alignment");
    }

    #[test]
    fn a_still_phone_teaches_the_gyroscope_bias() {
        let bias = [0.01, -0.02, 0.06];
        let mut rng = 12345u64;
        let mut noise = || {
            // A small deterministic jitter (xorshift), ±0.005 rad/s.
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng % 1000) as f64 / 1000.0 * 0.01 - 0.005
        };
        for (still_bias, drift_max) in [(true, 1.0), (false, 60.0)] {
            let s = EkfSettings {
                still_gyro_bias: still_bias,
                standing_gyro_bias: false,
                ..EkfSettings::default()
            };
            let mut f = Filter::new(&s).unwrap();
            f.six_axis();
            let mut first = None;
            for i in 0..(200 * 60) {
                let t = i as f64 * 0.005;
                f.gyro(t, [bias[0] + noise(), bias[1] + noise(), bias[2] + noise()]);
                f.acc(t, [0.0, 0.0, 9.81]);
                if t >= 10.0 && first.is_none() {
                    first = f.attitude();
                }
            }
            let drift = quat::yaw_between(&f.attitude().unwrap(), &first.unwrap()).to_degrees();
            if still_bias {
                assert!(drift < drift_max, "learnt: drifted {drift}° in 50 s");
            } else {
                assert!(drift > drift_max, "not learnt: drifted only {drift}°");
            }
        }
    }

    /// A phone turning about several axes with a gyroscope biased by 0.05 rad/s on every
    /// axis: with the bias state the filter learns it and the attitude stays right; without
    /// it the error grows.
    #[test]
    fn the_bias_state_learns_a_constant_gyroscope_bias() {
        let d = DIP.to_radians();
        let field = Vector3::new(0.0, B * d.cos(), -B * d.sin());
        let run = |bias_sd: f64, switch: f64, bias: f64| {
            let s = EkfSettings {
                gyro_bias_sd: bias_sd,
                gyro_bias_walk: 1e-5,
                still_gyro_bias: false,
                gyro_bias_switch: switch,
                ..EkfSettings::default()
            };
            let mut f = DeviationEkf::new(s)
                .unwrap()
                .with_initial(UnitQuaternion::identity(), super::tests::tests_field());
            let mut q = UnitQuaternion::identity();
            let mut worst: f64 = 0.0;
            for i in 0..(100 * 120) {
                let t = i as f64 * 0.01;
                // A slow tumble: rates about every body axis.
                let w = Vector3::new(
                    0.3 * (0.5 * t).sin(),
                    0.2 * (0.3 * t).cos(),
                    0.25 * (0.2 * t).sin(),
                );
                q *= UnitQuaternion::from_scaled_axis(w * 0.01);
                f.gyro(t, [w.x + bias, w.y + bias, w.z + bias]);
                let g = q.inverse() * Vector3::new(0.0, 0.0, 9.81);
                f.acc(t, [g.x, g.y, g.z]);
                if i % 2 == 0 {
                    let m = q.inverse() * field;
                    f.mag(t, [m.x, m.y, m.z]);
                }
                if t > 60.0 {
                    worst = worst.max(quat::angle_between(&f.attitude().unwrap(), &q).to_degrees());
                }
            }
            (worst, f.b, f.stats().bias_switches)
        };
        let (with, b, _) = run(0.05, 0.0, 0.05);
        assert!(with < 3.0, "with the bias state: {with}° (bias {b})");
        assert!((b - Vector3::repeat(0.05)).norm() < 0.01, "{b}");
        let (without, _, _) = run(0.0, 0.0, 0.05);
        assert!(without > 2.0 * with, "without: {without}°, with: {with}°");
        // The default: no bias state, the second filter's attitude once its bias holds.
        let (switched, _, n) = run(0.0, 0.06, 0.05);
        assert_eq!(n, 1, "switches");
        assert!(switched < 3.0, "switched: {switched}°");
        // A clean gyroscope: no switch, the filter without a bias state to the bit.
        let (clean, _, n) = run(0.0, 0.06, 0.0);
        assert_eq!(n, 0, "switches on a clean gyroscope");
        assert_eq!(clean, run(0.0, 0.0, 0.0).0);
    }

    /// The `uncalibrated` preset is the default with a bias state; an unknown name lists it.
    #[test]
    fn the_uncalibrated_preset_has_a_bias_state() {
        let u = EkfSettings::preset("uncalibrated").unwrap();
        assert!(DeviationEkf::new(u.clone()).unwrap().bias_state);
        assert!(
            !DeviationEkf::new(EkfSettings::default())
                .unwrap()
                .bias_state
        );
        assert_eq!(u.gyro_bias_acc_gain, 0.3);
        let e = EkfSettings::preset("raw").unwrap_err().to_string();
        assert!(e.contains("uncalibrated"), "{e}");
    }
}
