//! Position estimation per step: [`shs`], the step-and-heading system (dead reckoning; the
//! particle filter's motion model without a map), and the map-aided [`particle`] filter.

mod backward;
pub mod estimate;
mod kld;
pub mod map_filter;
mod map_path;
mod motion;
pub mod particle;
pub mod resampling;
pub mod shs;
pub mod smoother;
pub mod start;

pub use map_filter::{FilterSummary, MapFilter};
pub use particle::{Estimate, EstimateKind, ParticleFilter, PfSettings, Start};
pub use shs::dead_reckon;
pub use smoother::{Smoother, Smoothing};
pub use start::{ResolvedStart, StartSpec, check_on_map, check_start};
