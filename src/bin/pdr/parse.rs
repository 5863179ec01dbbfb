//! Value parsers for the command line's options: numbers in a range, windows, formats.

use pdr::Error;

/// Value parsers for numeric options: finite numbers in a range, said in the message.
pub fn finite(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("'{s}' is not a finite number"))
    }
}

fn in_range(s: &str, lo: f64, hi: f64, unit: &str) -> Result<f64, String> {
    let v = finite(s)?;
    pdr::config::check_range("the value", v, lo, hi, unit).map_err(|e| e.to_string())
}

/// A person's height in metres (0.5 to 2.5).
pub fn height(s: &str) -> Result<f64, String> {
    pdr::config::check_height(finite(s)?).map_err(|e| e.to_string())
}

/// A magnetic declination, degrees.
pub fn declination(s: &str) -> Result<f64, String> {
    in_range(s, -180.0, 180.0, "degrees")
}

/// `--declination DEG|auto`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Declination {
    Deg(f64),
    Auto,
}

/// A magnetic declination in degrees, or `auto` (the World Magnetic Model's).
pub fn declination_or_auto(s: &str) -> Result<Declination, String> {
    if s.trim().eq_ignore_ascii_case("auto") {
        Ok(Declination::Auto)
    } else {
        declination(s).map(Declination::Deg)
    }
}

pub fn latitude(s: &str) -> Result<f64, String> {
    in_range(s, -90.0, 90.0, "degrees")
}

pub fn longitude(s: &str) -> Result<f64, String> {
    in_range(s, -180.0, 180.0, "degrees")
}

/// A time or duration in seconds, > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(format!("'{s}' must be greater than 0"))
    }
}

/// A time or duration in seconds, ≥ 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v = finite(s)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("'{s}' must be 0 or more"))
    }
}

/// A plot's file name: SVG only (checked before any work is done).
pub fn svg_path(s: &str) -> Result<std::path::PathBuf, String> {
    let p = std::path::PathBuf::from(s);
    pdr::report::check_svg_path(&p).map_err(|e| e.to_string())?;
    Ok(p)
}

/// A count of at least 1.
pub fn count(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!("'{s}' must be a whole number of at least 1")),
    }
}

/// `--ignore-sensor`: a sensor family or kind (see `pdr::SensorKind::family`).
#[derive(Clone, Debug)]
pub struct IgnoredSensor(pub Vec<pdr::recording::SensorKind>);

impl std::str::FromStr for IgnoredSensor {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        pdr::recording::SensorKind::family(s.trim())
            .map(IgnoredSensor)
            .ok_or_else(|| {
                format!(
                    "unknown sensor '{s}'; use magnetometer, gyroscope, accelerometer, barometer or a stream name (rotation_vector, ...)"
                )
            })
    }
}

/// `--format`: `auto` (the default, `None`) sniffs the format.
#[derive(Clone, Copy, Debug)]
pub struct InputFormat(pub Option<pdr::Format>);

impl std::str::FromStr for InputFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "auto" {
            Ok(InputFormat(None))
        } else {
            s.parse().map(|f| InputFormat(Some(f)))
        }
    }
}

/// A `START:END` window in seconds (`flag` names the option in the message).
pub fn parse_window(w: &str, flag: &str) -> Result<(f64, f64), Error> {
    let bad = || {
        Error::Settings(format!(
            "{flag} wants START:END in seconds since the first sample, e.g. 10:22; got '{w}'"
        ))
    };
    let (s, e) = w.split_once(':').ok_or_else(bad)?;
    let s: f64 = s.trim().parse().map_err(|_| bad())?;
    let e: f64 = e.trim().parse().map_err(|_| bad())?;
    if e <= s {
        return Err(bad());
    }
    Ok((s, e))
}
