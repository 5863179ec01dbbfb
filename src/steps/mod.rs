//! Steps: streaming detection ([`detector`], with the peak pickers [`salvi`] and
//! [`periodic`] and the gyroscope's [`handling`] gate) and step-length models ([`length`]).

pub mod detector;
pub mod handling;
pub mod heading;
pub mod length;
pub mod periodic;
pub mod salvi;

pub use detector::{DetectorSettings, Method, Step, StepDetector, detect_steps};
pub use length::{LengthModel, Profile};
