//! pdr's errors as the Python exceptions of `pdr.errors` (file and line kept as attributes).

use pyo3::prelude::*;

/// The exception class `name` of `pdr.errors`, called with `args`.
fn raise(
    py: Python<'_>,
    name: &str,
    msg: String,
    path: Option<String>,
    line: Option<usize>,
) -> PyErr {
    let made = py.import("pdr.errors").and_then(|m| {
        let class = m.getattr(name)?;
        class.call1((msg.clone(), path, line))
    });
    match made {
        Ok(obj) => PyErr::from_value(obj),
        Err(e) => e,
    }
}

/// A pdr error as its Python exception.
pub fn to_py(e: pdr::Error) -> PyErr {
    Python::attach(|py| {
        let msg = pdr::error::bounded(&e.to_string());
        match &e {
            pdr::Error::Io { path, .. } => {
                raise(py, "ReadError", msg, Some(path.display().to_string()), None)
            }
            pdr::Error::Parse { path, line, .. } => raise(
                py,
                "BadInput",
                msg,
                Some(path.display().to_string()),
                Some(*line),
            ),
            pdr::Error::Invalid { path, .. } => {
                raise(py, "BadInput", msg, Some(path.display().to_string()), None)
            }
            pdr::Error::MissingSensor { path, .. } => raise(
                py,
                "MissingSensor",
                msg,
                Some(path.display().to_string()),
                None,
            ),
            pdr::Error::NoTruth { path, .. } => {
                raise(py, "NoTruth", msg, Some(path.display().to_string()), None)
            }
            pdr::Error::Settings(_) => raise(py, "SettingsError", msg, None, None),
            _ => raise(py, "PdrError", msg, None, None),
        }
    })
}

/// An array the caller passed that pdr cannot take (shape, NaN, time order).
pub fn bad_array(msg: impl Into<String>) -> PyErr {
    Python::attach(|py| raise(py, "InvalidArray", msg.into(), None, None))
}

/// `Result<T, pdr::Error>` → `PyResult<T>`.
pub trait OrPy<T> {
    fn or_py(self) -> PyResult<T>;
}

impl<T> OrPy<T> for pdr::Result<T> {
    fn or_py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}
