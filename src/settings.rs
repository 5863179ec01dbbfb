//! One settings file for the whole pipeline: a TOML with a table per stage
//! (`[steps]`, `[length]`, `[attitude]`, `[heading]`, `[filter]`, `[events]`), each key
//! optional (missing keys keep the preset's value), unknown keys refused with their line.
//!
//! ```
//! let s = pdr::Settings::from_toml_str("[steps]\nwalk_std = 0.5\n[filter]\nparticles = 800\n", "default")?;
//! assert_eq!(s.steps.walk_std, 0.5);
//! assert_eq!(s.filter.particles, 800);
//! assert_eq!(s.attitude, pdr::attitude::EkfSettings::default());
//! assert!(pdr::Settings::from_toml_str("[filter]\nparticles = 100000000000000\n", "default").is_err());
//! # Ok::<(), pdr::Error>(())
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::attitude::EkfSettings;
use crate::error::{Error, Result};
use crate::filter::PfSettings;
use crate::steps::heading::HeadingMethod;
use crate::steps::length::StepLength;
use crate::steps::{DetectorSettings, LengthModel};

/// Every stage's settings.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Settings {
    /// Step detection ([`DetectorSettings`]).
    pub steps: DetectorSettings,
    /// Step length ([`LengthSettings`]).
    pub length: LengthSettings,
    /// The attitude filter ([`EkfSettings`]).
    pub attitude: EkfSettings,
    /// Step headings ([`HeadingSettings`]).
    pub heading: HeadingSettings,
    /// The particle filter on the floor plan ([`PfSettings`]).
    pub filter: PfSettings,
    /// Landmark event detection ([`EventSettings`]).
    pub events: EventSettings,
}

/// Step length: `K · term` per step (Tian et al. 2016: term = h·√f; power: h·f^α; Weinberg
/// 2002: term = (Amax − Amin)^¼). A profile from `pdr fit-steps` replaces this table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LengthSettings {
    /// The model: `tian`, `power`, `weinberg` or `constant` (K metres per step).
    pub model: LengthModel,
    /// K, fitted by least squares on walks of known length. Default 0.3076: Tian's model
    /// fitted on the 180 SLE test_path1 walks.
    pub k: f64,
    /// The power model's exponent α (`L = K·h·f^α`), fitted with K by `pdr fit-steps --model
    /// power`; ignored by the other models.
    pub alpha: f64,
    /// The walker's height, m, when neither the recording nor the caller says (Tian's
    /// model needs one).
    pub height_m: Option<f64>,
    /// One K per person, by the name a recording gives (`pdr fit-steps --per-person`).
    pub per_person: BTreeMap<String, f64>,
}

impl Default for LengthSettings {
    fn default() -> Self {
        LengthSettings {
            model: LengthModel::Tian,
            k: 0.3076,
            alpha: 0.5,
            // The walker nobody measured: 1.70 m lies between the sexes' mean adult heights
            // in most of Europe and North America (NCD-RisC 2016, eLife 5:e13410). The SLE
            // walkers K was fitted on average 1.77 m, and the ILC and IPIN walkers' steps are
            // shorter than the model's at 1.75 m (their SHS paths 8 % and 15-22 % too long).
            height_m: Some(1.70),
            per_person: BTreeMap::new(),
        }
    }
}

impl LengthSettings {
    /// The per-step model for a walker: K for `person`, the height (`height_m`, else this
    /// table's) checked once. Errors when the model needs a height and none is known.
    pub fn for_walker(&self, height_m: Option<f64>, person: Option<&str>) -> Result<StepLength> {
        let h = height_m.or(self.height_m);
        // `terms` checks the height and says what is missing.
        self.model.height(h)?;
        let k = person
            .and_then(|p| self.per_person.get(p))
            .copied()
            .unwrap_or(self.k);
        Ok(StepLength {
            model: self.model,
            k,
            h: h.unwrap_or(1.0),
            alpha: self.alpha,
        })
    }
}

impl From<&crate::steps::Profile> for LengthSettings {
    fn from(p: &crate::steps::Profile) -> Self {
        LengthSettings {
            model: p.model,
            k: p.k,
            alpha: p.alpha,
            height_m: p.height_m,
            per_person: p.per_person.clone(),
        }
    }
}

impl From<&LengthSettings> for crate::steps::Profile {
    /// The settings' step lengths as a profile (fitted on no walks of its own).
    fn from(l: &LengthSettings) -> Self {
        crate::steps::Profile {
            model: l.model,
            k: l.k,
            alpha: l.alpha,
            height_m: l.height_m,
            walks: 0,
            residual_rms_m: 0.0,
            mean_abs_error_pct: 0.0,
            per_person: l.per_person.clone(),
        }
    }
}

/// Where headings come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HeadingSource {
    /// pdr's attitude filter.
    Ekf,
    /// The phone's rotation vector (Android's own fusion).
    RotationVector,
}

impl std::str::FromStr for HeadingSource {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "ekf" => Ok(HeadingSource::Ekf),
            "rotation-vector" | "rv" => Ok(HeadingSource::RotationVector),
            _ => Err(format!(
                "unknown heading source '{s}'; use ekf or rotation-vector"
            )),
        }
    }
}

/// Step headings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HeadingSettings {
    /// `ekf` (pdr's attitude filter) or `rotation-vector` (the phone's own fusion).
    pub source: HeadingSource,
    /// `auto` (by the carrying mode: `axis` in the hand, `pca` in a pocket), `axis` (the
    /// phone's top edge) or `pca` (the principal axis of the horizontal acceleration).
    pub method: HeadingMethod,
    /// Magnetic declination, degrees east: the map's y axis is then true north.
    pub declination_deg: f64,
}

impl Default for HeadingSettings {
    fn default() -> Self {
        HeadingSettings {
            source: HeadingSource::Ekf,
            method: HeadingMethod::Auto,
            declination_deg: 0.0,
        }
    }
}

pub use crate::events::EventSettings;

impl Settings {
    /// `default` (pdr's) or `thesis` (the thesis's step detector and attitude filter).
    pub fn preset(name: &str) -> Result<Settings> {
        Ok(Settings {
            steps: DetectorSettings::preset(name)?,
            attitude: EkfSettings::preset(name)?,
            ..Settings::default()
        })
    }

    /// The preset with a settings file on top (see the module docs).
    pub fn load(path: &Path, preset: &str) -> Result<Settings> {
        Settings::load_onto(Settings::preset(preset)?, path)
    }

    /// `base` with a settings file on top, checked.
    pub fn load_onto(base: Settings, path: &Path) -> Result<Settings> {
        let s = overlay_file(base, path, "settings file")?;
        s.check().map_err(|e| match e {
            Error::Settings(m) => Error::invalid(path, m),
            e => e,
        })?;
        Ok(s)
    }

    /// As [`Settings::load`] from a string.
    pub fn from_toml_str(text: &str, preset: &str) -> Result<Settings> {
        let s: Settings = overlay(
            Settings::preset(preset)?,
            text,
            Path::new("<settings>"),
            "settings file",
        )?;
        s.check()?;
        Ok(s)
    }

    /// Every value within its bounds (lower and upper: a value out of them is a unit
    /// mistake or a typo, and some would exhaust the memory).
    pub fn check(&self) -> Result<()> {
        check_steps(&self.steps)?;
        check_attitude(&self.attitude)?;
        check_filter(&self.filter)?;
        let l = &self.length;
        range("length.k", l.k, 1e-3, 5.0)?;
        let (alo, ahi) = crate::steps::length::ALPHA_RANGE;
        range("length.alpha", l.alpha, alo, ahi)?;
        if let Some(h) = l.height_m {
            crate::config::check_height(h)?;
        }
        for (who, k) in &l.per_person {
            range(&format!("length.per_person.{who}"), *k, 1e-3, 5.0)?;
        }
        range(
            "heading.declination_deg",
            self.heading.declination_deg,
            -180.0,
            180.0,
        )?;
        let e = &self.events;
        if let Some(o) = e.watch_offset_s {
            range("events.watch_offset_s", o, -86400.0, 86400.0)?;
        }
        for (k, v, lo, hi) in [
            ("events.still_max_std", e.still_max_std, 0.0, 10.0),
            ("events.still_min_s", e.still_min_s, 0.1, 60.0),
            (
                "events.door_min_angle_deg",
                e.door_min_angle_deg,
                1.0,
                1080.0,
            ),
            (
                "events.door_min_peak_rad_s",
                e.door_min_peak_rad_s,
                0.0,
                50.0,
            ),
            ("events.turn_min_deg", e.turn_min_deg, 1.0, 360.0),
            ("events.turn_within_s", e.turn_within_s, 0.1, 60.0),
            ("events.stairs_min_hpa", e.stairs_min_hpa, 0.01, 100.0),
            ("events.stairs_within_s", e.stairs_within_s, 0.5, 600.0),
            ("events.storey_m", e.storey_m, 1.0, 50.0),
            ("events.floor_smooth_s", e.floor_smooth_s, 0.0, 60.0),
            ("events.floor_level_s", e.floor_level_s, 1.0, 600.0),
            (
                "events.floor_level_range_m",
                e.floor_level_range_m,
                0.05,
                10.0,
            ),
            (
                "events.floor_anchor_tau_s",
                e.floor_anchor_tau_s,
                0.1,
                3600.0,
            ),
            (
                "events.floor_change_storeys",
                e.floor_change_storeys,
                0.1,
                2.0,
            ),
        ] {
            range(k, v, lo, hi)?;
        }
        Ok(())
    }
}

/// `value` within `lo..=hi`, else a settings error naming the key.
fn range(key: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(Error::Settings(format!(
            "{key} must lie between {lo} and {hi}; got {value}"
        )))
    }
}

/// The step detector's bounds (its own `check` adds the relations between keys).
pub fn check_steps(s: &DetectorSettings) -> Result<()> {
    for (k, v, lo, hi) in [
        ("steps.rate_hz", s.rate_hz, 10.0, 1000.0),
        ("steps.lowpass_hz", s.lowpass_hz, 0.1, 50.0),
        ("steps.lowpass_order", s.lowpass_order as f64, 1.0, 8.0),
        ("steps.walk_window_s", s.walk_window_s, 0.05, 10.0),
        ("steps.walk_std", s.walk_std, 0.0, 20.0),
        ("steps.max_interval_s", s.max_interval_s, 0.2, 10.0),
        ("steps.smooth_len", s.smooth_len as f64, 1.0, 201.0),
        ("steps.smooth_sd", s.smooth_sd, 0.01, 100.0),
        ("steps.score_len", s.score_len as f64, 3.0, 501.0),
        ("steps.threshold_sd", s.threshold_sd, 0.0, 10.0),
        ("steps.min_interval_s", s.min_interval_s, 0.0, 2.0),
        ("steps.period_window_s", s.period_window_s, 0.5, 30.0),
        ("steps.stride_min_s", s.stride_min_s, 0.1, 5.0),
        ("steps.stride_max_s", s.stride_max_s, 0.2, 10.0),
        ("steps.peak_window", s.peak_window, 0.01, 1.0),
        ("steps.prominence_sd", s.prominence_sd, 0.0, 10.0),
        ("steps.amplitude_window_s", s.amplitude_window_s, 0.1, 30.0),
        ("steps.merge_gap", s.merge_gap, 0.0, 1.0),
        ("steps.periodicity_min", s.periodicity_min, 0.0, 1.0),
        ("steps.hold_s", s.hold_s, 0.0, 60.0),
        ("steps.burst_steps", s.burst_steps as f64, 0.0, 100.0),
        ("steps.burst_ratio", s.burst_ratio, 1.0, 10.0),
        ("steps.handling_window_s", s.handling_window_s, 0.2, 10.0),
        (
            "steps.handling_first_look_s",
            s.handling_first_look_s,
            0.0,
            10.0,
        ),
        ("steps.handling_rate2", s.handling_rate2, 0.0, 50.0),
        ("steps.handling_rate3", s.handling_rate3, 0.0, 50.0),
        (
            "steps.handling_smooth_rate3",
            s.handling_smooth_rate3,
            0.0,
            50.0,
        ),
        (
            "steps.handling_smooth_tilt",
            s.handling_smooth_tilt,
            0.0,
            1.0,
        ),
        ("steps.handling_hold_s", s.handling_hold_s, 0.0, 60.0),
        (
            "steps.handling_hold_rate3",
            s.handling_hold_rate3,
            0.0,
            50.0,
        ),
        (
            "steps.handling_smooth_hold_s",
            s.handling_smooth_hold_s,
            0.0,
            60.0,
        ),
        (
            "steps.handling_smooth_ratio",
            s.handling_smooth_ratio,
            0.0,
            100.0,
        ),
        ("steps.handling_yaw_sd", s.handling_yaw_sd, 0.0, 50.0),
        ("steps.handling_yaw_share", s.handling_yaw_share, 0.0, 1.0),
        ("steps.handling_yaw_axis", s.handling_yaw_axis, 0.0, 1.0),
    ] {
        range(k, v, lo, hi)?;
    }
    if let Some(v) = s.instant_shift_s {
        range("steps.instant_shift_s", v, -1.0, 1.0)?;
    }
    if let Some(v) = s.stats_window_s {
        range("steps.stats_window_s", v, 0.1, 600.0)?;
    }
    crate::steps::StepDetector::new(s.clone()).map(|_| ())
}

/// The attitude filter's bounds.
pub fn check_attitude(s: &EkfSettings) -> Result<()> {
    for (k, v, lo, hi) in [
        ("attitude.gyro_noise", s.gyro_noise, 1e-6, 10.0),
        ("attitude.drift_noise", s.drift_noise, 0.0, 1.0),
        ("attitude.acc_noise", s.acc_noise, 1e-4, 100.0),
        ("attitude.mag_noise", s.mag_noise, 1e-4, 10.0),
        ("attitude.gravity", s.gravity, 1.0, 20.0),
        ("attitude.acc_gate", s.acc_gate, 1e-3, 50.0),
        ("attitude.mag_norm_gate", s.mag_norm_gate, 1e-3, 10.0),
        ("attitude.mag_dip_gate_deg", s.mag_dip_gate_deg, 1e-3, 180.0),
        (
            "attitude.mag_innovation_gate",
            s.mag_innovation_gate,
            0.0,
            1e3,
        ),
        ("attitude.field_tracking_s", s.field_tracking_s, 0.0, 3600.0),
        ("attitude.mag_soft_norm", s.mag_soft_norm, 0.0, 1e3),
        ("attitude.mag_soft_dip_deg", s.mag_soft_dip_deg, 0.0, 180.0),
        (
            "attitude.mag_soft_stability_ut",
            s.mag_soft_stability_ut,
            0.0,
            1e3,
        ),
        (
            "attitude.mag_soft_innovation_deg",
            s.mag_soft_innovation_deg,
            0.0,
            180.0,
        ),
        ("attitude.init_window_s", s.init_window_s, 1e-3, 60.0),
        ("attitude.init_sd", s.init_sd, 1e-4, 10.0),
        ("attitude.gyro_bias_sd", s.gyro_bias_sd, 0.0, 1.0),
        ("attitude.gyro_bias_walk", s.gyro_bias_walk, 0.0, 0.1),
        (
            "attitude.gyro_bias_acc_gain",
            s.gyro_bias_acc_gain,
            0.0,
            1.0,
        ),
        ("attitude.field_reset_s", s.field_reset_s, 0.0, 86_400.0),
        ("attitude.gyro_bias_switch", s.gyro_bias_switch, 0.0, 1.0),
    ] {
        range(k, v, lo, hi)?;
    }
    s.check()
}

/// The particle filter's bounds: at most a million particles (80 MB of cloud).
pub fn check_filter(s: &PfSettings) -> Result<()> {
    for (k, v, lo, hi) in [
        ("filter.particles", s.particles as f64, 1.0, 1e6),
        ("filter.min_particles", s.min_particles as f64, 1.0, 1e6),
        ("filter.kld_epsilon", s.kld_epsilon, 1e-4, 1.0),
        ("filter.kld_bin_m", s.kld_bin_m, 0.01, 100.0),
        ("filter.kld_bin_deg", s.kld_bin_deg, 0.1, 360.0),
        ("filter.start_radius_m", s.start_radius_m, 0.0, 100.0),
        ("filter.mode_radius_m", s.mode_radius_m, 0.0, 100.0),
        ("filter.length_sd", s.length_sd, 0.0, 1.0),
        ("filter.heading_sd_deg", s.heading_sd_deg, 0.0, 180.0),
        ("filter.turn_heading_sd", s.turn_heading_sd, 0.0, 10.0),
        ("filter.offset_sd_deg", s.offset_sd_deg, 0.0, 180.0),
        ("filter.offset_walk_deg", s.offset_walk_deg, 0.0, 90.0),
        ("filter.scale_sd", s.scale_sd, 0.0, 1.0),
        ("filter.scale_walk", s.scale_walk, 0.0, 1.0),
        ("filter.scale_revert", s.scale_revert, 0.0, 1.0),
        ("filter.resample_below", s.resample_below, 0.0, 1.0),
        ("filter.cluster_radius_m", s.cluster_radius_m, 0.01, 100.0),
        (
            "filter.max_wall_passes",
            s.max_wall_passes as f64,
            0.0,
            1000.0,
        ),
        ("filter.landmark_sd_m", s.landmark_sd_m, 0.01, 100.0),
    ] {
        range(k, v, lo, hi)?;
    }
    if let crate::filter::Smoothing::Lag(n) = s.smoothing {
        range("filter.smoothing (lag)", n as f64, 1.0, 10000.0)?;
    }
    Ok(())
}

/// `base` with the TOML file at `path` on top (see [`overlay`]).
pub fn overlay_file<T>(base: T, path: &Path, what: &str) -> Result<T>
where
    T: Serialize + serde::de::DeserializeOwned,
{
    let text = crate::io::text::read_text(path)?;
    overlay(base, &text, path, what)
}

/// `base` with the TOML `text` on top, table by table (a key missing from `text` keeps
/// `base`'s value); errors name `path`, the line and the key. `what` names the kind of file.
pub fn overlay<T>(base: T, text: &str, path: &Path, what: &str) -> Result<T>
where
    T: Serialize + serde::de::DeserializeOwned,
{
    let text = text.trim_start_matches('\u{feff}');
    let over: toml::Table = toml::from_str(text).map_err(|e| {
        Error::parse(
            path,
            crate::config::line_of(text, e.span().map(|s| s.start)),
            e.message().to_string(),
        )
    })?;
    let over = serde_json::to_value(&over).map_err(|e| Error::Settings(e.to_string()))?;
    merged(base, over)?.map_err(|e| {
        // The merged value has no spans: point at the line of the key the message names.
        let msg = e.to_string();
        let key = msg.split('`').nth(1).unwrap_or("");
        let line = text
            .lines()
            .position(|l| {
                // The key itself, not a longer one that starts with it.
                !key.is_empty()
                    && l.split_once('=')
                        .is_some_and(|(k, _)| k.trim().trim_matches('"') == key)
            })
            .map_or(1, |i| i + 1);
        Error::parse(path, line, format!("bad {what}: {msg}"))
    })
}

/// `base` with `over` on top, table by table, as [`overlay`] does with a TOML text (a
/// binding's keyword arguments arrive as JSON); unknown keys and wrong types are errors
/// naming the key. Not checked against the bounds: call `check` on the result.
///
/// ```
/// let s: pdr::Settings = pdr::settings::overlay_json(
///     pdr::Settings::default(), serde_json::json!({"filter": {"particles": 500}}))?;
/// assert_eq!(s.filter.particles, 500);
/// assert_eq!(s.steps, pdr::steps::DetectorSettings::default());
/// # Ok::<(), pdr::Error>(())
/// ```
pub fn overlay_json<T>(base: T, over: serde_json::Value) -> Result<T>
where
    T: Serialize + serde::de::DeserializeOwned,
{
    merged(base, over)?.map_err(|e| Error::Settings(format!("bad settings: {e}")))
}

/// `base` with `over` merged on top, as JSON (which, unlike TOML, keeps the base's `None`s
/// as nulls); the outer error is a base that does not serialise, the inner a merged value
/// that does not deserialise (for the caller to word).
fn merged<T>(base: T, over: serde_json::Value) -> Result<std::result::Result<T, serde_json::Error>>
where
    T: Serialize + serde::de::DeserializeOwned,
{
    let mut m = serde_json::to_value(&base).map_err(|e| Error::Settings(e.to_string()))?;
    merge(&mut m, over);
    Ok(serde_json::from_value(m))
}

/// Tables merge key by key; anything else replaces.
fn merge(base: &mut serde_json::Value, over: serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) if slot.is_object() && v.is_object() => merge(slot, v),
                    _ => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_round_trip_and_partial_tables() {
        let d = Settings::default();
        d.check().unwrap();
        let text = toml::to_string(&d).unwrap();
        assert_eq!(Settings::from_toml_str(&text, "default").unwrap(), d);
        let t = Settings::preset("thesis").unwrap();
        assert_eq!(t.steps, DetectorSettings::thesis());
        assert_eq!(t.attitude, EkfSettings::thesis());
        // A key on top of the thesis preset keeps the preset's other keys.
        let s = Settings::from_toml_str("[steps]\nwalk_std = 0.7\n", "thesis").unwrap();
        assert_eq!(s.steps.walk_std, 0.7);
        assert_eq!(s.steps.lowpass_hz, 5.0);
        assert!(Settings::preset("fast").is_err());
    }

    #[test]
    fn refuses_unknown_keys_and_values_out_of_bounds() {
        let e = Settings::from_toml_str("[filter]\nparticle = 5\n", "default")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`particle`") && e.contains("<settings>:2:"),
            "{e}"
        );
        for (text, key) in [
            ("[steps]\nwalk_window_s = 1e13\n", "steps.walk_window_s"),
            (
                "[filter]\nparticles = 100000000000000\n",
                "filter.particles",
            ),
            ("[filter]\nlength_sd = -0.1\n", "filter.length_sd"),
            ("[filter]\nturn_heading_sd = -1\n", "filter.turn_heading_sd"),
            (
                "[steps]\nhandling_first_look_s = 20\n",
                "steps.handling_first_look_s",
            ),
            ("[attitude]\nsmooth_heading = 3\n", "expected a boolean"),
            ("[attitude]\ngyro_noise = 1e9\n", "attitude.gyro_noise"),
            (
                "[attitude]\ngyro_bias_switch = -0.1\n",
                "attitude.gyro_bias_switch",
            ),
            ("[length]\nk = 30\n", "length.k"),
            (
                "[heading]\ndeclination_deg = 400\n",
                "heading.declination_deg",
            ),
        ] {
            let e = Settings::from_toml_str(text, "default")
                .unwrap_err()
                .to_string();
            assert!(e.contains(key), "{text}: {e}");
        }
        let e = Settings::from_toml_str("[length]\nheight_m = 175\n", "default")
            .unwrap_err()
            .to_string();
        assert!(e.contains("metres"), "{e}");
    }
}
