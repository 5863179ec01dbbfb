//! Attitude against a reference orientation (motion capture): at each reference frame the
//! estimate interpolated by slerp (never extrapolated, never across gaps), then the total
//! angle error `2 acos |⟨q_est, q_ref⟩|` and the heading error, the twist about Up of
//! `q_est ⊙ q_ref⁻¹` (see `attitude::quat::yaw_between`).

use nalgebra::UnitQuaternion;
use serde::Serialize;

use super::Stats;
use crate::attitude::quat;
use crate::error::{Error, Result};
use crate::recording::{PoseSample, Recording, SensorKind};

/// Per-frame errors, degrees.
#[derive(Clone, Debug, Default)]
pub struct AttitudeErrors {
    pub t: Vec<f64>,
    pub angle_deg: Vec<f64>,
    pub yaw_deg: Vec<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct AttitudeScore {
    pub frames: usize,
    pub angle_deg: Stats,
    pub yaw_deg: Stats,
}

impl AttitudeErrors {
    pub fn score(&self) -> AttitudeScore {
        AttitudeScore {
            frames: self.t.len(),
            angle_deg: Stats::of(&self.angle_deg),
            yaw_deg: Stats::of(&self.yaw_deg),
        }
    }
}

pub use crate::attitude::quat::interpolate;

/// Errors at every reference frame from `skip_s` after the start of the common interval.
/// `correction` is applied to the estimate first (declination: `Rz(−δ) ⊙ q`).
pub fn errors(
    t_est: &[f64],
    q_est: &[UnitQuaternion<f64>],
    reference: &[PoseSample],
    correction: &UnitQuaternion<f64>,
    skip_s: f64,
) -> AttitudeErrors {
    let mut out = AttitudeErrors::default();
    let (Some(&e0), Some(r0)) = (t_est.first(), reference.first()) else {
        return out;
    };
    let start = e0.max(r0.t) + skip_s;
    for r in reference {
        if r.t < start {
            continue;
        }
        let Some(q) = interpolate(t_est, q_est, r.t, 0.1) else {
            continue;
        };
        let est = correction * q;
        let truth = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            r.q[0], r.q[1], r.q[2], r.q[3],
        ));
        out.t.push(r.t);
        out.angle_deg
            .push(quat::angle_between(&est, &truth).to_degrees());
        out.yaw_deg
            .push(quat::yaw_between(&est, &truth).to_degrees());
    }
    out
}

/// One recording's attitude errors: pdr's filter and, when recorded, the phone's rotation
/// vector, against the reference.
#[derive(Clone, Debug, Serialize)]
pub struct AttitudeRow {
    pub name: String,
    pub path: String,
    pub carrying_mode: Option<String>,
    pub pdr: AttitudeScore,
    pub rotation_vector: Option<AttitudeScore>,
    /// Which streams the filter took and how they were corrected.
    pub inputs: Vec<String>,
    pub filter: crate::attitude::EkfStats,
    /// With a relative (six-axis) heading, aligned to the reference at the start: the
    /// heading error's trend, degrees per minute.
    pub yaw_drift_deg_per_min: Option<f64>,
    /// The headings over time, when asked for (for a plot).
    #[serde(skip)]
    pub series: Option<HeadingSeries>,
}

/// Headings over time (degrees, azimuth of the phone's y axis) of pdr, the rotation vector
/// and the reference, and pdr's heading error.
#[derive(Clone, Debug)]
pub struct HeadingSeries {
    pub t: Vec<f64>,
    pub pdr: Vec<f64>,
    pub rv: Vec<(f64, f64)>,
    pub truth: Vec<(f64, f64)>,
    pub pdr_err: AttitudeErrors,
}

/// How [`score_recording`] runs.
#[derive(Clone, Debug, Default)]
pub struct AttitudeEval {
    pub settings: crate::attitude::EkfSettings,
    pub calibs: Vec<crate::attitude::Calibration>,
    /// Degrees east, for a reference relative to true north.
    pub declination_deg: f64,
    /// Seconds left out at the start of the common interval.
    pub skip_s: f64,
    /// A reference for recordings without their own.
    pub reference: Option<Vec<PoseSample>>,
}

fn unit(r: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r[0], r[1], r[2], r[3]))
}

/// Runs the filter over `rec` and scores it (and the rotation vector) against the
/// reference; with `series` also keeps the headings over time.
pub fn score_recording(rec: &Recording, e: &AttitudeEval, series: bool) -> Result<AttitudeRow> {
    let reference = e
        .reference
        .clone()
        .or_else(|| rec.truth.orientation.clone())
        .ok_or_else(|| {
            Error::no_truth(
                &rec.source,
                "has no reference orientation (give a reference file for it)",
            )
        })?;
    let north = quat::about_up(-e.declination_deg.to_radians());
    let mut corr = north;
    let inputs = crate::attitude::inputs(rec, &e.calibs)?;
    let track = crate::attitude::estimate(&inputs, &e.settings)?;
    // A six-axis heading is relative to the start: turned onto the reference's at the
    // start of the scored interval, what remains is its drift.
    let relative = track.stats.relative_heading;
    if relative {
        let offset = start_offset(&track.t, &track.q, &reference, &corr, e.skip_s);
        corr = quat::about_up(offset) * corr;
    }
    let err = errors(&track.t, &track.q, &reference, &corr, e.skip_s);
    let yaw_drift_deg_per_min = relative
        .then(|| drift(&track.t, &track.q, &reference, &corr, e.skip_s))
        .flatten();
    let rv = rec.stream(SensorKind::RotationVector).map(|s| {
        let q: Vec<_> = (0..s.len()).map(|i| unit(s.row(i))).collect();
        (s.t.clone(), q)
    });
    let rv_score = rv
        .as_ref()
        .map(|(t, q)| errors(t, q, &reference, &north, e.skip_s).score());
    let series = series.then(|| {
        let fwd = nalgebra::Vector3::y();
        let heading_with = |c: &UnitQuaternion<f64>, q: &UnitQuaternion<f64>| {
            quat::azimuth_of(&(c * q), &fwd).to_degrees()
        };
        let heading = |q: &UnitQuaternion<f64>| heading_with(&corr, q);
        let every = (track.t.len() / 4000).max(1);
        HeadingSeries {
            t: track.t.iter().step_by(every).copied().collect(),
            pdr: track.q.iter().step_by(every).map(heading).collect(),
            rv: rv
                .as_ref()
                .map(|(t, q)| {
                    let every = (t.len() / 4000).max(1);
                    t.iter()
                        .zip(q)
                        .step_by(every)
                        .map(|(t, q)| (*t, heading_with(&north, q)))
                        .collect()
                })
                .unwrap_or_default(),
            truth: reference
                .iter()
                .map(|r| (r.t, quat::azimuth_of(&unit(&r.q), &fwd).to_degrees()))
                .collect(),
            pdr_err: err.clone(),
        }
    });
    if err.t.is_empty() {
        return Err(Error::invalid(
            &rec.source,
            "the estimate and the reference do not overlap (after the skipped start)",
        ));
    }
    Ok(AttitudeRow {
        name: rec.name.clone(),
        path: rec.source.display().to_string(),
        carrying_mode: rec.meta.carrying_mode.clone(),
        pdr: err.score(),
        rotation_vector: rv_score,
        inputs: inputs.notes,
        filter: track.stats,
        yaw_drift_deg_per_min,
        series,
    })
}

/// The signed heading error, rad: the twist about Up of `truth ⊙ est⁻¹` (positive: the
/// estimate must turn counter-clockwise to meet the reference).
fn twist(est: &UnitQuaternion<f64>, truth: &UnitQuaternion<f64>) -> f64 {
    let dq = truth * est.inverse();
    let a = 2.0 * dq.k.atan2(dq.w);
    a.sin().atan2(a.cos())
}

/// Signed heading errors (rad) at the reference frames from `skip_s` on, with their times.
fn twists(
    t_est: &[f64],
    q_est: &[UnitQuaternion<f64>],
    reference: &[PoseSample],
    correction: &UnitQuaternion<f64>,
    skip_s: f64,
) -> Vec<(f64, f64)> {
    let (Some(&e0), Some(r0)) = (t_est.first(), reference.first()) else {
        return Vec::new();
    };
    let start = e0.max(r0.t) + skip_s;
    reference
        .iter()
        .filter(|r| r.t >= start)
        .filter_map(|r| {
            let q = interpolate(t_est, q_est, r.t, 0.1)?;
            Some((r.t, twist(&(correction * q), &unit(&r.q))))
        })
        .collect()
}

/// The turn about Up that puts a relative heading onto the reference's: the circular
/// mean of the signed errors over the first 2 s of the scored interval.
fn start_offset(
    t_est: &[f64],
    q_est: &[UnitQuaternion<f64>],
    reference: &[PoseSample],
    correction: &UnitQuaternion<f64>,
    skip_s: f64,
) -> f64 {
    let tw = twists(t_est, q_est, reference, correction, skip_s);
    let Some(&(t0, _)) = tw.first() else {
        return 0.0;
    };
    let (s, c) = tw
        .iter()
        .take_while(|(t, _)| *t < t0 + 2.0)
        .fold((0.0, 0.0), |(s, c), (_, a)| (s + a.sin(), c + a.cos()));
    s.atan2(c)
}

/// The heading drift, degrees per minute: the least-squares slope of the (unwrapped)
/// signed heading error against time. `None` under 10 s of frames.
fn drift(
    t_est: &[f64],
    q_est: &[UnitQuaternion<f64>],
    reference: &[PoseSample],
    correction: &UnitQuaternion<f64>,
    skip_s: f64,
) -> Option<f64> {
    let tw = twists(t_est, q_est, reference, correction, skip_s);
    let (t0, t1) = (tw.first()?.0, tw.last()?.0);
    if t1 - t0 < 10.0 {
        return None;
    }
    // Unwrap so that a drift past ±180° stays a line.
    let mut prev = tw[0].1;
    let mut acc = prev;
    let pts: Vec<(f64, f64)> = tw
        .iter()
        .map(|&(t, a)| {
            let d = a - prev;
            acc += d.sin().atan2(d.cos());
            prev = a;
            (t - t0, acc.to_degrees())
        })
        .collect();
    let n = pts.len() as f64;
    let (mt, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, y)| (a + t / n, b + y / n));
    let (sty, stt) = pts.iter().fold((0.0, 0.0), |(a, b), (t, y)| {
        (a + (t - mt) * (y - my), b + (t - mt).powi(2))
    });
    (stt > 0.0).then(|| 60.0 * sty / stt)
}

/// The means over recordings of pdr's and the rotation vector's mean errors.
pub fn summary_json(rows: &[AttitudeRow]) -> serde_json::Value {
    let mean_of = |f: &dyn Fn(&AttitudeRow) -> Option<f64>| {
        let v: Vec<f64> = rows.iter().filter_map(f).collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    serde_json::json!({
        "recordings": rows.len(),
        "pdr_mean_angle_deg": mean_of(&|r| Some(r.pdr.angle_deg.mean)),
        "pdr_mean_yaw_deg": mean_of(&|r| Some(r.pdr.yaw_deg.mean)),
        "rotation_vector_mean_angle_deg": mean_of(&|r| r.rotation_vector.as_ref().map(|s| s.angle_deg.mean)),
        "rotation_vector_mean_yaw_deg": mean_of(&|r| r.rotation_vector.as_ref().map(|s| s.yaw_deg.mean)),
    })
}

/// The table `pdr eval attitude` prints; `setup` says the preset, declination and skip.
pub fn table(rows: &[AttitudeRow], setup: &str) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<36} {:>6} | {:>26} | {:>26}",
        "", "", "pdr: angle / yaw (deg)", "rotation vector: angle / yaw"
    );
    let _ = writeln!(
        o,
        "{:<36} {:>6} | {:>7} {:>6} {:>5} {:>5} | {:>7} {:>6} {:>5} {:>5}",
        "recording", "frames", "mean", "med", "p90", "yaw", "mean", "med", "p90", "yaw"
    );
    for r in rows {
        let p = &r.pdr;
        let _ = write!(
            o,
            "{:<36} {:>6} | {:>7.2} {:>6.2} {:>5.1} {:>5.2} |",
            r.name, p.frames, p.angle_deg.mean, p.angle_deg.median, p.angle_deg.p90, p.yaw_deg.mean
        );
        let _ = match &r.rotation_vector {
            Some(v) => writeln!(
                o,
                " {:>7.2} {:>6.2} {:>5.1} {:>5.2}",
                v.angle_deg.mean, v.angle_deg.median, v.angle_deg.p90, v.yaw_deg.mean
            ),
            None => writeln!(o, "       -"),
        };
    }
    let summary = summary_json(rows);
    let f = |v: &serde_json::Value| v.as_f64().map_or("-".to_string(), |x| format!("{x:.2}"));
    let _ = writeln!(o, "\n{setup}");
    let _ = writeln!(
        o,
        "mean over recordings: pdr angle {} yaw {} | rotation vector angle {} yaw {}",
        f(&summary["pdr_mean_angle_deg"]),
        f(&summary["pdr_mean_yaw_deg"]),
        f(&summary["rotation_vector_mean_angle_deg"]),
        f(&summary["rotation_vector_mean_yaw_deg"])
    );
    let relative: Vec<_> = rows.iter().filter(|r| r.filter.relative_heading).collect();
    if !relative.is_empty() {
        let _ = writeln!(
            o,
            "six-axis (no magnetometer): the heading is relative, turned onto the reference's over the first 2 s scored; its drift:"
        );
        for r in relative {
            let d = r
                .yaw_drift_deg_per_min
                .map_or("- (under 10 s)".into(), |d| format!("{d:+.2} deg/min"));
            let _ = writeln!(o, "  {:<36} {d}", r.name);
        }
    }
    o
}
