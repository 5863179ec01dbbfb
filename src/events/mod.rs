//! Events along a walk (a door opened, stairs, standing still, ...): the landmark
//! measurements of the particle filter. Today they come from a [`log`] (a CSV written by
//! hand or by a recording app's button); detectors from the sensors are the next part.

pub mod log;

pub use log::{Event, read_csv};
