//! The walked distance a recording's ground truth states, and over which stretch of time:
//! what step-length models are fitted on (`pdr fit-steps`) and scored against (`pdr eval
//! distance`).
//!
//! - A stated total distance (the SLE walks, a folder's `truth.json`, the simulator's
//!   every-step positions) covers the whole recording.
//! - Surveyed waypoints (the IPIN logfiles' POSI, the ILC traces) give the straight lines
//!   between consecutive waypoints on one floor, each covering the time between its two
//!   waypoints. Pairs on two floors are left out: their steps climb stairs, whose horizontal
//!   length is a tread, not a step, and the waypoints say nothing of the stairwell's turns.
//!   Pairs at one point (within [`SAME_POINT_M`]) are left out too: the walker stood, or
//!   went somewhere and came back, and the line says nothing of that path.
//!   Straight lines are the walked length only where the walker went straight between
//!   waypoints: IPIN's, placed at every turn, come within a few per cent (the corners cut),
//!   and sparser ones make the fitted steps short.

use crate::recording::{Recording, Waypoint};
use crate::steps::Step;

/// Two waypoints closer than this are one point (m): a surveyed point visited twice.
pub const SAME_POINT_M: f64 = 0.25;

/// A recording's known walked distance and the time it covers.
#[derive(Clone, Debug, PartialEq)]
pub struct KnownDistance {
    /// Metres.
    pub distance_m: f64,
    /// The stretches `[t0, t1)` the distance was walked over, seconds on the recording's
    /// clock; `None` is the whole recording.
    pub stretches: Option<Vec<(f64, f64)>>,
    /// Waypoint pairs left out because they are on two floors.
    pub floor_changes: usize,
    /// Waypoint pairs left out because they are one point ([`SAME_POINT_M`]).
    pub same_point: usize,
}

impl KnownDistance {
    /// What `rec`'s ground truth says of its walked distance: the stated total first, else
    /// the waypoints (two or more); `None` without either.
    pub fn of(rec: &Recording) -> Option<KnownDistance> {
        if let Some(d) = rec.truth.distance_m {
            return Some(KnownDistance {
                distance_m: d,
                stretches: None,
                floor_changes: 0,
                same_point: 0,
            });
        }
        Self::from_waypoints(rec.truth.waypoints.as_deref()?)
    }

    /// The straight lines between consecutive waypoints on one floor and apart; `None`
    /// when no pair is left.
    pub fn from_waypoints(w: &[Waypoint]) -> Option<KnownDistance> {
        let (mut d, mut stretches) = (0.0, Vec::new());
        let (mut floor_changes, mut same_point) = (0, 0);
        for p in w.windows(2) {
            let line = (p[1].x - p[0].x).hypot(p[1].y - p[0].y);
            if p[0].floor != p[1].floor {
                floor_changes += 1;
            } else if line < SAME_POINT_M {
                same_point += 1;
            } else if p[1].t > p[0].t {
                d += line;
                stretches.push((p[0].t, p[1].t));
            }
        }
        (!stretches.is_empty()).then_some(KnownDistance {
            distance_m: d,
            stretches: Some(stretches),
            floor_changes,
            same_point,
        })
    }

    /// Is an instant within the distance's time?
    pub fn covers(&self, t: f64) -> bool {
        self.stretches
            .as_ref()
            .is_none_or(|s| s.iter().any(|&(a, b)| (a..b).contains(&t)))
    }

    /// The steps walked over the distance.
    pub fn steps(&self, steps: &[Step]) -> Vec<Step> {
        steps.iter().filter(|s| self.covers(s.t)).cloned().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wp(t: f64, x: f64, y: f64, floor: Option<i32>) -> Waypoint {
        Waypoint { t, x, y, floor }
    }

    fn step(t: f64) -> Step {
        Step {
            t,
            frequency_hz: Some(2.0),
            acc_range: 1.0,
            length_m: None,
            heading: None,
        }
    }

    #[test]
    fn waypoints_on_one_floor_give_their_lines_and_times() {
        // 3-4-5 along floor 0, ten seconds at that point, the stairs to floor -2, 6 m there.
        let w = [
            wp(0.0, 0.0, 0.0, Some(0)),
            wp(10.0, 3.0, 4.0, Some(0)),
            wp(20.0, 3.0, 4.0, Some(0)),
            wp(40.0, 0.0, 0.0, Some(-2)),
            wp(50.0, 6.0, 0.0, Some(-2)),
        ];
        let k = KnownDistance::from_waypoints(&w).unwrap();
        assert!((k.distance_m - 11.0).abs() < 1e-12, "{}", k.distance_m);
        assert_eq!(
            k.stretches.as_deref(),
            Some(&[(0.0, 10.0), (40.0, 50.0)][..])
        );
        assert_eq!((k.floor_changes, k.same_point), (1, 1));
        let steps: Vec<Step> = [-1.0, 0.0, 5.0, 10.0, 19.9, 20.0, 30.0, 45.0, 50.0]
            .map(step)
            .to_vec();
        let t: Vec<f64> = k.steps(&steps).iter().map(|s| s.t).collect();
        assert_eq!(t, [0.0, 5.0, 45.0]);
    }

    #[test]
    fn a_stated_distance_covers_the_whole_recording() {
        let mut rec = Recording::new(std::path::Path::new("w"), crate::io::Format::Folder);
        assert_eq!(KnownDistance::of(&rec), None);
        rec.truth.waypoints = Some(vec![wp(0.0, 0.0, 0.0, None), wp(5.0, 0.0, 2.0, None)]);
        assert_eq!(KnownDistance::of(&rec).unwrap().distance_m, 2.0);
        rec.truth.distance_m = Some(15.0);
        let k = KnownDistance::of(&rec).unwrap();
        assert_eq!((k.distance_m, k.stretches.is_none()), (15.0, true));
        assert!(k.covers(-1e9));
        // Waypoints only across floors, or all at one instant, state nothing.
        let w = [wp(0.0, 0.0, 0.0, Some(0)), wp(9.0, 1.0, 0.0, Some(1))];
        assert_eq!(KnownDistance::from_waypoints(&w), None);
        let w = [wp(3.0, 0.0, 0.0, None), wp(3.0, 1.0, 0.0, None)];
        assert_eq!(KnownDistance::from_waypoints(&w), None);
    }
}
