//! Plots and reports for people: what each stage saw, drawn as SVG (no fonts or system
//! libraries needed to write them; any browser shows them).

pub mod cdf;
pub mod floor;
pub mod headings;
pub mod html;
pub mod sphere;
pub mod step_stages;

pub use cdf::plot_error_cdf;
pub use floor::{Overlay, plot_floor, plot_floor_zoomed, plot_trajectories};
pub use headings::plot_headings;
pub use sphere::plot_sphere;
pub use step_stages::plot_step_stages;
