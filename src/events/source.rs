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
            EventSource::Detect => Ok(detect(rec, steps, settings.clock(), settings.wrist)?.events),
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
}

impl Default for EventSettings {
    fn default() -> Self {
        EventSettings {
            watch_offset_s: None,
            wrist: Wrist::Watch,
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
