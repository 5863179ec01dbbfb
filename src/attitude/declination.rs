//! Magnetic declination from the World Magnetic Model (NOAA WMM, through the
//! `world_magnetic_model` crate, which bundles the 2020 and 2025 models: dates 2020–2029),
//! so estimates relative to magnetic north can be turned to true north.

use world_magnetic_model::GeomagneticField;
use world_magnetic_model::time::{Date, Month};
use world_magnetic_model::uom::si::angle::degree;
use world_magnetic_model::uom::si::f32::{Angle, Length};
use world_magnetic_model::uom::si::length::meter;
use world_magnetic_model::uom::si::magnetic_flux_density::nanotesla;

use crate::error::{Error, Result};

/// The WMM's field at a place and date.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Wmm {
    /// East of true north, degrees.
    pub declination_deg: f64,
    /// Below the horizontal, degrees.
    pub inclination_deg: f64,
    /// Total intensity, µT.
    pub field_ut: f64,
}

/// `date` as `YYYY-MM-DD`.
pub fn wmm(lat_deg: f64, lon_deg: f64, altitude_m: f64, date: &str) -> Result<Wmm> {
    let bad = || {
        Error::Settings(format!(
            "a date is written YYYY-MM-DD (e.g. 2024-05-31); got '{date}'"
        ))
    };
    let mut parts = date.trim().splitn(3, '-');
    let y: i32 = parts.next().and_then(|s| s.parse().ok()).ok_or_else(bad)?;
    let m: u8 = parts.next().and_then(|s| s.parse().ok()).ok_or_else(bad)?;
    let d: u8 = parts.next().and_then(|s| s.parse().ok()).ok_or_else(bad)?;
    let month = Month::try_from(m).map_err(|_| bad())?;
    let date = Date::from_calendar_date(y, month, d).map_err(|_| bad())?;
    let f = GeomagneticField::new(
        Length::new::<meter>(altitude_m as f32),
        Angle::new::<degree>(lat_deg as f32),
        Angle::new::<degree>(lon_deg as f32),
        date,
    )
    .map_err(|e| {
        Error::Settings(format!(
            "the World Magnetic Model cannot give the declination there and then: {e}"
        ))
    })?;
    Ok(Wmm {
        declination_deg: f.declination().get::<degree>() as f64,
        inclination_deg: f.inclination().get::<degree>() as f64,
        field_ut: f.f().get::<nanotesla>() as f64 / 1000.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delft_and_bad_input() {
        // Delft, 2026: declination about +2.5° east, dip about 67°, about 49 µT.
        let w = wmm(52.0, 4.36, 0.0, "2026-06-01").unwrap();
        assert!((1.5..3.5).contains(&w.declination_deg), "{w:?}");
        assert!((65.0..69.0).contains(&w.inclination_deg), "{w:?}");
        assert!((47.0..51.0).contains(&w.field_ut), "{w:?}");
        assert!(
            wmm(52.0, 4.36, 0.0, "2016-05-31").is_err(),
            "outside the bundled models"
        );
        assert!(wmm(52.0, 4.36, 0.0, "yesterday").is_err());
        assert!(wmm(95.0, 4.36, 0.0, "2026-06-01").is_err());
    }
}
