//! The initial attitude: accelerometer (up) and magnetometer (north and dip) averaged over
//! the first `window_s` seconds, then TRIAD (`quat::from_up_and_north`). Without a
//! magnetometer (none expected, or none within [`MAG_WAIT_S`] after the window) the
//! attitude starts from gravity alone, its heading relative: azimuth 0 is where the phone's
//! top edge (or, with the phone upright, its back) pointed at the start.

use nalgebra::{UnitQuaternion, Vector3};

use super::ekf::FieldRef;
use super::quat;

/// How long past the averaging window the initialiser waits for a first magnetometer
/// sample before it starts six-axis (phones start their sensors up to ~1 s apart).
pub const MAG_WAIT_S: f64 = 1.0;

#[derive(Clone, Debug)]
pub struct Initialiser {
    window_s: f64,
    start: Option<f64>,
    acc: Vector3<f64>,
    n_acc: usize,
    mag: Vector3<f64>,
    n_mag: usize,
    /// No magnetometer will come: start from gravity at the end of the window.
    six_axis: bool,
}

impl Initialiser {
    pub fn new(window_s: f64) -> Self {
        Initialiser {
            window_s,
            start: None,
            acc: Vector3::zeros(),
            n_acc: 0,
            mag: Vector3::zeros(),
            n_mag: 0,
            six_axis: false,
        }
    }

    /// Says that no magnetometer samples will come: the initial attitude comes from the
    /// accelerometer alone as soon as the window is full.
    pub fn six_axis(&mut self) {
        self.six_axis = true;
    }

    /// Adds a sample; returns the initial attitude once the window is full, with the field
    /// reference when there was a magnetometer (`None`: the heading is relative).
    pub fn push(
        &mut self,
        t: f64,
        a: Option<Vector3<f64>>,
        m: Option<Vector3<f64>>,
    ) -> Option<(UnitQuaternion<f64>, Option<FieldRef>)> {
        let t0 = *self.start.get_or_insert(t);
        if let Some(a) = a {
            self.acc += a;
            self.n_acc += 1;
        }
        if let Some(m) = m
            && !self.six_axis
        {
            self.mag += m;
            self.n_mag += 1;
        }
        if t - t0 < self.window_s || self.n_acc == 0 {
            return None;
        }
        let a = self.acc / self.n_acc as f64;
        if self.n_mag == 0 {
            if !self.six_axis && t - t0 < self.window_s + MAG_WAIT_S {
                return None;
            }
            return match from_gravity(&a) {
                Some(q0) => Some((q0, None)),
                None => {
                    // No gravity in the average (free fall, zeros): start over.
                    let six = self.six_axis;
                    *self = Initialiser::new(self.window_s);
                    self.six_axis = six;
                    None
                }
            };
        }
        let m = self.mag / self.n_mag as f64;
        let Some(q0) = quat::from_up_and_north(&a, &m) else {
            // Degenerate (field along gravity): start over.
            let six = self.six_axis;
            *self = Initialiser::new(self.window_s);
            self.six_axis = six;
            return None;
        };
        let norm = m.norm();
        let up_component = (a.normalize().dot(&m) / norm).clamp(-1.0, 1.0);
        Some((
            q0,
            Some(FieldRef {
                magnitude: norm,
                // The angle below the horizontal.
                dip: (-up_component).asin(),
            }),
        ))
    }
}

/// An attitude from the up direction alone (body frame), with the heading set to 0 for
/// the phone's top edge (body y) or, when that is within ~37° of vertical, its back (−z).
pub fn from_gravity(up_b: &Vector3<f64>) -> Option<UnitQuaternion<f64>> {
    let up = up_b.try_normalize(1e-9)?;
    let hint = if up.y.abs() < 0.8 {
        Vector3::y()
    } else {
        -Vector3::z()
    };
    quat::from_up_and_north(&up, &hint)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_alone_gives_the_tilt_and_a_zero_heading() {
        // Flat, screen up: identity (top edge north).
        let q = from_gravity(&Vector3::new(0.0, 0.0, 9.81)).unwrap();
        assert!(q.angle() < 1e-12, "{q:?}");
        // Upright (top edge up): the back of the phone points north.
        let q = from_gravity(&Vector3::new(0.0, 9.81, 0.0)).unwrap();
        let back = q * -Vector3::z();
        assert!((back - Vector3::y()).norm() < 1e-12, "{back}");
        // Any tilt: the body's up maps to earth up.
        let up_b = Vector3::new(1.0, -2.0, 3.0);
        let q = from_gravity(&up_b).unwrap();
        assert!((q * up_b.normalize() - Vector3::z()).norm() < 1e-12);
        assert!(from_gravity(&Vector3::zeros()).is_none());
    }

    #[test]
    fn waits_for_a_magnetometer_then_starts_without_one() {
        let a = Some(Vector3::new(0.0, 0.0, 9.81));
        let mut i = Initialiser::new(0.5);
        let mut t = 0.0;
        let mut done = None;
        while done.is_none() {
            done = i.push(t, a, None).map(|r| (t, r));
            t += 0.01;
        }
        let (t_init, (_, field)) = done.unwrap();
        assert!(field.is_none());
        assert!((t_init - 1.5).abs() < 0.011, "{t_init}");
        // Told that none will come: at the end of the window.
        let mut i = Initialiser::new(0.5);
        i.six_axis();
        let mut t = 0.0;
        while i.push(t, a, Some(Vector3::new(0.0, 20.0, -40.0))).is_none() {
            t += 0.01;
        }
        assert!((t - 0.5).abs() < 0.011, "{t}");
    }
}
