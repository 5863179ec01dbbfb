//! Steps: streaming detection ([`detector`], with the peak pickers [`salvi`] and
//! [`periodic`] and the gyroscope's [`handling`] gate), step-length models ([`length`])
//! and the walked distance they are fitted on ([`known_distance`]).

pub mod detector;
pub mod handling;
pub mod heading;
pub mod known_distance;
pub mod length;
pub mod periodic;
pub mod salvi;

pub use detector::{DetectorSettings, Method, Step, StepDetector, detect_steps};
pub use known_distance::KnownDistance;
pub use length::{LengthModel, Profile};
