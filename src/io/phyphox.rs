//! phyphox (RWTH Aachen's app) exports: a CSV per sensor set (`Raw Data.csv`, or
//! `Accelerometer.csv`, `Gyroscope.csv`, ... from a multi-sensor experiment), a folder of
//! them being one recording. Headers name each column with its unit in brackets, often
//! quoted: `"Time (s)","Acceleration x (m/s^2)",...`; time is seconds since the experiment
//! started. The export's separator and decimal mark are chosen in the app: comma with a
//! decimal point, tab with a decimal point, or semicolon with a decimal comma; pdr takes the
//! separator from the header and, with semicolons, reads decimal commas.
//!
//! Columns read: `Acceleration x/y/z (m/s^2)` (the "Acceleration with g" experiment:
//! accelerometer), `Linear Acceleration x/y/z (m/s^2)` (gravity removed), `Gyroscope x/y/z
//! (rad/s)`, `Magnetic field x/y/z (µT)`, `Pressure (hPa)`; others are listed in the notes.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::text::{self, parse_f64};
use crate::recording::{Device, Recording, SensorKind, Stream};

const GROUPS: [(SensorKind, &[&str]); 5] = [
    (
        SensorKind::Accelerometer,
        &[
            "acceleration x (m/s^2)",
            "acceleration y (m/s^2)",
            "acceleration z (m/s^2)",
        ],
    ),
    (
        SensorKind::LinearAcceleration,
        &[
            "linear acceleration x (m/s^2)",
            "linear acceleration y (m/s^2)",
            "linear acceleration z (m/s^2)",
        ],
    ),
    (
        SensorKind::Gyroscope,
        &[
            "gyroscope x (rad/s)",
            "gyroscope y (rad/s)",
            "gyroscope z (rad/s)",
        ],
    ),
    (
        SensorKind::Magnetometer,
        &[
            "magnetic field x (µt)",
            "magnetic field y (µt)",
            "magnetic field z (µt)",
        ],
    ),
    (SensorKind::Pressure, &["pressure (hpa)"]),
];

fn clean(c: &str) -> String {
    c.trim().trim_matches('"').trim().to_lowercase()
}

/// Does this header line look like a phyphox export?
pub fn is_header(line: &str) -> bool {
    let first = line
        .split([',', ';', '\t'])
        .next()
        .map(clean)
        .unwrap_or_default();
    first == "time (s)"
}

/// phyphox CSVs in a folder (sorted).
pub fn files_in(dir: &Path) -> Vec<std::path::PathBuf> {
    text::csv_files_with_header(dir, is_header)
}

pub fn read(path: &Path) -> Result<Recording> {
    let files = text::export_files(path, is_header, "phyphox")?;
    let mut rec = Recording::new(path, Format::Phyphox);
    let mut dev = Device::new("phone");
    dev.model = Some("phyphox".into());
    for f in &files {
        let data = text::load(f)?;
        for s in parse(f, &data, &mut rec.notes)? {
            if dev.stream(s.kind).is_some() {
                rec.notes.push(format!(
                    "{}: a second {} stream ignored",
                    f.display(),
                    s.kind
                ));
                continue;
            }
            dev.streams.push(s);
        }
    }
    if dev.streams.is_empty() {
        return Err(Error::invalid(
            path,
            "no sensor columns phyphox names (Acceleration x (m/s^2), Gyroscope x (rad/s), ...)",
        ));
    }
    rec.devices.push(dev);
    Ok(rec)
}

/// The streams of one export file.
pub fn parse(path: &Path, data: &[u8], notes: &mut Vec<String>) -> Result<Vec<Stream>> {
    let mut lines = text::lines(data).filter(|(_, l)| !l.trim_ascii().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| Error::parse(path, 1, "empty: no header line"))?;
    let header = String::from_utf8_lossy(header).into_owned();
    let sep = [',', '\t', ';']
        .into_iter()
        .max_by_key(|c| header.matches(*c).count())
        .unwrap_or(',');
    let decimal_comma = sep == ';';
    let cols: Vec<String> = header.split(sep).map(clean).collect();
    if cols.first().map(String::as_str) != Some("time (s)") {
        return Err(Error::parse(
            path,
            1,
            format!(
                "a phyphox export starts with \"Time (s)\", found {}",
                text::show(header.as_bytes())
            ),
        ));
    }
    let mut groups: Vec<(Stream, Vec<usize>)> = Vec::new();
    let mut used = vec![false; cols.len()];
    used[0] = true;
    for (kind, names) in GROUPS {
        let idx: Option<Vec<usize>> = names
            .iter()
            .map(|n| cols.iter().position(|c| c == n))
            .collect();
        if let Some(idx) = idx {
            for &i in &idx {
                used[i] = true;
            }
            let names: Vec<&str> = if kind == SensorKind::Pressure {
                vec!["p"]
            } else {
                vec!["x", "y", "z"]
            };
            groups.push((Stream::new(kind, &names), idx));
        }
    }
    let other: Vec<&str> = cols
        .iter()
        .zip(&used)
        .filter(|(_, u)| !**u)
        .map(|(c, _)| c.as_str())
        .collect();
    if !other.is_empty() {
        notes.push(format!(
            "{}: ignored columns {}",
            path.display(),
            other.join(", ")
        ));
    }
    if decimal_comma {
        notes.push(format!(
            "{}: semicolon-separated, decimal commas",
            path.display()
        ));
    }
    let mut buf = Vec::new();
    for (n, line) in lines {
        let fields: Vec<&[u8]> = line.split(|&b| b == sep as u8).collect();
        if fields.len() < cols.len() {
            return Err(Error::parse(
                path,
                n,
                format!(
                    "{} fields, but the header has {} columns (a cut or short row)",
                    fields.len(),
                    cols.len()
                ),
            ));
        }
        let num = |i: usize, what: &str, buf: &mut Vec<u8>| -> Result<Option<f64>> {
            let f = fields.get(i).copied().unwrap_or(b"").trim_ascii();
            let f = f.strip_prefix(b"\"").unwrap_or(f);
            let f = f.strip_suffix(b"\"").unwrap_or(f);
            if f.is_empty() {
                return Ok(None);
            }
            let f = if decimal_comma {
                buf.clear();
                buf.extend(f.iter().map(|&b| if b == b',' { b'.' } else { b }));
                &buf[..]
            } else {
                f
            };
            parse_f64(path, n, f, what).map(Some)
        };
        let Some(t) = num(0, "Time (s)", &mut buf)? else {
            return Err(Error::parse(path, n, "the time is empty"));
        };
        for (s, idx) in groups.iter_mut() {
            let mut v = Vec::with_capacity(3);
            let mut empty = Vec::new();
            for &i in idx.iter() {
                match num(i, &cols[i], &mut buf)? {
                    Some(x) => v.push(x),
                    None => empty.push(cols[i].as_str()),
                }
            }
            // A sensor with no value in this row (buffers of other lengths) is left out;
            // one with some of its values missing is a broken row.
            if v.len() == idx.len() {
                text::push_checked(s, path, n, t, &v)?;
            } else if !v.is_empty() {
                return Err(Error::parse(
                    path,
                    n,
                    format!("half-empty {} sample: {} empty", s.kind, empty.join(", ")),
                ));
            }
        }
    }
    if !groups.is_empty() && groups.iter().all(|(s, _)| s.is_empty()) {
        return Err(Error::invalid(
            path,
            "no samples: the header names sensor columns but no row follows it",
        ));
    }
    Ok(groups
        .into_iter()
        .map(|g| g.0)
        .filter(|s| !s.is_empty())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comma_tab_and_semicolon_exports() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("Raw Data.csv");
        std::fs::write(
            &p,
            "\"Time (s)\",\"Acceleration x (m/s^2)\",\"Acceleration y (m/s^2)\",\"Acceleration z (m/s^2)\",\"Absolute acceleration (m/s^2)\"\n\
             0.000,0.1,0.2,9.8,9.8\n0.010,0.1,0.2,9.7,9.7\n",
        )
        .unwrap();
        let rec = read(&p).unwrap();
        let a = rec.stream(SensorKind::Accelerometer).unwrap();
        assert_eq!(a.len(), 2);
        assert!((a.row(1)[2] - 9.7).abs() < 1e-12);
        assert!(
            rec.notes
                .iter()
                .any(|n| n.contains("absolute acceleration"))
        );
        // Semicolons with decimal commas, and a folder of two sensor files.
        std::fs::write(
            dir.path().join("Gyroscope.csv"),
            "\"Time (s)\";\"Gyroscope x (rad/s)\";\"Gyroscope y (rad/s)\";\"Gyroscope z (rad/s)\"\n0,005;0,01;-0,02;0,5\n",
        )
        .unwrap();
        let rec = read(dir.path()).unwrap();
        let g = rec.stream(SensorKind::Gyroscope).unwrap();
        assert_eq!((g.t[0], g.row(0)[1], g.row(0)[2]), (0.005, -0.02, 0.5));
        assert!(rec.stream(SensorKind::Accelerometer).is_some());
        // Tabs.
        let t = dir.path().join("tab.csv");
        std::fs::write(&t, "Time (s)\tPressure (hPa)\n0.0\t1013.2\n1.0\t1013.1\n").unwrap();
        assert_eq!(
            read(&t)
                .unwrap()
                .stream(SensorKind::Pressure)
                .unwrap()
                .len(),
            2
        );
    }

    #[test]
    fn bad_numbers_and_headers_are_reported() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("Raw Data.csv");
        std::fs::write(&p, "\"Time (s)\",\"Gyroscope x (rad/s)\",\"Gyroscope y (rad/s)\",\"Gyroscope z (rad/s)\"\n0,1,2,3\n0.01,1,x,3\n").unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains("Raw Data.csv:3") && e.contains("'x'"), "{e}");
        std::fs::write(&p, "\"Time (s)\",\"Light (lx)\"\n0,1\n").unwrap();
        let e = read(&p).unwrap_err().to_string();
        assert!(e.contains("no sensor columns"), "{e}");
    }
}
