//! The data model every reader produces and every stage consumes.
//!
//! A [`Recording`] holds one or more [`Device`]s (phone, watch), each with time-ordered
//! sensor [`Stream`]s in SI units, plus optional [`GroundTruth`] and [`Metadata`].
//! Timestamps are seconds (f64) on the file's own clock, never re-based: a reader converts
//! the unit (ns → s, ms → s) and nothing else, so outputs line up with the input file.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// What a stream measures. Units inside pdr are fixed per kind (see [`SensorKind::unit`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorKind {
    /// Specific force including gravity, m/s² (Android `TYPE_ACCELEROMETER`).
    Accelerometer,
    /// Raw acceleration then the platform's bias estimate, m/s².
    AccelerometerUncalibrated,
    /// Acceleration with gravity removed by the platform, m/s².
    LinearAcceleration,
    /// Angular rate, bias-compensated by the platform, rad/s.
    Gyroscope,
    /// Raw angular rate then the platform's drift estimate, rad/s.
    GyroscopeUncalibrated,
    /// Magnetic field with the platform's hard-iron correction, µT.
    Magnetometer,
    /// Raw magnetic field then the platform's hard-iron estimate, µT.
    MagnetometerUncalibrated,
    /// Platform attitude, body to East-North-Up (magnetic north): qw, qx, qy, qz.
    RotationVector,
    /// Android legacy orientation angles (azimuth, pitch, roll), rad.
    Orientation,
    /// Barometric pressure, hPa.
    Pressure,
    /// Cumulative step counters logged beside the data (app or hardware), steps.
    StepCounter,
}

impl SensorKind {
    pub const ALL: [SensorKind; 11] = [
        SensorKind::Accelerometer,
        SensorKind::AccelerometerUncalibrated,
        SensorKind::LinearAcceleration,
        SensorKind::Gyroscope,
        SensorKind::GyroscopeUncalibrated,
        SensorKind::Magnetometer,
        SensorKind::MagnetometerUncalibrated,
        SensorKind::RotationVector,
        SensorKind::Orientation,
        SensorKind::Pressure,
        SensorKind::StepCounter,
    ];

    /// The snake_case name used in output and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SensorKind::Accelerometer => "accelerometer",
            SensorKind::AccelerometerUncalibrated => "accelerometer_uncalibrated",
            SensorKind::LinearAcceleration => "linear_acceleration",
            SensorKind::Gyroscope => "gyroscope",
            SensorKind::GyroscopeUncalibrated => "gyroscope_uncalibrated",
            SensorKind::Magnetometer => "magnetometer",
            SensorKind::MagnetometerUncalibrated => "magnetometer_uncalibrated",
            SensorKind::RotationVector => "rotation_vector",
            SensorKind::Orientation => "orientation",
            SensorKind::Pressure => "pressure",
            SensorKind::StepCounter => "step_counter",
        }
    }

    /// The SI (or conventional) unit of every value column of this kind inside pdr.
    pub fn unit(self) -> &'static str {
        match self {
            SensorKind::Accelerometer
            | SensorKind::AccelerometerUncalibrated
            | SensorKind::LinearAcceleration => "m/s²",
            SensorKind::Gyroscope | SensorKind::GyroscopeUncalibrated => "rad/s",
            SensorKind::Magnetometer | SensorKind::MagnetometerUncalibrated => "µT",
            SensorKind::RotationVector => "1",
            SensorKind::Orientation => "rad",
            SensorKind::Pressure => "hPa",
            SensorKind::StepCounter => "steps",
        }
    }

    pub fn from_name(s: &str) -> Option<SensorKind> {
        SensorKind::ALL.into_iter().find(|k| k.name() == s)
    }

    /// The kinds a sensor name stands for when a user asks to leave a sensor out: a family
    /// (`magnetometer` or `mag`: calibrated and uncalibrated; `gyroscope`/`gyro`,
    /// `accelerometer`/`acc`, `barometer` for pressure) or any one kind by its name.
    pub fn family(s: &str) -> Option<Vec<SensorKind>> {
        use SensorKind::*;
        Some(match s {
            "magnetometer" | "mag" => vec![Magnetometer, MagnetometerUncalibrated],
            "gyroscope" | "gyro" => vec![Gyroscope, GyroscopeUncalibrated],
            "accelerometer" | "acc" => {
                vec![Accelerometer, AccelerometerUncalibrated, LinearAcceleration]
            }
            "barometer" => vec![Pressure],
            other => vec![SensorKind::from_name(other)?],
        })
    }
}

impl fmt::Display for SensorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One sensor's samples: timestamps and a row of values per sample, stored row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Stream {
    pub kind: SensorKind,
    /// Column names, e.g. `x, y, z` or `x, y, z, bias_x, bias_y, bias_z`.
    pub columns: Vec<String>,
    /// Seconds on the recording's clock, non-decreasing.
    pub t: Vec<f64>,
    /// `t.len() * columns.len()` values, row after row.
    pub data: Vec<f64>,
}

impl Stream {
    pub fn new(kind: SensorKind, columns: &[&str]) -> Stream {
        Stream {
            kind,
            columns: columns.iter().map(|c| c.to_string()).collect(),
            t: Vec::new(),
            data: Vec::new(),
        }
    }

    /// A three-axis stream with columns x, y, z.
    pub fn xyz(kind: SensorKind) -> Stream {
        Stream::new(kind, &["x", "y", "z"])
    }

    /// An empty stream of `kind` with pdr's columns for it: `p` for pressure, `qw,qx,qy,qz`
    /// for the rotation vector, else `x,y,z`.
    pub fn for_kind(kind: SensorKind) -> Stream {
        match kind {
            SensorKind::RotationVector => Stream::new(kind, &["qw", "qx", "qy", "qz"]),
            SensorKind::Pressure => Stream::new(kind, &["p"]),
            _ => Stream::xyz(kind),
        }
    }

    pub fn width(&self) -> usize {
        self.columns.len()
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Appends one sample. `values` must have `width()` entries.
    pub fn push(&mut self, t: f64, values: &[f64]) {
        debug_assert_eq!(values.len(), self.width());
        self.t.push(t);
        self.data.extend_from_slice(values);
    }

    pub fn row(&self, i: usize) -> &[f64] {
        let w = self.width();
        &self.data[i * w..(i + 1) * w]
    }

    /// The first three columns of sample `i` as a vector.
    pub fn vec3(&self, i: usize) -> Vector3<f64> {
        let r = self.row(i);
        Vector3::new(r[0], r[1], r[2])
    }

    /// Iterates over `(t, values)`.
    pub fn rows(&self) -> impl Iterator<Item = (f64, &[f64])> + '_ {
        self.t
            .iter()
            .copied()
            .zip(self.data.chunks_exact(self.width().max(1)))
    }

    /// One column as a vector (for plotting and tests).
    pub fn column(&self, c: usize) -> Vec<f64> {
        self.data
            .iter()
            .skip(c)
            .step_by(self.width())
            .copied()
            .collect()
    }
}

/// One device of a recording (a phone, a watch) with its own streams and clock.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Device {
    /// `phone` or `watch`, or a name the file gives.
    pub name: String,
    /// Manufacturer and model when the file says.
    pub model: Option<String>,
    pub streams: Vec<Stream>,
}

impl Device {
    pub fn new(name: &str) -> Device {
        Device {
            name: name.to_string(),
            ..Default::default()
        }
    }

    pub fn stream(&self, kind: SensorKind) -> Option<&Stream> {
        self.streams.iter().find(|s| s.kind == kind)
    }
}

/// A surveyed ground-truth position in the map's metric frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Waypoint {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    /// The floor the point is on, where the recording says (0 ground, negative below).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<i32>,
}

/// A reference attitude (body to East-North-Up, Hamilton, scalar first) and optionally
/// the position of the tracked body in metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseSample {
    pub t: f64,
    /// w, x, y, z.
    pub q: [f64; 4],
    pub position: Option<[f64; 3]>,
}

/// The input formats pdr reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    Oxford,
    Sle,
    Senslogs,
    Ilc,
    Csv,
    Folder,
    Sensorlog,
    Phyphox,
    Sensorlogger,
    Ipin,
    SpSwHar,
}

impl Format {
    pub const ALL: [Format; 11] = [
        Format::Oxford,
        Format::Sle,
        Format::Senslogs,
        Format::Ilc,
        Format::Csv,
        Format::Folder,
        Format::Sensorlog,
        Format::Phyphox,
        Format::Sensorlogger,
        Format::Ipin,
        Format::SpSwHar,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Format::Oxford => "oxford",
            Format::Sle => "sle",
            Format::Senslogs => "senslogs",
            Format::Ilc => "ilc",
            Format::Csv => "csv",
            Format::Folder => "folder",
            Format::Sensorlog => "sensorlog",
            Format::Phyphox => "phyphox",
            Format::Sensorlogger => "sensorlogger",
            Format::Ipin => "ipin",
            Format::SpSwHar => "sp-sw-har",
        }
    }
}

impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Format {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Format, String> {
        Format::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Format::ALL.iter().map(|f| f.name()).collect();
                format!(
                    "unknown format '{s}'; use auto or one of {}",
                    names.join(", ")
                )
            })
    }
}

/// Something that happened at an instant: a door opened, stairs, a button press, a
/// detected turn. The same type for a recording's true events, a log file's and pdr's
/// detectors'.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Event {
    /// Seconds on the recording's clock.
    pub t: f64,
    /// Lower case; `type` in files and JSON, as in the events CSV.
    #[serde(rename = "type")]
    pub kind: String,
    /// 0..1; 1 for a logged event.
    pub confidence: f64,
    pub device: Option<String>,
}

impl Event {
    pub fn new(t: f64, kind: &str, confidence: f64) -> Event {
        Event {
            t,
            kind: kind.into(),
            confidence,
            device: None,
        }
    }
}

/// Whatever ground truth the file carries; `None` means "not in this recording".
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GroundTruth {
    /// Step instants (heel strikes), seconds.
    pub steps: Option<Vec<f64>>,
    /// Surveyed positions, sorted by time.
    pub waypoints: Option<Vec<Waypoint>>,
    /// Reference orientation (and position), sorted by time.
    pub orientation: Option<Vec<PoseSample>>,
    /// Total walked distance, metres.
    pub distance_m: Option<f64>,
    pub events: Option<Vec<Event>>,
    /// Labelled activity segments, sorted by start (an activity data set's labels).
    pub activities: Option<Vec<Activity>>,
}

/// A labelled stretch of time: what the person was doing from `start` to `end`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Activity {
    /// Seconds on the recording's clock.
    pub start: f64,
    pub end: f64,
    /// snake_case: `seated`, `standing_up`, `walking`, `turning`, `sitting_down`, ...
    pub label: String,
    /// For a turn, `left` or `right` when the data set says.
    pub direction: Option<String>,
}

/// Facts about the recording that are not samples.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Metadata {
    /// The person's height in metres (step-length models use it).
    pub person_height_m: Option<f64>,
    /// How the phone was carried, normalised to snake_case (`in_hand`, `front_pocket`,
    /// `back_pocket`, `bag`, `hand_swinging`, ...).
    pub carrying_mode: Option<String>,
    /// Anything else the file says (person, floor, site, notes, ...).
    pub extra: BTreeMap<String, String>,
}

/// A whole recording as read from disk.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// A short name (file or folder name without extensions).
    pub name: String,
    /// Where it was read from.
    pub source: PathBuf,
    pub format: Format,
    pub devices: Vec<Device>,
    pub truth: GroundTruth,
    pub meta: Metadata,
    /// What the reader assumed or changed (units, restored gravity, ignored lines).
    pub notes: Vec<String>,
}

impl Recording {
    /// The day the recording was made (`YYYY-MM-DD`), when it says: an ILC trace's
    /// `startTime` (UTC), a Senslogs start time, an IPIN logfile's `Date of creation`.
    pub fn date(&self) -> Option<String> {
        use world_magnetic_model::time::OffsetDateTime;
        let x = &self.meta.extra;
        let unix = x
            .get("start_time_unix_ms")
            .and_then(|v| v.trim().parse::<f64>().ok())
            .map(|ms| ms / 1000.0)
            .or_else(|| {
                x.get("start_time_unix_s")
                    .and_then(|v| v.trim().parse::<f64>().ok())
            });
        if let Some(d) = unix
            .filter(|s| s.is_finite() && s.abs() < 1e11)
            .and_then(|s| OffsetDateTime::from_unix_timestamp(s as i64).ok())
        {
            return Some(format!(
                "{:04}-{:02}-{:02}",
                d.year(),
                u8::from(d.month()),
                d.day()
            ));
        }
        // "Wed Jun 14 10:00:58 GMT+02:00 2023" (Java's Date.toString()).
        let t: Vec<&str> = x.get("created")?.split_whitespace().collect();
        const MONTHS: [&str; 12] = [
            "Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec",
        ];
        let month = MONTHS.iter().position(|m| Some(m) == t.get(1))? + 1;
        let day: u32 = t.get(2)?.parse().ok()?;
        let year: i32 = t.last()?.parse().ok()?;
        ((1..=31).contains(&day) && (1900..=2200).contains(&year))
            .then(|| format!("{year:04}-{month:02}-{day:02}"))
    }

    /// Where the recording's own metres lie on Earth, when it says: an IPIN logfile's
    /// local East-North frame (`enu_origin` = "lat,lon" of its first POSI, the same
    /// projection as [`crate::pose::GeoRef`]).
    pub fn geo_ref(&self) -> Option<crate::pose::GeoRef> {
        let (lat, lon) = self.meta.extra.get("enu_origin")?.split_once(',')?;
        let (lat0, lon0): (f64, f64) = (lat.trim().parse().ok()?, lon.trim().parse().ok()?);
        (lat0.abs() <= 90.0 && lon0.abs() <= 180.0).then_some(crate::pose::GeoRef {
            lon0,
            lat0,
            phi_deg: lat0,
        })
    }

    pub fn new(source: &Path, format: Format) -> Recording {
        Recording {
            name: recording_name(source),
            source: source.to_path_buf(),
            format,
            devices: Vec::new(),
            truth: GroundTruth::default(),
            meta: Metadata::default(),
            notes: Vec::new(),
        }
    }

    /// The first stream of this kind on any device (the phone comes first).
    pub fn stream(&self, kind: SensorKind) -> Option<&Stream> {
        self.devices.iter().find_map(|d| d.stream(kind))
    }

    /// Drops every stream of these kinds from every device (to run a nine-axis recording as
    /// a six-axis one, say) and notes what went; returns how many streams were dropped.
    pub fn ignore(&mut self, kinds: &[SensorKind]) -> usize {
        let mut gone = Vec::new();
        for d in &mut self.devices {
            d.streams.retain(|s| {
                let drop = kinds.contains(&s.kind);
                if drop {
                    gone.push(format!("{} {}", d.name, s.kind.name()));
                }
                !drop
            });
        }
        if !gone.is_empty() {
            self.notes
                .push(format!("ignored as asked: {}", gone.join(", ")));
        }
        gone.len()
    }

    /// Keeps device `name` alone (e.g. to detect events from a watch by itself): it becomes
    /// the recording's first device, which every stage reads as the body-worn one. Returns
    /// whether the device exists (nothing changes when it does not).
    pub fn only_device(&mut self, name: &str) -> bool {
        if !self.devices.iter().any(|d| d.name == name) {
            return false;
        }
        let dropped: Vec<String> = self
            .devices
            .iter()
            .filter(|d| d.name != name)
            .map(|d| d.name.clone())
            .collect();
        self.devices.retain(|d| d.name == name);
        if !dropped.is_empty() {
            self.notes.push(format!(
                "{name} alone, as asked: {} left out",
                dropped.join(", ")
            ));
        }
        true
    }

    /// Moves every timestamp of device `name` by `dt` seconds (to test clock alignment with
    /// a known offset); the metadata's `{name}_shift_s` keeps the total shift. Returns
    /// whether the device exists.
    pub fn shift_device(&mut self, name: &str, dt: f64) -> bool {
        let Some(d) = self.devices.iter_mut().find(|d| d.name == name) else {
            return false;
        };
        for s in &mut d.streams {
            for t in &mut s.t {
                *t += dt;
            }
        }
        let key = format!("{name}_shift_s");
        let before: f64 = self
            .meta
            .extra
            .get(&key)
            .and_then(|v| v.parse().ok())
            .unwrap_or(0.0);
        self.meta.extra.insert(key, (before + dt).to_string());
        self.notes
            .push(format!("{name}: timestamps shifted by {dt:+} s as asked"));
        true
    }

    /// Like [`Recording::stream`], but a missing stream is an error that names the sensor
    /// and lists what the recording has.
    pub fn require(&self, kind: SensorKind) -> Result<&Stream> {
        self.stream(kind).ok_or_else(|| {
            let have: Vec<&str> = self
                .devices
                .iter()
                .flat_map(|d| d.streams.iter().map(|s| s.kind.name()))
                .collect();
            Error::missing_sensor(&self.source, kind.name(), &have)
        })
    }
}

/// File or folder name without `.gz` and the format extension.
pub fn recording_name(path: &Path) -> String {
    let mut name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string());
    for ext in [".gz", ".txt", ".csv", ".json"] {
        if let Some(s) = name.strip_suffix(ext) {
            name = s.to_string();
        }
    }
    name
}
