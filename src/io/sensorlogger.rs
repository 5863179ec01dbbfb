//! Sensor Logger (Kelvin Choi's iOS/Android app): a recording exported as a zip or a folder
//! of per-sensor CSVs, each with `time` (Unix epoch, ns), `seconds_elapsed` and the values by
//! name (`z,y,x` in that order in the files; pdr reads them by name), plus `metadata.csv`
//! (`platform`: iOS or Android). Documented in the app's "awesome-sensor-logger" UNITS.md and
//! COORDINATES.md, which pdr follows:
//!
//! - `TotalAcceleration.csv` (Android): the accelerometer with gravity, Android's sign (the
//!   specific force, pdr's convention).
//! - `Accelerometer.csv` is the acceleration *without* gravity and `Gravity.csv` the gravity
//!   vector, both m/s²; their sum is the accelerometer. On iOS all three axes have the
//!   opposite sign to Android's, so pdr negates the sum there (not when the metadata says
//!   the app's "Standardise Units & Frames" was on).
//! - `Gyroscope.csv` rad/s (same on both platforms), `Magnetometer.csv` µT, `Barometer.csv`
//!   `pressure` in mbar = hPa.
//!
//! Other files (location, orientation, audio, ...) are not read.

use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::table::Table;
use crate::recording::{Device, Recording, SensorKind, Stream};

const FILES: [&str; 7] = [
    "accelerometer.csv",
    "totalacceleration.csv",
    "gravity.csv",
    "gyroscope.csv",
    "magnetometer.csv",
    "barometer.csv",
    "metadata.csv",
];

/// A folder or zip that holds Sensor Logger CSVs (an `Accelerometer.csv` or
/// `TotalAcceleration.csv` with a `seconds_elapsed` column).
pub fn looks_like(path: &Path) -> bool {
    files(path)
        .map(|f| {
            ["accelerometer.csv", "totalacceleration.csv"]
                .iter()
                .any(|k| f.get(*k).is_some_and(|d| head_has(d, "seconds_elapsed")))
        })
        .unwrap_or(false)
}

fn head_has(data: &[u8], needle: &str) -> bool {
    let head = &data[..data.len().min(512)];
    String::from_utf8_lossy(head)
        .lines()
        .next()
        .is_some_and(|l| l.contains(needle))
}

/// The known files by lower-case name: from a folder, or a zip (any folder inside it).
fn files(path: &Path) -> Result<HashMap<String, Vec<u8>>> {
    let mut out = HashMap::new();
    if path.is_dir() {
        let rd = std::fs::read_dir(path).map_err(|e| Error::io(path, e))?;
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().to_lowercase();
            // `X.csv` or `X.csv.gz` (gunzipped by content), as in every folder format.
            let name = name.strip_suffix(".gz").unwrap_or(&name).to_string();
            if FILES.contains(&name.as_str()) {
                let p = e.path();
                let raw = std::fs::read(&p).map_err(|e| Error::io(&p, e))?;
                out.insert(name, super::text::decode(&p, raw)?);
            }
        }
        return Ok(out);
    }
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut z = zip::ZipArchive::new(f)
        .map_err(|e| Error::invalid(path, format!("not a readable zip: {e}")))?;
    for i in 0..z.len() {
        let mut entry = z
            .by_index(i)
            .map_err(|e| Error::invalid(path, format!("zip entry {i}: {e}")))?;
        let full = entry
            .name()
            .map_err(|e| Error::invalid(path, format!("zip entry {i}: {e}")))?
            .to_string();
        let name = full.rsplit('/').next().unwrap_or("").to_lowercase();
        let name = name.strip_suffix(".gz").unwrap_or(&name).to_string();
        if FILES.contains(&name.as_str()) {
            let mut buf = Vec::new();
            entry
                .read_to_end(&mut buf)
                .map_err(|e| Error::invalid(path, format!("{name} in the zip: {e}")))?;
            out.insert(name.clone(), super::text::decode(&path.join(&full), buf)?);
        }
    }
    Ok(out)
}

/// (t s, values) of one file's `cols`.
fn samples(path: &Path, name: &str, data: &[u8], cols: &[&str]) -> Result<Vec<(f64, Vec<f64>)>> {
    let p = path.join(name);
    let t = Table::parse(&p, data)?;
    let expected = format!("time,seconds_elapsed,{}", cols.join(","));
    let ct = t.need("time", &expected)?;
    let idx: Vec<usize> = cols
        .iter()
        .map(|c| t.need(c, &expected))
        .collect::<Result<_>>()?;
    let mut out = Vec::with_capacity(t.rows.len());
    let mut last = f64::NEG_INFINITY;
    for (n, f) in &t.rows {
        let ns = crate::io::text::parse_i64(&p, *n, f[ct].as_bytes(), "time (ns)")?;
        let ts = ns as f64 * 1e-9;
        if ts < last {
            return Err(Error::parse(
                &p,
                *n,
                format!("time must not decrease, found {ts} s after {last} s"),
            ));
        }
        last = ts;
        let v = idx
            .iter()
            .zip(cols)
            .map(|(&c, name)| t.f64(*n, f, c, name))
            .collect::<Result<Vec<f64>>>()?;
        out.push((ts, v));
    }
    Ok(out)
}

pub fn read(path: &Path) -> Result<Recording> {
    let files = files(path)?;
    let mut rec = Recording::new(path, Format::Sensorlogger);
    let mut dev = Device::new("phone");
    // The platform and the standardisation switch, from metadata.csv.
    let (mut ios, mut standard) = (None, false);
    if let Some(m) = files.get("metadata.csv") {
        let t = Table::parse(&path.join("metadata.csv"), m)?;
        if let Some((_, f)) = t.rows.first() {
            if let Some(c) = t.col("platform") {
                ios = Some(f[c].to_lowercase().contains("ios"));
            }
            if let Some(c) = t.col("device name") {
                dev.model = Some(f[c].clone());
            }
            standard = t
                .header
                .iter()
                .position(|h| h.contains("standardis"))
                .is_some_and(|c| f[c].eq_ignore_ascii_case("true"));
        }
    }
    let xyz = ["x", "y", "z"];
    let acc = if let Some(d) = files.get("totalacceleration.csv") {
        rec.notes
            .push("accelerometer from TotalAcceleration.csv (Android sign, with gravity)".into());
        samples(path, "TotalAcceleration.csv", d, &xyz)?
    } else {
        let (Some(a), Some(g)) = (files.get("accelerometer.csv"), files.get("gravity.csv")) else {
            return Err(Error::invalid(
                path,
                "Sensor Logger: needs TotalAcceleration.csv, or Accelerometer.csv and Gravity.csv (their sum is the accelerometer)",
            ));
        };
        let a = samples(path, "Accelerometer.csv", a, &xyz)?;
        let g = samples(path, "Gravity.csv", g, &xyz)?;
        let ios = ios.unwrap_or_else(|| {
            rec.notes.push(
                "no platform in metadata.csv: assumed iOS (it logs no TotalAcceleration.csv)"
                    .into(),
            );
            true
        });
        let sign = if ios && !standard { -1.0 } else { 1.0 };
        rec.notes.push(format!(
            "accelerometer = Accelerometer + Gravity{}",
            if sign < 0.0 {
                ", negated (iOS sign)"
            } else {
                ""
            }
        ));
        // Pair each sample with the gravity sample nearest in time (within 20 ms).
        let mut out = Vec::with_capacity(a.len());
        let mut j = 0;
        for (t, v) in a {
            while j + 1 < g.len() && (g[j + 1].0 - t).abs() <= (g[j].0 - t).abs() {
                j += 1;
            }
            if let Some((tg, gv)) = g.get(j)
                && (tg - t).abs() <= 0.02
            {
                out.push((t, (0..3).map(|k| sign * (v[k] + gv[k])).collect()));
            }
        }
        out
    };
    let mut empty = Vec::new();
    let mut push = |kind: SensorKind, cols: &[&str], s: Vec<(f64, Vec<f64>)>| {
        let mut st = Stream::new(kind, cols);
        for (t, v) in s {
            st.push(t, &v);
        }
        if st.is_empty() {
            empty.push(kind);
        } else {
            dev.streams.push(st);
        }
    };
    if acc.is_empty() {
        return Err(Error::invalid(path, "no accelerometer samples"));
    }
    push(SensorKind::Accelerometer, &xyz, acc);
    if let Some(d) = files.get("gyroscope.csv") {
        push(
            SensorKind::Gyroscope,
            &xyz,
            samples(path, "Gyroscope.csv", d, &xyz)?,
        );
    }
    if let Some(d) = files.get("magnetometer.csv") {
        push(
            SensorKind::Magnetometer,
            &xyz,
            samples(path, "Magnetometer.csv", d, &xyz)?,
        );
    }
    if let Some(d) = files.get("barometer.csv") {
        push(
            SensorKind::Pressure,
            &["p"],
            samples(path, "Barometer.csv", d, &["pressure"])?,
        );
    }
    rec.devices.push(dev);
    for kind in empty {
        rec.notes.push(format!(
            "the {kind} file has a header but no samples (the sensor recorded nothing)"
        ));
    }
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, ios: bool) {
        let rows = |f: &dyn Fn(usize) -> [f64; 3]| {
            let mut s = String::from("time,seconds_elapsed,z,y,x\n");
            for i in 0..5 {
                let v = f(i);
                s.push_str(&format!(
                    "{},{},{},{},{}\n",
                    1_698_501_144_401_773_000u64 + i as u64 * 10_000_000,
                    i as f64 * 0.01,
                    v[2],
                    v[1],
                    v[0]
                ));
            }
            s
        };
        let sgn = if ios { -1.0 } else { 1.0 };
        std::fs::write(
            dir.join("Accelerometer.csv"),
            rows(&|_| [0.1 * sgn, 0.0, 0.0]),
        )
        .unwrap();
        std::fs::write(
            dir.join("Gravity.csv"),
            rows(&|_| [0.0, 0.0, 9.80665 * sgn]),
        )
        .unwrap();
        std::fs::write(dir.join("Gyroscope.csv"), rows(&|_| [0.01, 0.02, 0.03])).unwrap();
        std::fs::write(
            dir.join("metadata.csv"),
            format!(
                "version,device name,recording time,platform\n3,Test Phone,2023-10-28,{}\n",
                if ios { "iOS" } else { "Android" }
            ),
        )
        .unwrap();
    }

    #[test]
    fn ios_and_android_give_the_same_specific_force() {
        for ios in [true, false] {
            let dir = tempfile::tempdir().unwrap();
            write(dir.path(), ios);
            assert!(looks_like(dir.path()));
            let rec = read(dir.path()).unwrap();
            let a = rec.stream(SensorKind::Accelerometer).unwrap();
            assert_eq!(a.len(), 5);
            // Face up, moving right: +9.81 on z and +0.1 on x, whatever the platform.
            let r = a.row(0);
            assert!(
                (r[2] - 9.80665).abs() < 1e-9 && (r[0] - 0.1).abs() < 1e-9,
                "{ios}: {r:?}"
            );
            assert!((a.t[1] - a.t[0] - 0.01).abs() < 1e-6);
            let g = rec.stream(SensorKind::Gyroscope).unwrap();
            assert_eq!(g.row(0), &[0.01, 0.02, 0.03]);
        }
    }

    #[test]
    fn zips_and_bad_files() {
        let dir = tempfile::tempdir().unwrap();
        write(dir.path(), true);
        // The same files in a zip, inside a folder as the app exports them.
        let zp = dir.path().join("rec.zip");
        {
            let mut z = zip::ZipWriter::new(std::fs::File::create(&zp).unwrap());
            for n in ["Accelerometer.csv", "Gravity.csv", "metadata.csv"] {
                z.start_file(
                    format!("2023-10-28_13-52-24/{n}"),
                    zip::write::SimpleFileOptions::default(),
                )
                .unwrap();
                std::io::Write::write_all(&mut z, &std::fs::read(dir.path().join(n)).unwrap())
                    .unwrap();
            }
            z.finish().unwrap();
        }
        assert!(looks_like(&zp));
        assert_eq!(
            read(&zp)
                .unwrap()
                .stream(SensorKind::Accelerometer)
                .unwrap()
                .len(),
            5
        );
        // A word for a time: reported at its file and line.
        std::fs::write(
            dir.path().join("Gyroscope.csv"),
            "time,seconds_elapsed,z,y,x\nnow,0,1,2,3\n",
        )
        .unwrap();
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("Gyroscope.csv:2") && e.contains("'now'"), "{e}");
        // No gravity and no total acceleration.
        std::fs::remove_file(dir.path().join("Gravity.csv")).unwrap();
        let e = read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("TotalAcceleration.csv"), "{e}");
    }
}
