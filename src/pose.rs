//! The one trajectory vocabulary: a [`Pose`] per instant, a [`Trajectory`] of them. The
//! step-and-heading path, the particle filter's estimate, its smoothed estimate, the files
//! pdr writes and the plots all use it.

use serde::Serialize;

/// Where the walker was at `t`: map metres (x east, y north), heading (azimuth, rad,
/// clockwise from the map's north), and, from the particle filter, the spread.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pose {
    /// s, on the recording's clock.
    pub t: f64,
    pub x: f64,
    pub y: f64,
    /// Azimuth of the walking direction, rad, clockwise from north.
    pub heading: f64,
    /// Standard deviation of x and y, m (the filter's cloud); `None` for dead reckoning.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std: Option<[f64; 2]>,
    /// The floor (0 ground, negative below), where known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floor: Option<i32>,
}

impl Pose {
    /// A pose without spread or floor.
    pub fn new(t: f64, x: f64, y: f64, heading: f64) -> Pose {
        Pose {
            t,
            x,
            y,
            heading,
            std: None,
            floor: None,
        }
    }

    pub fn xy(&self) -> [f64; 2] {
        [self.x, self.y]
    }
}

/// Poses in time order.
pub type Trajectory = Vec<Pose>;

/// The position at `t` by linear interpolation between poses (held before the first and
/// after the last); `None` for an empty trajectory.
pub fn position_at(track: &[Pose], t: f64) -> Option<[f64; 2]> {
    let first = track.first()?;
    if t <= first.t {
        return Some([first.x, first.y]);
    }
    let i = track.partition_point(|p| p.t < t);
    if i >= track.len() {
        let l = track.last()?;
        return Some([l.x, l.y]);
    }
    let (a, b) = (&track[i - 1], &track[i]);
    let f = if b.t > a.t {
        (t - a.t) / (b.t - a.t)
    } else {
        1.0
    };
    Some([a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)])
}

/// The map frame's geographic reference (ILC's convention): x east and y north in metres
/// from (lon0, lat0), on a sphere of R = 6378137 m scaled by cos φ in x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GeoRef {
    pub lon0: f64,
    pub lat0: f64,
    /// The reference latitude φ, degrees.
    pub phi_deg: f64,
}

const R_EARTH: f64 = 6_378_137.0;

impl GeoRef {
    /// Map metres → (lon, lat) degrees.
    pub fn lonlat(&self, x: f64, y: f64) -> [f64; 2] {
        [
            self.lon0 + (x / (R_EARTH * self.phi_deg.to_radians().cos())).to_degrees(),
            self.lat0 + (y / R_EARTH).to_degrees(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_holds_at_the_ends() {
        let tr = [Pose::new(0.0, 0.0, 0.0, 0.0), Pose::new(2.0, 4.0, 2.0, 0.0)];
        assert_eq!(position_at(&tr, 0.5), Some([1.0, 0.5]));
        assert_eq!(position_at(&tr, -1.0), Some([0.0, 0.0]));
        assert_eq!(position_at(&tr, 9.0), Some([4.0, 2.0]));
        assert_eq!(position_at(&[], 1.0), None);
    }
}
