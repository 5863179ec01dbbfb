//! Where a walk's landmark events come from: a log file, pdr's detectors, or the
//! recording's own true events (a simulation's: the upper bound of what events can do).

use std::path::Path;

use super::Wrist;
use super::{Event, detect, read_csv};
use crate::error::{Error, Result};
use crate::recording::Recording;
use crate::steps::Step;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Default, PartialEq)]
pub enum EventSource {
    /// No events.
    #[default]
    None,
    /// Events read from a log (one recording's).
    Log(Vec<Event>),
    /// pdr's detectors over each recording.
    Detect,
    /// Each recording's true events.
    Truth,
}

impl EventSource {
    /// `detect`, `truth`, or the path of an events CSV (read now; notes about it in the
    /// second value, e.g. the unit its times were taken in).
    pub fn parse(spec: &Path) -> Result<(EventSource, Vec<String>)> {
        match spec.to_str() {
            Some("detect") => Ok((EventSource::Detect, Vec::new())),
            Some("truth") => Ok((EventSource::Truth, Vec::new())),
            _ => {
                let (e, notes) = read_csv(spec)?;
                let notes = notes
                    .into_iter()
                    .map(|n| format!("{}: {n}", spec.display()))
                    .collect();
                Ok((EventSource::Log(e), notes))
            }
        }
    }

    /// Whether the events depend on the recording (a log belongs to one recording).
    pub fn per_recording(&self) -> bool {
        matches!(self, EventSource::Detect | EventSource::Truth)
    }

    /// The events of `rec` (whose steps, with headings, are `steps`), in time order.
    pub fn events_for(
        &self,
        rec: &Recording,
        steps: &[Step],
        settings: &EventSettings,
    ) -> Result<Vec<Event>> {
        match self {
            EventSource::None => Ok(Vec::new()),
            EventSource::Log(e) => Ok(e.clone()),
            EventSource::Truth => Ok(rec
                .truth
                .events
                .as_ref()
                .ok_or_else(|| {
                    Error::invalid(
                        &rec.source,
                        "has no true events to use (only simulated recordings carry them)",
                    )
                })?
                .to_vec()),
            EventSource::Detect => Ok(detect(rec, steps, settings)?.events),
        }
    }
}

/// Landmark event detection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EventSettings {
    /// The watch's clock: watch = phone + this many seconds; none (the default): estimated
    /// from the two devices' accelerations.
    pub watch_offset_s: Option<f64>,
    /// Whose gyroscope is the hand that opens doors: `watch` or `phone`.
    pub wrist: Wrist,
    /// Still: no step and the acceleration magnitude's std over 0.5 s below this, m/s².
    pub still_max_std: f64,
    /// Still: for at least this long, s.
    pub still_min_s: f64,
    /// Door: the wrist turns through at least this angle beyond the body's turning, degrees.
    pub door_min_angle_deg: f64,
    /// Door: with a peak wrist rate of at least this, rad/s.
    pub door_min_peak_rad_s: f64,
    /// Turn: the phone turns about the vertical by at least this angle, degrees ...
    pub turn_min_deg: f64,
    /// ... at a mean rate of at least `turn_min_deg / turn_within_s` (over one second), s.
    pub turn_within_s: f64,
    /// Stairs: the (2 s smoothed) pressure changes by at least this, hPa (≈ 0.12 hPa per
    /// metre) ...
    pub stairs_min_hpa: f64,
    /// ... within this long, s.
    pub stairs_within_s: f64,
    /// Floors: the storey height (floor to floor), m, when the building does not say. A
    /// change of Δh is round(Δh / storey_m) floors: 3.5 m counts one floor right for storeys
    /// of 2.1-5.2 m and two floors for 2.6-4.4 m, homes (2.8-3 m) to offices and shops
    /// (3.5-4.5 m).
    pub storey_m: f64,
    /// Floors: the pressure is averaged over this long, s.
    pub floor_smooth_s: f64,
    /// Floors: on a level while the height stays within `floor_level_range_m` for this
    /// long, s.
    pub floor_level_s: f64,
    /// Floors: the height range of a level, m.
    pub floor_level_range_m: f64,
    /// Floors: on a level, the floor's height follows the barometer's drift with this time
    /// constant, s.
    pub floor_anchor_tau_s: f64,
    /// Floors: a level this many storeys from the floor's height is another floor.
    pub floor_change_storeys: f64,
}

impl Default for EventSettings {
    fn default() -> Self {
        EventSettings {
            watch_offset_s: None,
            wrist: Wrist::Watch,
            still_max_std: 0.25,
            still_min_s: 1.0,
            door_min_angle_deg: 120.0,
            door_min_peak_rad_s: 1.5,
            turn_min_deg: 60.0,
            turn_within_s: 2.0,
            stairs_min_hpa: 0.25,
            stairs_within_s: 8.0,
            storey_m: 3.5,
            floor_smooth_s: 2.0,
            floor_level_s: 8.0,
            floor_level_range_m: 0.5,
            floor_anchor_tau_s: 20.0,
            floor_change_storeys: 0.6,
        }
    }
}

impl EventSettings {
    pub fn clock(&self) -> super::WatchClock {
        match self.watch_offset_s {
            Some(o) => super::WatchClock::Offset(o),
            None => super::WatchClock::Auto,
        }
    }
}
