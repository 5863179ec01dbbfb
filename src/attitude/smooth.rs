//! Offline attitude smoothing: the attitude filter run forward and, on the time-reversed
//! streams, backward; at each gyroscope sample the two estimates are combined by their
//! covariances (the two-filter smoother, Fraser & Potter 1969): with `η` the rotation
//! (earth frame) from the forward estimate to the backward one and `P_f`, `P_b` the two
//! deviation covariances, the smoothed attitude is `exp(P_f (P_f + P_b)⁻¹ η) ⊙ q_f`. Why: a
//! forward filter knows only the past, so a heading that went wrong in a disturbed field (or
//! before the field reference settled, or while the gyroscope's bias was being learnt)
//! stays wrong until the magnetometer is trusted again; the backward pass brings the clean
//! field after it. The heading gains most (the tilt is observed all the time); the
//! cross-covariances let a tilt difference correct the heading too.
//!
//! The backward pass integrates `−(ω − b)` with `b` the gyroscope bias the forward pass
//! ended with (rest periods come mostly before a walk, which the backward pass reaches
//! last), and keeps learning what is left. Needs the whole recording: batch mode only.
//! Memory: the forward attitude and covariance per gyroscope sample (64 bytes).

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use super::ekf::EkfSettings;
use super::run::{AttitudeTrack, Filter, Inputs};
use crate::error::Result;
use crate::recording::Stream;

/// A deviation covariance's six distinct terms (xx, yy, zz, xy, xz, yz), in f32: the
/// forward pass keeps one per gyroscope sample.
type Cov6 = [f32; 6];

fn pack(p: &Matrix3<f64>) -> Cov6 {
    [
        p[(0, 0)],
        p[(1, 1)],
        p[(2, 2)],
        p[(0, 1)],
        p[(0, 2)],
        p[(1, 2)],
    ]
    .map(|v| v as f32)
}

fn unpack(c: &Cov6) -> Matrix3<f64> {
    let [xx, yy, zz, xy, xz, yz] = c.map(f64::from);
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

/// What a pass ends with.
pub(crate) struct PassEnd {
    pub(crate) final_bias: Vector3<f64>,
    pub(crate) stats: super::ekf::EkfStats,
}

fn row3(s: &Stream, i: usize) -> [f64; 3] {
    let r = s.row(i);
    [r[0], r[1], r[2]]
}

/// Runs the filter over the merged streams in time order (at equal times the gyroscope
/// first), or with `backward` (the bias to take off) on the time-reversed streams, calling
/// `on_state(i, q, P)` after gyroscope sample `i` once the filter has started (`P` the
/// deviation covariance where the filter has one).
pub(crate) fn pass(
    inputs: &Inputs,
    settings: &EkfSettings,
    backward: Option<Vector3<f64>>,
    on_state: &mut dyn FnMut(usize, UnitQuaternion<f64>, Option<Matrix3<f64>>),
) -> Result<PassEnd> {
    let mut ekf = Filter::new(settings)?;
    if inputs.mag.is_empty() {
        ekf.six_axis();
    }
    let (g, a, m) = (&inputs.gyro, &inputs.acc, &inputs.mag);
    let n = [g.len(), a.len(), m.len()];
    let end = [g, a, m]
        .iter()
        .filter_map(|s| s.t.last().copied())
        .fold(f64::NEG_INFINITY, f64::max);
    // The k-th sample of a stream in pass order: its index and its time on the pass's clock.
    let at = |s: &Stream, len: usize, k: usize| -> Option<(usize, f64)> {
        (k < len).then(|| match backward {
            None => (k, s.t[k]),
            Some(_) => (len - 1 - k, end - s.t[len - 1 - k]),
        })
    };
    let mut k = [0usize; 3];
    loop {
        let next = [at(g, n[0], k[0]), at(a, n[1], k[1]), at(m, n[2], k[2])];
        let time = |x: Option<(usize, f64)>| x.map_or(f64::INFINITY, |x| x.1);
        let (tg, ta, tm) = (time(next[0]), time(next[1]), time(next[2]));
        if tg.is_infinite() && ta.is_infinite() && tm.is_infinite() {
            break;
        }
        if tg <= ta && tg <= tm {
            let i = next[0].expect("gyro").0;
            let mut w = row3(g, i);
            if let Some(b) = backward {
                w = [b[0] - w[0], b[1] - w[1], b[2] - w[2]];
            }
            ekf.gyro(tg, w);
            k[0] += 1;
            if let Some(q) = ekf.attitude() {
                on_state(i, q, ekf.deviation_cov());
            }
        } else if ta <= tm {
            ekf.acc(ta, row3(a, next[1].expect("acc").0));
            k[1] += 1;
        } else {
            ekf.mag(tm, row3(m, next[2].expect("mag").0));
            k[2] += 1;
        }
    }
    Ok(PassEnd {
        final_bias: ekf.total_gyro_bias().unwrap_or_else(Vector3::zeros),
        stats: ekf.stats(),
    })
}

/// The forward filter's attitude per gyroscope sample once started.
pub(crate) fn forward(inputs: &Inputs, settings: &EkfSettings) -> Result<AttitudeTrack> {
    let mut out = AttitudeTrack {
        t: Vec::with_capacity(inputs.gyro.len()),
        q: Vec::with_capacity(inputs.gyro.len()),
        stats: Default::default(),
    };
    let end = pass(inputs, settings, None, &mut |i, q, _| {
        out.t.push(inputs.gyro.t[i]);
        out.q.push(q);
    })?;
    out.stats = end.stats;
    Ok(out)
}

/// The attitude per gyroscope sample smoothed over the whole recording (see the module's
/// notes). With the quaternion filter (no deviation covariance) or a six-axis recording (a
/// heading relative to each pass's own start) it is the forward filter's.
pub fn estimate_smoothed(inputs: &Inputs, settings: &EkfSettings) -> Result<AttitudeTrack> {
    if inputs.mag.is_empty() || settings.filter != super::ekf::FilterKind::Deviation {
        return forward(inputs, settings);
    }
    let mut state: Vec<Option<(UnitQuaternion<f64>, Cov6)>> = vec![None; inputs.gyro.len()];
    let fwd = pass(inputs, settings, None, &mut |i, q, p| {
        // The deviation filter always has its covariance.
        state[i] = p.map(|p| (q, pack(&p)));
    })?;
    // The backward pass combines as it goes: the forward state becomes the smoothed one
    // (its covariance is not needed again; each sample is visited once).
    pass(inputs, settings, Some(fwd.final_bias), &mut |i, qb, pb| {
        let Some(pb) = pb else { return };
        match &mut state[i] {
            Some((qf, cf)) => {
                let pf = unpack(cf);
                let eta = (qb * qf.inverse()).scaled_axis();
                let gain = (pf + pb)
                    .try_inverse()
                    .map_or_else(Matrix3::zeros, |s| pf * s);
                *qf = UnitQuaternion::from_scaled_axis(gain * eta) * *qf;
            }
            // Before the forward filter started: the backward pass's attitude.
            None => state[i] = Some((qb, pack(&pb))),
        }
    })?;
    let mut out = AttitudeTrack {
        t: Vec::with_capacity(inputs.gyro.len()),
        q: Vec::with_capacity(inputs.gyro.len()),
        stats: fwd.stats,
    };
    for (s, &t) in state.iter().zip(&inputs.gyro.t) {
        if let Some((q, _)) = s {
            out.t.push(t);
            out.q.push(*q);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::quat;
    use crate::recording::SensorKind;

    /// A flat phone turning about the vertical at `rate` (rad/s) for `secs`, its gyroscope
    /// off by `bias` (rad/s, about the vertical) at 100 Hz, accelerometer and magnetometer
    /// at 50 Hz; over `gap` the field it reads is 1.8 times as strong (a disturbance every
    /// gate refuses). Returns the inputs and the true heading at time t.
    fn turning(
        rate: f64,
        bias: f64,
        secs: f64,
        gap: std::ops::Range<f64>,
    ) -> (Inputs, impl Fn(f64) -> f64) {
        let truth = move |t: f64| 0.4 + rate * t;
        let dip = 60f64.to_radians();
        let field = Vector3::new(0.0, dip.cos(), -dip.sin()) * 48.0;
        let mut i = Inputs {
            gyro: Stream::xyz(SensorKind::Gyroscope),
            acc: Stream::xyz(SensorKind::Accelerometer),
            mag: Stream::xyz(SensorKind::Magnetometer),
            notes: Vec::new(),
        };
        for k in 0..(secs * 100.0) as usize {
            let t = k as f64 / 100.0;
            i.gyro.push(t, &[0.0, 0.0, rate + bias]);
            if k % 2 == 0 {
                let m = if gap.contains(&t) { field * 1.8 } else { field };
                let mb = quat::about_up(truth(t)).inverse() * m;
                i.acc.push(t, &[0.0, 0.0, 9.81]);
                i.mag.push(t, &[mb.x, mb.y, mb.z]);
            }
        }
        (i, truth)
    }

    /// Mean |heading error| (degrees) over the track's samples in [t0, t1).
    fn error(track: &AttitudeTrack, truth: &dyn Fn(f64) -> f64, t0: f64, t1: f64) -> f64 {
        let e: Vec<f64> = track
            .t
            .iter()
            .zip(&track.q)
            .filter(|(t, _)| (t0..t1).contains(*t))
            .map(|(t, q)| quat::yaw_between(q, &quat::about_up(truth(*t))).to_degrees())
            .collect();
        e.iter().sum::<f64>() / e.len() as f64
    }

    #[test]
    fn the_backward_pass_follows_the_same_turn() {
        let (i, truth) = turning(0.3, 0.0, 30.0, 0.0..0.0);
        let s = EkfSettings::default();
        let fwd = super::super::run::forward(&i, &s).unwrap();
        let smoothed = estimate_smoothed(&i, &s).unwrap();
        assert_eq!(smoothed.t.len(), i.gyro.len(), "every gyroscope sample");
        // A clean field: both within a fraction of a degree of the truth.
        for (name, track) in [("forward", &fwd), ("smoothed", &smoothed)] {
            let e = error(track, &truth, 1.0, 30.0);
            assert!(e < 0.5, "{name}: {e:.2}°");
        }
        // The backward pass alone, halfway: the same attitude, reached from the end.
        let n = i.gyro.len();
        let mut half = None;
        pass(&i, &s, Some(Vector3::zeros()), &mut |k, q, _| {
            if k == n / 2 {
                half = Some(q);
            }
        })
        .unwrap();
        let t = i.gyro.t[n / 2];
        let e = quat::yaw_between(&half.unwrap(), &quat::about_up(truth(t))).to_degrees();
        assert!(e < 0.5, "backward at {t} s: {e:.2}°");
    }

    #[test]
    fn a_refused_field_is_bridged_from_both_sides() {
        // 25 s of a refused field with a gyroscope 0.01 rad/s off: the forward filter's
        // heading drifts from the gap's start, the backward one's (the other way) from its
        // end, and their variances grow alike: the combination cancels most of both.
        let (i, truth) = turning(0.3, 0.01, 70.0, 20.0..45.0);
        let s = EkfSettings::default();
        let fwd = super::super::run::forward(&i, &s).unwrap();
        let smoothed = estimate_smoothed(&i, &s).unwrap();
        let (ef, es) = (
            error(&fwd, &truth, 20.0, 45.0),
            error(&smoothed, &truth, 20.0, 45.0),
        );
        assert!(ef > 5.0, "forward over the gap: {ef:.2}°");
        assert!(es < 0.1 * ef, "smoothed {es:.2}° against forward {ef:.2}°");
        // Where the field is read, the forward filter lags the bias; the backward one
        // leads it.
        let (ef, es) = (
            error(&fwd, &truth, 50.0, 65.0),
            error(&smoothed, &truth, 50.0, 65.0),
        );
        assert!(
            es < 0.3 * ef,
            "after it: smoothed {es:.2}° against forward {ef:.2}°"
        );
        // Off, the batch estimate is the forward filter's.
        let off = EkfSettings {
            smooth_heading: false,
            ..s
        };
        assert_eq!(super::super::run::estimate(&i, &off).unwrap().q, fwd.q);
    }
}
