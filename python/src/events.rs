//! Landmark events (still, turns, doors, posture, stairs): over a recording, and the
//! streaming detector.

use pyo3::prelude::*;

use pdr::events::detect::{EventDetector as Inner, WristInput};

use crate::arrays::sensor;
use crate::errors::{OrPy, bad_array};
use crate::recording::Recording;
use crate::settings::resolve;

/// An event as a tuple: t (s, the phone's clock), type, confidence.
type EventTuple = (f64, String, f64);
/// The events, the watch's clock offset and its confidence, the notes.
type DetectedTuple = (Vec<EventTuple>, Option<f64>, Option<f64>, Vec<String>);

fn tuples(e: Vec<pdr::events::Event>) -> Vec<EventTuple> {
    e.into_iter().map(|e| (e.t, e.kind, e.confidence)).collect()
}

/// The detectors over a recording, as `pdr events` runs them: the events, the watch's
/// clock offset and its confidence (when estimated), the notes.
#[pyfunction]
pub fn detect_events(
    py: Python<'_>,
    rec: &Recording,
    preset: &str,
    overrides: &str,
) -> PyResult<DetectedTuple> {
    let s = resolve(preset, overrides, false).or_py()?;
    let r = rec.rec.clone();
    let d = py
        .detach(|| {
            let o = pdr::pipeline::Options {
                settings: s.clone(),
                ..Default::default()
            };
            let sh = pdr::pipeline::steps_and_headings(&r, &o)?;
            pdr::events::detect(&r, &sh.steps, &s.events)
        })
        .or_py()?;
    Ok((
        tuples(d.events),
        d.watch_offset_s,
        d.offset_confidence,
        d.notes,
    ))
}

/// Every detector, sample by sample (settings `[events]`).
#[pyclass(module = "pdr._pdr")]
pub struct EventDetector {
    d: Inner,
    last: f64,
}

#[pymethods]
impl EventDetector {
    /// `wrist`: "watch" (with `watch_offset`, watch = phone + offset, s), "phone" or "none".
    #[new]
    fn new(
        preset: &str,
        overrides: &str,
        wrist: &str,
        watch_offset: f64,
        in_hand: bool,
    ) -> PyResult<Self> {
        let s = resolve(preset, overrides, false).or_py()?;
        let wrist = match wrist {
            "watch" => WristInput::Watch {
                offset_s: watch_offset,
            },
            "phone" => WristInput::Phone,
            "none" => WristInput::None,
            w => {
                return Err(bad_array(format!(
                    "wrist wants watch, phone or none, got '{w}'"
                )));
            }
        };
        if !watch_offset.is_finite() {
            return Err(bad_array("watch_offset must be a finite number of seconds"));
        }
        Ok(EventDetector {
            d: Inner::new(&s.events, wrist, in_hand),
            last: f64::NEG_INFINITY,
        })
    }
    /// A phone accelerometer sample (t in s, m/s²); the events it completed.
    fn push_acc(&mut self, t: f64, acc: Vec<f64>) -> PyResult<Vec<EventTuple>> {
        let a = sensor::<3>(pdr::SensorKind::Accelerometer, t, acc)?;
        crate::arrays::in_order(&mut self.last, t, "accelerometer")?;
        Ok(tuples(self.d.push_acc(t, a)))
    }
    /// A phone gyroscope sample (t in s, rad/s).
    fn push_gyro(&mut self, t: f64, gyro: Vec<f64>) -> PyResult<Vec<EventTuple>> {
        let w = sensor::<3>(pdr::SensorKind::Gyroscope, t, gyro)?;
        Ok(tuples(self.d.push_gyro(t, w)))
    }
    /// A watch gyroscope sample (t in s on the watch's clock, rad/s).
    fn push_watch_gyro(&mut self, t: f64, gyro: Vec<f64>) -> PyResult<()> {
        let w = sensor::<3>(pdr::SensorKind::Gyroscope, t, gyro)?;
        self.d.push_watch_gyro(t, w);
        Ok(())
    }
    /// A pressure sample (t in s, hPa).
    fn push_pressure(&mut self, t: f64, hpa: f64) -> PyResult<Vec<EventTuple>> {
        if !(t.is_finite() && hpa.is_finite()) {
            return Err(bad_array("pressure: t and hPa must be finite numbers"));
        }
        Ok(tuples(self.d.push_pressure(t, hpa)))
    }
    /// A detected step at t (s).
    fn push_step(&mut self, t: f64) -> PyResult<()> {
        if !t.is_finite() {
            return Err(bad_array("a step's time must be a finite number"));
        }
        self.d.push_step(t);
        Ok(())
    }
    /// The end of the streams: the events still pending.
    fn finish(&mut self) -> Vec<EventTuple> {
        tuples(self.d.finish())
    }
}
