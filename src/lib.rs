//! # pdr — pedestrian dead reckoning on floor plans
//!
//! pdr turns a phone's (and optionally a watch's) accelerometer, gyroscope and magnetometer
//! recording, plus a floor plan, into the path the person walked. This crate is the library;
//! the `pdr` binary is a thin command line on top of it.
//!
//! The data flows one way: [`io::read`] → [`Recording`] (SI units, the file's own clock) →
//! calibration → attitude → steps → headings → trajectory → particle filter → evaluation.
//! [`Settings`] hold every stage's settings (one TOML file); [`pipeline::track`] runs the
//! whole chain on a recording, [`tracker::Tracker`] the same chain sample by sample (an
//! app's live position), and [`eval`] scores the result against ground truth.
//!
//! The whole pipeline on a recording and its floor plan:
//!
//! ```
//! use std::sync::Arc;
//! use pdr::pipeline::{self, TrackJob};
//!
//! // An ILC trace (a phone walked through a mall, with surveyed waypoints) and its floor.
//! let floor = "tests/fixtures/ilc/site1/B1";
//! let rec = pdr::io::read(format!("{floor}/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz").as_ref(), None)?;
//! let map = Arc::new(pdr::map::load(floor.as_ref())?);
//!
//! // Default settings, starting at the first waypoint (`TrackJob::default()`).
//! let mut job = TrackJob::default();
//! job.options.settings.filter.particles = 1000;
//! let run = pipeline::track(&rec, &job, Some(map))?;
//! let path = run.best(); // the particle filter's trajectory: one pose per step
//! println!("{} steps; at the end x = {:.1} m, y = {:.1} m", run.sh.steps.len(),
//!          path.last().unwrap().x, path.last().unwrap().y);
//!
//! // Against the surveyed waypoints: the filter beats dead reckoning alone.
//! let score = pdr::eval::track::score_run(&rec, &run)?;
//! let (shs, pf) = (score.stats["shs"].mean, score.stats["filter"].mean);
//! assert!(pf < 6.0 && pf < shs, "filter {pf:.2} m, SHS {shs:.2} m");
//! # Ok::<(), pdr::Error>(())
//! ```
//!
//! Reading one stream:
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
pub mod math;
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
