//! Step-and-heading dead reckoning (thesis eq. 2-1): per step of length l and heading θ
//! (azimuth, clockwise from north), `x += l·sin θ`, `y += l·cos θ` in a map frame with x
//! east and y north (the thesis writes the same with θ measured from the x axis).

use crate::pose::Pose;
use crate::steps::Step;

/// The trajectory from `start` (at time `t0`): one point at the start, then one per step.
/// A step without a length (the first after a pause) does not move; a step without a
/// heading keeps the previous one.
pub fn dead_reckon(start: [f64; 2], t0: f64, steps: &[Step]) -> Vec<Pose> {
    let mut out = Vec::with_capacity(steps.len() + 1);
    let (mut x, mut y) = (start[0], start[1]);
    let mut heading = steps.iter().find_map(|s| s.heading).unwrap_or(0.0);
    out.push(Pose::new(t0, x, y, heading));
    // Steps before the start do not move the estimate.
    for s in steps.iter().filter(|s| s.t >= t0) {
        if let Some(h) = s.heading {
            heading = h;
        }
        if let Some(l) = s.length_m {
            x += l * heading.sin();
            y += l * heading.cos();
        }
        out.push(Pose::new(s.t.max(t0), x, y, heading));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::position_at;

    fn step(t: f64, l: Option<f64>, heading: Option<f64>) -> Step {
        Step {
            t,
            frequency_hz: Some(2.0),
            acc_range: 1.0,
            length_m: l,
            heading,
        }
    }

    #[test]
    fn a_square_walk_closes() {
        // Two steps north, two east, two south, two west.
        let az = [0.0, 0.0, 90.0, 90.0, 180.0, 180.0, 270.0, 270.0f64];
        let steps: Vec<Step> = (1..=8)
            .map(|k| step(k as f64 * 0.5, Some(0.5), Some(az[k - 1].to_radians())))
            .collect();
        let tr = dead_reckon([10.0, 20.0], 0.0, &steps);
        assert_eq!(tr.len(), 9);
        assert!((tr[2].x - 10.0).abs() < 1e-12 && (tr[2].y - 21.0).abs() < 1e-12);
        assert!((tr[4].x - 11.0).abs() < 1e-12 && (tr[4].y - 21.0).abs() < 1e-12);
        assert!((tr[8].x - 10.0).abs() < 1e-9 && (tr[8].y - 20.0).abs() < 1e-9);
        let mid = position_at(&tr, 0.75).unwrap();
        assert!((mid[1] - 20.75).abs() < 1e-12);
        assert_eq!(position_at(&tr, -1.0), Some([10.0, 20.0]));
    }

    #[test]
    fn steps_before_the_start_do_not_move_it() {
        // Calibration waving before the first waypoint: its "steps" are not the walk.
        let steps = [
            step(-5.0, Some(0.7), Some(1.0)),
            step(-4.5, Some(0.7), Some(2.0)),
            step(0.5, Some(0.7), Some(0.0)),
        ];
        let p = dead_reckon([1.0, 2.0], 0.0, &steps);
        assert_eq!(p.len(), 2);
        assert!(
            (p[1].x - 1.0).abs() < 1e-12 && (p[1].y - 2.7).abs() < 1e-12,
            "{:?}",
            p[1]
        );
    }

    #[test]
    fn steps_without_length_or_heading() {
        let steps = [
            step(1.0, None, Some(std::f64::consts::FRAC_PI_2)),
            step(1.5, Some(1.0), None),
            step(2.0, Some(1.0), Some(0.0)),
        ];
        let tr = dead_reckon([0.0, 0.0], 0.0, &steps);
        assert_eq!((tr[1].x, tr[1].y), (0.0, 0.0));
        assert!((tr[2].x - 1.0).abs() < 1e-12, "kept the heading east");
        assert!((tr[3].y - 1.0).abs() < 1e-12);
    }
}
