//! The simulator's bundled floor: a 40 m × 20 m office with a 3 m corridor along its
//! middle and five rooms on each side, each behind a 1 m door in the corridor wall.

use crate::map::{Cell, FloorMap, Grid, Landmark};

/// Cell size of the bundled floor, m.
pub const CELL_M: f64 = 0.1;

/// The bundled floor with its ten doors as `door` landmarks (at the door's centre, in the
/// corridor wall).
pub fn bundled() -> FloorMap {
    let (w, h) = (40.0, 20.0);
    let mut g = Grid::new((w / CELL_M) as usize, (h / CELL_M) as usize, CELL_M);
    let wall = 0.2;
    // Outer walls.
    g.fill_rect(0.0, 0.0, w, wall, Cell::Obstacle);
    g.fill_rect(0.0, h - wall, w, h, Cell::Obstacle);
    g.fill_rect(0.0, 0.0, wall, h, Cell::Obstacle);
    g.fill_rect(w - wall, 0.0, w, h, Cell::Obstacle);
    // Corridor walls at y = 8.3..8.5 and 11.5..11.7; rooms 8 m wide.
    let (south, north) = (8.3, 11.5);
    g.fill_rect(0.0, south, w, south + wall - 0.01, Cell::Obstacle);
    g.fill_rect(0.0, north, w, north + wall - 0.01, Cell::Obstacle);
    for k in 1..5 {
        let x = 8.0 * k as f64;
        g.fill_rect(x, 0.0, x + wall - 0.01, south, Cell::Obstacle);
        g.fill_rect(x, north + wall, x + wall - 0.01, h, Cell::Obstacle);
    }
    let mut landmarks = Vec::new();
    for k in 0..5 {
        let xc = 8.0 * k as f64 + 4.1;
        for y in [south, north] {
            g.fill_rect(xc - 0.5, y, xc + 0.49, y + wall - 0.01, Cell::Free);
            landmarks.push(Landmark {
                x: xc,
                y: y + wall / 2.0,
                kind: "door".into(),
            });
        }
    }
    FloorMap {
        name: "pdr simulator office (40 m × 20 m, 10 rooms)".into(),
        source: "bundled:office".into(),
        grid: g,
        landmarks,
        geo: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doors_connect_rooms_to_the_corridor() {
        let m = bundled();
        let g = &m.grid;
        assert_eq!(m.landmarks.len(), 10);
        // Through a door: free; through the wall beside it: blocked.
        let d = &m.landmarks[0];
        assert!(!g.blocked(d.x, d.y - 1.0, d.x, d.y + 1.0));
        assert!(g.blocked(d.x + 1.5, d.y - 1.0, d.x + 1.5, d.y + 1.0));
        // Along the corridor: free end to end.
        assert!(!g.blocked(0.5, 10.0, 39.5, 10.0));
    }
}
