//! Plots and reports for people: what each stage saw, drawn as SVG (no fonts or system
//! libraries needed to write them; any browser shows them).

pub mod cdf;
pub mod explain;
pub mod floor;
pub mod headings;
pub mod html;
pub mod sphere;
pub mod step_stages;
pub mod track_report;

pub use cdf::plot_error_cdf;
pub use explain::plot_explain;
pub use floor::{
    Overlay, plot_floor, plot_floor_zoomed, plot_run, plot_trajectories, trajectory_title,
};
pub use headings::plot_headings;
pub use sphere::plot_sphere;
pub use step_stages::plot_step_stages;
pub use track_report::write_track_report;

use std::path::Path;

/// Plots are SVG: a file named otherwise (`plot.png`) is refused rather than filled with
/// SVG text under a misleading name.
pub fn check_svg_path(path: &Path) -> crate::Result<()> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if ext == "svg" {
        Ok(())
    } else {
        Err(crate::Error::invalid(
            path,
            "plots are written as SVG: name the file .svg (for a PNG, convert it, e.g. rsvg-convert -o plot.png plot.svg)",
        ))
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn only_svg_names_are_taken() {
        assert!(super::check_svg_path("a/b.SVG".as_ref()).is_ok());
        let e = super::check_svg_path("x.png".as_ref())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("x.png: plots are written as SVG"), "{e}");
    }
}
