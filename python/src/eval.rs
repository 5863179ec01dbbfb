//! Batch evaluation: over files with the library's threads, or one recording at a time for
//! a distributed engine (a Dask task per recording), pooled into the CLI's statistics.

use std::path::PathBuf;

use pyo3::prelude::*;
use rayon::prelude::*;

use pdr::eval::batch::{Failure, partition};
use pdr::eval::track::{RecordingScore, report_json, score_run, waypoints_of};
use pdr::pipeline::{self, TrackJob};

use crate::errors::OrPy;
use crate::recording::format_of;
use crate::track::{MAPS, job};

/// `f` on a pool of `threads` threads (0: every core).
fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> pdr::Result<T> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| pdr::Error::Settings(format!("cannot start {threads} threads: {e}")))?;
    Ok(pool.install(f))
}

/// A batch's successes and its failures with their paths.
type Batch<T> = (Vec<T>, Vec<(PathBuf, pdr::Error)>);

/// `f` on every recording found under `paths`, read in `format`, on `threads` threads:
/// what every batch call pools.
fn each_recording<T: Send>(
    paths: &[PathBuf],
    format: Option<pdr::Format>,
    threads: usize,
    f: impl Fn(&pdr::Recording) -> pdr::Result<T> + Sync,
) -> pdr::Result<Batch<T>> {
    let paths = pdr::io::find_recordings(paths)?;
    let results = on_threads(threads, || {
        paths
            .par_iter()
            .map(|p| f(&pdr::io::read(p, format)?))
            .collect::<Vec<_>>()
    })?;
    Ok(partition(&paths, results))
}

/// One recording scored against its waypoints, as `pdr eval track` scores it.
fn score(
    path: &std::path::Path,
    format: Option<pdr::Format>,
    map: Option<&std::path::Path>,
    job: &TrackJob,
) -> pdr::Result<RecordingScore> {
    let rec = pdr::io::read(path, format)?;
    waypoints_of(&rec)?;
    let map = map.map(|m| MAPS.get(&rec, m)).transpose()?;
    let run = pipeline::track(&rec, job, map)?;
    score_run(&rec, &run)
}

/// `pdr eval track --json` over `paths` (files or folders), on `threads` threads (0: all
/// cores), with the GIL released. Returns the JSON text.
#[pyfunction]
#[pyo3(signature = (paths, map, start, preset, overrides, events=None, height_m=None, format=None, threads=0))]
pub fn evaluate_track(
    py: Python<'_>,
    paths: Vec<PathBuf>,
    map: Option<PathBuf>,
    start: &str,
    preset: &str,
    overrides: &str,
    events: Option<&str>,
    height_m: Option<f64>,
    format: Option<&str>,
    threads: usize,
) -> PyResult<String> {
    let job = job(preset, overrides, true, start, events, height_m, None).or_py()?;
    let format = format_of(format)?;
    py.detach(|| -> pdr::Result<String> {
        let paths = pdr::io::find_recordings(&paths)?;
        let results: Vec<pdr::Result<RecordingScore>> = on_threads(threads, || {
            paths
                .par_iter()
                .map(|p| score(p, format, map.as_deref(), &job))
                .collect()
        })?;
        let (rows, failures) = partition(&paths, results);
        Ok(report_json(&rows, &Failure::all(&failures)).to_string())
    })
    .or_py()
}

/// One recording for a distributed batch: `("ok", score)` with the score as JSON text (see
/// `pool_track`), or `("failed" | "skipped", message)`; never raises for the recording's
/// own problems, so that one bad file does not fail the batch.
#[pyfunction]
#[pyo3(signature = (path, map, start, preset, overrides, events=None, height_m=None, format=None))]
pub fn score_track(
    py: Python<'_>,
    path: PathBuf,
    map: Option<PathBuf>,
    start: &str,
    preset: &str,
    overrides: &str,
    events: Option<&str>,
    height_m: Option<f64>,
    format: Option<&str>,
) -> PyResult<(String, String)> {
    let job = job(preset, overrides, true, start, events, height_m, None).or_py()?;
    let format = format_of(format)?;
    Ok(
        py.detach(|| match score(&path, format, map.as_deref(), &job) {
            Ok(s) => ("ok".to_string(), s.to_wire()),
            Err(e) => {
                let f = Failure::new(&path, &e);
                (
                    (if f.skipped { "skipped" } else { "failed" }).to_string(),
                    f.message,
                )
            }
        }),
    )
}

/// Pools `score_track` results (in the order of `paths`) into `pdr eval track --json`.
#[pyfunction]
pub fn pool_track(paths: Vec<String>, results: Vec<(String, String)>) -> PyResult<String> {
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for (p, (status, text)) in paths.into_iter().zip(results) {
        match status.as_str() {
            "ok" => rows.push(RecordingScore::from_wire(&text).or_py()?),
            s => failures.push(Failure {
                path: p,
                message: text,
                skipped: s == "skipped",
            }),
        }
    }
    Ok(report_json(&rows, &failures).to_string())
}

/// `pdr eval steps --json` over `paths`, with the GIL released.
#[pyfunction]
#[pyo3(signature = (paths, preset, overrides, tolerance_s=0.2, debounce_s=0.0, format=None, threads=0))]
pub fn evaluate_steps(
    py: Python<'_>,
    paths: Vec<PathBuf>,
    preset: &str,
    overrides: &str,
    tolerance_s: f64,
    debounce_s: f64,
    format: Option<&str>,
    threads: usize,
) -> PyResult<String> {
    let s = crate::settings::resolve(preset, overrides, false).or_py()?;
    let format = format_of(format)?;
    if !(tolerance_s > 0.0
        && tolerance_s.is_finite()
        && debounce_s >= 0.0
        && debounce_s.is_finite())
    {
        return Err(crate::errors::to_py(pdr::Error::Settings(format!(
            "tolerance_s must be positive and debounce_s non-negative; got {tolerance_s}, {debounce_s}"
        ))));
    }
    py.detach(|| -> pdr::Result<String> {
        let (rows, failures) = each_recording(&paths, format, threads, |rec| {
            pdr::eval::steps::score_recording(rec, &s.steps, tolerance_s, debounce_s)
        })?;
        Ok(pdr::eval::steps::report_json(
            &rows,
            &failures,
            preset,
            &s.steps,
            tolerance_s,
            debounce_s,
        )
        .to_string())
    })
    .or_py()
}

/// `pdr fit-steps --json` over `paths`: a step-length model's constants fitted by least
/// squares on walks of known length (a stated distance, else the lines between waypoints on
/// one floor), on `threads` threads with the GIL released. Returns the profile's JSON with
/// `failed` and `skipped` lists; raises when no walk is left to fit on.
#[pyfunction]
#[pyo3(signature = (paths, model, preset, overrides, per_person=false, height_m=None, format=None, threads=0))]
#[allow(clippy::too_many_arguments)]
pub fn fit_steps(
    py: Python<'_>,
    paths: Vec<PathBuf>,
    model: &str,
    preset: &str,
    overrides: &str,
    per_person: bool,
    height_m: Option<f64>,
    format: Option<&str>,
    threads: usize,
) -> PyResult<String> {
    let s = crate::settings::resolve(preset, overrides, false).or_py()?;
    let model: pdr::steps::LengthModel = model.parse().map_err(pdr::Error::Settings).or_py()?;
    if let Some(h) = height_m {
        pdr::config::check_height(h).or_py()?;
    }
    let format = format_of(format)?;
    py.detach(|| -> pdr::Result<String> {
        let (walks, failures) = each_recording(&paths, format, threads, |rec| {
            pdr::steps::length::FitWalk::of_recording(model, rec, &s.steps, height_m)
        })?;
        let profile = pdr::steps::length::fit(model, &walks, per_person, height_m)?;
        let mut v = serde_json::to_value(&profile).expect("a profile is JSON");
        let (failed, skipped) = pdr::eval::batch::failure_lists(&Failure::all(&failures));
        v["failed"] = failed;
        v["skipped"] = skipped;
        Ok(v.to_string())
    })
    .or_py()
}

/// Any attitude track (`t` (N,), `q` (N, 4) w, x, y, z body → ENU) against the recording's
/// reference orientation, as `pdr eval attitude` scores pdr's: JSON {frames, angle_deg,
/// yaw_deg} with the statistics in degrees.
#[pyfunction]
#[pyo3(signature = (rec, t, q, skip_s=5.0, declination_deg=0.0))]
pub fn attitude_error(
    py: Python<'_>,
    rec: &crate::recording::Recording,
    t: numpy::PyReadonlyArray1<'_, f64>,
    q: numpy::PyReadonlyArray2<'_, f64>,
    skip_s: f64,
    declination_deg: f64,
) -> PyResult<String> {
    let t = crate::arrays::times(&t, "t")?;
    let q = crate::arrays::rows(&q, t.len(), 4, "q")?;
    let r = rec.rec.clone();
    let reference = r
        .truth
        .orientation
        .clone()
        .ok_or_else(|| pdr::Error::no_truth(&r.source, "has no reference orientation"))
        .or_py()?;
    let q: Vec<nalgebra::UnitQuaternion<f64>> = q
        .chunks(4)
        .map(|c| {
            let q = nalgebra::Quaternion::new(c[0], c[1], c[2], c[3]);
            // Unit to rounding (pdr's own): taken as it is, so that pdr's attitude scores
            // here exactly as `pdr eval attitude` scores it; else normalised.
            if (q.norm() - 1.0).abs() < 1e-12 {
                nalgebra::UnitQuaternion::new_unchecked(q)
            } else {
                nalgebra::UnitQuaternion::from_quaternion(q)
            }
        })
        .collect();
    let score = py.detach(|| {
        let corr = pdr::attitude::north_correction(declination_deg);
        pdr::eval::attitude::errors(&t, &q, &reference, &corr, skip_s).score()
    });
    Ok(serde_json::to_string(&score).expect("a score serialises"))
}
