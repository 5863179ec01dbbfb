//! Attitude: sensor calibration ([`calibration`]), the quaternion EKF ([`ekf`]) and running
//! it over a recording ([`run`]); `quat` has the quaternion algebra as matrices.
//!
//! Convention everywhere: Hamilton quaternions, scalar first, rotating body vectors into
//! East-North-Up (`v_enu = R(q) v_body`); the body frame is the phone's sensor frame
//! (x right, y top, z out of the screen). Estimates are relative to magnetic north unless
//! a declination is applied.

pub mod calibration;
mod core;
pub mod declination;
pub mod ekf;
pub mod init;
pub mod mekf;
pub(crate) mod quat;
pub mod run;
#[cfg(feature = "sdp")]
pub mod sdp;
pub mod smooth;
mod standing_bias;

pub use calibration::Calibration;
pub use ekf::{AttitudeEkf, AttitudeEkf as QuaternionEkf, EkfSettings, EkfStats, FieldRef};
/// pdr's default attitude filter: the orientation-deviation (multiplicative) EKF.
pub use mekf::DeviationEkf;
pub use run::{AttitudeTrack, Filter as AttitudeFilter, Inputs, estimate, inputs};

/// The rotation that turns an attitude relative to magnetic north into one relative to
/// true north, for a declination in degrees east: `Rz(−δ)`, applied as `q_true = c ⊙ q`.
pub fn north_correction(declination_deg: f64) -> nalgebra::UnitQuaternion<f64> {
    quat::about_up(-declination_deg.to_radians())
}
