//! Events along a walk (a door opened, stairs, standing still, a sharp turn): the landmark
//! measurements of the particle filter. From a log ([`crate::io::events_log`], a CSV written by hand or by a
//! recording app's button) or from the sensors ([`mod@detect`]): [`still`], [`turn`], [`door`]
//! (from a wrist device), [`posture`] (standing up, sitting down: a phone in a pocket),
//! [`stairs`] (barometer), with [`align`] for a watch's clock; [`floors`]: the floor track
//! from the barometer (floor changes with their size).

pub mod align;
pub mod detect;
pub mod door;
pub mod floors;
pub mod posture;
pub mod source;
pub mod stairs;
pub mod still;
pub mod turn;

pub use crate::io::events_log::read_csv;
pub use crate::recording::Event;
pub use detect::{Detected, WatchClock, Wrist, detect};
pub use door::DoorDetector;
pub use floors::{FloorChange, FloorTracker};
pub use posture::PostureDetector;
pub use source::{EventSettings, EventSource};
pub use stairs::StairsDetector;
pub use still::StillDetector;
pub use turn::TurnDetector;
