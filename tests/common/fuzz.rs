//! A stable-Rust mutation fuzzer for pdr's readers, the pipeline after them, and maps
//! (issue 17). Seeded mutations of a small real or synthetic recording of every format;
//! each case must end in `Ok` with finite outputs or in a typed error: never a panic, an
//! abort, a hang, NaN in an output, or memory beyond a fixed multiple of the input.
//! `tests/fuzz.rs` runs a short campaign in `cargo test`; `examples/fuzz.rs` a long one.

#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Counts the bytes allocated now and the peak since the last [`CountingAlloc::reset`].
pub struct CountingAlloc;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
/// Allocations beyond this fail (null: the process aborts with a message, not the machine).
static HARD_LIMIT: AtomicUsize = AtomicUsize::new(usize::MAX);

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let now = CURRENT.fetch_add(l.size(), Ordering::Relaxed) + l.size();
        if now > HARD_LIMIT.load(Ordering::Relaxed) {
            CURRENT.fetch_sub(l.size(), Ordering::Relaxed);
            return std::ptr::null_mut();
        }
        PEAK.fetch_max(now, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        CURRENT.fetch_sub(l.size(), Ordering::Relaxed);
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        if new > l.size() {
            let now = CURRENT.fetch_add(new - l.size(), Ordering::Relaxed) + new - l.size();
            if now > HARD_LIMIT.load(Ordering::Relaxed) {
                CURRENT.fetch_sub(new - l.size(), Ordering::Relaxed);
                return std::ptr::null_mut();
            }
            PEAK.fetch_max(now, Ordering::Relaxed);
        } else {
            CURRENT.fetch_sub(l.size() - new, Ordering::Relaxed);
        }
        unsafe { System.realloc(p, l, new) }
    }
}

impl CountingAlloc {
    /// Starts a case: the peak from now.
    pub fn reset() -> usize {
        let now = CURRENT.load(Ordering::Relaxed);
        PEAK.store(now, Ordering::Relaxed);
        now
    }
    pub fn peak() -> usize {
        PEAK.load(Ordering::Relaxed)
    }
    pub fn set_hard_limit(bytes: usize) {
        HARD_LIMIT.store(bytes, Ordering::Relaxed);
    }
}

/// One input to mutate: a format and its files (one for single-file formats).
pub struct Seed {
    pub name: &'static str,
    /// `None`: a map (the first file is the spec).
    pub format: Option<pdr::Format>,
    pub folder: bool,
    pub files: Vec<(String, Vec<u8>)>,
}

fn gunzip(p: &Path) -> Vec<u8> {
    let raw = std::fs::read(p).unwrap();
    let mut out = Vec::new();
    flate2::read::MultiGzDecoder::new(&raw[..])
        .read_to_end(&mut out)
        .unwrap();
    out
}

/// The first `n` lines of `data` (seeds stay small so that a case is fast).
fn head_lines(data: &[u8], n: usize) -> Vec<u8> {
    let mut end = 0;
    for _ in 0..n {
        match memchr::memchr(b'\n', &data[end..]) {
            Some(i) => end += i + 1,
            None => return data.to_vec(),
        }
    }
    data[..end].to_vec()
}

fn walk_rows(n: usize, row: impl Fn(f64, f64) -> String) -> String {
    (0..n)
        .map(|i| {
            let t = i as f64 * 0.01;
            row(t, 2.5 * (2.0 * std::f64::consts::PI * 1.8 * t).sin())
        })
        .collect()
}

/// The seeds: trimmed fixtures where the repository has them, synthetic files in each
/// format's layout where it does not (no licence needed), and three maps.
pub fn seeds(fixtures: &Path) -> Vec<Seed> {
    let mut out = Vec::new();
    let ilc = fixtures.join("ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz");
    out.push(Seed {
        name: "ilc",
        format: Some(pdr::Format::Ilc),
        folder: false,
        files: vec![("trace.txt".into(), head_lines(&gunzip(&ilc), 500))],
    });
    let sl = fixtures.join("attitude/Thibaud_Nexus5_NoDist_Texting");
    let mut files = Vec::new();
    for f in [
        "accelerometer",
        "gyroscope",
        "magnetometer",
        "rotation-vector",
    ] {
        files.push((
            format!("{f}.txt"),
            head_lines(&gunzip(&sl.join(format!("{f}.txt.gz"))), 200),
        ));
    }
    files.push((
        "record.properties".into(),
        std::fs::read(sl.join("record.properties")).unwrap(),
    ));
    out.push(Seed {
        name: "senslogs",
        format: Some(pdr::Format::Senslogs),
        folder: true,
        files,
    });
    let ox = fixtures.join("oxford-steps/optimisation/Pixel_Jamie_Hard_InHand_1");
    out.push(Seed {
        name: "oxford",
        format: Some(pdr::Format::Oxford),
        folder: true,
        files: vec![
            (
                "accelerometer.csv".into(),
                head_lines(&gunzip(&ox.join("accelerometer.csv.gz")), 400),
            ),
            (
                "stepcounter.csv".into(),
                head_lines(&gunzip(&ox.join("stepcounter.csv.gz")), 40),
            ),
        ],
    });
    let csv = format!(
        "t,ax,ay,az,gx,gy,gz,mx,my,mz\n{}",
        walk_rows(300, |t, a| format!(
            "{t:.2},{:.3},0.1,{:.3},0.01,{:.3},0.02,20.5,1.2,-40.1\n",
            0.3 * a,
            9.81 + a,
            0.2 * a
        ))
    );
    out.push(Seed {
        name: "csv",
        format: Some(pdr::Format::Csv),
        folder: false,
        files: vec![("walk.csv".into(), csv.clone().into_bytes())],
    });
    out.push(Seed {
        name: "folder",
        format: Some(pdr::Format::Folder),
        folder: true,
        files: vec![
            ("phone.csv".into(), csv.clone().into_bytes()),
            ("watch.csv".into(), head_lines(csv.as_bytes(), 150)),
            (
                "truth_steps.csv".into(),
                b"t\n0.4\n0.95\n1.5\n2.05\n".to_vec(),
            ),
            (
                "truth_positions.csv".into(),
                b"t,x,y,heading\n0,1,1,0\n1,1.7,1,0\n2.9,3,1,0\n".to_vec(),
            ),
            ("truth_events.csv".into(), b"t,type\n1.2,door\n".to_vec()),
        ],
    });
    let q = "\"";
    let phy = format!(
        "{q}Time (s){q},{q}Acceleration x (m/s^2){q},{q}Acceleration y (m/s^2){q},{q}Acceleration z (m/s^2){q},{q}Gyroscope x (rad/s){q},{q}Gyroscope y (rad/s){q},{q}Gyroscope z (rad/s){q}\n{}",
        walk_rows(300, |t, a| format!(
            "{t:.3},{:.4},0.1,{:.4},0.01,{:.4},0.02\n",
            0.3 * a,
            9.81 + a,
            0.2 * a
        ))
    );
    out.push(Seed {
        name: "phyphox",
        format: Some(pdr::Format::Phyphox),
        folder: false,
        files: vec![("Raw Data.csv".into(), phy.into_bytes())],
    });
    let slog = format!(
        "loggingTime(txt),loggingSample(N),accelerometerTimestamp_sinceReboot(s),accelerometerAccelerationX(G),accelerometerAccelerationY(G),accelerometerAccelerationZ(G),gyroTimestamp_sinceReboot(s),gyroRotationX(rad/s),gyroRotationY(rad/s),gyroRotationZ(rad/s)\n{}",
        walk_rows(300, |t, a| format!(
            "2024-01-01 10:00:{:06.3},{},{:.3},{:.4},0.01,{:.4},{:.3},0.01,{:.4},0.02\n",
            t,
            (t * 100.0) as u64,
            1000.0 + t,
            0.03 * a,
            -1.0 - 0.1 * a,
            1000.0 + t,
            0.2 * a
        ))
    );
    out.push(Seed {
        name: "sensorlog",
        format: Some(pdr::Format::Sensorlog),
        folder: false,
        files: vec![("log.csv".into(), slog.into_bytes())],
    });
    let logger = |v: &dyn Fn(f64) -> [f64; 3]| {
        let mut s = String::from("time,seconds_elapsed,z,y,x\n");
        for i in 0..300u64 {
            let t = i as f64 * 0.01;
            let v = v(t);
            s.push_str(&format!(
                "{},{t},{},{},{}\n",
                1_698_501_144_401_773_000u64 + i * 10_000_000,
                v[2],
                v[1],
                v[0]
            ));
        }
        s.into_bytes()
    };
    let bounce = |t: f64| 2.5 * (2.0 * std::f64::consts::PI * 1.8 * t).sin();
    out.push(Seed {
        name: "sensorlogger",
        format: Some(pdr::Format::Sensorlogger),
        folder: true,
        files: vec![
            (
                "Accelerometer.csv".into(),
                logger(&|t| [0.3 * bounce(t), 0.1, bounce(t)]),
            ),
            ("Gravity.csv".into(), logger(&|_| [0.0, 0.0, 9.80665])),
            (
                "Gyroscope.csv".into(),
                logger(&|t| [0.01, 0.2 * bounce(t), 0.02]),
            ),
            ("Magnetometer.csv".into(), logger(&|_| [20.5, 1.2, -40.1])),
        ],
    });
    let sle = {
        let n = 300;
        let arr = |f: &dyn Fn(usize) -> f64| {
            (0..n)
                .map(|i| format!("{:.4}", f(i)))
                .collect::<Vec<_>>()
                .join(",")
        };
        let b = |i: usize| bounce(i as f64 * 0.01);
        format!(
            "{{\"smartphone_position\":\"hand-reading\",\"walking_speed\":\"normal\",\"path_length\":3.5,\"height\":1.7,\"leg_length\":0.9,\"gender\":\"female\",\"sampling_frequency\":100,\"linear_acceleration\":{{\"x\":[{}],\"y\":[{}],\"z\":[{}]}},\"orientation\":{{\"x\":[{}],\"y\":[{}],\"z\":[{}]}}}}",
            arr(&|_| 0.0),
            arr(&|i| 0.3 * b(i)),
            arr(&b),
            arr(&|_| 45.0),
            arr(&|_| -10.0),
            arr(&|_| 0.0)
        )
    };
    out.push(Seed {
        name: "sle",
        format: Some(pdr::Format::Sle),
        folder: false,
        files: vec![("walk.json".into(), sle.into_bytes())],
    });
    let ipin = format!(
        "% LogFile created by the 'GetSensorData' App for Android.\n% Manufacturer: \tsamsung\n% Model: \tSM-A520F\n%\n{}POSI;0.50;1;49.4441000;11.0851000;0;0\nPOSI;2.90;2;49.4441200;11.0851300;0;0\n",
        walk_rows(300, |t, a| format!(
            "ACCE;{t:.4};{:.4};{:.4};0.1;{:.4};3\nGYRO;{t:.4};{:.4};0.01;{:.4};0.02;3\nMAGN;{t:.4};{:.4};20.5;1.2;-40.1;0\nAHRS;{t:.4};{:.4};10.0;1.0;-16.5;0.42;0.03;-0.08;3\n",
            t + 1000.0,
            0.3 * a,
            9.81 + a,
            t + 1000.0,
            0.2 * a,
            t + 1000.0,
            t + 1000.0
        ))
    );
    out.push(Seed {
        name: "ipin",
        format: Some(pdr::Format::Ipin),
        folder: false,
        files: vec![("log.txt".into(), ipin.into_bytes())],
    });
    // sp-sw-har: the fixture's pair (first 300 rows each) and its side tables.
    let har = fixtures.join("sp-sw-har");
    let mut files = Vec::new();
    for f in ["s01_01_sp", "s01_01_sw"] {
        files.push((
            format!("{f}.csv"),
            head_lines(&gunzip(&har.join(format!("s01/{f}.csv.gz"))), 300),
        ));
    }
    for f in ["executions_info.csv", "subjects_info.csv"] {
        let text = std::fs::read(har.join(f)).unwrap();
        files.push((f.to_string(), head_lines(&text, 8)));
    }
    out.push(Seed {
        name: "sp-sw-har",
        format: Some(pdr::Format::SpSwHar),
        folder: false,
        files,
    });
    // Maps: a vector plan (metres) with its spec, and a raster spec with its image.
    let gj = br#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"MultiPolygon","coordinates":[[[[0,0],[20,0],[20,10],[0,10],[0,0]]]]}},{"type":"Feature","properties":{"name":"shop"},"geometry":{"type":"Polygon","coordinates":[[[2,2],[5,2],[5,5],[2,5],[2,2]]]}}]}"#;
    out.push(Seed {
        name: "map-vector",
        format: None,
        folder: true,
        files: vec![
            (
                "map.toml".into(),
                b"name = \"fuzz\"\ngeojson = \"plan.geojson\"\nlandmarks = \"lm.csv\"\n[vector]\ncrs = \"metres\"\ncell_m = 0.25\n".to_vec(),
            ),
            ("plan.geojson".into(), gj.to_vec()),
            ("lm.csv".into(), b"x,y,type\n1,1,door\n10,5,stairs\n".to_vec()),
        ],
    });
    let mut png = Vec::new();
    image::RgbaImage::from_fn(40, 20, |x, y| {
        if (5..10).contains(&x) && y > 5 {
            image::Rgba([80, 80, 80, 255])
        } else {
            image::Rgba([255, 255, 255, 255])
        }
    })
    .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
    .unwrap();
    out.push(Seed {
        name: "map-raster",
        format: None,
        folder: true,
        files: vec![
            (
                "map.toml".into(),
                b"image = \"plan.png\"\nwidth_m = 20\nheight_m = 10\n".to_vec(),
            ),
            ("plan.png".into(), png),
        ],
    });
    out
}

const EXTREMES: [&str; 14] = [
    "1e308",
    "-1e308",
    "1e160",
    "NaN",
    "inf",
    "-inf",
    "1e-320",
    "0",
    "-0",
    "99999999999999999999",
    "1e7",
    "-1000000",
    "1.7976931348623157e309",
    "0x10",
];

fn tokens(data: &[u8]) -> Vec<(usize, usize)> {
    // Runs of number-ish bytes.
    let mut out = Vec::new();
    let mut i = 0;
    while i < data.len() {
        if data[i].is_ascii_digit() || data[i] == b'-' || data[i] == b'.' {
            let s = i;
            while i < data.len()
                && (data[i].is_ascii_alphanumeric() || matches!(data[i], b'-' | b'.' | b'+'))
            {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

fn line_spans(data: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut s = 0;
    for i in memchr::memchr_iter(b'\n', data) {
        out.push((s, i + 1));
        s = i + 1;
    }
    if s < data.len() {
        out.push((s, data.len()));
    }
    out
}

/// One mutation of `data`; returns its name.
pub fn mutate(data: &mut Vec<u8>, rng: &mut StdRng) -> &'static str {
    if data.is_empty() {
        data.extend_from_slice(b"\n");
    }
    let n = data.len();
    match rng.random_range(0..16u32) {
        0 => {
            let i = rng.random_range(0..n);
            data[i] ^= 1 << rng.random_range(0..8);
            "bit flip"
        }
        1 => {
            data.truncate(rng.random_range(0..n));
            "truncate"
        }
        2 => {
            let i = rng.random_range(0..=n);
            let k = rng.random_range(1..16);
            let bytes: Vec<u8> = (0..k).map(|_| rng.random()).collect();
            data.splice(i..i, bytes);
            "insert bytes"
        }
        3 => {
            let i = rng.random_range(0..n);
            let j = (i + rng.random_range(1..64)).min(n);
            data.drain(i..j);
            "delete bytes"
        }
        4 | 5 => {
            let lines = line_spans(data);
            let (s, e) = lines[rng.random_range(0..lines.len())];
            let line = data[s..e].to_vec();
            let at = lines[rng.random_range(0..lines.len())].0;
            data.splice(at..at, line);
            "duplicate line"
        }
        6 => {
            let mut lines: Vec<Vec<u8>> = line_spans(data)
                .iter()
                .map(|&(s, e)| data[s..e].to_vec())
                .collect();
            let k = lines.len();
            for _ in 0..3.min(k) {
                let (a, b) = (rng.random_range(0..k), rng.random_range(0..k));
                lines.swap(a, b);
            }
            *data = lines.concat();
            "shuffle lines"
        }
        7 => {
            // Swap two fields of every line.
            let sep = if data.contains(&b'\t') { b'\t' } else { b',' };
            let (a, b) = (rng.random_range(0..4usize), rng.random_range(0..4usize));
            let text: Vec<Vec<u8>> = line_spans(data)
                .iter()
                .map(|&(s, e)| {
                    let mut f: Vec<&[u8]> = data[s..e].split(|&c| c == sep).collect();
                    if a < f.len() && b < f.len() {
                        f.swap(a, b);
                    }
                    f.join(&sep)
                })
                .collect();
            *data = text.concat();
            "swap columns"
        }
        8 | 9 => {
            let t = tokens(data);
            if t.is_empty() {
                return "extreme number (none)";
            }
            let (s, e) = t[rng.random_range(0..t.len())];
            let x = EXTREMES[rng.random_range(0..EXTREMES.len())];
            data.splice(s..e, x.bytes());
            "extreme number"
        }
        10 => {
            let t = tokens(data);
            if t.is_empty() {
                return "empty field (none)";
            }
            let (s, e) = t[rng.random_range(0..t.len())];
            data.drain(s..e);
            "empty field"
        }
        11 => {
            let i = rng.random_range(0..=n);
            let c = [b'x', b'9', b',', b' '][rng.random_range(0..4)];
            data.splice(
                i..i,
                std::iter::repeat_n(c, rng.random_range(1000..200_000)),
            );
            "long line"
        }
        12 => {
            let i = rng.random_range(0..=n);
            let b: &[u8] =
                [&b"\0"[..], b"\xff\xfe", b"\xc3\x28", b"\xef\xbb\xbf"][rng.random_range(0..4)];
            data.splice(i..i, b.iter().copied());
            "NUL / invalid UTF-8 / BOM"
        }
        13 => {
            let mut out = Vec::with_capacity(n + n / 20);
            let cr_only = rng.random_bool(0.5);
            for &b in data.iter() {
                if b == b'\n' {
                    if cr_only {
                        out.push(b'\r');
                    } else {
                        out.extend_from_slice(b"\r\n");
                    }
                } else {
                    out.push(b);
                }
            }
            *data = out;
            "CRLF / CR"
        }
        14 => {
            let mut out = b"\xef\xbb\xbf".to_vec();
            out.extend_from_slice(data);
            *data = out;
            "BOM"
        }
        _ => {
            // A time jump: the first number of a line far forward, backward or equal.
            let lines = line_spans(data);
            let (s, e) = lines[rng.random_range(0..lines.len())];
            let t = tokens(&data[s..e]);
            let Some(&(a, b)) = t.first() else {
                return "time jump (none)";
            };
            let jump =
                ["1e15", "-5", "0", "1000000", "1e9", "99999999999999"][rng.random_range(0..6)];
            data.splice(s + a..s + b, jump.bytes());
            "time jump"
        }
    }
}

/// How a case ended.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Outcome {
    /// Read (and, for a recording, the pipeline ran) with finite outputs.
    Ok,
    /// A typed error: its variant.
    Error(&'static str),
    /// A defect: a panic, a NaN/inf output, too slow, too much memory.
    Failure(String),
}

fn kind(e: &pdr::Error) -> &'static str {
    match e {
        pdr::Error::Io { .. } => "io",
        pdr::Error::Parse { .. } => "parse",
        pdr::Error::Invalid { .. } => "invalid",
        pdr::Error::MissingSensor { .. } => "missing sensor",
        pdr::Error::NoTruth { .. } => "no truth",
        pdr::Error::Settings(_) => "settings",
        _ => "other",
    }
}

/// The stages after the reader, on a recording that was read: steps with lengths and
/// headings (which run the attitude filter), every output finite.
fn pipeline(rec: &pdr::Recording) -> Result<(), String> {
    let o = pdr::pipeline::Options::default();
    let Ok(sh) = pdr::pipeline::steps_and_headings(rec, &o) else {
        return Ok(());
    };
    for s in &sh.steps {
        let finite = s.t.is_finite()
            && s.acc_range.is_finite()
            && s.length_m.is_none_or(f64::is_finite)
            && s.heading.is_none_or(f64::is_finite)
            && s.frequency_hz.is_none_or(f64::is_finite);
        if !finite {
            return Err(format!("a step with a non-finite value: {s:?}"));
        }
    }
    if let Some(q) = sh
        .attitude_q
        .iter()
        .find(|q| !q.coords.iter().all(|c| c.is_finite()))
    {
        return Err(format!("a non-finite attitude {q:?}"));
    }
    let shs = sh.dead_reckon([0.0, 0.0], sh.steps.first().map_or(0.0, |s| s.t));
    if let Some(p) = shs.iter().find(|p| !(p.x.is_finite() && p.y.is_finite())) {
        return Err(format!("a non-finite position {p:?}"));
    }
    Ok(())
}

/// The limits a case must stay within.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    pub time: Duration,
    /// Fixed part, plus `per_input_byte` times the input's size.
    pub memory_base: usize,
    pub memory_per_input_byte: usize,
}

/// Runs one case in `dir` (emptied first): writes the seed's files with file `which`
/// mutated, reads it (forcing the format half the time, sniffing otherwise), runs the
/// pipeline or loads the map.
pub fn run_case(seed: &Seed, case: u64, dir: &Path, limits: &Limits) -> (Outcome, &'static str) {
    let mut rng = StdRng::seed_from_u64(case ^ 0x9e37_79b9_7f4a_7c15);
    let which = rng.random_range(0..seed.files.len());
    let mut data = seed.files[which].1.clone();
    let mut what = "";
    for _ in 0..rng.random_range(1..4) {
        what = mutate(&mut data, &mut rng);
    }
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).unwrap();
    let mut input = 0;
    for (i, (name, bytes)) in seed.files.iter().enumerate() {
        let b = if i == which { &data } else { bytes };
        input += b.len();
        std::fs::write(dir.join(name), b).unwrap();
    }
    let target: PathBuf = if seed.folder {
        match seed.format {
            Some(_) => dir.to_path_buf(),
            None => dir.join(&seed.files[0].0),
        }
    } else {
        dir.join(&seed.files[0].0)
    };
    let force = rng.random_bool(0.5);
    let start = CountingAlloc::reset();
    let t0 = Instant::now();
    let result = std::panic::catch_unwind(|| -> Result<(), Outcome> {
        match seed.format {
            Some(f) => {
                let rec = pdr::io::read(&target, force.then_some(f))
                    .map_err(|e| Outcome::Error(kind(&e)))?;
                pipeline(&rec).map_err(Outcome::Failure)
            }
            None => {
                let m = pdr::map::load(&target).map_err(|e| Outcome::Error(kind(&e)))?;
                let (w, h) = m.grid.size_m();
                if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
                    return Err(Outcome::Failure(format!("a map of {w} × {h} m")));
                }
                if m.grid.free_fraction() == 0.0 {
                    return Err(Outcome::Failure("a map with no free cell".into()));
                }
                Ok(())
            }
        }
    });
    let elapsed = t0.elapsed();
    let used = CountingAlloc::peak().saturating_sub(start);
    let outcome = match result {
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Outcome::Failure(format!("panic: {msg}"))
        }
        Ok(Err(o)) => o,
        Ok(Ok(())) => Outcome::Ok,
    };
    let outcome = if matches!(outcome, Outcome::Failure(_)) {
        outcome
    } else if elapsed > limits.time {
        Outcome::Failure(format!("took {elapsed:?}"))
    } else if used > limits.memory_base + limits.memory_per_input_byte * input {
        Outcome::Failure(format!("{} MB for {} kB of input", used >> 20, input >> 10))
    } else {
        outcome
    };
    (outcome, what)
}

/// Outcomes per seed: (ok, errors by kind, failures with their case numbers).
#[derive(Default, Debug)]
pub struct Tally {
    pub ok: usize,
    pub errors: BTreeMap<&'static str, usize>,
    pub failures: Vec<(u64, &'static str, String)>,
}

/// `cases` cases of every seed, from case number `first`; quiet unless `progress`.
pub fn campaign(
    seeds: &[Seed],
    first: u64,
    cases: u64,
    dir: &Path,
    limits: &Limits,
    progress: bool,
) -> BTreeMap<&'static str, Tally> {
    let mut out: BTreeMap<&'static str, Tally> = BTreeMap::new();
    // Silence the panic hook: panics are counted, not printed, case after case.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    for seed in seeds {
        let tally = out.entry(seed.name).or_default();
        let t0 = Instant::now();
        for case in first..first + cases {
            let (o, what) = run_case(seed, case, dir, limits);
            match o {
                Outcome::Ok => tally.ok += 1,
                Outcome::Error(k) => *tally.errors.entry(k).or_default() += 1,
                Outcome::Failure(f) => tally.failures.push((case, what, f)),
            }
            if progress && (case - first + 1).is_multiple_of(10_000) {
                eprintln!(
                    "{}: {} cases, {:.0} s, {} failures",
                    seed.name,
                    case - first + 1,
                    t0.elapsed().as_secs_f64(),
                    tally.failures.len()
                );
            }
        }
    }
    std::panic::set_hook(hook);
    out
}

/// The table of cases per format and outcome.
pub fn table(t: &BTreeMap<&'static str, Tally>) -> String {
    let mut s = format!(
        "{:14} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9}\n",
        "seed", "ok", "parse", "invalid", "missing", "other", "failures"
    );
    for (name, x) in t {
        let get = |k: &str| x.errors.get(k).copied().unwrap_or(0);
        let other: usize = x
            .errors
            .iter()
            .filter(|(k, _)| !matches!(**k, "parse" | "invalid" | "missing sensor"))
            .map(|(_, v)| v)
            .sum();
        s.push_str(&format!(
            "{name:14} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9}\n",
            x.ok,
            get("parse"),
            get("invalid"),
            get("missing sensor"),
            other,
            x.failures.len()
        ));
    }
    s
}
