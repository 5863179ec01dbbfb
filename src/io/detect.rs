//! `--format auto`: tell the format from the folder's files or the file's first bytes.
//!
//! - a folder with `accelerometer.csv` + `stepcounter.csv` → `oxford`;
//!   with Senslogs `*.txt` files → `senslogs`; with `phone.csv` → `folder`; with SensorLog
//!   CSVs → `sensorlog`;
//! - a SensorLog header (`loggingTime(txt)`, `…Timestamp_sinceReboot(s)`) → `sensorlog`;
//! - a phyphox header (`"Time (s)",...`) → `phyphox` (also a folder of such CSVs);
//! - a zip or folder with Sensor Logger's `Accelerometer.csv` / `TotalAcceleration.csv`
//!   (`time,seconds_elapsed,...`) → `sensorlogger`;
//! - a file inside such a folder → that folder's format (the whole folder is read);
//! - a JSON object with `linear_acceleration` → `sle`;
//! - lines `<unix ms>\tTYPE_...` or a `#\tstartTime` header → `ilc`;
//! - a header whose first column is `t` (or `t[unit]`, `time`) → `csv`;
//! - seven numeric comma-separated fields → `oxford` (single-file layout).

use std::path::Path;

use super::registry::READERS;
use crate::error::{Error, Result};
use crate::io::{Format, senslogs, text};

/// The size of a file's head that sniffing decodes.
pub const SNIFF_BYTES: usize = 64 * 1024;

pub fn detect(path: &Path) -> Result<Format> {
    if path.is_dir() {
        if let Some(r) = READERS
            .iter()
            .find(|r| r.sniff_dir.is_some_and(|f| f(path)))
        {
            return Ok(r.format);
        }
        return Err(Error::invalid(
            path,
            "cannot tell the format of this folder (expected an oxford folder with accelerometer.csv, \
             a senslogs folder with accelerometer.txt, or a pdr folder with phone.csv); name the format",
        ));
    }
    let fname = path
        .file_name()
        .map(|n| n.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if let Some(dir) = path.parent() {
        if (fname.starts_with("accelerometer.csv") || fname.starts_with("stepcounter.csv"))
            && text::find_in(dir, "stepcounter.csv").is_some()
        {
            return Ok(Format::Oxford);
        }
        if fname.ends_with(".txt") || fname.ends_with(".txt.gz") {
            let stem = fname.trim_end_matches(".gz").trim_end_matches(".txt");
            let known = [
                "accelerometer",
                "gyroscope",
                "gyroscope-calibrated",
                "magnetometer",
                "magnetometer-calibrated",
                "rotation-vector",
                "linear-acceleration",
            ];
            if known.contains(&stem) && senslogs::looks_like(dir) {
                return Ok(Format::Senslogs);
            }
        }
    }
    if fname.ends_with(".zip") {
        if super::sensorlogger::looks_like(path) {
            return Ok(Format::Sensorlogger);
        }
        return Err(Error::invalid(
            path,
            "a zip, but not a Sensor Logger export (no Accelerometer.csv or TotalAcceleration.csv with seconds_elapsed)",
        ));
    }
    // Only the head is decoded: a large gzip file is decompressed once, by its reader.
    let head = text::head(path, SNIFF_BYTES)?;
    detect_bytes(path, &head)
}

/// Sniffs decompressed file content (its first [`SNIFF_BYTES`] count).
pub fn detect_bytes(path: &Path, data: &[u8]) -> Result<Format> {
    let head = &data[..data.len().min(SNIFF_BYTES)];
    if let Some(r) = READERS
        .iter()
        .find(|r| r.sniff_head.is_some_and(|f| f(head)))
    {
        return Ok(r.format);
    }
    if head.trim_ascii_start().first() == Some(&b'{') {
        return Err(Error::invalid(
            path,
            "a JSON file, but not an SLE walk (no \"linear_acceleration\" key)",
        ));
    }
    Err(Error::invalid(
        path,
        "cannot tell the format from the content; name the format (oxford, sle, senslogs, ilc, csv, folder, sensorlog, phyphox, sensorlogger)",
    ))
}
