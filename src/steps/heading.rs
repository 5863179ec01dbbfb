//! The walking direction per step, from the attitude and the accelerometer.
//!
//! - `axis`: the phone is held in front (texting, reading): the walking direction is the
//!   horizontal projection of the phone's top edge (body y), averaged over the step.
//! - `pca`: in a pocket, a bag or a swinging hand the phone's axes do not point where the
//!   person walks. Over the last stride (two steps) the horizontal acceleration in the earth
//!   frame swings mostly along the walking direction (the body brakes at each heel strike
//!   and pushes off after), so its principal axis is the walking line (Steinhoff & Schiele
//!   2010; Deng et al. 2015). The sign comes from gait: at heel strike the body brakes, so the
//!   forward acceleration is negative while the vertical acceleration peaks; the direction
//!   with the negative correlation between vertical and along-axis acceleration is forward.
//! - `auto`: `axis` for texting / in-hand recordings, `pca` otherwise.
//!
//! Headings are azimuths, radians, clockwise from north (the attitude's north: magnetic
//! unless a declination was applied).

use std::collections::VecDeque;

use nalgebra::{Matrix2, SymmetricEigen, UnitQuaternion, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::recording::Stream;
use crate::steps::Step;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HeadingMethod {
    Auto,
    Axis,
    Pca,
}

impl std::str::FromStr for HeadingMethod {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "auto" => Ok(HeadingMethod::Auto),
            "axis" => Ok(HeadingMethod::Axis),
            "pca" => Ok(HeadingMethod::Pca),
            _ => Err(format!(
                "unknown heading method '{s}'; use auto, axis or pca"
            )),
        }
    }
}

impl HeadingMethod {
    /// `auto` resolved by the carrying mode (recordings that say it).
    pub fn resolve(self, carrying_mode: Option<&str>) -> HeadingMethod {
        match self {
            HeadingMethod::Auto => match carrying_mode {
                Some(m)
                    if m.contains("texting")
                        || m.contains("in_hand")
                        || m.contains("reading")
                        || m.contains("swinging") =>
                {
                    HeadingMethod::Axis
                }
                None => HeadingMethod::Axis,
                _ => HeadingMethod::Pca,
            },
            m => m,
        }
    }
}

/// The attitude at `t` (slerp), from a time-sorted track.
fn attitude_at(
    t_att: &[f64],
    q_att: &[UnitQuaternion<f64>],
    t: f64,
) -> Option<UnitQuaternion<f64>> {
    crate::attitude::quat::interpolate(t_att, q_att, t, 0.2)
}

/// The window a step's heading is estimated on: the last stride (two step intervals,
/// 0.6–1.5 s) before the step.
pub fn window(step: &Step) -> (f64, f64) {
    let stride = step.frequency_hz.map_or(1.1, |f| 2.0 / f).clamp(0.6, 1.5);
    (step.t - stride, step.t)
}

/// The prior for the forward direction in the phone's frame, by carrying mode: in a front
/// trouser pocket the phone stands upright with the screen facing forward (the SLE and Inria
/// recordings agree), so forward is about +z; elsewhere none (the gait rule decides).
pub fn forward_hint(carrying_mode: Option<&str>) -> Option<Vector3<f64>> {
    match carrying_mode {
        Some(m) if m.contains("front_pocket") || m == "pocket" => Some(Vector3::z()),
        _ => None,
    }
}

/// One heading per step (`None` where the attitude or the samples do not cover it), from
/// the whole attitude track at once. [`HeadingEstimator`] computes the same per step as the
/// samples arrive.
/// `hint`: a prior for the forward direction in the phone's frame ([`forward_hint`]).
pub fn step_headings(
    steps: &[Step],
    t_att: &[f64],
    q_att: &[UnitQuaternion<f64>],
    acc: &Stream,
    method: HeadingMethod,
    hint: Option<Vector3<f64>>,
) -> Result<Vec<Option<f64>>> {
    if method == HeadingMethod::Auto {
        return Err(Error::Settings("resolve the heading method first".into()));
    }
    let samples: Vec<(f64, [f64; 3])> = acc.rows().map(|(t, r)| (t, [r[0], r[1], r[2]])).collect();
    let mut out = Vec::with_capacity(steps.len());
    let mut fwd = ForwardInBody {
        hint,
        ..Default::default()
    };
    for s in steps {
        out.push(heading_of(s, &samples, t_att, q_att, method, &mut fwd));
    }
    Ok(out)
}

/// The heading of step `s` from the accelerometer samples and attitude around it.
fn heading_of(
    s: &Step,
    samples: &[(f64, [f64; 3])],
    t_att: &[f64],
    q_att: &[UnitQuaternion<f64>],
    method: HeadingMethod,
    fwd: &mut ForwardInBody,
) -> Option<f64> {
    let (t0, t1) = window(s);
    let lo = samples.partition_point(|x| x.0 < t0);
    let hi = samples.partition_point(|x| x.0 <= t1);
    let w = &samples[lo..hi.max(lo)];
    match method {
        HeadingMethod::Axis => axis_heading(w, t_att, q_att),
        _ => pca_axis(w, t_att, q_att).map(|(a, v, q)| fwd.heading(a, v, &q)),
    }
}

/// The streaming heading estimator: feed accelerometer samples, the attitude and the steps
/// (each in time order, interleaved as they come); each step comes back with its heading
/// once the attitude has passed the step's end (or at [`HeadingEstimator::finish`]). Holds
/// only the last seconds of samples: memory is bounded by [`HeadingEstimator::KEEP_S`].
#[derive(Clone, Debug)]
pub struct HeadingEstimator {
    method: HeadingMethod,
    fwd: ForwardInBody,
    acc: VecDeque<(f64, [f64; 3])>,
    att_t: VecDeque<f64>,
    att_q: VecDeque<UnitQuaternion<f64>>,
    pending: VecDeque<Step>,
    /// The latest step's time: later steps' windows start at most 1.5 s before it.
    last_step: f64,
}

impl HeadingEstimator {
    /// Samples older than this behind the newest are dropped (a step detector confirms a
    /// step well within it); a step that waits longer for its attitude is given what there is.
    pub const KEEP_S: f64 = 12.0;

    /// `method` must be resolved (not `auto`); `hint` as for [`step_headings`].
    pub fn new(method: HeadingMethod, hint: Option<Vector3<f64>>) -> Result<Self> {
        if method == HeadingMethod::Auto {
            return Err(Error::Settings("resolve the heading method first".into()));
        }
        Ok(HeadingEstimator {
            method,
            fwd: ForwardInBody {
                hint,
                ..Default::default()
            },
            acc: VecDeque::new(),
            att_t: VecDeque::new(),
            att_q: VecDeque::new(),
            pending: VecDeque::new(),
            last_step: f64::NEG_INFINITY,
        })
    }

    pub fn push_acc(&mut self, t: f64, a: [f64; 3]) {
        self.acc.push_back((t, a));
    }

    pub fn push_attitude(&mut self, t: f64, q: UnitQuaternion<f64>) {
        self.att_t.push_back(t);
        self.att_q.push_back(q);
    }

    /// A step without a heading yet (in time order).
    pub fn push_step(&mut self, s: Step) {
        self.last_step = self.last_step.max(s.t);
        self.pending.push_back(s);
    }

    /// Appends the steps whose heading is now known to `out`, in order.
    pub fn poll(&mut self, out: &mut Vec<Step>) {
        let newest = self.acc.back().map_or(f64::NEG_INFINITY, |a| a.0);
        let att = self.att_t.back().copied().unwrap_or(f64::NEG_INFINITY);
        while let Some(s) = self.pending.front() {
            let (_, t1) = window(s);
            // The attitude covers every sample of the window, or has waited long enough.
            if att < t1 && newest < t1 + Self::KEEP_S {
                break;
            }
            let s = self.pending.pop_front().expect("front");
            out.push(self.resolve(s));
        }
        self.prune(newest);
    }

    /// The remaining steps, with what there is.
    pub fn finish(&mut self, out: &mut Vec<Step>) {
        while let Some(s) = self.pending.pop_front() {
            out.push(self.resolve(s));
        }
    }

    fn resolve(&mut self, mut s: Step) -> Step {
        let samples = self.acc.make_contiguous();
        let (t, q) = (self.att_t.make_contiguous(), self.att_q.make_contiguous());
        s.heading = heading_of(&s, samples, t, q, self.method, &mut self.fwd);
        s
    }

    /// Drops samples no pending or later step can need: before the oldest pending (or the
    /// latest) step's window, and more than `KEEP_S` behind the newest sample. The attitude
    /// keeps one sample before the cut, for interpolation.
    fn prune(&mut self, newest: f64) {
        let oldest = self.pending.front().map_or(self.last_step, |s| s.t);
        let cut = oldest.max(newest - Self::KEEP_S) - 1.5 - 1e-9;
        while self.acc.front().is_some_and(|a| a.0 < cut) {
            self.acc.pop_front();
        }
        while self.att_t.len() > 1 && self.att_t[1] < cut {
            self.att_t.pop_front();
            self.att_q.pop_front();
        }
    }
}

fn axis_heading(
    w: &[(f64, [f64; 3])],
    t_att: &[f64],
    q_att: &[UnitQuaternion<f64>],
) -> Option<f64> {
    // Mean horizontal direction of body y over the window.
    let mut v = Vector2::zeros();
    for &(t, _) in w {
        let q = attitude_at(t_att, q_att, t)?;
        let y = q * Vector3::y();
        let hz = Vector2::new(y[0], y[1]);
        if let Some(u) = hz.try_normalize(1e-6) {
            v += u;
        }
    }
    (v.norm() > 1e-9).then(|| v[0].atan2(v[1]))
}

/// The principal horizontal axis over the window (earth frame, unit), the gait-rule sign
/// vote (+1: the axis as returned is forward), and the attitude at the window's end.
fn pca_axis(
    w: &[(f64, [f64; 3])],
    t_att: &[f64],
    q_att: &[UnitQuaternion<f64>],
) -> Option<(Vector2<f64>, f64, UnitQuaternion<f64>)> {
    if w.len() < 10 {
        return None;
    }
    // Earth-frame acceleration over the stride.
    let mut e = Vec::with_capacity(w.len());
    for &(t, a) in w {
        let q = attitude_at(t_att, q_att, t)?;
        e.push(q * Vector3::from(a));
    }
    let q_end = attitude_at(t_att, q_att, w[w.len() - 1].0)?;
    let n = e.len() as f64;
    let mean = e.iter().sum::<Vector3<f64>>() / n;
    let mut c = Matrix2::zeros();
    for a in &e {
        let d = Vector2::new(a[0] - mean[0], a[1] - mean[1]);
        c += d * d.transpose();
    }
    let eig = SymmetricEigen::new(c / n);
    let i = usize::from(eig.eigenvalues[0] < eig.eigenvalues[1]);
    let axis = Vector2::new(eig.eigenvectors[(0, i)], eig.eigenvectors[(1, i)]);
    // Gait: the trunk brakes (forward acceleration < 0) while the vertical peaks.
    let corr: f64 = e
        .iter()
        .map(|a| (a[2] - mean[2]) * ((a[0] - mean[0]) * axis[0] + (a[1] - mean[1]) * axis[1]))
        .sum();
    Some((axis, if corr > 0.0 { -1.0 } else { 1.0 }, q_end))
}

/// Learns the walking direction in the phone's frame (constant while the phone sits in the
/// same place): each stride's principal axis, in the body frame, takes the sign closer to
/// the learned direction, which then moves a little towards it. For the first strides the
/// reference is the sum of the strides' gait-rule directions (a majority vote).
#[derive(Clone, Debug, Default)]
struct ForwardInBody {
    dir: Option<Vector3<f64>>,
    gait: Vector3<f64>,
    strides: usize,
    /// A prior for the forward direction in the body frame (from the carrying mode).
    hint: Option<Vector3<f64>>,
}

impl ForwardInBody {
    const WARMUP: usize = 6;

    fn heading(&mut self, axis: Vector2<f64>, vote: f64, q: &UnitQuaternion<f64>) -> f64 {
        let body = q.inverse() * Vector3::new(axis[0], axis[1], 0.0);
        self.strides += 1;
        self.gait += body * vote;
        let reference = match self.dir {
            Some(d) if self.strides > Self::WARMUP => d,
            _ => self.hint.unwrap_or(self.gait),
        };
        let chosen = if reference.dot(&body) >= 0.0 {
            body
        } else {
            -body
        };
        self.dir = Some(match self.dir {
            Some(d) if self.strides > Self::WARMUP => (d * 0.9 + chosen * 0.1)
                .try_normalize(1e-9)
                .unwrap_or(chosen),
            _ => reference.try_normalize(1e-9).unwrap_or(chosen),
        });
        let f = q * chosen;
        f[0].atan2(f[1])
    }
}

pub use crate::math::wrap;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::SensorKind;

    /// A walker heading `azimuth` (rad from north, clockwise) at 2 steps/s: vertical bounce,
    /// forward braking at each heel strike (in phase with the vertical peak), lateral sway at
    /// the stride rate; the phone in an arbitrary fixed attitude `q`.
    fn walk(
        azimuth: f64,
        q: UnitQuaternion<f64>,
    ) -> (Vec<Step>, Vec<f64>, Vec<UnitQuaternion<f64>>, Stream) {
        let fwd = Vector3::new(azimuth.sin(), azimuth.cos(), 0.0);
        let left = Vector3::new(-fwd[1], fwd[0], 0.0);
        let mut acc = Stream::xyz(SensorKind::Accelerometer);
        let (mut t_att, mut q_att) = (Vec::new(), Vec::new());
        for i in 0..2000 {
            let t = i as f64 * 0.01;
            let ph = std::f64::consts::TAU * 2.0 * t;
            let a_n = Vector3::new(0.0, 0.0, 9.81 + 2.0 * ph.cos()) - fwd * (1.5 * ph.cos())
                + left * (0.6 * (0.5 * ph).sin());
            let a_b = q.inverse() * a_n;
            acc.push(t, &[a_b[0], a_b[1], a_b[2]]);
            t_att.push(t);
            q_att.push(q);
        }
        let steps = (2..38)
            .map(|k| Step {
                t: k as f64 * 0.5,
                frequency_hz: Some(2.0),
                acc_range: 4.0,
                length_m: None,
                heading: None,
            })
            .collect();
        (steps, t_att, q_att, acc)
    }

    #[test]
    fn pca_finds_the_walking_direction_with_its_sign() {
        for az_deg in [0.0f64, 37.0, 123.0, -150.0] {
            let az = az_deg.to_radians();
            // A phone in a pocket: tilted, top edge up, not pointing where the person walks.
            let q = UnitQuaternion::from_euler_angles(1.3, 0.4, 0.9);
            let (steps, t, qs, acc) = walk(az, q);
            let h = step_headings(&steps, &t, &qs, &acc, HeadingMethod::Pca, None).unwrap();
            for x in h.iter().skip(2) {
                let e = wrap(x.unwrap() - az).to_degrees().abs();
                assert!(e < 2.0, "walking at {az_deg}°: heading error {e}°");
            }
        }
    }

    #[test]
    fn axis_follows_the_top_edge() {
        // Texting: screen up, top edge towards azimuth 70° (clockwise from north).
        let az = 70f64.to_radians();
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -az);
        let (steps, t, qs, acc) = walk(az, q);
        let h = step_headings(&steps, &t, &qs, &acc, HeadingMethod::Axis, None).unwrap();
        for x in &h {
            assert!(wrap(x.unwrap() - az).abs() < 1e-9);
        }
        assert_eq!(
            HeadingMethod::Auto.resolve(Some("front_pocket")),
            HeadingMethod::Pca
        );
        assert_eq!(
            HeadingMethod::Auto.resolve(Some("texting")),
            HeadingMethod::Axis
        );
        assert!(step_headings(&steps, &t, &qs, &acc, HeadingMethod::Auto, None).is_err());
        assert!((wrap(3.5 * std::f64::consts::PI) + 0.5 * std::f64::consts::PI).abs() < 1e-12);
    }
}
