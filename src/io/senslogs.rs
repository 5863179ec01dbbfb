//! Inria Senslogs folders (the attitude benchmark of Michel et al. 2017/2018).
//!
//! One text file per sensor, `t v1 v2 ...` separated by spaces, `t` in seconds since the
//! start of the recording (the same clock for every file; it may be slightly negative).
//! Files are matched by name (with or without `.gz`):
//!
//! | file | stream | columns |
//! |---|---|---|
//! | accelerometer.txt | accelerometer | x y z (m/s², with gravity) |
//! | gyroscope.txt | gyroscope_uncalibrated | x y z bias_x bias_y bias_z (rad/s) |
//! | gyroscope-calibrated.txt | gyroscope | x y z |
//! | magnetometer.txt | magnetometer_uncalibrated | x y z bias_x bias_y bias_z (µT) |
//! | magnetometer-calibrated.txt | magnetometer | x y z |
//! | rotation-vector.txt | rotation_vector | file order qx qy qz qw \[h\]; stored qw qx qy qz \[heading_accuracy\] |
//! | linear-acceleration.txt | linear_acceleration | x y z |
//! | pressure.txt | pressure | p (hPa) |
//!
//! `groundtruth.csv(.gz)` (header `t,qw,qx,qy,qz[,px,py,pz]`, columns by name) is the
//! reference orientation, body to ENU true north, and position in metres.
//! `record.properties` gives the device model and start time.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::text::{self, parse_f64, push_checked};
use crate::recording::{Device, PoseSample, Recording, SensorKind, Stream};

const UNCAL: [&str; 6] = ["x", "y", "z", "bias_x", "bias_y", "bias_z"];

/// The sensor files this reader knows, with how many values each line needs.
const FILES: [(&str, SensorKind, usize); 8] = [
    ("accelerometer.txt", SensorKind::Accelerometer, 3),
    ("gyroscope-calibrated.txt", SensorKind::Gyroscope, 3),
    ("gyroscope.txt", SensorKind::GyroscopeUncalibrated, 6),
    ("magnetometer-calibrated.txt", SensorKind::Magnetometer, 3),
    ("magnetometer.txt", SensorKind::MagnetometerUncalibrated, 6),
    ("rotation-vector.txt", SensorKind::RotationVector, 4),
    ("linear-acceleration.txt", SensorKind::LinearAcceleration, 3),
    ("pressure.txt", SensorKind::Pressure, 1),
];

/// True when `dir` looks like a Senslogs folder.
pub fn looks_like(dir: &Path) -> bool {
    text::find_in(dir, "accelerometer.txt").is_some()
        || text::find_in(dir, "gyroscope.txt").is_some()
        || text::find_in(dir, "magnetometer.txt").is_some()
}

pub fn read(path: &Path) -> Result<Recording> {
    read_some(path, &super::Want::default())
}

/// [`read`], reading only the files of the sensors `want` asks for (and the motion
/// capture's truth only when it asks for the truth).
pub fn read_some(path: &Path, want: &super::Want) -> Result<Recording> {
    let dir = if path.is_file() {
        path.parent().unwrap_or(Path::new("."))
    } else {
        path
    };
    let mut rec = Recording::new(dir, Format::Senslogs);
    let mut phone = Device::new("phone");
    // The per-sensor files are independent: parsed in parallel (and the motion capture's
    // truth beside them), the first error in file order reported.
    let calibrated = |k: SensorKind| match k {
        SensorKind::GyroscopeUncalibrated => Some(SensorKind::Gyroscope),
        SensorKind::MagnetometerUncalibrated => Some(SensorKind::Magnetometer),
        SensorKind::AccelerometerUncalibrated => Some(SensorKind::Accelerometer),
        _ => None,
    };
    let present = |k: SensorKind| {
        FILES
            .iter()
            .any(|&(name, kind, _)| kind == k && text::find_in(dir, name).is_some())
    };
    let files: Vec<_> = FILES
        .iter()
        .filter(|(_, kind, _)| want.wants(*kind))
        .filter(|(_, kind, _)| {
            !(want.calibrated_first
                && calibrated(*kind).is_some_and(|c| want.wants(c) && present(c)))
        })
        .filter_map(|&(name, kind, need)| Some((text::find_in(dir, name)?, kind, need)))
        .collect();
    let gt_path = text::find_in(dir, "groundtruth.csv").filter(|_| want.truth);
    let (streams, gt) = rayon::join(
        || {
            use rayon::prelude::*;
            files
                .par_iter()
                .map(|(p, kind, need)| read_sensor(p, *kind, *need))
                .collect::<Vec<_>>()
        },
        || gt_path.as_deref().map(read_groundtruth),
    );
    for s in streams {
        phone.streams.push(s?);
    }
    if phone.streams.is_empty() {
        return Err(Error::invalid(
            dir,
            "a senslogs folder needs accelerometer.txt, gyroscope.txt or magnetometer.txt (or .gz); none found",
        ));
    }
    if let Some(p) = text::find_in(dir, "record.properties")
        && let Ok(b) = text::load(&p)
    {
        let s = String::from_utf8_lossy(&b);
        let get = |k: &str| {
            s.lines()
                .filter_map(|l| l.split_once('='))
                .find(|(a, _)| a.trim() == k)
                .map(|(_, v)| v.trim().to_string())
        };
        phone.model = match (get("Manufacturer"), get("Model")) {
            (Some(a), Some(b)) => Some(format!("{a} {b}")),
            (a, b) => a.or(b),
        };
        if let Some(v) = get("StartTime") {
            rec.meta.extra.insert("start_time_unix_s".into(), v);
        }
        if let Some(v) = get("OSVersion") {
            rec.meta.extra.insert("android_api_level".into(), v);
        }
    }
    if let Some(p) = text::find_in(dir, "timeAlignment.txt")
        && let Ok(b) = text::load(&p)
    {
        let v = String::from_utf8_lossy(&b).trim().to_string();
        rec.meta.extra.insert("mocap_time_offset_s".into(), v);
    }
    if let Some(gt) = gt {
        let gt = gt?;
        // The motion-capture positions (ENU room frame, metres) are the track's truth: as
        // waypoints, one per second, so tracks start at and are scored against them.
        let wps = positions_as_waypoints(&gt, 1.0);
        if wps.len() >= 2 {
            rec.notes.push(format!(
                "waypoints: {} motion-capture positions, one per second (ENU room frame, m)",
                wps.len()
            ));
            rec.truth.waypoints = Some(wps);
        }
        rec.truth.orientation = Some(gt);
    }
    // The folder name of the attitude benchmark says the motion.
    let lname = rec.name.to_lowercase();
    for (token, mode) in [
        ("texting", "texting"),
        ("swinging", "hand_swinging"),
        ("frontpocket", "front_pocket"),
        ("backpocket", "back_pocket"),
    ] {
        if lname.contains(token) {
            rec.meta.carrying_mode = Some(mode.into());
        }
    }
    rec.devices.push(phone);
    rec.notes
        .push("timestamps: seconds since the recording start, as in the files".into());
    Ok(rec)
}

fn read_sensor(path: &Path, kind: SensorKind, need: usize) -> Result<Stream> {
    let data = text::load(path)?;
    parse_sensor(path, &data, kind, need)
}

/// One Senslogs sensor file already in memory (`time v1 v2 ...` per line, spaces; `need`
/// values); `path` is used in messages.
pub fn parse_sensor(path: &Path, data: &[u8], kind: SensorKind, need: usize) -> Result<Stream> {
    let mut stream = match kind {
        SensorKind::GyroscopeUncalibrated | SensorKind::MagnetometerUncalibrated => {
            Stream::new(kind, &UNCAL)
        }
        _ => Stream::for_kind(kind),
    };
    // One row a line: room for all of them at once (no regrowth copies).
    let rows = memchr::memchr_iter(b'\n', data).count() + 1;
    stream.t.reserve_exact(rows);
    stream.data.reserve_exact(rows * stream.columns.len());
    let mut heading_acc: Option<Vec<f64>> = None;
    let mut vals = [0f64; 8];
    text::split_lines(data, b" \t", true, |ln, _, fields| {
        if fields.len() < need + 1 {
            return Err(Error::parse(
                path,
                ln,
                format!(
                    "{kind} needs a time and {need} values, found {} fields",
                    fields.len()
                ),
            ));
        }
        let t = parse_f64(path, ln, fields[0], "the time (s)")?;
        for i in 0..need {
            vals[i] = parse_f64(path, ln, fields[i + 1], "a value")?;
        }
        if kind == SensorKind::RotationVector {
            // The file says qx qy qz qw; pdr stores scalar first.
            let (x, y, z, w) = (vals[0], vals[1], vals[2], vals[3]);
            push_checked(&mut stream, path, ln, t, &[w, x, y, z])?;
            if fields.len() > 5 {
                let h = parse_f64(path, ln, fields[5], "the heading accuracy")?;
                heading_acc.get_or_insert_with(Vec::new).push(h);
            }
        } else {
            push_checked(&mut stream, path, ln, t, &vals[..need])?;
        }
        Ok(())
    })?;
    if stream.is_empty() {
        return Err(Error::invalid(path, "no samples"));
    }
    // Keep the heading accuracy as a fifth column when every row had it.
    if let Some(h) = heading_acc
        && h.len() == stream.len()
    {
        let mut s = Stream::new(kind, &["qw", "qx", "qy", "qz", "heading_accuracy"]);
        for (i, (t, r)) in stream.rows().enumerate() {
            s.push(t, &[r[0], r[1], r[2], r[3], h[i]]);
        }
        stream = s;
    }
    Ok(stream)
}

/// Reference orientation: header names pick the columns.
/// The first reference position in each `every_s` interval, as waypoints (x east, y north).
pub fn positions_as_waypoints(gt: &[PoseSample], every_s: f64) -> Vec<crate::recording::Waypoint> {
    let mut out: Vec<crate::recording::Waypoint> = Vec::new();
    for s in gt {
        let Some([x, y, _]) = s.position else {
            continue;
        };
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        if out.last().is_none_or(|w| s.t >= w.t + every_s) {
            out.push(crate::recording::Waypoint {
                t: s.t,
                x,
                y,
                floor: None,
            });
        }
    }
    out
}

pub fn read_groundtruth(path: &Path) -> Result<Vec<PoseSample>> {
    let data = text::load(path)?;
    let mut it = text::lines(&data);
    let Some((_, header)) = it.next() else {
        return Err(Error::invalid(path, "no header"));
    };
    let names: Vec<String> = String::from_utf8_lossy(header)
        .split(',')
        .map(|s| s.trim().to_lowercase())
        .collect();
    let col = |n: &str| names.iter().position(|c| c == n);
    let need = ["t", "qw", "qx", "qy", "qz"];
    let idx: Vec<usize> = need
        .iter()
        .map(|n| {
            col(n).ok_or_else(|| {
                Error::parse(
                    path,
                    1,
                    format!(
                        "the header needs columns t,qw,qx,qy,qz, found '{}'",
                        names.join(",")
                    ),
                )
            })
        })
        .collect::<Result<_>>()?;
    let pos = match (col("px"), col("py"), col("pz")) {
        (Some(a), Some(b), Some(c)) => Some([a, b, c]),
        _ => None,
    };
    let mut out: Vec<PoseSample> = Vec::new();
    for (ln, line) in it {
        if line.is_empty() {
            continue;
        }
        let f: Vec<&[u8]> = line.split(|&b| b == b',').collect();
        if f.len() < names.len() {
            return Err(Error::parse(
                path,
                ln,
                format!("expected {} fields, found {}", names.len(), f.len()),
            ));
        }
        let g = |i: usize, what: &str| parse_f64(path, ln, f[i], what);
        let t = g(idx[0], "t")?;
        if let Some(last) = out.last()
            && t < last.t
        {
            return Err(Error::parse(
                path,
                ln,
                format!(
                    "ground-truth times must not decrease, found {t} after {}",
                    last.t
                ),
            ));
        }
        let q = [
            g(idx[1], "qw")?,
            g(idx[2], "qx")?,
            g(idx[3], "qy")?,
            g(idx[4], "qz")?,
        ];
        let position = match pos {
            Some([a, b, c]) => Some([g(a, "px")?, g(b, "py")?, g(c, "pz")?]),
            None => None,
        };
        out.push(PoseSample { t, q, position });
    }
    Ok(out)
}
