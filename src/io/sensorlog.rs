//! SensorLog (Bernd Thomas's iOS / watchOS app; the thesis recorded with it): one wide CSV
//! per device, a header naming each column with its unit in brackets
//! (`accelerometerAccelerationX(G)`, `gyroRotationX(rad/s)`, `magnetometerX(µT)`,
//! `motionQuaternionW(R)`, `altimeterPressure(kPa)`), one row per logging tick, and each
//! sensor's own `…Timestamp_sinceReboot(s)` column (the device's uptime clock: a phone and a
//! watch each have their own, hence `pdr events --watch-offset`).
//!
//! Conversions at the edge: accelerations in g are multiplied by −9.80665 m/s² (Core Motion
//! reports −1 g on z lying face up; pdr's accelerometer is the specific force, +g up);
//! pressure kPa → hPa; the calibrated `motionMagneticField` is preferred over the raw
//! `magnetometer` when the file has it; the attitude quaternion becomes a rotation vector
//! (body → ENU) only when its reference frame is magnetic or true north
//! (`XMagneticNorthZVertical`, `XTrueNorthZVertical`: x north, so ENU = Rz(90°) · q); a row
//! that repeats a sensor's previous timestamp adds no sample. A folder holding several
//! SensorLog CSVs is one recording, a file whose name contains "watch" is the watch.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::text::{self, parse_f64};
use crate::recording::{Device, Recording, SensorKind, Stream};

use crate::math::STANDARD_GRAVITY as G;

/// Does this header line look like SensorLog's?
pub fn is_header(line: &str) -> bool {
    line.contains("Timestamp_sinceReboot(s)") || line.starts_with("loggingTime(txt)")
}

/// SensorLog CSVs in a folder (sorted), if any.
pub fn files_in(dir: &Path) -> Vec<std::path::PathBuf> {
    text::csv_files_with_header(dir, is_header)
}

pub fn read(path: &Path) -> Result<Recording> {
    let files = text::export_files(path, is_header, "SensorLog")?;
    let mut rec = Recording::new(path, Format::Sensorlog);
    // The phone first.
    let mut parsed = Vec::new();
    for f in &files {
        let data = text::load(f)?;
        let is_watch = f
            .file_name()
            .map(|n| n.to_string_lossy().to_lowercase().contains("watch"))
            .unwrap_or(false);
        let (dev, notes) = parse(f, &data, if is_watch { "watch" } else { "phone" })?;
        parsed.push((is_watch, dev, notes));
    }
    parsed.sort_by_key(|p| p.0);
    for (_, d, notes) in parsed {
        rec.notes
            .extend(notes.into_iter().map(|n| format!("{}: {n}", d.name)));
        rec.devices.push(d);
    }
    Ok(rec)
}

/// One SensorLog CSV as a device.
pub fn parse(path: &Path, data: &[u8], name: &str) -> Result<(Device, Vec<String>)> {
    let mut lines = text::lines(data).filter(|(_, l)| !l.trim_ascii().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| Error::parse(path, 1, "empty: no header line"))?;
    let header = String::from_utf8_lossy(header).into_owned();
    let sep = [',', ';', '|', '\t']
        .into_iter()
        .max_by_key(|c| header.matches(*c).count())
        .unwrap_or(',');
    let cols: Vec<&str> = header.split(sep).map(|c| c.trim()).collect();
    let ncols = cols.len();
    let find = |name: &str| cols.iter().position(|c| *c == name);
    let mut notes = Vec::new();
    struct Group {
        stream: Stream,
        t: usize,
        v: Vec<usize>,
        scale: f64,
        quat: bool,
    }
    let mut groups: Vec<Group> = Vec::new();
    let mut add = |kind: SensorKind, t: &str, v: &[&str], scale: f64, what: &str| -> bool {
        let (Some(tc), Some(vc)) = (
            find(t),
            v.iter().map(|c| find(c)).collect::<Option<Vec<usize>>>(),
        ) else {
            return false;
        };
        notes.push(what.to_string());
        let cols = if kind == SensorKind::RotationVector {
            vec!["qw", "qx", "qy", "qz"]
        } else if kind == SensorKind::Pressure {
            vec!["p"]
        } else {
            vec!["x", "y", "z"]
        };
        groups.push(Group {
            stream: Stream::new(kind, &cols),
            t: tc,
            v: vc,
            scale,
            quat: kind == SensorKind::RotationVector,
        });
        true
    };
    add(
        SensorKind::Accelerometer,
        "accelerometerTimestamp_sinceReboot(s)",
        &[
            "accelerometerAccelerationX(G)",
            "accelerometerAccelerationY(G)",
            "accelerometerAccelerationZ(G)",
        ],
        -G,
        "accelerometer read in g and negated (Core Motion's sign) to m/s²",
    );
    add(
        SensorKind::Gyroscope,
        "gyroTimestamp_sinceReboot(s)",
        &[
            "gyroRotationX(rad/s)",
            "gyroRotationY(rad/s)",
            "gyroRotationZ(rad/s)",
        ],
        1.0,
        "gyroscope read in rad/s",
    );
    let calibrated = add(
        SensorKind::Magnetometer,
        "motionTimestamp_sinceReboot(s)",
        &[
            "motionMagneticFieldX(µT)",
            "motionMagneticFieldY(µT)",
            "motionMagneticFieldZ(µT)",
        ],
        1.0,
        "magnetometer: Core Motion's calibrated field, µT",
    );
    if !calibrated {
        add(
            SensorKind::Magnetometer,
            "magnetometerTimestamp_sinceReboot(s)",
            &[
                "magnetometerX(µT)",
                "magnetometerY(µT)",
                "magnetometerZ(µT)",
            ],
            1.0,
            "magnetometer: the raw field, µT (uncalibrated: a magnetometer calibration helps)",
        );
    }
    let frame = find("motionAttitudeReferenceFrame(txt)");
    add(
        SensorKind::Pressure,
        "altimeterTimestamp_sinceReboot(s)",
        &["altimeterPressure(kPa)"],
        10.0,
        "pressure read in kPa",
    );
    let quat_ok = add(
        SensorKind::RotationVector,
        "motionTimestamp_sinceReboot(s)",
        &[
            "motionQuaternionW(R)",
            "motionQuaternionX(R)",
            "motionQuaternionY(R)",
            "motionQuaternionZ(R)",
        ],
        1.0,
        "rotation vector from Core Motion's attitude (north-referenced frames only)",
    );
    if groups
        .iter()
        .all(|g| g.stream.kind != SensorKind::Accelerometer)
    {
        return Err(Error::parse(
            path,
            1,
            "a SensorLog file without accelerometer columns (accelerometerTimestamp_sinceReboot(s), accelerometerAccelerationX(G), ...)",
        ));
    }
    // Rz(90°): Core Motion's x-north frame to ENU.
    let rz = nalgebra::UnitQuaternion::from_axis_angle(
        &nalgebra::Vector3::z_axis(),
        std::f64::consts::FRAC_PI_2,
    );
    let mut quat_dropped = 0usize;
    let mut fields: Vec<&[u8]> = Vec::new();
    for (n, line) in lines {
        fields.clear();
        fields.extend(line.split(|&b| b == sep as u8));
        if fields.len() < ncols {
            return Err(Error::parse(
                path,
                n,
                format!(
                    "{} fields, but the header has {ncols} columns (a cut or short row)",
                    fields.len()
                ),
            ));
        }
        for g in groups.iter_mut() {
            let get = |c: usize| fields.get(c).map(|f| f.trim_ascii()).unwrap_or(b"");
            let tf = get(g.t);
            if tf.is_empty() {
                continue;
            }
            let t = parse_f64(path, n, tf, "the timestamp")?;
            if g.stream.t.last().is_some_and(|&l| t == l) {
                continue;
            }
            let empty = g.v.iter().filter(|&&c| get(c).is_empty()).count();
            if empty == g.v.len() {
                continue;
            }
            if empty > 0 {
                return Err(Error::parse(
                    path,
                    n,
                    format!(
                        "half-empty {} sample: {empty} of its {} values empty",
                        g.stream.kind,
                        g.v.len()
                    ),
                ));
            }
            let mut v: Vec<f64> = Vec::with_capacity(4);
            for &c in &g.v {
                v.push(parse_f64(path, n, get(c), &g.stream.kind.to_string())? * g.scale);
            }
            if g.quat {
                let ok = frame
                    .and_then(|c| fields.get(c))
                    .map(|f| {
                        let f = String::from_utf8_lossy(f);
                        f.contains("MagneticNorth") || f.contains("TrueNorth")
                    })
                    .unwrap_or(false);
                if !ok {
                    quat_dropped += 1;
                    continue;
                }
                let q = rz
                    * nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                        v[0], v[1], v[2], v[3],
                    ));
                v = vec![q.w, q.i, q.j, q.k];
            }
            text::push_checked(&mut g.stream, path, n, t, &v)?;
        }
    }
    if quat_ok && quat_dropped > 0 {
        notes.push(format!(
            "{quat_dropped} attitude rows in a frame without north (XArbitrary…) left out of the rotation vector"
        ));
    }
    let mut dev = Device::new(name);
    dev.model = Some(format!("SensorLog ({name})"));
    dev.streams = groups
        .into_iter()
        .map(|g| g.stream)
        .filter(|s| !s.is_empty())
        .collect();
    if dev.stream(SensorKind::Accelerometer).is_none() {
        return Err(Error::invalid(path, "no accelerometer samples"));
    }
    Ok((dev, notes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> String {
        let mut s = String::from(
            "loggingTime(txt),loggingSample(N),accelerometerTimestamp_sinceReboot(s),accelerometerAccelerationX(G),accelerometerAccelerationY(G),accelerometerAccelerationZ(G),gyroTimestamp_sinceReboot(s),gyroRotationX(rad/s),gyroRotationY(rad/s),gyroRotationZ(rad/s),motionTimestamp_sinceReboot(s),motionAttitudeReferenceFrame(txt),motionQuaternionX(R),motionQuaternionY(R),motionQuaternionZ(R),motionQuaternionW(R),motionMagneticFieldX(µT),motionMagneticFieldY(µT),motionMagneticFieldZ(µT),altimeterTimestamp_sinceReboot(s),altimeterPressure(kPa)\n",
        );
        for i in 0..5 {
            let t = 1000.0 + i as f64 * 0.01;
            // The altimeter repeats its timestamp (it is slower).
            let ta = 1000.0 + (i / 2) as f64 * 0.02;
            s.push_str(&format!(
                "2024-08-22 14:12:07.{:03} +0200,{i},{t},0.01,0.02,-1.0,{t},0.1,0.2,0.3,{t},XMagneticNorthZVertical,0,0,0,1,20,0,-40,{ta},101.3\n",
                869 + i
            ));
        }
        s
    }

    #[test]
    fn reads_units_signs_and_frames() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("2024-08-22_14_12_07_iPhone.csv");
        std::fs::write(&p, sample()).unwrap();
        let rec = read(&p).unwrap();
        let d = &rec.devices[0];
        assert_eq!(d.name, "phone");
        let a = d.stream(SensorKind::Accelerometer).unwrap();
        assert_eq!(a.len(), 5);
        // −1 g on z face up → +9.81 m/s² specific force.
        assert!((a.row(0)[2] - 9.80665).abs() < 1e-9);
        assert_eq!(d.stream(SensorKind::Pressure).unwrap().len(), 3);
        assert!((d.stream(SensorKind::Pressure).unwrap().row(0)[0] - 1013.0).abs() < 1e-9);
        // Identity attitude in x-north → the body's y axis points west in ENU: Rz(90°).
        let q = d
            .stream(SensorKind::RotationVector)
            .unwrap()
            .row(0)
            .to_vec();
        assert!((q[0] - (0.5f64).sqrt()).abs() < 1e-9 && (q[3] - (0.5f64).sqrt()).abs() < 1e-9);
        // A folder with a phone and a watch file is one recording, phone first.
        std::fs::write(dir.path().join("2024-08-22_Apple Watch.csv"), sample()).unwrap();
        let rec = read(dir.path()).unwrap();
        assert_eq!(rec.devices.len(), 2);
        assert_eq!(
            (rec.devices[0].name.as_str(), rec.devices[1].name.as_str()),
            ("phone", "watch")
        );
    }

    #[test]
    fn bad_input_is_reported_at_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("log.csv");
        let mut s = sample();
        s = s.replacen("0.02,-1.0", "0.02,abc", 1);
        std::fs::write(&p, &s).unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains("log.csv:2") && e.contains("'abc'"), "{e}");
        std::fs::write(&p, "loggingTime(txt),loggingSample(N)\nx,1\n").unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains("without accelerometer"), "{e}");
    }
}
