//! What every batch evaluation does with its per-recording results, whoever runs them (the
//! CLI's threads, the Python package's, a Dask cluster's workers): split the successes from
//! the failures, and list the failures and the skipped recordings for the JSON.

use std::path::PathBuf;

use crate::error::Error;

/// Splits a batch's results into the successes and the failures (with their paths).
pub fn partition<T>(
    paths: &[PathBuf],
    results: Vec<Result<T, Error>>,
) -> (Vec<T>, Vec<(PathBuf, Error)>) {
    let mut ok = Vec::new();
    let mut failed = Vec::new();
    for (p, r) in paths.iter().zip(results) {
        match r {
            Ok(v) => ok.push(v),
            Err(e) => failed.push((p.clone(), e)),
        }
    }
    (ok, failed)
}

/// Whether a failure only means the recording lacks the ground truth to score (skipped).
pub fn is_skip(e: &Error) -> bool {
    matches!(e, Error::NoTruth { .. })
}

/// A recording that failed or was skipped, as the JSON lists it: its path, the message,
/// and whether it was only skipped (no ground truth). Plain data, so a failure can travel
/// from another process (a Dask worker) as well as come from an [`Error`] here.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    pub path: String,
    pub message: String,
    pub skipped: bool,
}

impl Failure {
    pub fn new(path: &std::path::Path, e: &Error) -> Failure {
        Failure {
            path: path.display().to_string(),
            message: e.to_string(),
            skipped: is_skip(e),
        }
    }

    /// Every failure of a [`partition`].
    pub fn all(failures: &[(PathBuf, Error)]) -> Vec<Failure> {
        failures.iter().map(|(p, e)| Failure::new(p, e)).collect()
    }
}

/// The `failed` and `skipped` lists of a batch's JSON (`{path, error}`, `{path, why}`).
pub fn failure_lists(failures: &[Failure]) -> (serde_json::Value, serde_json::Value) {
    let list = |skipped: bool, key: &str| -> serde_json::Value {
        failures
            .iter()
            .filter(|f| f.skipped == skipped)
            .map(|f| serde_json::json!({"path": f.path, key: f.message}))
            .collect()
    };
    (list(false, "error"), list(true, "why"))
}

/// The `failed` list of a batch's JSON: each path with its error.
pub fn failures_json(failures: &[(PathBuf, Error)]) -> serde_json::Value {
    failure_lists(&Failure::all(failures)).0
}

/// The `skipped` list of a batch's JSON: recordings without the ground truth needed.
pub fn skipped_json(failures: &[(PathBuf, Error)]) -> serde_json::Value {
    failure_lists(&Failure::all(failures)).1
}
