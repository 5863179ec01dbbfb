//! Floor plans: the occupancy [`grid`] (from a floor-plan image and its scale) with the
//! collision test, and [`spec`], the map spec file (or an ILC floor folder) that says where
//! the plan is and how big, and the [`landmarks`] events are matched with; a [`building`]
//! stacks floors and joins them by stairs and lifts.

pub mod building;
pub mod collision;
pub mod grid;
pub mod landmarks;
pub mod spec;
pub mod vector;

pub use building::{Building, Connector, is_building, load_building};
pub use collision::Collider;
pub use grid::{Cell, ColourRules, Grid};
pub use landmarks::Landmark;
pub use spec::{FloorMap, MapSpec, load, save};
