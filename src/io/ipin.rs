//! IPIN competition logfiles (the GetSensorData Android app; every IPIN smartphone track
//! since 2016): one `;`-separated record per line, `TYPE;AppTimestamp(s);SensorTimestamp(s);
//! values...;Accuracy`, with a `%` header that documents every type and names the phone.
//!
//! - `ACCE` (m/s²), `GYRO` (rad/s), `MAGN` (µT; the header writes `Mag_X(uT);;Mag_Y`, the
//!   data lines have one `;`), `PRES` (mbar = hPa).
//! - `AHRS;…;PitchX;RollY;YawZ(deg);Quat(2);Quat(3);Quat(4)`: the phone's own attitude, read
//!   as the rotation vector (Android's x, y, z; w = √(1 − |v|²); body → ENU, magnetic north).
//! - `POSI;Timestamp(s);Counter;Latitude;Longitude;floor ID;Building ID`: the ground truth,
//!   read as waypoints in metres in a local East-North frame whose origin is the first POSI
//!   (equirectangular about its latitude: under a millimetre of error across a building),
//!   with the floor kept per waypoint. The notes state the origin.
//! - Every other type (`WIFI`, `BLE4`, `GNSS`, `LIGH`, `SOUN`, ...) is ignored and counted in
//!   the notes.
//!
//! The clock is the AppTimestamp (seconds since the app started): common to all sensors and
//! to POSI. The SensorTimestamp is each sensor's own (regular, another origin per sensor),
//! so it cannot line the streams up with each other or with the truth.
//!
//! The text is Latin-1 (the header's comments); only the header's text fields need it.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::text::{self, parse_f64, push_checked};
use crate::recording::{Device, Recording, SensorKind, Stream, Waypoint};

/// The app's header, or its record lines.
pub fn sniff(head: &[u8]) -> bool {
    memchr::memmem::find(head, b"GetSensorData").is_some()
        || text::lines(head)
            .map(|(_, l)| l)
            .find(|l| !l.is_empty() && l[0] != b'%')
            .is_some_and(|l| {
                [
                    &b"ACCE;"[..],
                    b"GYRO;",
                    b"MAGN;",
                    b"POSI;",
                    b"AHRS;",
                    b"PRES;",
                ]
                .iter()
                .any(|p| l.starts_with(p))
            })
}

pub fn read(path: &Path) -> Result<Recording> {
    let data = text::load(path)?;
    parse(path, &data)
}

/// Latin-1 bytes as text.
fn latin1(b: &[u8]) -> String {
    b.iter().map(|&c| c as char).collect()
}

const EARTH_R: f64 = 6_378_137.0;

/// Parses a logfile already in memory; `path` is used in messages.
pub fn parse(path: &Path, data: &[u8]) -> Result<Recording> {
    let mut rec = Recording::new(path, Format::Ipin);
    let mut dev = Device::new("phone");
    let mut acc = Stream::xyz(SensorKind::Accelerometer);
    let mut gyr = Stream::xyz(SensorKind::Gyroscope);
    let mut mag = Stream::xyz(SensorKind::Magnetometer);
    let mut pres = Stream::new(SensorKind::Pressure, &["p"]);
    let mut rv = Stream::new(SensorKind::RotationVector, &["qw", "qx", "qy", "qz"]);
    let mut posi: Vec<(f64, f64, f64, i32, usize)> = Vec::new();
    let mut ignored: BTreeMap<String, usize> = BTreeMap::new();
    let (mut maker, mut model) = (None::<String>, None::<String>);
    let mut fields: Vec<&[u8]> = Vec::with_capacity(12);
    for (ln, line) in text::lines(data) {
        if line.is_empty() {
            continue;
        }
        if line[0] == b'%' {
            let s = latin1(&line[1..]);
            if let Some((k, v)) = s.split_once(':') {
                let (k, v) = (k.trim(), v.trim());
                match k {
                    "Manufacturer" => maker = Some(v.to_string()),
                    "Model" => model = Some(v.to_string()),
                    "API Android version" => {
                        rec.meta.extra.insert("android_api_level".into(), v.into());
                    }
                    "Android version Release" => {
                        rec.meta.extra.insert("android_version".into(), v.into());
                    }
                    "Date of creation" => {
                        rec.meta.extra.insert("created".into(), v.into());
                    }
                    _ => {}
                }
            }
            continue;
        }
        fields.clear();
        fields.extend(line.split(|&b| b == b';').map(|f| f.trim_ascii()));
        while fields.last().is_some_and(|f| f.is_empty()) {
            fields.pop();
        }
        let Some(&ty) = fields.first() else {
            return Err(Error::parse(
                path,
                ln,
                "a record without its type (ACCE, GYRO, ...): only separators",
            ));
        };
        let (stream, n) = match ty {
            b"ACCE" => (&mut acc, 3),
            b"GYRO" => (&mut gyr, 3),
            b"MAGN" => (&mut mag, 3),
            b"PRES" => (&mut pres, 1),
            b"AHRS" => (&mut rv, 6),
            b"POSI" => {
                if fields.len() < 6 {
                    return Err(Error::parse(
                        path,
                        ln,
                        format!(
                            "POSI needs Timestamp;Counter;Latitude;Longitude;floor ID[;Building ID], found {} fields",
                            fields.len() - 1
                        ),
                    ));
                }
                let t = parse_f64(path, ln, fields[1], "the POSI timestamp")?;
                let lat = parse_f64(path, ln, fields[3], "the latitude")?;
                let lon = parse_f64(path, ln, fields[4], "the longitude")?;
                if !((-90.0..=90.0).contains(&lat) && (-180.0..=180.0).contains(&lon)) {
                    return Err(Error::parse(
                        path,
                        ln,
                        format!("latitude {lat}, longitude {lon} are not on Earth"),
                    ));
                }
                let floor = text::parse_i64(path, ln, fields[5], "the floor ID")?;
                let floor = i32::try_from(floor)
                    .map_err(|_| Error::parse(path, ln, format!("floor {floor} is not a floor")))?;
                posi.push((t, lat, lon, floor, ln));
                continue;
            }
            other => {
                let name = latin1(&other[..other.len().min(16)]);
                *ignored.entry(name).or_default() += 1;
                continue;
            }
        };
        // TYPE;AppTimestamp;SensorTimestamp;values...;Accuracy
        if fields.len() < 3 + n {
            return Err(Error::parse(
                path,
                ln,
                format!(
                    "{} needs AppTimestamp;SensorTimestamp and {n} values, found {} fields",
                    latin1(ty),
                    fields.len() - 1
                ),
            ));
        }
        let t = parse_f64(path, ln, fields[1], "the AppTimestamp")?;
        let mut v = [0f64; 6];
        for k in 0..n {
            v[k] = parse_f64(path, ln, fields[3 + k], "a value")?;
        }
        if ty == b"AHRS" {
            // Quat(2..4) are Android's rotation vector x, y, z; w makes it unit.
            let (x, y, z) = (v[3], v[4], v[5]);
            let w2 = 1.0 - (x * x + y * y + z * z);
            if w2 < -1e-3 {
                return Err(Error::parse(
                    path,
                    ln,
                    format!("the AHRS rotation vector ({x}, {y}, {z}) is longer than 1"),
                ));
            }
            push_checked(stream, path, ln, t, &[w2.max(0.0).sqrt(), x, y, z])?;
        } else {
            push_checked(stream, path, ln, t, &v[..n])?;
        }
    }
    if acc.is_empty() {
        return Err(Error::invalid(
            path,
            "no ACCE lines: not an IPIN (GetSensorData) logfile, or one without the accelerometer",
        ));
    }
    dev.model = match (maker, model) {
        (Some(a), Some(b)) => Some(format!("{a} {b}")),
        (a, b) => a.or(b),
    };
    for s in [acc, gyr, mag, rv, pres] {
        if !s.is_empty() {
            dev.streams.push(s);
        }
    }
    rec.devices.push(dev);
    rec.notes.push(
        "IPIN logfile: the AppTimestamp clock (common to the sensors and POSI); AHRS as the rotation vector".into(),
    );
    if !posi.is_empty() {
        posi.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (_, lat0, lon0, _, _) = posi[0];
        let cos = lat0.to_radians().cos();
        rec.truth.waypoints = Some(
            posi.iter()
                .map(|&(t, lat, lon, floor, _)| Waypoint {
                    t,
                    x: (lon - lon0).to_radians() * EARTH_R * cos,
                    y: (lat - lat0).to_radians() * EARTH_R,
                    floor: Some(floor),
                })
                .collect(),
        );
        rec.meta
            .extra
            .insert("enu_origin".into(), format!("{lat0:.7},{lon0:.7}"));
        rec.notes.push(format!(
            "POSI as waypoints in metres, x east and y north of the first POSI (latitude {lat0:.7}°, longitude {lon0:.7}°)"
        ));
        let mut floors: Vec<i32> = posi.iter().map(|p| p.3).collect();
        floors.sort();
        floors.dedup();
        if let [f] = floors[..] {
            rec.meta.extra.insert("floor".into(), f.to_string());
        } else {
            let list: Vec<String> = floors.iter().map(|f| f.to_string()).collect();
            rec.notes
                .push(format!("the walk crosses floors {}", list.join(", ")));
        }
    }
    if !ignored.is_empty() {
        let list: Vec<String> = ignored.iter().map(|(k, n)| format!("{k} {n}")).collect();
        rec.notes
            .push(format!("ignored line types: {}", list.join(", ")));
    }
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = "% LogFile created by the 'GetSensorData' App for Android.\n\
% Manufacturer:            \tsamsung\n\
% Model:                   \tSM-A520F\n\
% Magnetometer data:  \t'MAGN;AppTimestamp(s);SensorTimestamp(s);Mag_X(uT);;Mag_Y(uT);Mag_Z(uT);Accuracy(integer)'\n\
%\n\
MAGN;0.0527;65093.5402;-2.10000;-34.14000;-45.42000;0\n\
GYRO;0.0536;65093.5461;-0.78496;-0.53878;0.09835;3\n\
ACCE;0.0542;65093.5471;-1.01514;8.26000;6.21535;3\n\
AHRS;0.0547;65093.5471;49.975651;11.576796;-16.530445;0.42904782;0.03004867;-0.08747417;3\n\
SOUN;0.0676;3093.40;0.09441;73.48\n\
PRES;0.0700;65093.55;978.41;0\n\
ACCE;0.0742;65093.5671;-1.0;8.3;6.2;3\n\
POSI;61.2;1;49.4441000;11.0851000;0;0\n\
POSI;70.5;2;49.4441900;11.0852000;-2;0\n";

    #[test]
    fn streams_truth_and_notes() {
        let rec = parse(Path::new("t.txt"), SAMPLE.as_bytes()).unwrap();
        assert!(sniff(SAMPLE.as_bytes()));
        let d = &rec.devices[0];
        assert_eq!(d.model.as_deref(), Some("samsung SM-A520F"));
        let acc = rec.stream(SensorKind::Accelerometer).unwrap();
        assert_eq!((acc.len(), acc.t[0], acc.row(0)[1]), (2, 0.0542, 8.26));
        assert_eq!(
            rec.stream(SensorKind::Magnetometer).unwrap().row(0)[1],
            -34.14
        );
        assert_eq!(rec.stream(SensorKind::Pressure).unwrap().row(0), &[978.41]);
        let q = rec
            .stream(SensorKind::RotationVector)
            .unwrap()
            .row(0)
            .to_vec();
        let norm: f64 = q.iter().map(|x| x * x).sum();
        assert!((norm - 1.0).abs() < 1e-12 && q[0] > 0.89, "{q:?}");
        let w = rec.truth.waypoints.as_ref().unwrap();
        assert_eq!((w[0].x, w[0].y, w[0].floor), (0.0, 0.0, Some(0)));
        // 0.0001° of longitude at 49.44° N is 7.24 m, 0.00009° of latitude 10.02 m.
        assert!(
            (w[1].x - 7.244).abs() < 0.01 && (w[1].y - 10.019).abs() < 0.01,
            "{:?}",
            w[1]
        );
        assert_eq!(w[1].floor, Some(-2));
        assert!(rec.notes.iter().any(|n| n.contains("SOUN 1")));
        assert!(rec.notes.iter().any(|n| n.contains("floors -2, 0")));
    }

    #[test]
    fn bad_lines_are_errors_at_their_line() {
        let bad = SAMPLE.replace(
            "ACCE;0.0742;65093.5671;-1.0;8.3;6.2;3",
            "ACCE;0.0742;65093.5671;-1.0;8.3",
        );
        let e = parse(Path::new("t.txt"), bad.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("t.txt:12:") && e.contains("ACCE needs"),
            "{e}"
        );
        let bad = SAMPLE.replace("49.4441900", "149.4");
        let e = parse(Path::new("t.txt"), bad.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.txt:14:") && e.contains("not on Earth"), "{e}");
        let bad = SAMPLE.replace("SOUN;0.0676;3093.40;0.09441;73.48", ";;;");
        let e = parse(Path::new("t.txt"), bad.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.txt:10:") && e.contains("without its type"),
            "{e}"
        );
        let bad = SAMPLE.replace("GYRO;0.0536", "GYRO;x");
        let e = parse(Path::new("t.txt"), bad.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.txt:7:"), "{e}");
    }
}
