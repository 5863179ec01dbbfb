//! The start of a walk as a user names it (`first-waypoint`, `anywhere`, `x,y`,
//! `x,y,heading`), resolved against a recording, and checked against the floor plan.

use std::str::FromStr;

use crate::error::{Error, Result};
use crate::map::Grid;
use crate::recording::{Recording, SensorKind};

use super::particle::Start;

/// Where a walk starts, before it is resolved against a recording.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum StartSpec {
    /// The recording's first ground-truth position (and its time); nothing else of the truth.
    #[default]
    FirstWaypoint,
    /// Nowhere known: the filter spreads particles over the map (global localisation); the
    /// step-and-heading path starts at the first waypoint, or at 0,0 without one.
    Anywhere,
    /// A point in the map's metres.
    Point([f64; 2]),
    /// A point and a heading in degrees clockwise from the map's north.
    Pose([f64; 2], f64),
}

impl FromStr for StartSpec {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = |why: &str| {
            Error::Settings(format!(
                "a start is first-waypoint, anywhere, x,y or x,y,heading (metres, degrees clockwise from north), e.g. 12.5,-3 or 12.5,-3,90; '{s}' {why}"
            ))
        };
        match s.trim() {
            "first-waypoint" => return Ok(StartSpec::FirstWaypoint),
            "anywhere" => return Ok(StartSpec::Anywhere),
            _ => {}
        }
        let v: Vec<f64> = s
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad("is not one of these"))?;
        if v.iter().any(|x| !x.is_finite()) {
            return Err(bad("has a value that is not a finite number"));
        }
        match v[..] {
            [x, y] => Ok(StartSpec::Point([x, y])),
            [x, y, h] => Ok(StartSpec::Pose([x, y], h)),
            _ => Err(bad("has the wrong number of values")),
        }
    }
}

/// A start resolved against a recording.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResolvedStart {
    /// How the particle filter starts.
    pub filter: Start,
    /// Where the step-and-heading path starts.
    pub point: [f64; 2],
    /// The start time on the recording's clock: the first waypoint's, else the first
    /// accelerometer sample's.
    pub t0: f64,
}

impl StartSpec {
    pub fn resolve(&self, rec: &Recording) -> Result<ResolvedStart> {
        let t_first = rec
            .stream(SensorKind::Accelerometer)
            .and_then(|s| s.t.first().copied())
            .unwrap_or(0.0);
        let first = || {
            rec.truth
                .waypoints
                .as_ref()
                .and_then(|w| w.first())
                .map(|w| ([w.x, w.y], w.t))
        };
        Ok(match *self {
            StartSpec::FirstWaypoint => {
                let (p, t) = first().ok_or_else(|| {
                    Error::invalid(
                        &rec.source,
                        "has no waypoints or positions to start from; give the start as x,y",
                    )
                })?;
                ResolvedStart {
                    filter: Start::Point(p),
                    point: p,
                    t0: t,
                }
            }
            StartSpec::Anywhere => ResolvedStart {
                filter: Start::Anywhere,
                point: first().map_or([0.0, 0.0], |w| w.0),
                t0: t_first,
            },
            StartSpec::Point(p) => ResolvedStart {
                filter: Start::Point(p),
                point: p,
                t0: t_first,
            },
            StartSpec::Pose(p, h) => ResolvedStart {
                filter: Start::Pose(p, h.to_radians()),
                point: p,
                t0: t_first,
            },
        })
    }
}

/// Checks that a start point is finite and on the map at all.
pub fn check_on_map(p: [f64; 2], grid: &Grid) -> Result<()> {
    let (w, h) = grid.size_m();
    let o = grid.origin;
    if !(p[0].is_finite() && p[1].is_finite()) {
        return Err(Error::Settings(format!(
            "the start ({}, {}) is not a finite point",
            p[0], p[1]
        )));
    }
    if p[0] < o[0] || p[0] > o[0] + w || p[1] < o[1] || p[1] > o[1] + h {
        return Err(Error::Settings(format!(
            "the start ({:.2}, {:.2}) is outside the map, which spans x {:.1}..{:.1} m and y {:.1}..{:.1} m",
            p[0],
            p[1],
            o[0],
            o[0] + w,
            o[1],
            o[1] + h
        )));
    }
    Ok(())
}

/// Checks that a start point a user gives lies on the map with a free cell within
/// `radius_m`, so that particles can be placed there. (A surveyed first waypoint is not
/// held to this: surveyors step into booths the plan draws as obstacles, and the filter
/// then seeds in the obstacle and lets the cloud walk out.)
pub fn check_start(p: [f64; 2], radius_m: f64, grid: &Grid) -> Result<()> {
    check_on_map(p, grid)?;
    // Free cells of the disc, scanned on the grid (a few hundred cells).
    let r = radius_m.max(grid.cell_x.max(grid.cell_y));
    let (steps_x, steps_y) = (
        (r / grid.cell_x).ceil() as i64,
        (r / grid.cell_y).ceil() as i64,
    );
    for j in -steps_y..=steps_y {
        for i in -steps_x..=steps_x {
            let (dx, dy) = (i as f64 * grid.cell_x, j as f64 * grid.cell_y);
            if dx * dx + dy * dy <= r * r && grid.is_free(p[0] + dx, p[1] + dy) {
                return Ok(());
            }
        }
    }
    Err(Error::Settings(format!(
        "the start ({:.2}, {:.2}) is inside a wall or obstacle: no walkable cell within {r:.1} m of it",
        p[0], p[1]
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::grid::Cell;

    #[test]
    fn parses_and_refuses() {
        assert_eq!(
            "3.5,-2".parse::<StartSpec>().unwrap(),
            StartSpec::Point([3.5, -2.0])
        );
        assert_eq!(
            "-3.5,2,90".parse::<StartSpec>().unwrap(),
            StartSpec::Pose([-3.5, 2.0], 90.0)
        );
        assert_eq!(
            "anywhere".parse::<StartSpec>().unwrap(),
            StartSpec::Anywhere
        );
        for bad in ["nan,nan", "inf,0", "3;4", "1", "1,2,3,4", ""] {
            let e = bad.parse::<StartSpec>().unwrap_err().to_string();
            assert!(e.contains(&format!("'{bad}'")), "{bad}: {e}");
        }
    }

    #[test]
    fn a_start_must_be_on_the_map_near_a_free_cell() {
        // 10 m × 10 m, 0.5 m cells, a wall block in the middle.
        let mut g = Grid::new(20, 20, 0.5);
        g.fill_rect(3.0, 3.0, 7.0, 7.0, Cell::Obstacle);
        assert!(check_start([1.0, 1.0], 1.0, &g).is_ok());
        let e = check_start([9999.0, 9999.0], 1.0, &g)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("outside the map") && e.contains("0.0..10.0"),
            "{e}"
        );
        let e = check_start([5.0, 5.0], 1.0, &g).unwrap_err().to_string();
        assert!(e.contains("inside a wall"), "{e}");
        // Near the block's edge: a free cell within the radius.
        assert!(check_start([3.2, 5.0], 1.0, &g).is_ok());
        assert!(check_start([f64::NAN, 1.0], 1.0, &g).is_err());
    }
}
