//! The attitude filter, streaming (per-sensor updates) and batch.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use pdr::attitude::{self, AttitudeFilter as Filter, EkfStats};

use crate::arrays::{mat, rows, sensor, times, vec1};
use crate::errors::OrPy;
use crate::recording::Recording;
use crate::settings::resolve;

/// The attitude filter (pdr's settings `[attitude]`), sample by sample.
#[pyclass(module = "pdr._pdr")]
pub struct AttitudeFilter {
    f: Filter,
    last: [f64; 3],
    before: EkfStats,
    after: EkfStats,
}

impl AttitudeFilter {
    fn order(&mut self, i: usize, t: f64, what: &str) -> PyResult<()> {
        crate::arrays::in_order(&mut self.last[i], t, what)?;
        self.before = self.f.stats();
        Ok(())
    }
}

#[pymethods]
impl AttitudeFilter {
    #[new]
    fn new(preset: &str, overrides: &str) -> PyResult<Self> {
        let s = resolve(preset, overrides, false).or_py()?;
        let f = Filter::new(&s.attitude).or_py()?;
        let st = f.stats();
        Ok(AttitudeFilter {
            f,
            last: [f64::NEG_INFINITY; 3],
            before: st,
            after: st,
        })
    }
    /// No magnetometer samples will come: the filter starts from gravity alone (heading
    /// relative to the start) as soon as its averaging window is full.
    fn six_axis(&mut self) {
        self.f.six_axis();
    }
    /// Time update with a gyroscope sample (t in s, w in rad/s, body axes).
    fn update_gyro(&mut self, t: f64, w: Vec<f64>) -> PyResult<()> {
        let w = sensor::<3>(pdr::SensorKind::Gyroscope, t, w)?;
        self.order(0, t, "gyroscope")?;
        self.f.gyro(t, w);
        self.after = self.f.stats();
        Ok(())
    }
    /// Measurement update with an accelerometer sample (m/s²); false when gated out.
    fn update_accel(&mut self, t: f64, a: Vec<f64>) -> PyResult<bool> {
        let a = sensor::<3>(pdr::SensorKind::Accelerometer, t, a)?;
        self.order(1, t, "accelerometer")?;
        self.f.acc(t, a);
        self.after = self.f.stats();
        Ok(self.after.acc_updates > self.before.acc_updates)
    }
    /// Measurement update with a magnetometer sample (µT); false when gated or rejected.
    fn update_mag(&mut self, t: f64, m: Vec<f64>) -> PyResult<bool> {
        let m = sensor::<3>(pdr::SensorKind::Magnetometer, t, m)?;
        self.order(2, t, "magnetometer")?;
        self.f.mag(t, m);
        self.after = self.f.stats();
        Ok(self.after.mag_updates > self.before.mag_updates)
    }
    /// (w, x, y, z), body → East-North-Up (magnetic north); None while initialising.
    #[getter]
    fn quaternion(&self) -> Option<(f64, f64, f64, f64)> {
        self.f.attitude().map(|q| (q.w, q.i, q.j, q.k))
    }
    #[getter]
    fn initialising(&self) -> bool {
        self.f.attitude().is_none()
    }
    /// The last accelerometer sample was gated out (its magnitude far from gravity).
    #[getter]
    fn accel_gated(&self) -> bool {
        self.after.acc_gated > self.before.acc_gated
    }
    /// The last magnetometer sample was gated (magnitude or dip off the reference).
    #[getter]
    fn mag_gated(&self) -> bool {
        self.after.mag_gated > self.before.mag_gated
    }
    /// The last magnetometer sample was rejected (it disagreed with the gyroscope heading).
    #[getter]
    fn mag_rejected(&self) -> bool {
        self.after.mag_rejected > self.before.mag_rejected
    }
    /// Counts of what the filter did.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        stats_dict(py, &self.f.stats())
    }
}

fn stats_dict<'py>(py: Python<'py>, s: &EkfStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("gyro_updates", s.gyro_updates)?;
    d.set_item("acc_updates", s.acc_updates)?;
    d.set_item("acc_gated", s.acc_gated)?;
    d.set_item("mag_updates", s.mag_updates)?;
    d.set_item("mag_gated", s.mag_gated)?;
    d.set_item("mag_rejected", s.mag_rejected)?;
    d.set_item("relative_heading", s.relative_heading)?;
    d.set_item("mag_aligned", s.mag_aligned)?;
    Ok(d)
}

fn stream(kind: pdr::SensorKind, t: Vec<f64>, data: Vec<f64>) -> pdr::Stream {
    let mut s = pdr::Stream::xyz(kind);
    s.t = t;
    s.data = data;
    s
}

type Quats<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyDict>,
);

/// The filter over whole arrays: the attitude after every gyroscope sample, (N, 4) rows of
/// w, x, y, z aligned with `t_gyr` (NaN rows while initialising).
#[pyfunction]
pub fn estimate_attitude<'py>(
    py: Python<'py>,
    t_gyr: PyReadonlyArray1<'py, f64>,
    gyr: PyReadonlyArray2<'py, f64>,
    t_acc: PyReadonlyArray1<'py, f64>,
    acc: PyReadonlyArray2<'py, f64>,
    t_mag: PyReadonlyArray1<'py, f64>,
    mag: PyReadonlyArray2<'py, f64>,
    preset: &str,
    overrides: &str,
) -> PyResult<Quats<'py>> {
    let s = resolve(preset, overrides, false).or_py()?;
    let tg = times(&t_gyr, "gyroscope")?;
    let g = rows(&gyr, tg.len(), 3, "gyroscope")?;
    let ta = times(&t_acc, "accelerometer")?;
    let a = rows(&acc, ta.len(), 3, "accelerometer")?;
    let tm = times(&t_mag, "magnetometer")?;
    let m = rows(&mag, tm.len(), 3, "magnetometer")?;
    let inputs = attitude::Inputs {
        gyro: stream(pdr::SensorKind::Gyroscope, tg, g),
        acc: stream(pdr::SensorKind::Accelerometer, ta, a),
        mag: stream(pdr::SensorKind::Magnetometer, tm, m),
        notes: Vec::new(),
    };
    let (q, stats) = py
        .detach(|| -> pdr::Result<_> {
            let track = attitude::estimate(&inputs, &s.attitude)?;
            // Aligned with the gyroscope samples: the track has a state per sample once
            // initialised (its times are a subsequence of the gyroscope's).
            let mut out = vec![f64::NAN; inputs.gyro.t.len() * 4];
            let mut k = 0;
            for (i, &t) in inputs.gyro.t.iter().enumerate() {
                if k < track.t.len() && track.t[k] == t {
                    let q = track.q[k];
                    out[i * 4..i * 4 + 4].copy_from_slice(&[q.w, q.i, q.j, q.k]);
                    k += 1;
                }
            }
            Ok((out, track.stats))
        })
        .or_py()?;
    Ok((
        vec1(py, inputs.gyro.t),
        mat(py, q, 4),
        stats_dict(py, &stats)?,
    ))
}

/// Times, (N, 4) quaternions, the stream notes and the filter's counts.
type RecordingAttitude<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Vec<String>,
    Bound<'py, PyDict>,
);

/// The attitude of a recording exactly as `pdr attitude` computes it (the platform's
/// corrected streams): the states' times, (N, 4) quaternions, the stream notes, stats.
#[pyfunction]
pub fn recording_attitude<'py>(
    py: Python<'py>,
    rec: &Recording,
    preset: &str,
    overrides: &str,
) -> PyResult<RecordingAttitude<'py>> {
    let s = resolve(preset, overrides, false).or_py()?;
    let r = rec.rec.clone();
    let (inputs, track) = py
        .detach(|| -> pdr::Result<_> {
            let inputs = attitude::inputs(&r, &[])?;
            let track = attitude::estimate(&inputs, &s.attitude)?;
            Ok((inputs, track))
        })
        .or_py()?;
    let q: Vec<f64> = track.q.iter().flat_map(|q| [q.w, q.i, q.j, q.k]).collect();
    Ok((
        vec1(py, track.t),
        mat(py, q, 4),
        inputs.notes,
        stats_dict(py, &track.stats)?,
    ))
}
