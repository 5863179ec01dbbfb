//! The sp-sw-har data set (Matey-Sanz, Casteleyn & Granell 2023, Data in Brief 51, 109809):
//! one timed up-and-go execution per pair of files, `sXX_YY_sp.csv[.gz]` (the phone, in a
//! trouser pocket) and `sXX_YY_sw.csv[.gz]` (the watch, on a wrist), each with the header
//! `x_acc,y_acc,z_acc,x_gyro,y_gyro,z_gyro,timestamp,label`.
//!
//! - Accelerometer m/s² with gravity, gyroscope rad/s, timestamp in Unix milliseconds (→ s),
//!   both devices on one clock. No magnetometer: pdr runs these six-axis.
//! - Every sample carries a label (`SEATED`, `STANDING_UP`, `WALKING`, `TURNING`,
//!   `SITTING_DOWN`); runs of one label become ground-truth activity segments (snake_case),
//!   each from its first sample to the next segment's first sample.
//! - `executions_info.csv` (beside the files or one folder up) gives the phone's pocket
//!   (`front`/`back`, `_inv` upside down: the carrying mode and `pocket` in the metadata) and
//!   the directions of the two turns, which the reader puts on the two `turning` segments in
//!   order; `subjects_info.csv` the height (cm → m).
//!
//! Reading one file of a pair reads both (the phone first); a folder search lists a pair
//! once, by its phone file.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::text::{self, parse_f64, push_checked};
use crate::recording::{Activity, Device, Recording, SensorKind, Stream};

const HEADER: &str = "x_acc,y_acc,z_acc,x_gyro,y_gyro,z_gyro,timestamp";

/// The data set's header (with or without the label column).
pub fn sniff(head: &[u8]) -> bool {
    super::registry::first_line(head)
        .is_some_and(|l| l == HEADER || l.strip_prefix(HEADER) == Some(",label"))
}

/// The execution (`s01_01`) and device (`sp`/`sw`) of a file name, when it follows the
/// data set's naming.
fn split_name(path: &Path) -> Option<(String, &'static str)> {
    let name = path.file_name()?.to_string_lossy().to_lowercase();
    let stem = name
        .strip_suffix(".gz")
        .unwrap_or(&name)
        .strip_suffix(".csv")?;
    for (suffix, dev) in [("_sp", "sp"), ("_sw", "sw")] {
        if let Some(id) = stem.strip_suffix(suffix) {
            return Some((id.to_string(), dev));
        }
    }
    None
}

/// The other file of a pair, when it exists (`.csv` or `.csv.gz`).
fn partner(path: &Path) -> Option<PathBuf> {
    let (id, dev) = split_name(path)?;
    let other = if dev == "sp" { "sw" } else { "sp" };
    text::find_in(path.parent()?, &format!("{id}_{other}.csv"))
}

/// A watch file whose phone file is beside it: the pair is listed by the phone's.
pub fn is_second_of_pair(path: &Path) -> bool {
    split_name(path).is_some_and(|(_, d)| d == "sw") && partner(path).is_some()
}

pub fn read(path: &Path) -> Result<Recording> {
    let mut files = vec![path.to_path_buf()];
    if let Some(p) = partner(path) {
        files.push(p);
    }
    // The phone first.
    files.sort_by_key(|p| split_name(p).map(|(_, d)| d != "sp"));
    let mut rec: Option<Recording> = None;
    for f in &files {
        let data = text::load(f)?;
        let one = parse(f, &data)?;
        match &mut rec {
            None => rec = Some(one),
            Some(r) => {
                r.devices.extend(one.devices);
                if r.truth.activities.is_none() {
                    r.truth.activities = one.truth.activities;
                }
                r.notes.extend(one.notes);
            }
        }
    }
    let mut rec = rec.expect("at least the file asked for");
    rec.source = path.to_path_buf();
    if rec.devices.len() == 2 {
        // The data set's devices share a clock (its label boundaries agree to ~1 ms).
        rec.meta.extra.insert("watch_offset_s".into(), "0".into());
    }
    if let Some((id, _)) = split_name(path) {
        rec.name = id.clone();
        describe(&mut rec, path, &id)?;
    }
    Ok(rec)
}

/// One file: a device (phone for `_sp`, watch for `_sw`, else phone) with its labels.
pub fn parse(path: &Path, data: &[u8]) -> Result<Recording> {
    let device = match split_name(path) {
        Some((_, "sw")) => "watch",
        _ => "phone",
    };
    let mut acc = Stream::xyz(SensorKind::Accelerometer);
    let mut gyr = Stream::xyz(SensorKind::Gyroscope);
    let mut labels: Vec<(f64, String)> = Vec::new();
    let mut header = false;
    let mut has_label = false;
    let mut repeated = 0usize;
    for (n, line) in text::lines(data) {
        let line = line.trim_ascii();
        if line.is_empty() {
            continue;
        }
        if !header {
            let l = String::from_utf8_lossy(line);
            if !(l == HEADER || l.strip_prefix(HEADER) == Some(",label")) {
                return Err(Error::parse(
                    path,
                    n,
                    format!(
                        "not an sp-sw-har file: the header should be {HEADER},label, found {}",
                        crate::error::bounded(&l)
                    ),
                ));
            }
            has_label = l.ends_with(",label");
            header = true;
            continue;
        }
        let fields: Vec<&[u8]> = line.split(|&b| b == b',').collect();
        let want = if has_label { 8 } else { 7 };
        if fields.len() != want {
            return Err(Error::parse(
                path,
                n,
                format!("{} fields, the header has {want}", fields.len()),
            ));
        }
        let mut v = [0.0; 6];
        for (i, x) in v.iter_mut().enumerate() {
            *x = parse_f64(path, n, fields[i], &format!("column {}", i + 1))?;
        }
        let ms = parse_f64(path, n, fields[6], "timestamp (Unix ms)")?;
        let t = ms / 1000.0;
        if acc.t.last() == Some(&t) {
            repeated += 1;
        }
        push_checked(&mut acc, path, n, t, &v[..3])?;
        push_checked(&mut gyr, path, n, t, &v[3..])?;
        if has_label {
            let label = std::str::from_utf8(fields[7])
                .ok()
                .map(|l| l.trim().to_lowercase())
                .filter(|l| {
                    !l.is_empty()
                        && l.len() <= 40
                        && l.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_')
                })
                .ok_or_else(|| {
                    Error::parse(
                        path,
                        n,
                        format!(
                            "the label must be a word like WALKING, found '{}'",
                            text::show(fields[7])
                        ),
                    )
                })?;
            if labels.last().is_none_or(|(_, l)| *l != label) {
                labels.push((t, label));
            }
        }
    }
    if !header {
        return Err(Error::invalid(path, "empty: no header line"));
    }
    if acc.is_empty() {
        return Err(Error::invalid(path, "no samples after the header"));
    }
    let end = *acc.t.last().expect("not empty");
    let mut rec = Recording::new(path, Format::SpSwHar);
    rec.notes.push(format!(
        "{device}: accelerometer (m/s², with gravity) and gyroscope (rad/s); timestamps read as Unix milliseconds"
    ));
    if repeated > 0 {
        rec.notes.push(format!(
            "{device}: {repeated} samples repeat the timestamp before them (batched delivery); kept"
        ));
    }
    if !labels.is_empty() {
        let segs = labels
            .iter()
            .enumerate()
            .map(|(i, (t, l))| Activity {
                start: *t,
                end: labels.get(i + 1).map_or(end, |n| n.0),
                label: l.clone(),
                direction: None,
            })
            .collect();
        rec.truth.activities = Some(segs);
    }
    let mut d = Device::new(device);
    d.streams = vec![acc, gyr];
    rec.devices.push(d);
    Ok(rec)
}

/// The data set's side tables: pocket and turn directions (`executions_info.csv`), height
/// (`subjects_info.csv`), looked for beside the file and one folder up.
fn describe(rec: &mut Recording, path: &Path, id: &str) -> Result<()> {
    let subject = id.split('_').next().unwrap_or(id).to_string();
    rec.meta.extra.insert("person".into(), subject.clone());
    let dirs: Vec<&Path> = path.ancestors().skip(1).take(2).collect();
    let find = |name: &str| dirs.iter().find_map(|d| text::find_in(d, name));
    if let Some(f) = find("executions_info.csv") {
        let t = super::table::Table::read(&f)?;
        let c_id = t.need(
            "execution_id",
            "execution_id,orientation,first_turn,second_turn",
        )?;
        if let Some((_, row)) = t.rows.iter().find(|(_, r)| r[c_id] == id) {
            if let Some(c) = t.col("orientation") {
                let o = row[c].clone();
                let place = if o.starts_with("front") {
                    "front_pocket"
                } else if o.starts_with("back") {
                    "back_pocket"
                } else {
                    "pocket"
                };
                rec.meta.carrying_mode = Some(place.into());
                rec.meta.extra.insert("pocket".into(), o);
            }
            let turns: Vec<Option<&'static str>> = ["first_turn", "second_turn"]
                .iter()
                .map(|k| {
                    t.col(k).and_then(|c| match row[c].as_str() {
                        "l" | "left" => Some("left"),
                        "r" | "right" => Some("right"),
                        _ => None,
                    })
                })
                .collect();
            if let Some(a) = &mut rec.truth.activities {
                for (k, seg) in a.iter_mut().filter(|s| s.label == "turning").enumerate() {
                    if let Some(Some(d)) = turns.get(k) {
                        seg.direction = Some(d.to_string());
                    }
                }
            }
        }
    }
    if let Some(f) = find("subjects_info.csv") {
        let t = super::table::Table::read(&f)?;
        if let (Some(c_id), Some(c_h)) = (t.col("subject_id"), t.col("height"))
            && let Some((n, row)) = t.rows.iter().find(|(_, r)| r[c_id] == subject)
        {
            let cm = t.f64(*n, row, c_h, "height (cm)")?;
            if (50.0..=250.0).contains(&cm) {
                rec.meta.person_height_m = Some(cm / 100.0);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const PHONE: &str = "x_acc,y_acc,z_acc,x_gyro,y_gyro,z_gyro,timestamp,label\n\
        0.1,9.8,0.2,0.01,0.02,0.03,1657533977810,SEATED\n\
        0.1,9.8,0.2,0.01,0.02,0.03,1657533977820,SEATED\n\
        0.1,9.8,0.2,0.01,0.02,0.03,1657533977820,WALKING\n\
        0.1,9.8,0.2,0.01,0.02,0.03,1657533977830,TURNING\n\
        0.1,9.8,0.2,0.01,0.02,0.03,1657533977840,WALKING\n\
        0.1,9.8,0.2,0.01,0.02,0.03,1657533977850,TURNING\n";

    #[test]
    fn a_pair_reads_as_phone_and_watch_with_labelled_turns() {
        let dir = tempfile::tempdir().unwrap();
        let s = dir.path().join("s07");
        std::fs::create_dir(&s).unwrap();
        std::fs::write(s.join("s07_03_sp.csv"), PHONE).unwrap();
        std::fs::write(s.join("s07_03_sw.csv"), PHONE.replace("9.8,0.2", "0.2,9.8")).unwrap();
        std::fs::write(
            dir.path().join("executions_info.csv"),
            "execution_id,orientation,first_turn,second_turn\ns07_03,front_inv,l,r\n",
        )
        .unwrap();
        std::fs::write(
            dir.path().join("subjects_info.csv"),
            "subject_id,age,gender,height,weight,dominant_hand,executions\ns07,30,F,165,60,R,9\n",
        )
        .unwrap();
        for f in ["s07_03_sp.csv", "s07_03_sw.csv"] {
            let rec = crate::io::read(&s.join(f), None).unwrap();
            assert_eq!(rec.format, Format::SpSwHar);
            assert_eq!(rec.name, "s07_03");
            let names: Vec<_> = rec.devices.iter().map(|d| d.name.as_str()).collect();
            assert_eq!(names, ["phone", "watch"]);
            let acc = rec.stream(SensorKind::Accelerometer).unwrap();
            assert_eq!(acc.len(), 6);
            assert!((acc.t[0] - 1657533977.81).abs() < 1e-6);
            assert!(rec.stream(SensorKind::Magnetometer).is_none());
            let a = rec.truth.activities.as_ref().unwrap();
            let labels: Vec<_> = a.iter().map(|s| s.label.as_str()).collect();
            assert_eq!(
                labels,
                ["seated", "walking", "turning", "walking", "turning"]
            );
            assert_eq!(a[2].direction.as_deref(), Some("left"));
            assert_eq!(a[4].direction.as_deref(), Some("right"));
            assert!((a[1].start - 1657533977.82).abs() < 1e-6);
            assert!((a[1].end - 1657533977.83).abs() < 1e-6);
            assert_eq!(rec.meta.carrying_mode.as_deref(), Some("front_pocket"));
            assert_eq!(rec.meta.extra["pocket"], "front_inv");
            assert_eq!(rec.meta.person_height_m, Some(1.65));
            assert!(
                rec.notes.iter().any(|n| n.contains("repeat")),
                "{:?}",
                rec.notes
            );
        }
        // A folder search lists the pair once.
        let found = crate::io::find::find_recordings(&[dir.path().to_path_buf()]).unwrap();
        assert_eq!(found, vec![s.join("s07_03_sp.csv")]);
    }

    #[test]
    fn bad_lines_are_errors_at_their_line() {
        let p = Path::new("x_sp.csv");
        for (text, line, what) in [
            (PHONE.replace("0.03,1657533977830", "0.03,"), 5, "timestamp"),
            (PHONE.replace(",TURNING\n0.1", ",TUR NING\n0.1"), 5, "label"),
            (
                PHONE.replace("0.01,0.02,0.03,1657533977840", "0.01,0.02,1657533977840"),
                6,
                "fields",
            ),
            (
                PHONE.replace("1657533977840", "1657533977000"),
                6,
                "decrease",
            ),
            ("x_acc,y_acc\n1,2\n".to_string(), 1, "header"),
        ] {
            let e = parse(p, text.as_bytes()).unwrap_err().to_string();
            assert!(e.starts_with(&format!("x_sp.csv:{line}:")), "{e}");
            assert!(e.contains(what), "{what}: {e}");
        }
        let e = parse(p, HEADER.as_bytes()).unwrap_err().to_string();
        assert!(e.contains("no samples"), "{e}");
    }
}
