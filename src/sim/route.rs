//! Routes on a floor plan: A* over the grid's free cells (8-connected, a cost for running
//! close to walls so that walkers keep to the middle), then string-pulled to straight legs.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::map::Grid;

/// The free-space path from `a` to `b` as a polyline (a, corners..., b), or None when `b`
/// cannot be reached.
pub fn plan(grid: &Grid, a: [f64; 2], b: [f64; 2]) -> Option<Vec<[f64; 2]>> {
    let (cols, rows) = (grid.cols as i64, grid.rows as i64);
    let cell = |p: [f64; 2]| grid.cell_of(p[0], p[1]);
    let (s, g) = (cell(a), cell(b));
    let inside = |c: (i64, i64)| c.0 >= 0 && c.1 >= 0 && c.0 < cols && c.1 < rows;
    if !inside(s) || !inside(g) || !grid.is_free(a[0], a[1]) || !grid.is_free(b[0], b[1]) {
        return None;
    }
    let idx = |c: (i64, i64)| (c.1 * cols + c.0) as usize;
    // Cells within 0.4 m of a wall cost three times as much to cross.
    let near = near_walls(grid, 0.4);
    let n = (cols * rows) as usize;
    let mut cost = vec![f64::INFINITY; n];
    let mut from = vec![u32::MAX; n];
    let mut open = BinaryHeap::new();
    let hcost =
        |c: (i64, i64)| (((c.0 - g.0) as f64).powi(2) + ((c.1 - g.1) as f64).powi(2)).sqrt();
    cost[idx(s)] = 0.0;
    open.push(Reverse((Ord64(hcost(s)), idx(s) as u32)));
    while let Some(Reverse((_, i))) = open.pop() {
        let i = i as usize;
        let c = ((i as i64) % cols, (i as i64) / cols);
        if c == g {
            break;
        }
        for (dc, dr) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let nc = (c.0 + dc, c.1 + dr);
            if !inside(nc) {
                continue;
            }
            let j = idx(nc);
            let x = grid.origin[0] + (nc.0 as f64 + 0.5) * grid.cell_x;
            let y = grid.origin[1] + (nc.1 as f64 + 0.5) * grid.cell_y;
            if !grid.is_free(x, y) {
                continue;
            }
            // No diagonal squeeze between two blocked cells.
            if dc != 0 && dr != 0 {
                let a = idx((c.0 + dc, c.1));
                let b = idx((c.0, c.1 + dr));
                if near[a] == 2 || near[b] == 2 {
                    continue;
                }
            }
            let step = if dc != 0 && dr != 0 { 2f64.sqrt() } else { 1.0 };
            let w = if near[j] == 1 { 3.0 } else { 1.0 };
            let nc_cost = cost[i] + step * w;
            if nc_cost < cost[j] {
                cost[j] = nc_cost;
                from[j] = i as u32;
                open.push(Reverse((Ord64(nc_cost + hcost(nc)), j as u32)));
            }
        }
    }
    if cost[idx(g)].is_infinite() {
        return None;
    }
    let mut cells = vec![idx(g)];
    while *cells.last().unwrap() != idx(s) {
        cells.push(from[*cells.last().unwrap()] as usize);
    }
    cells.reverse();
    let centre = |i: usize| {
        let (c, r) = ((i as i64) % cols, (i as i64) / cols);
        [
            grid.origin[0] + (c as f64 + 0.5) * grid.cell_x,
            grid.origin[1] + (r as f64 + 0.5) * grid.cell_y,
        ]
    };
    let inner = if cells.len() > 2 {
        &cells[1..cells.len() - 1]
    } else {
        &[][..]
    };
    let mut pts: Vec<[f64; 2]> = std::iter::once(a)
        .chain(inner.iter().map(|&i| centre(i)))
        .chain(std::iter::once(b))
        .collect();
    pts.dedup();
    Some(string_pull(grid, &pts, 0.3))
}

/// Straight legs: from each kept point, jump to the farthest later point reachable in a
/// straight line that keeps `margin` metres from walls.
fn string_pull(grid: &Grid, pts: &[[f64; 2]], margin: f64) -> Vec<[f64; 2]> {
    let clear = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l = (dx * dx + dy * dy).sqrt().max(1e-9);
        let (nx, ny) = (-dy / l * margin, dx / l * margin);
        !grid.blocked(a[0], a[1], b[0], b[1])
            && !grid.blocked(a[0] + nx, a[1] + ny, b[0] + nx, b[1] + ny)
            && !grid.blocked(a[0] - nx, a[1] - ny, b[0] - nx, b[1] - ny)
    };
    let mut out = vec![pts[0]];
    let mut i = 0;
    while i + 1 < pts.len() {
        let mut j = i + 1;
        for k in (i + 2..pts.len()).rev() {
            if clear(pts[i], pts[k]) {
                j = k;
                break;
            }
        }
        out.push(pts[j]);
        i = j;
    }
    out
}

/// Per cell: 2 = not free, 1 = free but within `d` m of a cell that is not, 0 = clear.
fn near_walls(grid: &Grid, d: f64) -> Vec<u8> {
    let (cols, rows) = (grid.cols, grid.rows);
    let k = (d / grid.cell_x.min(grid.cell_y)).ceil() as i64;
    let mut out = vec![0u8; cols * rows];
    for r in 0..rows {
        for c in 0..cols {
            if grid.get(c, r) != crate::map::Cell::Free {
                out[r * cols + c] = 2;
            }
        }
    }
    let blocked: Vec<usize> = (0..cols * rows).filter(|&i| out[i] == 2).collect();
    for i in blocked {
        let (c, r) = ((i % cols) as i64, (i / cols) as i64);
        for dr in -k..=k {
            for dc in -k..=k {
                let (nc, nr) = (c + dc, r + dr);
                if nc >= 0 && nr >= 0 && (nc as usize) < cols && (nr as usize) < rows {
                    let j = nr as usize * cols + nc as usize;
                    if out[j] == 0 {
                        out[j] = 1;
                    }
                }
            }
        }
    }
    out
}

/// f64 with a total order for the heap.
#[derive(Clone, Copy, PartialEq)]
struct Ord64(f64);
impl Eq for Ord64 {}
impl PartialOrd for Ord64 {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Ord64 {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans_through_a_door_in_straight_legs() {
        let m = super::super::floor::bundled();
        // From the corridor into the first south room and back out to the far end.
        let p = plan(&m.grid, [2.0, 10.0], [4.0, 4.0]).expect("reachable");
        assert!(p.len() <= 5, "{p:?}");
        for w in p.windows(2) {
            assert!(!m.grid.blocked(w[0][0], w[0][1], w[1][0], w[1][1]), "{w:?}");
        }
        // A point inside a wall cannot be reached.
        assert!(plan(&m.grid, [2.0, 10.0], [8.05, 4.0]).is_none());
    }
}
