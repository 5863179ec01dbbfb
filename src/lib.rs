//! # pdr — pedestrian dead reckoning on floor plans
//!
//! pdr turns a phone's (and optionally a watch's) accelerometer, gyroscope and magnetometer
//! recording, plus a floor plan, into the path the person walked. This crate is the library;
//! the `pdr` binary is a thin command line on top of it.
//!
//! The data flows one way: [`io::read`] → [`Recording`] (SI units, the file's own clock) →
//! calibration → attitude → steps → headings → trajectory → particle filter → evaluation.
//!
//! ```
//! use pdr::{io, SensorKind};
//! // A 10 s ILC trace from the test fixtures (any recording pdr reads will do).
//! let rec = io::read("tests/fixtures/ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz".as_ref(), None)?;
//! let acc = rec.require(SensorKind::Accelerometer)?;
//! println!("{} samples, first at t = {} s", acc.len(), acc.t[0]);
//! assert_eq!(acc.len(), 525);
//! # Ok::<(), pdr::Error>(())
//! ```

#![forbid(unsafe_code)]

pub mod attitude;
pub mod config;
pub mod error;
pub mod events;
pub mod filter;
pub mod io;
pub mod map;
pub mod pipeline;
pub mod pose;
pub mod recording;
pub mod settings;
pub mod signal;
pub mod sim;
pub mod summary;
pub mod tracker;

pub use error::{Error, Result};
pub use io::Format;
pub use pose::{Pose, Trajectory};
pub use recording::{
    Device, Event, GroundTruth, Metadata, PoseSample, Recording, SensorKind, Stream, Waypoint,
};
pub use settings::Settings;
pub mod eval;
pub mod report;
pub mod steps;
