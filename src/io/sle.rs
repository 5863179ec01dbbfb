//! SLE step-length walks (Vezočnik & Juric 2019): one JSON object per walk.
//!
//! The file has no timestamps: sample `i` is at `i / sampling_frequency` s (100 Hz).
//! `linear_acceleration` has gravity removed, which makes its magnitude a poor step signal,
//! so the reader **restores gravity** from the Android orientation angles and the
//! `accelerometer` stream is total acceleration like every other reader's:
//!
//! `g_dev = 9.80665 · (sin φ, −sin θ·cos φ, cos θ·cos φ)` with pitch θ and roll φ
//! (the data set README; Android's legacy orientation convention).
//!
//! The original gravity-free signal stays available as `linear_acceleration`, and the angles
//! (azimuth, pitch, roll, converted from degrees to radians) as `orientation`. Ground truth:
//! `path_length` (walked distance, m); metadata: height, leg length, gender, speed, mode.

use std::path::Path;

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::text;
use crate::recording::{Device, Recording, SensorKind, Stream};

/// Standard gravity, m/s².
pub use crate::math::STANDARD_GRAVITY as G;

#[derive(Deserialize)]
struct Axes {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

#[derive(Deserialize)]
struct Walk {
    smartphone_position: Option<String>,
    walking_speed: Option<String>,
    path_length: Option<f64>,
    height: Option<f64>,
    leg_length: Option<f64>,
    gender: Option<String>,
    sampling_frequency: f64,
    linear_acceleration: Axes,
    orientation: Axes,
}

/// A JSON object with `linear_acceleration` (or `sampling_frequency`).
pub fn sniff(head: &[u8]) -> bool {
    head.trim_ascii_start().first() == Some(&b'{')
        && (memchr::memmem::find(head, b"\"linear_acceleration\"").is_some()
            || memchr::memmem::find(head, b"\"sampling_frequency\"").is_some())
}

pub fn read(path: &Path) -> Result<Recording> {
    let data = text::load(path)?;
    parse(path, &data)
}

pub fn parse(path: &Path, data: &[u8]) -> Result<Recording> {
    let walk: Walk = serde_json::from_slice(data).map_err(|e| {
        let what = if e.is_eof() {
            "the JSON ends early (truncated file?)".to_string()
        } else {
            format!("not an SLE walk: {e}")
        };
        // serde_json's own message repeats the position; keep ours short.
        let what = what.split(" at line ").next().unwrap_or(&what).to_string();
        Error::parse(path, e.line().max(1), what)
    })?;
    let fs = walk.sampling_frequency;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(Error::invalid(
            path,
            format!("sampling_frequency must be a positive number, found {fs}"),
        ));
    }
    let n = walk.linear_acceleration.x.len();
    let lens = [
        walk.linear_acceleration.y.len(),
        walk.linear_acceleration.z.len(),
        walk.orientation.x.len(),
        walk.orientation.y.len(),
        walk.orientation.z.len(),
    ];
    if lens.iter().any(|&l| l != n) {
        return Err(Error::invalid(
            path,
            format!(
                "linear_acceleration and orientation arrays must have equal lengths, found {n} and {lens:?}"
            ),
        ));
    }
    if n == 0 {
        return Err(Error::invalid(path, "no samples (the arrays are empty)"));
    }
    let mut acc = Stream::xyz(SensorKind::Accelerometer);
    let mut lin = Stream::xyz(SensorKind::LinearAcceleration);
    let mut ori = Stream::new(SensorKind::Orientation, &["azimuth", "pitch", "roll"]);
    let (la, o) = (&walk.linear_acceleration, &walk.orientation);
    for i in 0..n {
        let t = i as f64 / fs;
        let (az, pitch, roll) = (
            o.x[i].to_radians(),
            o.y[i].to_radians(),
            o.z[i].to_radians(),
        );
        let g = [
            G * roll.sin(),
            -G * pitch.sin() * roll.cos(),
            G * pitch.cos() * roll.cos(),
        ];
        acc.push(t, &[la.x[i] + g[0], la.y[i] + g[1], la.z[i] + g[2]]);
        lin.push(t, &[la.x[i], la.y[i], la.z[i]]);
        ori.push(t, &[az, pitch, roll]);
    }

    let mut rec = Recording::new(path, Format::Sle);
    let mut phone = Device::new("phone");
    phone.streams = vec![acc, lin, ori];
    rec.devices.push(phone);
    rec.truth.distance_m = walk.path_length;
    rec.meta.person_height_m = walk.height;
    rec.meta.carrying_mode = walk.smartphone_position.map(|m| m.replace('-', "_"));
    let extra = &mut rec.meta.extra;
    if let Some(v) = walk.walking_speed {
        extra.insert("walking_speed".into(), v);
    }
    if let Some(v) = walk.gender {
        extra.insert("gender".into(), v);
    }
    if let Some(v) = walk.leg_length {
        extra.insert("leg_length_m".into(), v.to_string());
    }
    // personNN/test_pathK/<file>: who walked, and which path.
    let parents: Vec<String> = path
        .ancestors()
        .skip(1)
        .take(2)
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    if let [test_path, person] = parents.as_slice()
        && test_path.starts_with("test_path")
    {
        extra.insert("test_path".into(), test_path.clone());
        extra.insert("person".into(), person.clone());
    }
    rec.notes.push(format!(
        "no timestamps in the file: sample i is at i/{fs} s"
    ));
    rec.notes.push(
        "accelerometer = linear_acceleration + gravity restored from the orientation angles".into(),
    );
    rec.notes
        .push("orientation angles converted from degrees to radians".into());
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_is_restored() {
        // Phone upright (pitch -90°): gravity reads +g on y.
        let s = r#"{"path_length":15.0,"height":1.7,"sampling_frequency":100,
            "linear_acceleration":{"x":[0.5,0],"y":[0,0],"z":[0,0]},
            "orientation":{"x":[10,10],"y":[-90,-90],"z":[0,0]}}"#;
        let r = parse(Path::new("w.json"), s.as_bytes()).unwrap();
        let a = r.stream(SensorKind::Accelerometer).unwrap();
        assert!((a.row(0)[0] - 0.5).abs() < 1e-12);
        assert!((a.row(0)[1] - G).abs() < 1e-12);
        assert!(a.row(0)[2].abs() < 1e-12);
        assert_eq!(a.t[1], 0.01);
        assert_eq!(r.truth.distance_m, Some(15.0));
    }

    #[test]
    fn bad_json_names_the_line() {
        let e = parse(
            Path::new("w.json"),
            b"{\n\"sampling_frequency\": 100,\n oops",
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("w.json:3: "), "{e}");
    }
}
