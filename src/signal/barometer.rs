//! Height from pressure: the hypsometric equation for a layer of air at a constant
//! temperature (Wallace & Hobbs 2006, *Atmospheric Science*, eq. 3.29),
//! z₂ − z₁ = (R_d · T / g) · ln(p₁ / p₂), with R_d = 287.05 J/(kg·K), g = 9.80665 m/s² and
//! T = 288.15 K (15 °C, the standard atmosphere's): a scale height of 8434.4 m, so 1 hPa
//! is 8.6 m near 980 hPa. Indoors the temperature error is a few per cent of the height
//! change, well under a floor.

/// The scale height R_d · T / g at 15 °C, m.
pub const SCALE_HEIGHT_M: f64 = 287.05 * 288.15 / 9.80665;

/// The height (m) of a point at pressure `p` above one at `p_ref` (any one unit for both).
pub fn height_above(p: f64, p_ref: f64) -> f64 {
    SCALE_HEIGHT_M * (p_ref / p).ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hectopascal_is_about_eight_metres() {
        // 1013.25 → 1001.29 hPa: 100 m in the standard atmosphere (ISA tables: 1001.29).
        let h = height_above(1001.29, 1013.25);
        assert!((h - 100.0).abs() < 1.0, "{h}");
        // Lower pressure is higher up.
        assert!((height_above(980.0, 980.12) - 1.03).abs() < 0.01);
        assert_eq!(height_above(990.0, 990.0), 0.0);
    }
}
