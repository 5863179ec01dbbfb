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
    cells: Vec<Cell>,
    /// Per cell, the chessboard distance in cells to the nearest cell that is not free (or
    /// to the outside of the grid), saturated at 255; built on first use, dropped when a
    /// cell changes. It lets [`Grid::blocked`] skip the cell walk for steps that cannot
    /// reach a wall, which is most steps in a corridor.
    clearance: std::sync::OnceLock<Clearance>,
}

#[derive(Clone, Debug)]
struct Clearance {
    cells: Vec<u8>,
    /// 1 / cell size (x, y), so the hot path multiplies.
    inv: [f64; 2],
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

    #[cfg(test)]
    fn clearance(&self) -> &[u8] {
        &self.accel().cells
    }

    fn accel(&self) -> &Clearance {
        self.clearance.get_or_init(|| {
            // Two-pass chamfer transform with unit costs to all 8 neighbours: exact for
            // the chessboard metric (Rosenfeld & Pfaltz 1966).
            let (w, h) = (self.cols, self.rows);
            let mut d = vec![0u16; w * h];
            for r in 0..h {
                for c in 0..w {
                    if self.cells[r * w + c] == Cell::Free {
                        let border = (c + 1).min(r + 1).min(w - c).min(h - r);
                        d[r * w + c] = border.min(u16::MAX as usize) as u16;
                    }
                }
            }
            let relax = |d: &mut Vec<u16>, r: usize, c: usize, nr: usize, nc: usize| {
                let v = d[nr * w + nc].saturating_add(1);
                if v < d[r * w + c] {
                    d[r * w + c] = v;
                }
            };
            for r in 0..h {
                for c in 0..w {
                    if r > 0 {
                        relax(&mut d, r, c, r - 1, c);
                        if c > 0 {
                            relax(&mut d, r, c, r - 1, c - 1);
                        }
                        if c + 1 < w {
                            relax(&mut d, r, c, r - 1, c + 1);
                        }
                    }
                    if c > 0 {
                        relax(&mut d, r, c, r, c - 1);
                    }
                }
            }
            for r in (0..h).rev() {
                for c in (0..w).rev() {
                    if r + 1 < h {
                        relax(&mut d, r, c, r + 1, c);
                        if c > 0 {
                            relax(&mut d, r, c, r + 1, c - 1);
                        }
                        if c + 1 < w {
                            relax(&mut d, r, c, r + 1, c + 1);
                        }
                    }
                    if c + 1 < w {
                        relax(&mut d, r, c, r, c + 1);
                    }
                }
            }
            Clearance {
                cells: d.into_iter().map(|v| v.min(255) as u8).collect(),
                inv: [1.0 / self.cell_x, 1.0 / self.cell_y],
            }
        })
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

    /// Does the straight segment from (x0, y0) to (x1, y1) touch a cell that is not free (or
    /// leave the grid)? Exact on the grid: every cell the segment passes through is visited
    /// once (Amanatides & Woo 1987). For many tests in a row, take [`Grid::collider`] once.
    pub fn blocked(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> bool {
        self.collider().blocked(x0, y0, x1, y1)
    }

    /// The collision test with everything it reads resolved once (the hot loop's view).
    pub fn collider(&self) -> Collider<'_> {
        let a = self.accel();
        Collider {
            grid: self,
            clearance: &a.cells,
            inv: a.inv,
            origin: self.origin,
            cols: self.cols as i64,
            rows: self.rows as i64,
        }
    }
    /// A lower bound on the distance (m) from the point to the nearest cell that is not
    /// free (chessboard clearance of its cell, in cells, times the smaller cell side; 0
    /// outside the grid or on a blocked cell). Capped at 255 cells.
    pub fn clearance_m(&self, x: f64, y: f64) -> f64 {
        let (c, r) = self.cell_of(x, y);
        if c < 0 || r < 0 || c as usize >= self.cols || r as usize >= self.rows {
            return 0.0;
        }
        let k = self.accel().cells[r as usize * self.cols + c as usize];
        (k as f64 - 1.0).max(0.0) * self.cell_x.min(self.cell_y)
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
        if !(width_m > 0.0 && height_m > 0.0) {
            return Err(Error::invalid(
                path,
                "the floor plan needs its size in metres: set width_m and height_m (or meters_per_pixel) in the map spec",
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
        if !(width_m > 0.0 && height_m > 0.0) {
            return Err(Error::invalid(
                path,
                "the floor plan needs its size in metres: set width_m and height_m (or meters_per_pixel) in the map spec",
            ));
        }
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

/// [`Grid::blocked`] with the grid's fields and clearance resolved (see [`Grid::collider`]).
#[derive(Clone, Copy)]
pub struct Collider<'a> {
    grid: &'a Grid,
    clearance: &'a [u8],
    inv: [f64; 2],
    origin: [f64; 2],
    cols: i64,
    rows: i64,
}

impl Collider<'_> {
    /// See [`Grid::blocked`].
    #[inline]
    pub fn blocked(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> bool {
        let fx0 = (x0 - self.origin[0]) * self.inv[0];
        let fy0 = (y0 - self.origin[1]) * self.inv[1];
        let fx1 = (x1 - self.origin[0]) * self.inv[0];
        let fy1 = (y1 - self.origin[1]) * self.inv[1];
        // Also true for NaN; a start left of or below the grid is outside it.
        if !(fx0 >= 0.0 && fy0 >= 0.0) {
            return true;
        }
        // Truncation is floor here (fx0, fy0 ≥ 0), and much cheaper than a floor call.
        let (c, r) = (fx0 as i64, fy0 as i64);
        let (cols, rows) = (self.cols, self.rows);
        if c >= cols || r >= rows {
            return true;
        }
        let k = self.clearance[(r * cols + c) as usize];
        if k == 0 {
            return true;
        }
        // Ending outside the grid (or at NaN) crosses its edge.
        if !(fx1 >= 0.0 && fy1 >= 0.0 && fx1 < cols as f64 && fy1 < rows as f64) {
            return true;
        }
        // The segment is monotone in x and y, so every cell it touches lies between the
        // start and end cells: within their chessboard distance of the start cell. When
        // the nearest wall is farther, nothing is hit.
        let (ce, re) = (fx1 as i64, fy1 as i64);
        if (ce - c).abs().max((re - r).abs()) < k as i64 {
            return false;
        }
        self.walk(fx0, fy0, fx1, fy1)
    }

    /// The cell walk of [`Grid::blocked`], in cell units, both ends inside the grid.
    #[inline(never)]
    fn walk(&self, fx0: f64, fy0: f64, fx1: f64, fy1: f64) -> bool {
        let (dx, dy) = (fx1 - fx0, fy1 - fy0);
        let (mut c, mut r) = (fx0 as i64, fy0 as i64);
        let cols = self.cols;
        let (ce, re) = (fx1 as i64, fy1 as i64);
        let step_c: i64 = if dx > 0.0 { 1 } else { -1 };
        let step_r: i64 = if dy > 0.0 { 1 } else { -1 };
        // Parameter t in [0, 1] along the segment at the next vertical / horizontal line
        // (one division per axis).
        let (ix, iy) = (1.0 / dx, 1.0 / dy);
        let t_delta_c = ix.abs();
        let t_delta_r = iy.abs();
        let mut t_max_c = if dx > 0.0 {
            ((c + 1) as f64 - fx0) * ix
        } else if dx < 0.0 {
            (c as f64 - fx0) * ix
        } else {
            f64::INFINITY
        };
        let mut t_max_r = if dy > 0.0 {
            ((r + 1) as f64 - fy0) * iy
        } else if dy < 0.0 {
            (r as f64 - fy0) * iy
        } else {
            f64::INFINITY
        };
        // Bounded: a segment crosses at most |Δc| + |Δr| + 1 cells, all between the start
        // and end cells (an axis that has reached its end cell no longer steps), so all
        // inside the grid.
        let n = (ce - c).abs() + (re - r).abs() + 1;
        for _ in 0..n {
            if self.grid.cells[(r * cols + c) as usize] != Cell::Free {
                return true;
            }
            if c == ce && r == re {
                return false;
            }
            if r == re || (c != ce && t_max_c < t_max_r) {
                c += step_c;
                t_max_c += t_delta_c;
            } else {
                r += step_r;
                t_max_r += t_delta_r;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10 m × 6 m room with 0.1 m cells, a wall at x = 5 (0.2 m thick) with a 1 m door
    /// at y = 2..3.
    fn room() -> Grid {
        let mut g = Grid::new(100, 60, 0.1);
        g.fill_rect(5.0, 0.0, 5.19, 1.99, Cell::Obstacle);
        g.fill_rect(5.0, 3.0, 5.19, 6.0, Cell::Obstacle);
        g
    }

    #[test]
    fn a_wall_blocks_and_a_door_lets_through() {
        let g = room();
        assert!(g.blocked(4.0, 1.0, 6.0, 1.0), "through the wall");
        assert!(g.blocked(4.0, 4.5, 6.0, 4.0), "through the wall, slanted");
        assert!(!g.blocked(4.0, 2.5, 6.0, 2.5), "through the door");
        assert!(!g.blocked(4.5, 2.2, 5.6, 2.8), "through the door, slanted");
        assert!(!g.blocked(1.0, 1.0, 4.0, 5.0), "inside the room");
        assert!(g.blocked(9.5, 1.0, 10.5, 1.0), "leaving the map");
        assert!(g.blocked(1.0, 1.0, f64::NAN, 1.0));
        // A point segment on a free cell is free; on the wall it is blocked.
        assert!(!g.blocked(2.0, 2.0, 2.0, 2.0));
        assert!(g.blocked(5.1, 1.0, 5.1, 1.0));
    }

    #[test]
    fn corners_are_not_cut() {
        // One obstacle cell at (3, 3); a diagonal through its corner region.
        let mut g = Grid::new(10, 10, 1.0);
        g.set(3, 3, Cell::Obstacle);
        assert!(g.blocked(2.5, 2.5, 4.5, 4.5), "through the cell's diagonal");
        assert!(g.blocked(2.9, 3.5, 3.5, 2.9), "clipping the cell's corner");
        assert!(!g.blocked(2.5, 3.6, 3.4, 4.5), "passing beside the corner");
        // Every cell the segment touches is visited: compare with dense sampling.
        let mut s = 12345u64;
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            (s >> 11) as f64 / (1u64 << 53) as f64 * 10.0
        };
        let mut g = Grid::new(10, 10, 1.0);
        for (c, r) in [(2, 7), (5, 5), (7, 2), (4, 1), (8, 8)] {
            g.set(c, r, Cell::Obstacle);
        }
        for _ in 0..2000 {
            let (x0, y0, x1, y1) = (rnd(), rnd(), rnd(), rnd());
            let dense = (0..=4000).any(|k| {
                let f = k as f64 / 4000.0;
                !g.is_free(x0 + f * (x1 - x0), y0 + f * (y1 - y0))
            });
            // Dense sampling can miss a corner clip, never the reverse.
            if dense {
                assert!(g.blocked(x0, y0, x1, y1), "missed ({x0},{y0})-({x1},{y1})");
            }
        }
    }

    #[test]
    fn the_clearance_shortcut_agrees_with_the_cell_walk() {
        let mut s = 99u64;
        let mut rnd = |m: f64| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            (s >> 11) as f64 / (1u64 << 53) as f64 * m
        };
        let mut g = Grid::new(80, 60, 0.5);
        for _ in 0..40 {
            let (c, r) = (rnd(80.0) as usize, rnd(60.0) as usize);
            g.set(c, r, Cell::Obstacle);
        }
        let (mut shortcuts, mut n) = (0, 0);
        for _ in 0..20000 {
            let (x0, y0) = (rnd(40.0), rnd(30.0));
            let (l, a) = (rnd(6.0), rnd(std::f64::consts::TAU));
            let (x1, y1) = (x0 + l * a.cos(), y0 + l * a.sin());
            let (fx0, fy0, fx1, fy1) = (x0 / 0.5, y0 / 0.5, x1 / 0.5, y1 / 0.5);
            if !g.is_free(x0, y0) {
                continue;
            }
            n += 1;
            let k = g.clearance()[fy0 as usize * 80 + fx0 as usize] as f64;
            let reach = ((fx1.floor() - fx0.floor()).abs()).max((fy1.floor() - fy0.floor()).abs());
            shortcuts += (reach < k) as usize;
            let expected = if (0.0..80.0).contains(&fx1) && (0.0..60.0).contains(&fy1) {
                g.collider().walk(fx0, fy0, fx1, fy1)
            } else {
                true
            };
            assert_eq!(
                g.blocked(x0, y0, x1, y1),
                expected,
                "({x0},{y0})-({x1},{y1})"
            );
        }
        assert!(
            shortcuts > n / 10,
            "the shortcut was taken {shortcuts} of {n} times"
        );
        // The transform itself: next to an obstacle 1, at the border 1, free interior more.
        let mut g = Grid::new(9, 9, 1.0);
        g.set(4, 4, Cell::Obstacle);
        let k = g.clearance();
        assert_eq!(k[4 * 9 + 4], 0);
        assert_eq!(k[4 * 9 + 5], 1);
        assert_eq!(k[3 * 9 + 3], 1);
        assert_eq!(k[2 * 9 + 2], 2);
        assert_eq!(k[0], 1);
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
