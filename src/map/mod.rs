//! Floor plans: the occupancy [`grid`] (from a floor-plan image and its scale) with the
//! collision test, and [`spec`], the map spec file (or an ILC floor folder) that says where
//! the plan is and how big, and the [`landmarks`] events are matched with.

pub mod collision;
pub mod grid;
pub mod landmarks;
pub mod spec;
pub mod vector;

pub use collision::Collider;
pub use grid::{Cell, ColourRules, Grid};
pub use landmarks::Landmark;
pub use spec::{FloorMap, MapSpec, load, save};
