//! Running the EKF over a recording: pick the streams, apply calibrations, merge the
//! sensors in time order (each update on arrival), and collect the attitude per gyroscope
//! sample.

use nalgebra::UnitQuaternion;

use super::calibration::Calibration;
use super::ekf::{AttitudeEkf, EkfSettings, EkfStats, FilterKind};
use super::mekf::DeviationEkf;
use crate::error::{Error, Result};

use crate::recording::{Recording, SensorKind, Stream};

/// What [`select`] notes when a recording has no magnetometer.
pub const SIX_AXIS_NOTE: &str = "magnetometer: none; six-axis attitude (gyroscope + accelerometer): the heading is relative to the start and drifts with the gyroscope's bias";

/// The three input streams, in SI units, ready for the filter, and what was chosen. `mag`
/// is empty for a six-axis recording.
#[derive(Clone, Debug)]
pub struct Inputs {
    pub gyro: Stream,
    pub acc: Stream,
    pub mag: Stream,
    /// Which stream each came from and which corrections were applied.
    pub notes: Vec<String>,
}

/// The raw stream a calibration of `sensor` is fitted on and applied to: the platform's
/// uncalibrated stream (first three columns) when the recording has one, else the plain one.
pub fn raw_stream(rec: &Recording, sensor: SensorKind) -> Result<(SensorKind, Stream)> {
    let (uncal, cal) = match sensor {
        SensorKind::Gyroscope | SensorKind::GyroscopeUncalibrated => {
            (SensorKind::GyroscopeUncalibrated, SensorKind::Gyroscope)
        }
        SensorKind::Magnetometer | SensorKind::MagnetometerUncalibrated => (
            SensorKind::MagnetometerUncalibrated,
            SensorKind::Magnetometer,
        ),
        SensorKind::Accelerometer | SensorKind::AccelerometerUncalibrated => (
            SensorKind::AccelerometerUncalibrated,
            SensorKind::Accelerometer,
        ),
        other => {
            return Err(Error::Settings(format!(
                "{} cannot be calibrated; use gyro, acc or mag",
                other.name()
            )));
        }
    };
    if let Some(s) = rec.stream(uncal) {
        return Ok((uncal, first3(s)));
    }
    let s = rec.require(cal)?;
    Ok((cal, first3(s)))
}

fn first3(s: &Stream) -> Stream {
    let mut out = Stream::xyz(s.kind);
    for i in 0..s.len() {
        out.push(s.t[i], &s.row(i)[..3]);
    }
    out
}

/// The platform-calibrated stream, or the uncalibrated one minus the platform's own bias
/// columns (Android `*_UNCALIBRATED` carry them).
fn platform(rec: &Recording, cal: SensorKind, uncal: SensorKind) -> Result<(Stream, String)> {
    if let Some(s) = rec.stream(cal) {
        return Ok((first3(s), format!("{} as recorded", cal.name())));
    }
    if let Some(s) = rec.stream(uncal) {
        let mut out = Stream::xyz(cal);
        let with_bias = s.width() >= 6;
        for i in 0..s.len() {
            let r = s.row(i);
            let v = if with_bias {
                [r[0] - r[3], r[1] - r[4], r[2] - r[5]]
            } else {
                [r[0], r[1], r[2]]
            };
            out.push(s.t[i], &v);
        }
        let how = if with_bias {
            "minus the platform's bias columns"
        } else {
            "with no correction"
        };
        return Ok((out, format!("{} {how}", uncal.name())));
    }
    // Neither stream: the error names the sensor and lists what the recording has.
    Err(rec
        .require(cal)
        .err()
        .unwrap_or_else(|| Error::Settings(format!("no {} stream", cal.name()))))
}

/// Chooses and corrects the streams: a calibration for a sensor (from `pdr calibrate`)
/// replaces the platform's correction of that sensor.
pub fn inputs(rec: &Recording, calibs: &[Calibration]) -> Result<Inputs> {
    let mut i = select(rec, calibs)?;
    for (kind, s) in [
        (SensorKind::Gyroscope, &mut i.gyro),
        (SensorKind::Magnetometer, &mut i.mag),
        (SensorKind::Accelerometer, &mut i.acc),
    ] {
        // The first calibration of a sensor counts (as in `select`).
        if let Some(c) = calibs.iter().find(|c| c.sensor == kind) {
            *s = c.apply_stream(s);
        }
    }
    Ok(i)
}

/// The streams [`inputs`] corrects, before the calibrations: for a sensor with a
/// calibration its raw stream ([`raw_stream`]), else the platform-corrected one. A
/// streaming consumer (the [`crate::tracker::Tracker`]) applies the calibrations per sample.
pub fn select(rec: &Recording, calibs: &[Calibration]) -> Result<Inputs> {
    let mut notes = Vec::new();
    let mut pick = |kind: SensorKind, cal: SensorKind, uncal: SensorKind| -> Result<Stream> {
        if let Some(c) = calibs.iter().find(|c| c.sensor == kind) {
            let (source, raw) = raw_stream(rec, kind)?;
            notes.push(format!(
                "{}: {} with the calibration from {}",
                kind.name(),
                source.name(),
                c.fitted_on
            ));
            return Ok(raw);
        }
        let (s, note) = platform(rec, cal, uncal)?;
        notes.push(format!("{}: {note}", kind.name()));
        Ok(s)
    };
    let gyro = pick(
        SensorKind::Gyroscope,
        SensorKind::Gyroscope,
        SensorKind::GyroscopeUncalibrated,
    )?;
    // Without a magnetometer (and no calibration asking for one) the filter runs on six
    // axes: the heading is relative to the start.
    let has_mag = rec.stream(SensorKind::Magnetometer).is_some()
        || rec.stream(SensorKind::MagnetometerUncalibrated).is_some()
        || calibs.iter().any(|c| c.sensor == SensorKind::Magnetometer);
    let mag = if has_mag {
        pick(
            SensorKind::Magnetometer,
            SensorKind::Magnetometer,
            SensorKind::MagnetometerUncalibrated,
        )?
    } else {
        Stream::xyz(SensorKind::Magnetometer)
    };
    let acc = pick(
        SensorKind::Accelerometer,
        SensorKind::Accelerometer,
        SensorKind::AccelerometerUncalibrated,
    )?;
    if !has_mag {
        notes.push(SIX_AXIS_NOTE.into());
    }
    Ok(Inputs {
        gyro,
        acc,
        mag,
        notes,
    })
}

/// The highest output rate of [`AttitudeTrack::csv`] (sensors sample at most a few kHz).
pub const MAX_RATE_HZ: f64 = 10_000.0;
/// The most rows [`AttitudeTrack::csv`] writes at a rate (10⁸ rows: ~5 GB of text).
pub const MAX_ROWS: f64 = 1e8;

/// The attitude after each gyroscope sample (once initialised), body → ENU, magnetic north.
#[derive(Clone, Debug, Default)]
pub struct AttitudeTrack {
    pub t: Vec<f64>,
    pub q: Vec<UnitQuaternion<f64>>,
    pub stats: EkfStats,
}

/// Either filter behind one streaming interface.
#[derive(Clone, Debug)]
pub enum Filter {
    Quaternion(Box<AttitudeEkf>),
    Deviation(Box<DeviationEkf>),
}

impl Filter {
    pub fn new(settings: &EkfSettings) -> Result<Filter> {
        Ok(match settings.filter {
            FilterKind::Quaternion => {
                Filter::Quaternion(Box::new(AttitudeEkf::new(settings.clone())?))
            }
            FilterKind::Deviation => {
                Filter::Deviation(Box::new(DeviationEkf::new(settings.clone())?))
            }
        })
    }
    pub fn gyro(&mut self, t: f64, w: [f64; 3]) {
        match self {
            Filter::Quaternion(f) => f.gyro(t, w),
            Filter::Deviation(f) => f.gyro(t, w),
        }
    }
    pub fn acc(&mut self, t: f64, a: [f64; 3]) {
        match self {
            Filter::Quaternion(f) => f.acc(t, a),
            Filter::Deviation(f) => f.acc(t, a),
        }
    }
    pub fn mag(&mut self, t: f64, m: [f64; 3]) {
        match self {
            Filter::Quaternion(f) => f.mag(t, m),
            Filter::Deviation(f) => f.mag(t, m),
        }
    }
    /// No magnetometer will come (see [`AttitudeEkf::six_axis`]).
    pub fn six_axis(&mut self) {
        match self {
            Filter::Quaternion(f) => f.six_axis(),
            Filter::Deviation(f) => f.six_axis(),
        }
    }
    pub fn attitude(&self) -> Option<nalgebra::UnitQuaternion<f64>> {
        match self {
            Filter::Quaternion(f) => f.attitude(),
            Filter::Deviation(f) => f.attitude(),
        }
    }
    /// The covariance of the orientation deviation (rad², earth frame), where the filter
    /// has one (the deviation filter).
    pub fn deviation_cov(&self) -> Option<nalgebra::Matrix3<f64>> {
        match self {
            Filter::Quaternion(_) => None,
            Filter::Deviation(f) => Some(f.deviation_cov()),
        }
    }
    /// The gyroscope bias the attitude assumes, where the filter learns one.
    pub fn total_gyro_bias(&self) -> Option<nalgebra::Vector3<f64>> {
        match self {
            Filter::Quaternion(_) => None,
            Filter::Deviation(f) => Some(f.total_gyro_bias()),
        }
    }
    pub fn stats(&self) -> EkfStats {
        match self {
            Filter::Quaternion(f) => f.stats(),
            Filter::Deviation(f) => f.stats(),
        }
    }
}

/// The attitude per gyroscope sample over a recording read whole: with
/// `smooth_heading` the forward and backward passes' heading combined
/// ([`super::smooth::estimate_smoothed`]), else the filter's ([`forward`]).
pub fn estimate(inputs: &Inputs, settings: &EkfSettings) -> Result<AttitudeTrack> {
    if settings.smooth_heading {
        super::smooth::estimate_smoothed(inputs, settings)
    } else {
        forward(inputs, settings)
    }
}

/// Runs the filter over the merged streams (batch mode is this loop over the stream): the
/// attitude after each gyroscope sample once the filter has started.
pub fn forward(inputs: &Inputs, settings: &EkfSettings) -> Result<AttitudeTrack> {
    super::smooth::forward(inputs, settings)
}

/// The attitude of a recording read as it streams ([`crate::io::stream`]), in memory that
/// does not grow with it: `on_state(t, q)` after each gyroscope sample once the filter has
/// started, as [`forward`] would store it (samples merged in time order, at equal times the
/// gyroscope first, calibrations applied per sample). Returns the filter's statistics and
/// the notes [`select`] gives. The recording's rows must be in time order across sensors
/// (as pdr writes them); a sensor silent for over [`crate::io::stream::MAX_WAIT_S`] is not
/// waited for.
pub fn estimate_streamed(
    streamed: &mut crate::io::stream::Streamed,
    calibs: &[Calibration],
    settings: &EkfSettings,
    on_state: &mut dyn FnMut(f64, UnitQuaternion<f64>) -> Result<()>,
) -> Result<(EkfStats, Vec<String>)> {
    use crate::io::stream::{MAX_WAIT_S, TimeMerge};
    // Which streams, as `select` says (and its errors for a missing one).
    let present: Vec<SensorKind> = [
        SensorKind::Gyroscope,
        SensorKind::Accelerometer,
        SensorKind::Magnetometer,
    ]
    .into_iter()
    .filter(|k| streamed.kinds.contains(k))
    .collect();
    let notes = {
        let mut probe = streamed.rec.clone();
        for &k in &present {
            probe.devices[0].streams.push(Stream::xyz(k));
        }
        select(&probe, calibs)?.notes
    };
    let mut ekf = Filter::new(settings)?;
    if !present.contains(&SensorKind::Magnetometer) {
        ekf.six_axis();
    }
    let calib = |k: SensorKind| calibs.iter().find(|c| c.sensor == k);
    let (cg, ca, cm) = (
        calib(SensorKind::Gyroscope),
        calib(SensorKind::Accelerometer),
        calib(SensorKind::Magnetometer),
    );
    let fix = |c: Option<&Calibration>, x: [f64; 3]| c.map_or(x, |c| c.apply(x));
    let mut merge = TimeMerge::new(&present, MAX_WAIT_S);
    let mut row = Vec::new();
    loop {
        row.clear();
        let more = streamed.source.next_row(&mut row)?;
        for s in row.drain(..) {
            merge.push(s);
        }
        while let Some(s) = merge.pop(!more) {
            match s.kind {
                SensorKind::Gyroscope => {
                    ekf.gyro(s.t, fix(cg, s.xyz()));
                    if let Some(q) = ekf.attitude() {
                        on_state(s.t, q)?;
                    }
                }
                SensorKind::Accelerometer => ekf.acc(s.t, fix(ca, s.xyz())),
                _ => ekf.mag(s.t, fix(cm, s.xyz())),
            }
        }
        if !more {
            break;
        }
    }
    Ok((ekf.stats(), notes))
}

/// The CSV header of [`AttitudeTrack::csv`].
pub fn csv_header(euler: bool) -> &'static str {
    if euler {
        "t,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg\n"
    } else {
        "t,qw,qx,qy,qz\n"
    }
}

/// One row of [`AttitudeTrack::csv`].
pub fn push_csv_row(
    text: &mut String,
    t: f64,
    q: UnitQuaternion<f64>,
    correction: &UnitQuaternion<f64>,
    euler: bool,
) {
    use crate::io::text::push_fixed;
    let q = correction * q;
    push_fixed(text, t, 5);
    for v in [q.w, q.i, q.j, q.k] {
        text.push(',');
        push_fixed(text, v, 6);
    }
    if euler {
        let (roll, pitch, yaw) = q.euler_angles();
        for v in [yaw, pitch, roll] {
            text.push(',');
            push_fixed(text, v.to_degrees(), 3);
        }
    }
    text.push('\n');
}

impl AttitudeTrack {
    /// The track as CSV `t,qw,qx,qy,qz[,yaw_deg,pitch_deg,roll_deg]` (body → ENU after
    /// `correction`, e.g. the declination's), one row per state or, with `rate_hz`, by
    /// slerp on a uniform grid (no row across gaps over 0.5 s).
    pub fn csv(
        &self,
        correction: &UnitQuaternion<f64>,
        euler: bool,
        rate_hz: Option<f64>,
    ) -> Result<String> {
        let mut text = String::from(csv_header(euler));
        let mut row = |t: f64, q: UnitQuaternion<f64>| {
            push_csv_row(&mut text, t, q, correction, euler);
        };
        match rate_hz {
            Some(hz) if hz > 0.0 && hz <= MAX_RATE_HZ => {
                if let (Some(&t0), Some(&t1)) = (self.t.first(), self.t.last()) {
                    let n = ((t1 - t0) * hz).floor();
                    if n > MAX_ROWS {
                        return Err(Error::Settings(format!(
                            "{hz} Hz over {:.0} s is {n} rows, more than {MAX_ROWS}: lower the rate",
                            t1 - t0
                        )));
                    }
                    // t0 + k/hz, not t += 1/hz: at Unix-time magnitudes a small step would
                    // stop advancing t.
                    for k in 0..=n as u64 {
                        let t = t0 + k as f64 / hz;
                        if let Some(q) = super::quat::interpolate(&self.t, &self.q, t, 0.5) {
                            row(t, q);
                        }
                    }
                }
            }
            Some(hz) => {
                return Err(Error::Settings(format!(
                    "the output rate must lie between 0 and {MAX_RATE_HZ} Hz; got {hz}"
                )));
            }
            None => {
                for (t, q) in self.t.iter().zip(&self.q) {
                    row(*t, *q);
                }
            }
        }
        Ok(text)
    }
}
