//! Settings cross the boundary as a preset name and JSON overrides (the Python `Settings`
//! keeps what the user set, so that its repr and pickle are small and exact).

use pyo3::prelude::*;

use crate::errors::OrPy;

/// The preset with the overrides on top, checked. `eval`: the default smoothing is the
/// whole walk (as `pdr eval track`'s), unless the overrides set it.
pub fn resolve(preset: &str, overrides: &str, eval: bool) -> pdr::Result<pdr::Settings> {
    let mut base = pdr::Settings::preset(preset)?;
    if eval {
        base.filter.smoothing = pdr::filter::Smoothing::All;
    }
    let over: serde_json::Value = if overrides.trim().is_empty() {
        serde_json::Value::Object(Default::default())
    } else {
        serde_json::from_str(overrides)
            .map_err(|e| pdr::Error::Settings(format!("bad settings overrides: {e}")))?
    };
    let s: pdr::Settings = pdr::settings::overlay_json(base, over)?;
    s.check()?;
    Ok(s)
}

/// The full settings (JSON) for a preset and overrides; raises `SettingsError` when a
/// key is unknown or a value out of its bounds.
#[pyfunction]
#[pyo3(signature = (preset, overrides, eval=false))]
pub fn settings_resolve(preset: &str, overrides: &str, eval: bool) -> PyResult<String> {
    let s = resolve(preset, overrides, eval).or_py()?;
    Ok(serde_json::to_string(&s).expect("settings serialise"))
}

/// A settings file's tables as JSON overrides, checked against the preset (errors name
/// the file and line).
#[pyfunction]
pub fn settings_toml_overrides(text: &str, path: &str, preset: &str) -> PyResult<String> {
    let p = std::path::Path::new(path);
    let s: pdr::Settings = pdr::settings::overlay(
        pdr::Settings::preset(preset).or_py()?,
        text,
        p,
        "settings file",
    )
    .or_py()?;
    s.check()
        .map_err(|e| match e {
            pdr::Error::Settings(m) => pdr::Error::invalid(p, m),
            e => e,
        })
        .or_py()?;
    // What the file sets, as JSON (TOML has no nulls: every value is kept).
    let table: toml::Table = toml::from_str(text.trim_start_matches('\u{feff}'))
        .map_err(|e| pdr::Error::parse(p, 1, e.to_string()))
        .or_py()?;
    Ok(serde_json::to_string(&table).expect("a TOML table serialises"))
}
