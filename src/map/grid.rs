//! A floor plan as an occupancy grid in the map's metre frame (x east/right, y north/up,
//! origin at the bottom-left corner of the plan), built from a floor-plan image and its
//! scale, and the collision test the particle filter runs for every particle and step.
//!
//! Pixels are classified by colour rules ([`ColourRules`]); the defaults are the ILC rule B
//! (walkable unless opaque light-blue shop fill, or transparent and connected to the image
//! border, i.e. outside the building), which keeps 99.65 % of the site1 waypoints walkable.

use std::collections::VecDeque;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// What a cell is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[repr(u8)]
pub enum Cell {
    Free = 0,
    Obstacle = 1,
    /// Outside the building (transparent and connected to the image border).
    Outside = 2,
}

/// How pixel colours become cells.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ColourRules {
    /// A pixel with alpha below this is transparent.
    pub alpha_min: u8,
    /// Transparent pixels connected to the border are outside (not walkable).
    pub outside_from_border: bool,
    /// An opaque pixel is an obstacle when R ≤ `fill_r_max`, G ≥ `fill_g_min` and
    /// B ≥ `fill_b_min` (the ILC shop fill, RGB 195,235,245).
    pub fill_r_max: u8,
    pub fill_g_min: u8,
    pub fill_b_min: u8,
    /// Also treat every opaque pixel darker than this (R+G+B)/3 as an obstacle (walls drawn
    /// in black on other plans); 0 = off (ILC outlines are thin and often crossed).
    pub dark_max: u8,
}

impl Default for ColourRules {
    fn default() -> Self {
        ColourRules {
            alpha_min: 128,
            outside_from_border: true,
            fill_r_max: 215,
            fill_g_min: 200,
            fill_b_min: 220,
            dark_max: 0,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Grid {
    /// Cells per row and rows.
    pub cols: usize,
    pub rows: usize,
    /// Cell size in metres along x and y (fixed at construction: the collision cache
    /// keeps their inverses).
    pub cell_x: f64,
    pub cell_y: f64,
    /// Map coordinates of the grid's bottom-left corner, metres.
    pub origin: [f64; 2],
    /// Row 0 is the bottom row (y up).
    pub(super) cells: Vec<Cell>,
    /// Per cell, the chessboard distance in cells to the nearest cell that is not free (or
    /// to the outside of the grid), saturated at 255; built on first use, dropped when a
    /// cell changes. It lets [`Grid::blocked`] skip the cell walk for steps that cannot
    /// reach a wall, which is most steps in a corridor.
    pub(super) clearance: std::sync::OnceLock<super::collision::Clearance>,
}

/// The most cells a map may have (10⁸: 100 MB of cells, a 2 km × 2 km floor at 0.2 m).
pub const MAX_CELLS: f64 = 1e8;
/// The largest floor side, metres: a building, not a country (a larger size is a unit
/// mistake, e.g. degrees or millimetres).
pub const MAX_SIDE_M: f64 = 100_000.0;

/// The smallest floor side, metres (a smaller one is a unit mistake, and a subnormal one
/// would make cells of size 0).
pub const MIN_SIDE_M: f64 = 0.01;

/// A floor's size in metres: finite, from [`MIN_SIDE_M`] to [`MAX_SIDE_M`].
pub fn check_extent(path: &Path, width_m: f64, height_m: f64) -> Result<()> {
    for (what, v) in [("width", width_m), ("height", height_m)] {
        if !(MIN_SIDE_M..=MAX_SIDE_M).contains(&v) {
            return Err(Error::invalid(
                path,
                format!(
                    "the floor's {what} is {v} m; it must be a positive number of metres from {MIN_SIDE_M} to {MAX_SIDE_M}"
                ),
            ));
        }
    }
    Ok(())
}

/// The columns and rows of a `width_m` × `height_m` floor at `cell` metres, checked in
/// floating point before anything is allocated (at most [`MAX_CELLS`]).
pub fn cells_for(path: &Path, width_m: f64, height_m: f64, cell: f64) -> Result<(usize, usize)> {
    check_extent(path, width_m, height_m)?;
    if !((1e-3..=100.0).contains(&cell)) {
        return Err(Error::invalid(
            path,
            format!("cell_m is {cell}; it must lie between 0.001 and 100 metres"),
        ));
    }
    let (cols, rows) = (
        (width_m / cell).ceil().max(1.0),
        (height_m / cell).ceil().max(1.0),
    );
    if cols * rows > MAX_CELLS {
        return Err(Error::invalid(
            path,
            format!("{cols} × {rows} cells is too many (at most {MAX_CELLS}): raise cell_m"),
        ));
    }
    Ok((cols as usize, rows as usize))
}

impl Grid {
    /// A grid of `cols` × `rows` free cells of `cell` metres.
    pub fn new(cols: usize, rows: usize, cell: f64) -> Grid {
        Grid {
            cols,
            rows,
            cell_x: cell,
            cell_y: cell,
            origin: [0.0, 0.0],
            cells: vec![Cell::Free; cols * rows],
            clearance: Default::default(),
        }
    }

    /// Width and height in metres.
    pub fn size_m(&self) -> (f64, f64) {
        (
            self.cols as f64 * self.cell_x,
            self.rows as f64 * self.cell_y,
        )
    }

    pub fn get(&self, col: usize, row: usize) -> Cell {
        self.cells[row * self.cols + col]
    }

    pub fn set(&mut self, col: usize, row: usize, c: Cell) {
        self.cells[row * self.cols + col] = c;
        self.clearance = Default::default();
    }

    /// Marks the cells of a rectangle (metres) as `c` (for hand-made maps and tests).
    pub fn fill_rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Cell) {
        let (c0, r0) = self.cell_of(x0.min(x1), y0.min(y1));
        let (c1, r1) = self.cell_of(x0.max(x1), y0.max(y1));
        for r in r0.max(0)..=r1.min(self.rows as i64 - 1) {
            for col in c0.max(0)..=c1.min(self.cols as i64 - 1) {
                self.set(col as usize, r as usize, c);
            }
        }
    }

    /// The cell containing a point (may be outside the grid).
    #[inline]
    pub fn cell_of(&self, x: f64, y: f64) -> (i64, i64) {
        (
            ((x - self.origin[0]) / self.cell_x).floor() as i64,
            ((y - self.origin[1]) / self.cell_y).floor() as i64,
        )
    }

    /// Is the point on a free cell inside the grid?
    #[inline]
    pub fn is_free(&self, x: f64, y: f64) -> bool {
        let (c, r) = self.cell_of(x, y);
        c >= 0
            && r >= 0
            && (c as usize) < self.cols
            && (r as usize) < self.rows
            && self.cells[r as usize * self.cols + c as usize] == Cell::Free
    }

    /// The grid as an image, one pixel per cell, row 0 at the top (north up), each kind of
    /// cell in its colour: `[free, obstacle, outside]` RGBA.
    pub fn to_rgba(&self, colours: [[u8; 4]; 3]) -> image::RgbaImage {
        let mut img = image::RgbaImage::new(self.cols as u32, self.rows as u32);
        for r in 0..self.rows {
            for c in 0..self.cols {
                let px = colours[self.get(c, r) as usize];
                img.put_pixel(c as u32, (self.rows - 1 - r) as u32, image::Rgba(px));
            }
        }
        img
    }

    /// Free cells' share of the grid.
    pub fn free_fraction(&self) -> f64 {
        self.cells.iter().filter(|&&c| c == Cell::Free).count() as f64
            / self.cells.len().max(1) as f64
    }

    /// Runs of equal cells per row, for drawing: (row, first col, past-the-end col, cell).
    pub fn runs(&self) -> Vec<(usize, usize, usize, Cell)> {
        let mut out = Vec::new();
        for r in 0..self.rows {
            let mut start = 0;
            for c in 1..=self.cols {
                if c == self.cols || self.get(c, r) != self.get(start, r) {
                    out.push((r, start, c, self.get(start, r)));
                    start = c;
                }
            }
        }
        out
    }

    /// A floor-plan image of `width_m` × `height_m` metres (its top row at y = height_m).
    pub fn from_image(
        path: &Path,
        width_m: f64,
        height_m: f64,
        rules: &ColourRules,
    ) -> Result<Grid> {
        check_extent(path, width_m, height_m)?;
        // Decoding is width × height × 4 bytes: check the header's size first.
        let (w, h) = image::image_dimensions(path)
            .map_err(|e| Error::invalid(path, format!("cannot read the floor image: {e}")))?;
        if w as f64 * h as f64 > MAX_CELLS {
            return Err(Error::invalid(
                path,
                format!(
                    "the floor image is {w} × {h} pixels, more than {MAX_CELLS}: scale it down (a pixel per 0.1-0.5 m is plenty)"
                ),
            ));
        }
        let img = image::open(path)
            .map_err(|e| Error::invalid(path, format!("cannot read the floor image: {e}")))?
            .to_rgba8();
        Self::from_rgba(path, &img, width_m, height_m, rules)
    }

    /// A floor-plan image already in memory (PNG bytes); `name` is used in errors.
    pub fn from_image_bytes(
        name: &Path,
        bytes: &[u8],
        width_m: f64,
        height_m: f64,
        rules: &ColourRules,
    ) -> Result<Grid> {
        let img = image::load_from_memory(bytes)
            .map_err(|e| Error::invalid(name, format!("cannot read the floor image: {e}")))?
            .to_rgba8();
        Self::from_rgba(name, &img, width_m, height_m, rules)
    }

    fn from_rgba(
        path: &Path,
        img: &image::RgbaImage,
        width_m: f64,
        height_m: f64,
        rules: &ColourRules,
    ) -> Result<Grid> {
        check_extent(path, width_m, height_m)?;
        let (w, h) = (img.width() as usize, img.height() as usize);
        if w == 0 || h == 0 {
            return Err(Error::invalid(path, "the floor image is empty"));
        }
        let mut grid = Grid {
            cols: w,
            rows: h,
            cell_x: width_m / w as f64,
            cell_y: height_m / h as f64,
            origin: [0.0, 0.0],
            cells: vec![Cell::Free; w * h],
            clearance: Default::default(),
        };
        let transparent = |px: &image::Rgba<u8>| px.0[3] < rules.alpha_min;
        for (x, y, px) in img.enumerate_pixels() {
            let [r, g, b, a] = px.0;
            let opaque = a >= rules.alpha_min;
            let fill =
                opaque && r <= rules.fill_r_max && g >= rules.fill_g_min && b >= rules.fill_b_min;
            let dark = opaque
                && rules.dark_max > 0
                && ((r as u16 + g as u16 + b as u16) / 3) as u8 <= rules.dark_max;
            if fill || dark {
                // Image row 0 is the top; grid row 0 the bottom.
                grid.set(x as usize, h - 1 - y as usize, Cell::Obstacle);
            }
        }
        if rules.outside_from_border {
            // Flood fill over transparent pixels from the border.
            let mut seen = vec![false; w * h];
            let mut queue = VecDeque::new();
            for x in 0..w {
                queue.push_back((x, 0));
                queue.push_back((x, h - 1));
            }
            for y in 0..h {
                queue.push_back((0, y));
                queue.push_back((w - 1, y));
            }
            while let Some((x, y)) = queue.pop_front() {
                let i = y * w + x;
                if seen[i] || !transparent(img.get_pixel(x as u32, y as u32)) {
                    continue;
                }
                seen[i] = true;
                grid.set(x, h - 1 - y, Cell::Outside);
                if x > 0 {
                    queue.push_back((x - 1, y));
                }
                if x + 1 < w {
                    queue.push_back((x + 1, y));
                }
                if y > 0 {
                    queue.push_back((x, y - 1));
                }
                if y + 1 < h {
                    queue.push_back((x, y + 1));
                }
            }
        }
        Ok(grid)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A 10 m × 6 m room with 0.1 m cells, a wall at x = 5 (0.2 m thick) with a 1 m door
    /// at y = 2..3.
    pub(crate) fn room() -> Grid {
        let mut g = Grid::new(100, 60, 0.1);
        g.fill_rect(5.0, 0.0, 5.19, 1.99, Cell::Obstacle);
        g.fill_rect(5.0, 3.0, 5.19, 6.0, Cell::Obstacle);
        g
    }

    #[test]
    fn runs_cover_the_grid() {
        let g = room();
        let runs = g.runs();
        let covered: usize = runs.iter().map(|r| r.2 - r.1).sum();
        assert_eq!(covered, g.cols * g.rows);
        assert!(runs.iter().any(|r| r.3 == Cell::Obstacle));
        assert!((g.free_fraction() - (1.0 - 0.02 * 5.0 / 6.0)).abs() < 0.01);
    }
}
