//! Floor plans, the whole chain on a recording (`track`), and the streaming `Tracker`.

use std::path::PathBuf;
use std::sync::{Arc, LazyLock};

use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use pdr::filter::StartSpec;
use pdr::pipeline::{self, MapCache, Options, TrackJob};
use pdr::tracker::{self, MapSetup, TrackerSetup, Update};

use crate::arrays::{mat, sensor, vec1};
use crate::errors::{OrPy, bad_array};
use crate::recording::Recording;
use crate::settings::resolve;

/// Maps loaded once per process (a batch, or a Dask worker's tasks, share them).
pub static MAPS: LazyLock<MapCache> = LazyLock::new(MapCache::default);

/// A floor plan: walls, free space and landmarks, in metres.
#[pyclass(frozen, module = "pdr._pdr")]
pub struct Map {
    pub map: Arc<pdr::map::FloorMap>,
}

#[pymethods]
impl Map {
    #[getter]
    fn name(&self) -> String {
        self.map.name.clone()
    }
    /// (x_min, y_min, x_max, y_max) of the plan, m.
    #[getter]
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let g = &self.map.grid;
        let (w, h) = g.size_m();
        (g.origin[0], g.origin[1], g.origin[0] + w, g.origin[1] + h)
    }
    /// The landmarks: (x, y, kind).
    fn landmarks(&self) -> Vec<(f64, f64, String)> {
        self.map
            .landmarks
            .iter()
            .map(|l| (l.x, l.y, l.kind.clone()))
            .collect()
    }
    /// Whether (x, y) is walkable.
    fn is_free(&self, x: f64, y: f64) -> bool {
        self.map.grid.is_free(x, y)
    }
}

/// Loads a map spec (TOML), a GeoJSON plan or an ILC floor folder.
#[pyfunction]
pub fn load_map(py: Python<'_>, spec: PathBuf) -> PyResult<Map> {
    let map = py.detach(|| pdr::map::load(&spec)).or_py()?;
    Ok(Map { map: Arc::new(map) })
}

/// The map argument: a `Map`, a spec path (or `auto`, the recording's own), or None.
pub fn map_arg(
    rec: &pdr::Recording,
    map: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<Arc<pdr::map::FloorMap>>> {
    let Some(m) = map else { return Ok(None) };
    if m.is_none() {
        return Ok(None);
    }
    if let Ok(m) = m.cast::<Map>() {
        return Ok(Some(m.get().map.clone()));
    }
    let spec: PathBuf = m.extract()?;
    MAPS.get(rec, &spec).map(Some).or_py()
}

/// The job a `track` call runs: settings (preset + overrides), start, events, height.
pub fn job(
    preset: &str,
    overrides: &str,
    eval: bool,
    start: &str,
    events: Option<&str>,
    height_m: Option<f64>,
    landmarks: Option<PathBuf>,
) -> pdr::Result<TrackJob> {
    let settings = resolve(preset, overrides, eval)?;
    let start: StartSpec = start.parse()?;
    let events = match events {
        None => pdr::events::EventSource::None,
        Some(spec) => pdr::events::EventSource::parse(std::path::Path::new(spec))?.0,
    };
    if let Some(h) = height_m {
        pdr::config::check_height(h)?;
    }
    Ok(TrackJob {
        options: Options {
            settings,
            calibs: Vec::new(),
            height_m,
        },
        start,
        start_time: None,
        extra_landmarks: match landmarks {
            Some(p) => pdr::map::landmarks::load(&p)?,
            None => Vec::new(),
        },
        events,
        snapshot: 0,
        progress: Default::default(),
        // The first waypoint's floor, else 0 with a barometer.
        start_floor: None,
        declination_auto: false,
    })
}

/// A trajectory as arrays: t, x, y, heading (rad, clockwise from north), std (N, 2; NaN for
/// dead reckoning), floor (NaN where unknown).
pub fn trajectory<'py>(py: Python<'py>, poses: &[pdr::Pose]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("t", vec1(py, poses.iter().map(|p| p.t).collect()))?;
    d.set_item("x", vec1(py, poses.iter().map(|p| p.x).collect()))?;
    d.set_item("y", vec1(py, poses.iter().map(|p| p.y).collect()))?;
    d.set_item(
        "heading",
        vec1(py, poses.iter().map(|p| p.heading).collect()),
    )?;
    d.set_item(
        "std",
        mat(
            py,
            poses
                .iter()
                .flat_map(|p| p.std.unwrap_or([f64::NAN; 2]))
                .collect(),
            2,
        ),
    )?;
    d.set_item(
        "floor",
        vec1(
            py,
            poses
                .iter()
                .map(|p| p.floor.map_or(f64::NAN, f64::from))
                .collect(),
        ),
    )?;
    Ok(d)
}

/// The whole chain on a recording, as `pdr track` runs it.
#[pyfunction]
#[pyo3(signature = (rec, map, start, preset, overrides, events=None, height_m=None, landmarks=None, event_list=None))]
pub fn track<'py>(
    py: Python<'py>,
    rec: &Recording,
    map: Option<&Bound<'py, PyAny>>,
    start: &str,
    preset: &str,
    overrides: &str,
    events: Option<&str>,
    height_m: Option<f64>,
    landmarks: Option<PathBuf>,
    event_list: Option<Vec<(f64, String, f64)>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut job = job(preset, overrides, false, start, events, height_m, landmarks).or_py()?;
    if let Some(list) = event_list {
        // The caller's own events (t on the recording's clock, kind, confidence 0..1).
        let mut ev = Vec::with_capacity(list.len());
        for (t, kind, c) in list {
            if !t.is_finite() || !(0.0..=1.0).contains(&c) || kind.trim().is_empty() {
                return Err(bad_array(format!(
                    "an event is (t, kind[, confidence 0..1]) with a finite t; got ({t}, {kind:?}, {c})"
                )));
            }
            ev.push(pdr::Event::new(t, kind.trim(), c));
        }
        ev.sort_by(|a, b| a.t.total_cmp(&b.t));
        job.events = pdr::events::EventSource::Log(ev);
    }
    let r = rec.rec.clone();
    let map = map_arg(&r, map)?;
    let run = py.detach(|| pipeline::track(&r, &job, map)).or_py()?;
    let d = PyDict::new(py);
    let s = &run.sh.steps;
    d.set_item("steps_t", vec1(py, s.iter().map(|s| s.t).collect()))?;
    d.set_item(
        "steps_length",
        vec1(
            py,
            s.iter().map(|s| s.length_m.unwrap_or(f64::NAN)).collect(),
        ),
    )?;
    d.set_item(
        "steps_heading",
        vec1(
            py,
            s.iter().map(|s| s.heading.unwrap_or(f64::NAN)).collect(),
        ),
    )?;
    d.set_item("shs", trajectory(py, &run.shs)?)?;
    match &run.filter {
        Some(f) => {
            d.set_item("filter", trajectory(py, &f.track)?)?;
            d.set_item(
                "smoothed",
                f.smoothed
                    .as_deref()
                    .map(|s| trajectory(py, s))
                    .transpose()?,
            )?;
        }
        None => {
            d.set_item("filter", py.None())?;
            d.set_item("smoothed", py.None())?;
        }
    }
    let mut notes = run.sh.notes.clone();
    notes.extend(run.notes());
    d.set_item("notes", notes)?;
    d.set_item("warnings", run.warnings.clone())?;
    d.set_item(
        "events",
        run.events
            .iter()
            .map(|e| (e.t, e.kind.clone(), e.confidence, e.device.clone()))
            .collect::<Vec<_>>(),
    )?;
    Ok(d)
}

/// The library's streaming tracker.
#[pyclass(module = "pdr._pdr")]
pub struct Tracker {
    t: tracker::Tracker,
    last: [f64; 5],
}

fn updates<'py>(py: Python<'py>, ups: Vec<Update>) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for u in ups {
        match u {
            Update::Step(s) => out.append(("step", s.t, s.length_m, s.heading))?,
            Update::DeadReckoned(p) => {
                out.append(("dead_reckoned", p.t, p.x, p.y, p.heading, p.std, p.floor))?
            }
            Update::Filtered(p) => {
                out.append(("filtered", p.t, p.x, p.y, p.heading, p.std, p.floor))?
            }
            Update::Smoothed(p) => {
                out.append(("smoothed", p.t, p.x, p.y, p.heading, p.std, p.floor))?
            }
            Update::Attitude(t, q) => out.append(("attitude", t, (q.w, q.i, q.j, q.k)))?,
            Update::Particles(ps) => {
                let xy: Vec<f64> = ps
                    .iter()
                    .flat_map(|p| [f64::from(p[0]), f64::from(p[1])])
                    .collect();
                let a: Bound<'py, PyArray2<f64>> = mat(py, xy, 2);
                out.append(("particles", a))?
            }
            Update::FloorChange(c) => {
                out.append(("floor_change", c.t(), c.floors, c.height_m, c.via))?
            }
        }
    }
    Ok(out)
}

impl Tracker {
    fn check(&mut self, i: usize, t: f64, what: &str) -> PyResult<()> {
        crate::arrays::in_order(&mut self.last[i], t, what)
    }
}

#[pymethods]
impl Tracker {
    /// `start`: None (0,0 at `t0`), "x,y", "x,y,heading_deg" or "anywhere"; `t0` the start
    /// time on the sensors' clock; `building`: a building spec's path (the map, when not
    /// given, is the start floor's plan).
    #[new]
    #[pyo3(signature = (preset, overrides, map=None, start=None, t0=0.0, height_m=None, person=None, carrying_mode=None, attitude_updates=false, snapshot=0, six_axis=false, start_floor=None, building=None))]
    fn new(
        preset: &str,
        overrides: &str,
        map: Option<&Bound<'_, Map>>,
        start: Option<&str>,
        t0: f64,
        height_m: Option<f64>,
        person: Option<String>,
        carrying_mode: Option<String>,
        attitude_updates: bool,
        snapshot: usize,
        six_axis: bool,
        start_floor: Option<i32>,
        building: Option<std::path::PathBuf>,
    ) -> PyResult<Self> {
        let settings = resolve(preset, overrides, false).or_py()?;
        let building = match building {
            Some(p) => Some(std::sync::Arc::new(pdr::map::load_building(&p).or_py()?)),
            None => None,
        };
        let setup_map = match (building, map) {
            (b, Some(m)) => Some(MapSetup {
                map: m.get().map.clone(),
                extra_landmarks: Vec::new(),
                building: b,
            }),
            (Some(b), None) => Some(MapSetup::in_building(b, start_floor.unwrap_or(0)).or_py()?),
            (None, None) => None,
        };
        let start = match start {
            None => None,
            Some(s) => {
                let spec: StartSpec = s.parse().or_py()?;
                let filter = match spec {
                    StartSpec::Point(p) => pdr::filter::Start::Point(p),
                    StartSpec::Pose(p, h) => pdr::filter::Start::Pose(p, h.to_radians()),
                    StartSpec::Anywhere => pdr::filter::Start::Anywhere,
                    _ => {
                        return Err(crate::errors::to_py(pdr::Error::Settings(
                            "a streaming tracker has no waypoints: give the start as x,y, x,y,heading or anywhere".into(),
                        )));
                    }
                };
                let point = match spec {
                    StartSpec::Point(p) | StartSpec::Pose(p, _) => p,
                    _ => [0.0, 0.0],
                };
                Some(pdr::filter::ResolvedStart { filter, point, t0 })
            }
        };
        if let (Some(m), Some(s)) = (&setup_map, &start)
            && let StartSpec::Point(p) | StartSpec::Pose(p, _) = match s.filter {
                pdr::filter::Start::Point(p) => StartSpec::Point(p),
                pdr::filter::Start::Pose(p, h) => StartSpec::Pose(p, h),
                pdr::filter::Start::Anywhere => StartSpec::Anywhere,
            }
        {
            pdr::filter::check_start(p, settings.filter.start_radius_m, &m.map.grid).or_py()?;
        }
        let start = start.or(Some(pdr::filter::ResolvedStart {
            filter: pdr::filter::Start::Point([0.0, 0.0]),
            point: [0.0, 0.0],
            t0,
        }));
        let setup = TrackerSetup {
            options: Options {
                settings,
                calibs: Vec::new(),
                height_m,
            },
            height_m,
            person,
            carrying_mode,
            start,
            map: setup_map,
            attitude_updates,
            snapshot,
            six_axis,
            start_floor,
            // Streaming: the forward filter's heading (nothing to smooth it with yet).
            attitude_track: None,
        };
        Ok(Tracker {
            t: tracker::Tracker::new(setup).or_py()?,
            last: [f64::NEG_INFINITY; 5],
        })
    }
    fn push_accel<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        a: Vec<f64>,
    ) -> PyResult<Bound<'py, PyList>> {
        let a = sensor::<3>(pdr::SensorKind::Accelerometer, t, a)?;
        self.check(0, t, "accelerometer")?;
        updates(py, self.t.push_accel(t, a))
    }
    fn push_gyro<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        w: Vec<f64>,
    ) -> PyResult<Bound<'py, PyList>> {
        let w = sensor::<3>(pdr::SensorKind::Gyroscope, t, w)?;
        self.check(1, t, "gyroscope")?;
        updates(py, self.t.push_gyro(t, w))
    }
    fn push_mag<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        m: Vec<f64>,
    ) -> PyResult<Bound<'py, PyList>> {
        let m = sensor::<3>(pdr::SensorKind::Magnetometer, t, m)?;
        self.check(2, t, "magnetometer")?;
        updates(py, self.t.push_mag(t, m))
    }
    fn push_rotation<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: Vec<f64>,
    ) -> PyResult<Bound<'py, PyList>> {
        let q = sensor::<4>(pdr::SensorKind::RotationVector, t, q)?;
        self.check(3, t, "rotation vector")?;
        updates(py, self.t.push_rotation(t, q))
    }
    /// A pressure sample (hPa): the floor track; a floor change comes back as
    /// ("floor_change", t, floors, height_m, via).
    fn push_pressure<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        hpa: f64,
    ) -> PyResult<Bound<'py, PyList>> {
        let [p] = sensor::<1>(pdr::SensorKind::Pressure, t, vec![hpa])?;
        self.check(4, t, "pressure")?;
        updates(py, self.t.push_pressure(t, p))
    }
    /// A landmark event (e.g. "door") at t.
    #[pyo3(signature = (t, kind, confidence=1.0))]
    fn push_event(&mut self, t: f64, kind: &str, confidence: f64) -> PyResult<()> {
        if !t.is_finite() || !(0.0..=1.0).contains(&confidence) {
            return Err(bad_array(format!(
                "an event needs a finite time and a confidence in 0..1; got t = {t}, {confidence}"
            )));
        }
        self.t.push_event(pdr::Event::new(t, kind, confidence));
        Ok(())
    }
    /// The end of the walk: what was still pending (and the smoothed path, with smoothing).
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let ups = self.t.finish().or_py()?;
        updates(py, ups)
    }
    /// What the tracker noted (streams, the filter's start, the accelerometer's gaps, ...).
    fn notes(&self) -> Vec<String> {
        let mut n = self.t.notes().to_vec();
        n.extend(self.t.gap_note());
        n
    }
}
