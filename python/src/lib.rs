//! The native module `pdr._pdr`: the pdr library bound for Python. The Python package
//! (`python/pdr/`) wraps it with the documented API; these functions take contiguous f64
//! arrays (the Python layer converts) and release the GIL while they compute.

// Python functions take their options as keyword arguments: many, by design.
#![allow(clippy::too_many_arguments)]

use pyo3::prelude::*;

mod arrays;
mod attitude;
mod errors;
mod eval;
mod events;
mod recording;
mod settings;
mod steps;
mod track;

#[pymodule]
fn _pdr(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(recording::read, m)?)?;
    m.add_function(wrap_pyfunction!(recording::from_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(recording::find_recordings, m)?)?;
    m.add_function(wrap_pyfunction!(recording::simulate, m)?)?;
    m.add_class::<recording::Recording>()?;
    m.add_function(wrap_pyfunction!(settings::settings_resolve, m)?)?;
    m.add_function(wrap_pyfunction!(settings::settings_toml_overrides, m)?)?;
    m.add_class::<attitude::AttitudeFilter>()?;
    m.add_function(wrap_pyfunction!(attitude::estimate_attitude, m)?)?;
    m.add_function(wrap_pyfunction!(attitude::recording_attitude, m)?)?;
    m.add_class::<steps::StepDetector>()?;
    m.add_function(wrap_pyfunction!(steps::detect_steps, m)?)?;
    m.add_function(wrap_pyfunction!(steps::recording_steps, m)?)?;
    m.add_class::<events::EventDetector>()?;
    m.add_function(wrap_pyfunction!(events::detect_events, m)?)?;
    m.add_class::<track::Map>()?;
    m.add_class::<track::Tracker>()?;
    m.add_function(wrap_pyfunction!(track::load_map, m)?)?;
    m.add_function(wrap_pyfunction!(track::track, m)?)?;
    m.add_function(wrap_pyfunction!(eval::evaluate_track, m)?)?;
    m.add_function(wrap_pyfunction!(eval::score_track, m)?)?;
    m.add_function(wrap_pyfunction!(eval::pool_track, m)?)?;
    m.add_function(wrap_pyfunction!(eval::evaluate_steps, m)?)?;
    m.add_function(wrap_pyfunction!(eval::fit_steps, m)?)?;
    m.add_function(wrap_pyfunction!(eval::attitude_error, m)?)?;
    Ok(())
}
