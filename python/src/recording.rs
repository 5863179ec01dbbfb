//! Recordings: read with any of pdr's readers, or built from a caller's arrays.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::{mat, rows, times, vec1};
use crate::errors::{OrPy, bad_array};

/// A recording held by the native module (shared, never copied, by `track` and friends).
#[pyclass(frozen, module = "pdr._pdr")]
pub struct Recording {
    pub rec: Arc<pdr::Recording>,
}

#[pymethods]
impl Recording {
    #[getter]
    fn name(&self) -> String {
        self.rec.name.clone()
    }
    #[getter]
    fn source(&self) -> String {
        self.rec.source.display().to_string()
    }
    #[getter]
    fn format(&self) -> &'static str {
        self.rec.format.name()
    }
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.rec.notes.clone()
    }
    /// `(name, model)` of each device, the phone first.
    fn devices(&self) -> Vec<(String, Option<String>)> {
        self.rec
            .devices
            .iter()
            .map(|d| (d.name.clone(), d.model.clone()))
            .collect()
    }
    /// Device `i`'s streams: `(kind, unit, columns, t (N,), values (N, k))`.
    fn streams<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyList>> {
        let d = self.rec.devices.get(i).ok_or_else(|| {
            bad_array(format!(
                "the recording has {} device(s), not {}",
                self.rec.devices.len(),
                i + 1
            ))
        })?;
        let out = PyList::empty(py);
        for s in &d.streams {
            out.append((
                s.kind.name(),
                s.kind.unit(),
                s.columns.clone(),
                vec1(py, s.t.clone()),
                mat(py, s.data.clone(), s.width()),
            ))?;
        }
        Ok(out)
    }
    /// Metadata: the walker's height, carrying mode, and the reader's other keys.
    fn meta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.rec.meta;
        let d = PyDict::new(py);
        d.set_item("person_height_m", m.person_height_m)?;
        d.set_item("carrying_mode", m.carrying_mode.clone())?;
        for (k, v) in &m.extra {
            d.set_item(k, v)?;
        }
        Ok(d)
    }
    /// Ground truth: `steps` (N,), `waypoints` (N, 3: t, x, y), `orientation` (t (N,),
    /// q (N, 4)), `distance_m`, `events` [(t, kind, confidence, device)]; None where absent.
    fn truth<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = &self.rec.truth;
        let d = PyDict::new(py);
        d.set_item("steps", t.steps.clone().map(|s| vec1(py, s)))?;
        d.set_item(
            "waypoints",
            t.waypoints
                .as_ref()
                .map(|w| mat(py, w.iter().flat_map(|w| [w.t, w.x, w.y]).collect(), 3)),
        )?;
        d.set_item(
            "waypoint_floors",
            t.waypoints.as_ref().map(|w| {
                vec1(
                    py,
                    w.iter()
                        .map(|w| w.floor.map_or(f64::NAN, f64::from))
                        .collect(),
                )
            }),
        )?;
        d.set_item(
            "orientation",
            t.orientation.as_ref().map(|o| {
                (
                    vec1(py, o.iter().map(|p| p.t).collect()),
                    mat(py, o.iter().flat_map(|p| p.q).collect(), 4),
                )
            }),
        )?;
        d.set_item("distance_m", t.distance_m)?;
        d.set_item(
            "events",
            t.events.as_ref().map(|e| {
                e.iter()
                    .map(|e| (e.t, e.kind.clone(), e.confidence, e.device.clone()))
                    .collect::<Vec<_>>()
            }),
        )?;
        Ok(d)
    }
}

pub fn format_of(name: Option<&str>) -> PyResult<Option<pdr::Format>> {
    match name {
        None | Some("auto") => Ok(None),
        Some(n) => n
            .parse::<pdr::Format>()
            .map(Some)
            .map_err(|e| crate::errors::to_py(pdr::Error::Settings(e))),
    }
}

/// Reads a recording (file or folder) with pdr's readers; `format` None sniffs it.
#[pyfunction]
#[pyo3(signature = (path, format=None))]
pub fn read(py: Python<'_>, path: PathBuf, format: Option<&str>) -> PyResult<Recording> {
    let f = format_of(format)?;
    let rec = py.detach(|| pdr::io::read(&path, f)).or_py()?;
    Ok(Recording { rec: Arc::new(rec) })
}

/// The recordings under `paths` (files as given, folders searched), as pdr's batch
/// commands find them.
#[pyfunction]
pub fn find_recordings(py: Python<'_>, paths: Vec<PathBuf>) -> PyResult<Vec<String>> {
    let found = py.detach(|| pdr::io::find_recordings(&paths)).or_py()?;
    Ok(found.iter().map(|p| p.display().to_string()).collect())
}

type DeviceArrays<'py> = (
    String,
    Vec<(
        String,
        PyReadonlyArray1<'py, f64>,
        PyReadonlyArray2<'py, f64>,
    )>,
);

/// A recording from arrays: `devices` = [(name, [(kind, t, values (N, k))])], SI units.
#[pyfunction]
#[pyo3(signature = (name, devices, steps=None, waypoints=None, distance_m=None, height_m=None, carrying_mode=None))]
pub fn from_arrays(
    name: String,
    devices: Vec<DeviceArrays<'_>>,
    steps: Option<PyReadonlyArray1<'_, f64>>,
    waypoints: Option<PyReadonlyArray2<'_, f64>>,
    distance_m: Option<f64>,
    height_m: Option<f64>,
    carrying_mode: Option<String>,
) -> PyResult<Recording> {
    let mut rec = pdr::Recording::new(Path::new(&name), pdr::Format::Csv);
    rec.name = name.clone();
    rec.notes
        .push("built from arrays (SI units assumed)".into());
    for (dev, streams) in devices {
        let mut d = pdr::Device::new(&dev);
        for (kind, t, v) in streams {
            let k = pdr::SensorKind::from_name(&kind).ok_or_else(|| {
                let all: Vec<&str> = pdr::SensorKind::ALL.iter().map(|k| k.name()).collect();
                bad_array(format!(
                    "unknown sensor '{kind}'; use one of {}",
                    all.join(", ")
                ))
            })?;
            let what = format!("{dev} {kind}");
            let t = times(&t, &what)?;
            let width = v.shape()[1];
            use pdr::SensorKind as K;
            let widths: &[usize] = match k {
                K::RotationVector => &[4],
                K::Pressure | K::StepCounter => &[1],
                K::AccelerometerUncalibrated
                | K::GyroscopeUncalibrated
                | K::MagnetometerUncalibrated => &[3, 6],
                _ => &[3],
            };
            if !widths.contains(&width) {
                return Err(bad_array(format!(
                    "{what}: expected an array of shape (N, {}), got (N, {width})",
                    widths
                        .iter()
                        .map(|w| w.to_string())
                        .collect::<Vec<_>>()
                        .join(" or ")
                )));
            }
            let data = rows(&v, t.len(), width, &what)?;
            let columns: Vec<String> = match (k, width) {
                (pdr::SensorKind::RotationVector, 4) => {
                    ["qw", "qx", "qy", "qz"].map(String::from).to_vec()
                }
                (_, 1) => vec!["value".into()],
                (_, 3) => ["x", "y", "z"].map(String::from).to_vec(),
                (_, 6) => ["x", "y", "z", "bias_x", "bias_y", "bias_z"]
                    .map(String::from)
                    .to_vec(),
                _ => (0..width).map(|i| format!("v{i}")).collect(),
            };
            d.streams.push(pdr::Stream {
                kind: k,
                columns,
                t,
                data,
            });
        }
        rec.devices.push(d);
    }
    if let Some(s) = steps {
        rec.truth.steps = Some(times(&s, "steps")?);
    }
    if let Some(w) = waypoints {
        let n = w.shape()[0];
        let v = rows(&w, n, 3, "waypoints (t, x, y)")?;
        rec.truth.waypoints = Some(
            v.chunks(3)
                .map(|r| pdr::Waypoint {
                    t: r[0],
                    x: r[1],
                    y: r[2],
                    floor: None,
                })
                .collect(),
        );
    }
    pdr::io::check_plausible(&rec).map_err(|e| bad_array(e.to_string()))?;
    rec.truth.distance_m = distance_m;
    rec.meta.person_height_m = height_m;
    rec.meta.carrying_mode = carrying_mode;
    Ok(Recording { rec: Arc::new(rec) })
}

/// Simulates a walk on the bundled office floor (phone + watch, with exact truth) and
/// writes it and its map into `out` (a folder `read` reads, `map="auto"` finds the plan).
#[pyfunction]
#[pyo3(signature = (out, minutes=None, seed=None))]
pub fn simulate(
    py: Python<'_>,
    out: PathBuf,
    minutes: Option<f64>,
    seed: Option<u64>,
) -> PyResult<String> {
    py.detach(|| {
        let mut s = pdr::sim::SimSettings::default();
        if let Some(m) = minutes {
            s.minutes = m;
        }
        if let Some(seed) = seed {
            s.seed = seed;
        }
        s.check()?;
        let map = pdr::sim::floor::bundled();
        let sim = pdr::sim::simulate(&map, None, &s)?;
        sim.write(&out)?;
        pdr::map::save(&map, &out, "map")
    })
    .or_py()?;
    Ok(out.display().to_string())
}
