//! The initial attitude: accelerometer (up) and magnetometer (north and dip) averaged over
//! the first `window_s` seconds, then TRIAD (`quat::from_up_and_north`).

use nalgebra::{UnitQuaternion, Vector3};

use super::ekf::FieldRef;
use super::quat;

#[derive(Clone, Debug)]
pub struct Initialiser {
    window_s: f64,
    start: Option<f64>,
    acc: Vector3<f64>,
    n_acc: usize,
    mag: Vector3<f64>,
    n_mag: usize,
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
        }
    }

    /// Adds a sample; returns the initial attitude and field once the window is full.
    pub fn push(
        &mut self,
        t: f64,
        a: Option<Vector3<f64>>,
        m: Option<Vector3<f64>>,
    ) -> Option<(UnitQuaternion<f64>, FieldRef)> {
        let t0 = *self.start.get_or_insert(t);
        if let Some(a) = a {
            self.acc += a;
            self.n_acc += 1;
        }
        if let Some(m) = m {
            self.mag += m;
            self.n_mag += 1;
        }
        if t - t0 < self.window_s || self.n_acc == 0 || self.n_mag == 0 {
            return None;
        }
        let a = self.acc / self.n_acc as f64;
        let m = self.mag / self.n_mag as f64;
        let Some(q0) = quat::from_up_and_north(&a, &m) else {
            // Degenerate (field along gravity): start over.
            *self = Initialiser::new(self.window_s);
            return None;
        };
        let norm = m.norm();
        let up_component = (a.normalize().dot(&m) / norm).clamp(-1.0, 1.0);
        Some((
            q0,
            FieldRef {
                magnitude: norm,
                // The angle below the horizontal.
                dip: (-up_component).asin(),
            },
        ))
    }
}
