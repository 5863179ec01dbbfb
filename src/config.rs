//! TOML files pdr writes and reads back (step-length profiles, calibrations, settings):
//! errors name the file and the line.

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{Error, Result};

/// The heights a person can have, metres: a value outside is a unit mistake (170 for
/// 1.70 m), which would make every step length absurd.
pub const HEIGHT_RANGE_M: (f64, f64) = (0.5, 2.5);

/// `value` if it is finite and within `lo..=hi`, else an error that names `what`, the
/// range and the unit.
pub fn check_range(what: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Result<f64> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(Error::Settings(format!(
            "{what} must be a number from {lo} to {hi} {unit}; got {value}"
        )))
    }
}

/// A person's height in metres, checked against [`HEIGHT_RANGE_M`].
pub fn check_height(h: f64) -> Result<f64> {
    let (lo, hi) = HEIGHT_RANGE_M;
    check_range(
        "a person's height",
        h,
        lo,
        hi,
        "m (give it in metres, e.g. 1.75)",
    )
}

/// The 1-based line of a byte offset in `text`.
pub fn line_of(text: &str, offset: Option<usize>) -> usize {
    offset
        .map(|o| text[..o.min(text.len())].matches('\n').count() + 1)
        .unwrap_or(1)
}

/// Reads `path` as TOML into `T`; `what` names the kind of file in errors.
pub fn load_toml<T: DeserializeOwned>(path: &Path, what: &str) -> Result<T> {
    let text = crate::io::text::read_text(path)?;
    toml::from_str(&text).map_err(|e| {
        Error::parse(
            path,
            line_of(&text, e.span().map(|s| s.start)),
            format!("not a {what}: {}", e.message()),
        )
    })
}

/// Writes `value` as TOML under a `# header` comment line.
pub fn save_toml<T: Serialize>(path: &Path, header: &str, value: &T) -> Result<()> {
    let text = toml::to_string(value).map_err(|e| Error::Settings(e.to_string()))?;
    std::fs::write(path, format!("# {header}\n{text}")).map_err(|e| Error::io(path, e))
}
