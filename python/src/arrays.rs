//! Checking the arrays a caller passes, and making the arrays pdr returns (moved into
//! numpy, not copied).

use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;

use crate::errors::bad_array;

/// The time stamps: finite and non-decreasing.
pub fn times(t: &PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<Vec<f64>> {
    let t = t.as_array();
    let mut prev = f64::NEG_INFINITY;
    for (i, &x) in t.iter().enumerate() {
        if !x.is_finite() {
            return Err(bad_array(format!(
                "{what}: time stamp {i} is {x}, not a finite number of seconds"
            )));
        }
        if x < prev {
            return Err(bad_array(format!(
                "{what}: time goes backwards at sample {i} ({x} s after {prev} s); sort the samples by time"
            )));
        }
        prev = x;
    }
    Ok(t.to_vec())
}

/// An (N, width) array of finite values, N = `n`, row-major.
pub fn rows(
    v: &PyReadonlyArray2<'_, f64>,
    n: usize,
    width: usize,
    what: &str,
) -> PyResult<Vec<f64>> {
    let shape = v.shape();
    if shape[1] != width || shape[0] != n {
        return Err(bad_array(format!(
            "{what}: expected an array of shape ({n}, {width}) (one row per time stamp), got ({}, {})",
            shape[0], shape[1]
        )));
    }
    let a = v.as_array();
    let mut out = Vec::with_capacity(n * width);
    for (i, row) in a.rows().into_iter().enumerate() {
        for &x in row {
            if !x.is_finite() {
                return Err(bad_array(format!(
                    "{what}: row {i} has {x}; every value must be finite"
                )));
            }
            out.push(x);
        }
    }
    Ok(out)
}

/// One sample of `kind`: `N` finite values within what a sensor can measure.
pub fn sensor<const N: usize>(kind: pdr::SensorKind, t: f64, v: Vec<f64>) -> PyResult<[f64; N]> {
    let arr = sample::<N>(t, v, kind.name())?;
    match pdr::io::implausible(kind, t, &arr) {
        Some(why) => Err(bad_array(why)),
        None => Ok(arr),
    }
}

/// A streaming sample's time: not before the last one (which it becomes).
pub fn in_order(last: &mut f64, t: f64, what: &str) -> PyResult<()> {
    if t < *last {
        return Err(bad_array(format!(
            "{what}: time goes backwards ({t} s after {last} s); give each sensor's samples in time order"
        )));
    }
    *last = t;
    Ok(())
}

/// One sample's values: finite, `N` of them.
pub fn sample<const N: usize>(t: f64, v: Vec<f64>, what: &str) -> PyResult<[f64; N]> {
    if !t.is_finite() {
        return Err(bad_array(format!(
            "{what}: the time stamp is {t}, not a finite number of seconds"
        )));
    }
    let arr: [f64; N] = v.try_into().map_err(|v: Vec<f64>| {
        bad_array(format!("{what}: expected {N} values, got {}", v.len()))
    })?;
    if arr.iter().any(|x| !x.is_finite()) {
        return Err(bad_array(format!(
            "{what}: every value must be finite, got {arr:?}"
        )));
    }
    Ok(arr)
}

pub fn vec1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// `data` (row-major, `width` per row) as an (N, width) array, without a copy.
pub fn mat<'py>(py: Python<'py>, data: Vec<f64>, width: usize) -> Bound<'py, PyArray2<f64>> {
    let n = data.len() / width.max(1);
    Array2::from_shape_vec((n, width), data)
        .expect("row-major data of whole rows")
        .into_pyarray(py)
}
