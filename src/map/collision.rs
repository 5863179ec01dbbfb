//! Collision on the grid: does a step's straight segment touch a cell that is not free?
//! An exact cell walk (Amanatides & Woo 1987), skipped where the chamfer clearance of the
//! start cell says the step cannot reach a wall.

use super::grid::{Cell, Grid};

#[derive(Clone, Debug)]
pub(super) struct Clearance {
    cells: Vec<u8>,
    /// 1 / cell size (x, y), so the hot path multiplies.
    inv: [f64; 2],
}

impl Grid {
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
    use crate::map::grid::tests::room;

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
}
