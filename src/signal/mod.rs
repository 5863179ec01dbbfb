//! Small signal-processing blocks every stage reuses. Each is streaming (`push` one sample,
//! bounded state) with a batch helper that loops over the stream.
//!
//! - [`mod@resample`]: irregular timestamps (jitter, duplicates, gaps) to a uniform rate;
//! - [`butterworth`]: low-pass design, causal streaming filter, zero-phase offline filter;
//! - [`gaussian`]: Gaussian FIR smoothing (Salvi et al. 2018 window convention);
//! - [`moving`]: moving mean and standard deviation over a fixed window;
//! - [`barometer`]: height from pressure (the hypsometric equation).

pub mod barometer;
pub mod butterworth;
pub mod gaussian;
pub mod moving;
pub mod resample;

pub use butterworth::{Butterworth, SosFilter, filtfilt};
pub use gaussian::{GaussianSmoother, gaussian_kernel};
pub use moving::MovingStats;
pub use resample::{Resampler, resample};
