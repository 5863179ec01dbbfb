//! The step detector, streaming and batch.

use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

use pdr::steps::{self, Step};

use crate::arrays::{rows, sensor, times, vec1};
use crate::errors::OrPy;
use crate::recording::Recording;
use crate::settings::resolve;

/// A step as a tuple: t (s), frequency (Hz, None after a pause), Amax − Amin (m/s²).
type StepTuple = (f64, Option<f64>, f64);

fn tuple(s: &Step) -> StepTuple {
    (s.t, s.frequency_hz, s.acc_range)
}

/// The step detector (settings `[steps]`), sample by sample.
#[pyclass(module = "pdr._pdr")]
pub struct StepDetector {
    d: steps::StepDetector,
    last: f64,
    out: Vec<Step>,
}

#[pymethods]
impl StepDetector {
    #[new]
    fn new(preset: &str, overrides: &str) -> PyResult<Self> {
        let s = resolve(preset, overrides, false).or_py()?;
        Ok(StepDetector {
            d: steps::StepDetector::new(s.steps).or_py()?,
            last: f64::NEG_INFINITY,
            out: Vec::new(),
        })
    }
    /// An accelerometer sample (t in s, m/s²); returns the steps it confirmed.
    fn push(&mut self, t: f64, acc: Vec<f64>) -> PyResult<Vec<StepTuple>> {
        let a = sensor::<3>(pdr::SensorKind::Accelerometer, t, acc)?;
        crate::arrays::in_order(&mut self.last, t, "accelerometer")?;
        self.out.clear();
        self.d.push(t, a, &mut self.out);
        Ok(self.out.iter().map(tuple).collect())
    }
    /// A gyroscope sample (t in s, rad/s) for the handling gate; push them in time order
    /// with the accelerometer's.
    fn push_gyro(&mut self, t: f64, gyro: Vec<f64>) -> PyResult<()> {
        let w = sensor::<3>(pdr::SensorKind::Gyroscope, t, gyro)?;
        self.d.push_gyro(t, w);
        Ok(())
    }
    /// The end of the stream: the steps still pending.
    fn finish(&mut self) -> Vec<StepTuple> {
        self.out.clear();
        self.d.finish(&mut self.out);
        self.out.iter().map(tuple).collect()
    }
}

type StepArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

fn arrays<'py>(py: Python<'py>, s: &[Step]) -> StepArrays<'py> {
    (
        vec1(py, s.iter().map(|s| s.t).collect()),
        vec1(
            py,
            s.iter()
                .map(|s| s.frequency_hz.unwrap_or(f64::NAN))
                .collect(),
        ),
        vec1(py, s.iter().map(|s| s.acc_range).collect()),
    )
}

/// Steps in accelerometer arrays (with a gyroscope's for the handling gate):
/// times, frequencies (NaN after a pause), ranges.
#[pyfunction]
#[pyo3(signature = (t, acc, preset, overrides, gyro_t=None, gyro=None))]
pub fn detect_steps<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    acc: PyReadonlyArray2<'py, f64>,
    preset: &str,
    overrides: &str,
    gyro_t: Option<PyReadonlyArray1<'py, f64>>,
    gyro: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<StepArrays<'py>> {
    let s = resolve(preset, overrides, false).or_py()?;
    let t = times(&t, "accelerometer")?;
    let a = rows(&acc, t.len(), 3, "accelerometer")?;
    let mut stream = pdr::Stream::xyz(pdr::SensorKind::Accelerometer);
    stream.t = t;
    stream.data = a;
    let gyro = match (gyro_t, gyro) {
        (Some(gt), Some(g)) => {
            let gt = times(&gt, "gyroscope")?;
            let mut gs = pdr::Stream::xyz(pdr::SensorKind::Gyroscope);
            gs.data = rows(&g, gt.len(), 3, "gyroscope")?;
            gs.t = gt;
            Some(gs)
        }
        (None, None) => None,
        _ => {
            return Err(crate::errors::bad_array(
                "give the gyroscope as both gyro_t and gyro, or neither",
            ));
        }
    };
    let found = py
        .detach(|| steps::detector::detect_with_gyro(&stream, gyro.as_ref(), &s.steps))
        .or_py()?;
    Ok(arrays(py, &found))
}

/// Steps of a recording, as `pdr steps` finds them.
#[pyfunction]
pub fn recording_steps<'py>(
    py: Python<'py>,
    rec: &Recording,
    preset: &str,
    overrides: &str,
) -> PyResult<StepArrays<'py>> {
    let s = resolve(preset, overrides, false).or_py()?;
    let r = rec.rec.clone();
    let found = py.detach(|| steps::detect_steps(&r, &s.steps)).or_py()?;
    Ok(arrays(py, &found))
}
