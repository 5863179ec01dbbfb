//! Trajectories against surveyed waypoints (the ILC scorer's way): the error at every
//! waypoint but the first, the estimate interpolated linearly at the waypoint's time, with
//! the distance walked to it along the waypoint polyline.

use serde::Serialize;

use crate::pose::{Pose, position_at};
use crate::recording::Waypoint;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WaypointError {
    pub t: f64,
    pub error_m: f64,
    /// Length of the waypoint polyline from the first waypoint, m.
    pub walked_m: f64,
}

pub fn waypoint_errors(track: &[Pose], waypoints: &[Waypoint]) -> Vec<WaypointError> {
    let mut out = Vec::new();
    let mut walked = 0.0;
    for k in 1..waypoints.len() {
        let (a, b) = (&waypoints[k - 1], &waypoints[k]);
        walked += (b.x - a.x).hypot(b.y - a.y);
        if let Some(p) = position_at(track, b.t) {
            out.push(WaypointError {
                t: b.t,
                error_m: (p[0] - b.x).hypot(p[1] - b.y),
                walked_m: walked,
            });
        }
    }
    out
}
