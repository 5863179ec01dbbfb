//! Indoor Location Competition 2.0 traces (`<id>.txt`, tab separated).
//!
//! Each record is `unix_ms \t TYPE_NAME \t values...`; `#` lines carry metadata. Timestamps
//! are Unix milliseconds, converted to seconds (`ms / 1e3`), not re-based. Rows of different
//! widths are normal (a trailing accuracy flag); lines of unknown `TYPE_` are counted and
//! ignored. `TYPE_WAYPOINT x y` (metres, floor frame) becomes ground-truth waypoints, sorted
//! by time because the logger writes them late (file order is not time order).
//!
//! Robustness beyond the sample data: CRLF endings, two records joined on one line (a lost
//! line break glues the first record's last field to the next timestamp), and rotation
//! vectors given as x,y,z (w derived), x,y,z,w or x,y,z,w,heading-accuracy.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::text::{self, parse_f64, parse_i64, push_checked};
use crate::recording::{Device, Recording, SensorKind, Stream, Waypoint};

/// Lines `<unix ms>\tTYPE_...`, or a `startTime:` header.
pub fn sniff(head: &[u8]) -> bool {
    memchr::memmem::find(head, b"\tTYPE_").is_some()
        || memchr::memmem::find(head, b"startTime:").is_some()
}

pub fn read(path: &Path) -> Result<Recording> {
    let data = text::load(path)?;
    parse(path, &data)
}

const UNCAL: [&str; 6] = ["x", "y", "z", "bias_x", "bias_y", "bias_z"];

/// Index into the stream table for a record type, with the values it needs.
fn kind_of(ty: &[u8]) -> Option<(usize, SensorKind, usize)> {
    Some(match ty {
        b"TYPE_ACCELEROMETER" => (0, SensorKind::Accelerometer, 3),
        b"TYPE_GYROSCOPE" => (1, SensorKind::Gyroscope, 3),
        b"TYPE_MAGNETIC_FIELD" => (2, SensorKind::Magnetometer, 3),
        b"TYPE_ROTATION_VECTOR" => (3, SensorKind::RotationVector, 3),
        b"TYPE_ACCELEROMETER_UNCALIBRATED" => (4, SensorKind::AccelerometerUncalibrated, 6),
        b"TYPE_GYROSCOPE_UNCALIBRATED" => (5, SensorKind::GyroscopeUncalibrated, 6),
        b"TYPE_MAGNETIC_FIELD_UNCALIBRATED" => (6, SensorKind::MagnetometerUncalibrated, 6),
        b"TYPE_PRESSURE" => (7, SensorKind::Pressure, 1),
        _ => return None,
    })
}

fn new_stream(slot: usize) -> Stream {
    match slot {
        0 => Stream::xyz(SensorKind::Accelerometer),
        1 => Stream::xyz(SensorKind::Gyroscope),
        2 => Stream::xyz(SensorKind::Magnetometer),
        3 => Stream::new(SensorKind::RotationVector, &["qw", "qx", "qy", "qz"]),
        4 => Stream::new(SensorKind::AccelerometerUncalibrated, &UNCAL),
        5 => Stream::new(SensorKind::GyroscopeUncalibrated, &UNCAL),
        6 => Stream::new(SensorKind::MagnetometerUncalibrated, &UNCAL),
        _ => Stream::new(SensorKind::Pressure, &["p"]),
    }
}

/// A float literal (has a point or exponent), as opposed to an integer accuracy flag.
fn is_float_literal(f: &[u8]) -> bool {
    f.iter().any(|&b| b == b'.' || b == b'e' || b == b'E')
}

/// Parses an ILC trace already in memory; `path` is used in messages.
/// One stretch of lines parsed on its own (a file is cut at line ends into stretches parsed
/// in parallel): what it found, each stream's first line (to check time order across the
/// cut) and its first error.
#[derive(Default)]
struct Part {
    streams: [Option<Stream>; 8],
    first_line: [usize; 8],
    waypoints: Vec<Waypoint>,
    unknown: BTreeMap<String, usize>,
    headers: Vec<Vec<u8>>,
    joined: usize,
    error: Option<Error>,
}

/// Parses the lines of `data`, numbered from `first_ln`.
fn parse_part(path: &Path, data: &[u8], first_ln: usize) -> Part {
    let mut part = Part::default();
    let mut vals = [0f64; 8];
    let Part {
        streams,
        first_line,
        waypoints,
        unknown,
        headers,
        joined,
        ..
    } = &mut part;
    let result = text::split_lines(data, b"\t", false, |ln, line, all| {
        let ln = ln + first_ln - 1;
        if line.is_empty() {
            return Ok(());
        }
        if line[0] == b'#' {
            headers.push(line.to_vec());
            return Ok(());
        }
        let mut fields = all;
        // A trailing tab is harmless; an empty field inside the record would shift every
        // value after it into the wrong column.
        while let [rest @ .., b""] = fields {
            fields = rest;
        }
        if let Some(i) = fields.iter().position(|f| f.is_empty()) {
            return Err(Error::parse(
                path,
                ln,
                format!(
                    "field {} is empty (two tabs in a row); every field needs a value",
                    i + 1
                ),
            ));
        }
        let mut rec = |rf: &[&[u8]]| {
            let had: [bool; 8] = std::array::from_fn(|i| streams[i].is_some());
            record(path, ln, rf, streams, waypoints, unknown, &mut vals)?;
            for i in 0..8 {
                if !had[i] && streams[i].is_some() {
                    first_line[i] = ln;
                }
            }
            Ok(())
        };
        // Records glued together: a later field starts with TYPE_. Split them apart
        // (rare, so the common line takes the fast path).
        if !fields.iter().skip(2).any(|f| f.starts_with(b"TYPE_")) {
            return rec(fields);
        }
        let mut starts = vec![0usize];
        starts.extend(
            (2..fields.len())
                .filter(|&i| fields[i].starts_with(b"TYPE_"))
                .map(|i| i - 1),
        );
        *joined += starts.len() - 1;
        for r in 0..starts.len() {
            let end = starts.get(r + 1).map_or(fields.len(), |&s| s + 1);
            let mut rf: Vec<&[u8]> = fields[starts[r]..end].to_vec();
            // The timestamp of a glued record is the last 13 digits of the shared field;
            // the digits before it were the previous record's last value.
            if r > 0 && rf[0].len() > 13 {
                rf[0] = &rf[0][rf[0].len() - 13..];
            }
            if r + 1 < starts.len() {
                let last = rf.len() - 1;
                let f = rf[last];
                if f.len() > 13 {
                    rf[last] = &f[..f.len() - 13];
                } else {
                    rf.pop();
                }
            }
            rec(&rf)?;
        }
        Ok(())
    });
    part.error = result.err();
    part
}

/// Stretches of at least this many bytes are parsed in parallel (smaller files in one).
const PART_BYTES: usize = 4 << 20;

pub fn parse(path: &Path, data: &[u8]) -> Result<Recording> {
    // One stretch per thread, at least PART_BYTES each.
    let n = (data.len() / PART_BYTES).clamp(1, rayon::current_num_threads().max(1));
    parse_in(path, data, n)
}

/// [`parse`] with the text cut at line ends into `n` stretches parsed in parallel: the
/// same recording (or the same first error) for every `n`.
fn parse_in(path: &Path, data: &[u8], n: usize) -> Result<Recording> {
    use rayon::prelude::*;
    let mut rec = Recording::new(path, Format::Ilc);
    let mut brand_model = (None::<String>, None::<String>);
    let mut cuts = vec![0usize];
    for k in 1..n {
        let at = (data.len() * k / n).max(*cuts.last().expect("a cut"));
        match memchr::memchr(b'\n', &data[at..]) {
            Some(i) => cuts.push(at + i + 1),
            None => break,
        }
    }
    cuts.push(data.len());
    cuts.dedup();
    let mut first = vec![1usize];
    for w in cuts.windows(2).take(cuts.len().saturating_sub(2)) {
        let before = *first.last().expect("a line");
        first.push(before + memchr::memchr_iter(b'\n', &data[w[0]..w[1]]).count());
    }
    let parts: Vec<Part> = cuts
        .windows(2)
        .zip(&first)
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(w, &ln)| parse_part(path, &data[w[0]..w[1]], ln))
        .collect();
    // In file order: the first error (one inside a stretch, or time going back across a
    // cut, whichever line comes first), the streams joined.
    let mut streams: [Option<Stream>; 8] = Default::default();
    let mut waypoints: Vec<Waypoint> = Vec::new();
    let mut unknown: BTreeMap<String, usize> = BTreeMap::new();
    let mut joined = 0usize;
    for mut part in parts {
        let mut error = part.error.take().map(|e| {
            let line = match &e {
                Error::Parse { line, .. } => *line,
                _ => usize::MAX,
            };
            (line, e)
        });
        for ((acc, s), &line) in streams.iter().zip(&part.streams).zip(&part.first_line) {
            if let (Some(acc), Some(s)) = (acc, s)
                && let (Some(&last), Some(&t)) = (acc.t.last(), s.t.first())
                && t < last
                && error.as_ref().is_none_or(|(l, _)| line < *l)
            {
                error = Some((
                    line,
                    Error::parse(
                        path,
                        line,
                        format!(
                            "{} timestamps must not decrease, found {t} s after {last} s",
                            s.kind
                        ),
                    ),
                ));
            }
        }
        for h in &part.headers {
            header_line(h, &mut rec, &mut brand_model);
        }
        if let Some((_, e)) = error {
            return Err(e);
        }
        for (acc, s) in streams.iter_mut().zip(part.streams) {
            match (acc.as_mut(), s) {
                (Some(a), Some(s)) => {
                    a.t.extend_from_slice(&s.t);
                    a.data.extend_from_slice(&s.data);
                }
                (None, Some(s)) => *acc = Some(s),
                _ => {}
            }
        }
        waypoints.append(&mut part.waypoints);
        for (k, v) in part.unknown {
            *unknown.entry(k).or_default() += v;
        }
        joined += part.joined;
    }

    let mut phone = Device::new("phone");
    phone.model = match brand_model {
        (Some(b), Some(m)) => Some(format!("{b} {m}")),
        (b, m) => b.or(m),
    };
    phone.streams = streams.into_iter().flatten().collect();
    if phone.streams.is_empty() {
        return Err(Error::invalid(
            path,
            "no sensor samples: expected lines like '<unix ms>\\tTYPE_ACCELEROMETER\\tax\\tay\\taz'",
        ));
    }
    rec.devices.push(phone);
    rec.notes
        .push("timestamps: Unix milliseconds in the file, seconds here (ms / 1000)".into());
    if !waypoints.is_empty() {
        waypoints.sort_by(|a, b| a.t.total_cmp(&b.t));
        rec.notes
            .push("waypoints sorted by time (the logger writes them late)".into());
        rec.truth.waypoints = Some(waypoints);
    }
    if joined > 0 {
        rec.notes.push(format!(
            "{joined} records were joined to the line before; split apart"
        ));
    }
    if !unknown.is_empty() {
        let list: Vec<String> = unknown.iter().map(|(k, n)| format!("{k} ({n})")).collect();
        rec.notes
            .push(format!("ignored lines: {}", list.join(", ")));
    }
    Ok(rec)
}

fn header_line(line: &[u8], rec: &mut Recording, bm: &mut (Option<String>, Option<String>)) {
    let s = String::from_utf8_lossy(line);
    let items: Vec<&str> = s
        .trim_start_matches('#')
        .split('\t')
        .map(str::trim)
        .filter(|f| !f.is_empty())
        .collect();
    // A sensor description line: `type:1  name:BMI160 Accelerometer  vendor:...`.
    if let Some(ty) = items.first().and_then(|f| f.strip_prefix("type:")) {
        let desc: Vec<&str> = items[1..]
            .iter()
            .filter(|f| f.starts_with("name:") || f.starts_with("vendor:"))
            .map(|f| f.split_once(':').map_or(*f, |x| x.1))
            .collect();
        rec.meta
            .extra
            .insert(format!("sensor_type_{ty}"), desc.join(", "));
        return;
    }
    for item in items {
        let Some((k, v)) = item.split_once(':') else {
            continue;
        };
        let key = match k {
            "Brand" => {
                bm.0 = Some(v.to_string());
                continue;
            }
            "Model" => {
                bm.1 = Some(v.to_string());
                continue;
            }
            "startTime" => "start_time_unix_ms",
            "endTime" => "end_time_unix_ms",
            "SiteID" => "site_id",
            "SiteName" => "site_name",
            "FloorId" => "floor_id",
            "FloorName" => "floor",
            "AndroidName" => "android_version",
            "APILevel" => "android_api_level",
            "VersionName" => "logger_version",
            _ => continue,
        };
        rec.meta.extra.insert(key.to_string(), v.to_string());
    }
}

fn record(
    path: &Path,
    ln: usize,
    f: &[&[u8]],
    streams: &mut [Option<Stream>; 8],
    waypoints: &mut Vec<Waypoint>,
    unknown: &mut BTreeMap<String, usize>,
    vals: &mut [f64; 8],
) -> Result<()> {
    if f.len() < 2 {
        return Err(Error::parse(
            path,
            ln,
            format!(
                "expected '<unix ms>\\tTYPE_...\\tvalues', found {}",
                text::show(f.first().copied().unwrap_or(b""))
            ),
        ));
    }
    let ms = parse_i64(path, ln, f[0], "the timestamp (Unix ms)")?;
    let t = ms as f64 / 1e3;
    let ty = f[1];
    let values = &f[2..];
    if ty == b"TYPE_WAYPOINT" {
        if values.len() < 2 {
            return Err(Error::parse(
                path,
                ln,
                format!("TYPE_WAYPOINT needs 2 values (x y), found {}", values.len()),
            ));
        }
        waypoints.push(Waypoint {
            t,
            x: parse_f64(path, ln, values[0], "waypoint x")?,
            y: parse_f64(path, ln, values[1], "waypoint y")?,
            floor: None,
        });
        return Ok(());
    }
    let Some((slot, kind, need)) = kind_of(ty) else {
        let name = String::from_utf8_lossy(ty).into_owned();
        if !name.starts_with("TYPE_") {
            return Err(Error::parse(
                path,
                ln,
                format!(
                    "expected a record type like TYPE_ACCELEROMETER after the timestamp, found {}",
                    text::show(ty)
                ),
            ));
        }
        *unknown.entry(name).or_default() += 1;
        return Ok(());
    };
    if values.len() < need {
        return Err(Error::parse(
            path,
            ln,
            format!(
                "{} needs {need} values, found {}",
                String::from_utf8_lossy(ty),
                values.len()
            ),
        ));
    }
    for i in 0..need {
        vals[i] = parse_f64(path, ln, values[i], axis_name(i))?;
    }
    let stream = streams[slot].get_or_insert_with(|| new_stream(slot));
    if kind == SensorKind::RotationVector {
        let (x, y, z) = (vals[0], vals[1], vals[2]);
        let w = if values.len() >= 4 && is_float_literal(values[3]) {
            parse_f64(path, ln, values[3], "w")?
        } else {
            (1.0 - x * x - y * y - z * z).max(0.0).sqrt()
        };
        return push_checked(stream, path, ln, t, &[w, x, y, z]);
    }
    push_checked(stream, path, ln, t, &vals[..need])
}

fn axis_name(i: usize) -> &'static str {
    [
        "x", "y", "z", "bias x", "bias y", "bias z", "value 7", "value 8",
    ][i]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cut into stretches or not, the same recording, and the same first error wherever
    /// it is (inside a stretch, or time going back right after a cut).
    #[test]
    fn parallel_stretches_give_what_one_pass_gives() {
        let mut text = String::from("#\tBrand:OPPO\tModel:PBCM10\n");
        for i in 0..3000u64 {
            let ms = 1574581114000 + 10 * i;
            text += &format!("{ms}\tTYPE_ACCELEROMETER\t-1.{i}\t1.0\t9.1\t3\n");
            if i % 3 == 0 {
                text += &format!("{ms}\tTYPE_GYROSCOPE\t0.0{i}\t0.2\t0.3\t3\n");
            }
            if i % 500 == 7 {
                text += &format!("{ms}\tTYPE_WAYPOINT\t{i}.5\t17.0\n");
                text += "#\tFloorName:F2\n";
                text += &format!("{ms}\tTYPE_FOO\t1\n");
            }
        }
        let path = Path::new("p.txt");
        let one = parse_in(path, text.as_bytes(), 1).unwrap();
        for n in [2, 3, 7] {
            let r = parse_in(path, text.as_bytes(), n).unwrap();
            assert_eq!(
                r.devices[0].streams, one.devices[0].streams,
                "{n} stretches"
            );
            assert_eq!(r.truth.waypoints, one.truth.waypoints);
            assert_eq!(r.notes, one.notes);
            assert_eq!(r.meta.extra, one.meta.extra);
        }
        // Time going back on each line in turn near the cuts of 3 stretches.
        let lines: Vec<&str> = text.lines().collect();
        let cut = text.len() / 3;
        let near = text[..cut].lines().count();
        for at in near - 3..near + 3 {
            let mut bad: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            bad[at] = bad[at].replacen("1574581", "1474581", 1);
            let bad = bad.join("\n") + "\n";
            let e1 = parse_in(path, bad.as_bytes(), 1).unwrap_err().to_string();
            let e3 = parse_in(path, bad.as_bytes(), 3).unwrap_err().to_string();
            assert_eq!(e1, e3, "line {}", at + 1);
        }
    }

    const SAMPLE: &str = "#\tstartTime:1574581114223\n\
#\tBrand:OPPO\tModel:PBCM10\tAndroidName:8.1.0\tAPILevel:27\t\n\
1574581114230\tTYPE_WAYPOINT\t137.4\t179.1\n\
1574581114351\tTYPE_ACCELEROMETER\t-1.4\t1.0\t9.1\t2\n\
1574581114351\tTYPE_ROTATION_VECTOR\t0.0795\t-2.47E-4\t-0.665\t3\n\
1574581114351\tTYPE_FOO\t1\n\
1574581114371\tTYPE_ACCELEROMETER\t-1.5\t1.2\t9.0\t21574581114371\tTYPE_GYROSCOPE\t0.1\t0.2\t0.3\t3\r\n\
1574581114100\tTYPE_WAYPOINT\t1.0\t2.0\n";

    #[test]
    fn parses_types_joined_lines_and_waypoints() {
        let r = parse(Path::new("t.txt"), SAMPLE.as_bytes()).unwrap();
        let acc = r.stream(SensorKind::Accelerometer).unwrap();
        assert_eq!(acc.len(), 2);
        assert_eq!(acc.row(1), &[-1.5, 1.2, 9.0]);
        assert!((acc.t[1] - 1574581114.371).abs() < 1e-6);
        let gyr = r.stream(SensorKind::Gyroscope).unwrap();
        assert_eq!(gyr.row(0), &[0.1, 0.2, 0.3]);
        assert!((gyr.t[0] - 1574581114.371).abs() < 1e-6);
        let rv = r
            .stream(SensorKind::RotationVector)
            .unwrap()
            .row(0)
            .to_vec();
        let n: f64 = rv.iter().map(|v| v * v).sum();
        assert!((n - 1.0).abs() < 1e-12 && rv[0] > 0.7, "{rv:?}");
        let wp = r.truth.waypoints.as_ref().unwrap();
        assert_eq!(wp.len(), 2);
        assert_eq!((wp[0].x, wp[1].x), (1.0, 137.4), "sorted by time");
        assert_eq!(r.devices[0].model.as_deref(), Some("OPPO PBCM10"));
        assert!(r.notes.iter().any(|n| n.contains("TYPE_FOO (1)")));
        assert!(r.notes.iter().any(|n| n.contains("1 records were joined")));
    }

    #[test]
    fn short_rows_name_the_line() {
        let bad =
            "1574581114351\tTYPE_ACCELEROMETER\t1\t2\t3\n1574581114371\tTYPE_GYROSCOPE\t0.1\t0.2\n";
        let e = parse(Path::new("trace.txt"), bad.as_bytes()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "trace.txt:2: TYPE_GYROSCOPE needs 3 values, found 2"
        );
    }

    #[test]
    fn rotation_vector_with_w() {
        let s = "1\tTYPE_ROTATION_VECTOR\t0.0\t0.0\t0.6\t0.8\t0.17\n";
        let r = parse(Path::new("t"), s.as_bytes()).unwrap();
        assert_eq!(
            r.stream(SensorKind::RotationVector).unwrap().row(0),
            &[0.8, 0.0, 0.0, 0.6]
        );
    }
}
