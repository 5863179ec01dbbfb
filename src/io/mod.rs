//! Readers: one file per format, all returning the same [`Recording`].
//!
//! Every reader accepts `.gz` transparently (by the gzip magic, not the name), converts
//! units at the edge into pdr's SI units, records what it assumed in `Recording::notes`,
//! and turns bad input into an [`Error`] with file and line, never a panic.
//!
//! | format | input | streams | ground truth |
//! |---|---|---|---|
//! | `oxford` | folder with `accelerometer.csv` + `stepcounter.csv`, or one `t_ns,ax,ay,az,app_steps,gt_steps,hw_steps` file | accelerometer | step instants |
//! | `sle` | one JSON walk (100 Hz, no timestamps) | accelerometer (gravity restored), linear acceleration, orientation | walked distance, height |
//! | `senslogs` | folder of Inria Senslogs `*.txt` | accelerometer, gyroscope (+uncalibrated), magnetometer (+uncalibrated), rotation vector, linear acceleration, pressure | reference orientation and position (`groundtruth.csv`) |
//! | `ilc` | Indoor Location Competition 2.0 trace | accelerometer, gyroscope, magnetometer (+uncalibrated), rotation vector | waypoints |
//! | `csv` | pdr's generic CSV with a header | whatever columns it names | — |
//! | `sensorlog` | SensorLog (iOS/watchOS) wide CSV, or a folder of them (phone + watch) | accelerometer (g → m/s², sign flipped), gyroscope, magnetometer (calibrated if present), rotation vector (north frames), pressure (kPa) | — |
//! | `phyphox` | phyphox export CSV (`"Time (s)","Acceleration x (m/s^2)",...`; comma, tab, or semicolon with decimal commas), or a folder of them | accelerometer, linear acceleration, gyroscope, magnetometer, pressure | — |
//! | `sensorlogger` | Sensor Logger zip or folder of per-sensor CSVs (`time` ns, values by name) | accelerometer (TotalAcceleration, or Accelerometer + Gravity with iOS's sign flipped), gyroscope, magnetometer, pressure | — |
//! | `folder` | pdr's recording folder (`pdr simulate`): `phone.csv`, `watch.csv` | per device, as in `csv` | steps, positions (as waypoints), events |

pub mod csv;
pub mod detect;
pub mod events_log;
mod find;
pub mod folder;
pub mod ilc;
pub mod ipin;
pub mod oxford;
pub mod phyphox;
pub mod registry;
pub mod senslogs;
pub mod sensorlog;
pub mod sensorlogger;
pub mod sle;
pub mod spswhar;
pub mod stream;
pub(crate) mod table;
pub(crate) mod text;
pub mod trajectory;

pub use find::find_recordings;
pub use text::{MAX_ABS_T, bound, check_plausible, implausible};

use std::path::Path;

use crate::error::{Error, Result};
use crate::recording::Recording;

pub use crate::recording::Format;

/// Reads a recording from a file or folder. `format: None` sniffs it (see [`detect`]).
pub fn read(path: &Path, format: Option<Format>) -> Result<Recording> {
    // `-` is standard input; a pipe or a device (`/dev/stdin`, a named pipe) can be read
    // only once, so it is read whole, then sniffed and parsed in memory (single-file
    // formats only).
    if path == Path::new("-") {
        return read_stream(Path::new("<stdin>"), std::io::stdin().lock(), format);
    }
    if let Ok(m) = std::fs::metadata(path)
        && !m.is_file()
        && !m.is_dir()
    {
        let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        return read_stream(path, f, format);
    }
    if !path.exists() {
        return Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or folder"),
        ));
    }
    let format = match format {
        Some(f) => f,
        None => detect::detect(path)?,
    };
    let mut rec = (registry::reader(format).read)(path)?;
    finish(&mut rec)?;
    Ok(rec)
}

/// What a command needs of a recording: which sensors (`None`: all) and whether its
/// ground truth. Readers that can skip the rest do (a Senslogs folder's files are read only
/// for the sensors asked for); the others read everything and the unwanted streams are
/// dropped.
#[derive(Clone, Debug, PartialEq)]
pub struct Want {
    pub kinds: Option<Vec<crate::recording::SensorKind>>,
    pub truth: bool,
    /// An uncalibrated stream only where its sensor's calibrated one is missing (what the
    /// attitude takes without a calibration file).
    pub calibrated_first: bool,
}

impl Default for Want {
    fn default() -> Self {
        Want {
            kinds: None,
            truth: true,
            calibrated_first: false,
        }
    }
}

impl Want {
    /// The sensors an attitude estimate reads, no truth: with `calibrations` (files from
    /// `pdr calibrate`, which apply to the raw streams) the uncalibrated streams too, else
    /// those only where the platform's calibrated one is missing.
    pub fn attitude_with(calibrations: bool) -> Want {
        Want {
            calibrated_first: !calibrations,
            ..Want::attitude()
        }
    }

    /// The sensors an attitude estimate reads (calibrated or not), no truth.
    pub fn attitude() -> Want {
        use crate::recording::SensorKind::*;
        Want {
            kinds: Some(vec![
                Accelerometer,
                AccelerometerUncalibrated,
                Gyroscope,
                GyroscopeUncalibrated,
                Magnetometer,
                MagnetometerUncalibrated,
            ]),
            truth: false,
            calibrated_first: false,
        }
    }

    pub fn wants(&self, kind: crate::recording::SensorKind) -> bool {
        self.kinds.as_ref().is_none_or(|k| k.contains(&kind))
    }
}

/// [`read`] for what `want` asks: only those sensors' streams (and the truth when asked).
pub fn read_wanted(path: &Path, format: Option<Format>, want: &Want) -> Result<Recording> {
    let plain = path == Path::new("-") || !(path.is_file() || path.is_dir());
    let format = match format {
        Some(f) => Some(f),
        None if !plain => Some(detect::detect(path)?),
        None => None,
    };
    let mut rec = match format {
        Some(Format::Senslogs) if !plain => {
            let mut rec = senslogs::read_some(path, want)?;
            finish(&mut rec)?;
            rec
        }
        _ => read(path, format)?,
    };
    if want.kinds.is_some() {
        for d in &mut rec.devices {
            d.streams.retain(|s| want.wants(s.kind));
        }
    }
    Ok(rec)
}

/// A recording from a stream read to its end (standard input, a pipe), capped at
/// [`text::MAX_INFLATED`].
fn read_stream(name: &Path, r: impl std::io::Read, format: Option<Format>) -> Result<Recording> {
    use std::io::Read;
    let mut bytes = Vec::new();
    r.take(text::MAX_INFLATED as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(name, e))?;
    if bytes.len() > text::MAX_INFLATED {
        return Err(Error::invalid(
            name,
            format!(
                "more than {} MB: pdr reads a stream whole",
                text::MAX_INFLATED >> 20
            ),
        ));
    }
    read_bytes(name, bytes, format)
}

/// What every reader's recording goes through: values a sensor can measure, and notes
/// that quote the input within bounds (a 10 MB column name is not echoed).
fn finish(rec: &mut Recording) -> Result<()> {
    text::check_plausible(rec)?;
    for n in &mut rec.notes {
        if n.len() > crate::error::MAX_QUOTED {
            *n = crate::error::bounded(n);
        }
    }
    Ok(())
}

/// Reads a single-file recording already in memory (e.g. a bundled sample). `name` is used
/// as its path in messages. Folder formats (`senslogs`, oxford folders) need [`read`].
pub fn read_bytes(name: &Path, bytes: Vec<u8>, format: Option<Format>) -> Result<Recording> {
    let data = text::decode(name, bytes)?;
    let format = match format {
        Some(f) => f,
        None => detect::detect_bytes(name, &data)?,
    };
    match registry::reader(format).parse {
        Some(parse) => {
            let mut rec = parse(name, &data)?;
            finish(&mut rec)?;
            Ok(rec)
        }
        None => Err(Error::invalid(
            name,
            "this format is a folder; read it from disk",
        )),
    }
}
