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

use crate::error::{Error, Result};
use crate::io::{Format, senslogs, text};

pub fn detect(path: &Path) -> Result<Format> {
    if path.is_dir() {
        if text::find_in(path, "accelerometer.csv").is_some()
            || text::find_in(path, "stepcounter.csv").is_some()
        {
            return Ok(Format::Oxford);
        }
        if senslogs::looks_like(path) {
            return Ok(Format::Senslogs);
        }
        if super::folder::looks_like(path) {
            return Ok(Format::Folder);
        }
        if !super::sensorlog::files_in(path).is_empty() {
            return Ok(Format::Sensorlog);
        }
        if !super::phyphox::files_in(path).is_empty() {
            return Ok(Format::Phyphox);
        }
        if super::sensorlogger::looks_like(path) {
            return Ok(Format::Sensorlogger);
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
    let data = text::load(path)?;
    detect_bytes(path, &data)
}

/// Sniffs decompressed file content.
pub fn detect_bytes(path: &Path, data: &[u8]) -> Result<Format> {
    let head = &data[..data.len().min(64 * 1024)];
    let trimmed = head.trim_ascii_start();
    if trimmed.first() == Some(&b'{') {
        if memchr::memmem::find(head, b"\"linear_acceleration\"").is_some()
            || memchr::memmem::find(head, b"\"sampling_frequency\"").is_some()
        {
            return Ok(Format::Sle);
        }
        return Err(Error::invalid(
            path,
            "a JSON file, but not an SLE walk (no \"linear_acceleration\" key)",
        ));
    }
    if memchr::memmem::find(head, b"\tTYPE_").is_some()
        || memchr::memmem::find(head, b"startTime:").is_some()
    {
        return Ok(Format::Ilc);
    }
    for (_, line) in text::lines(head) {
        let s = String::from_utf8_lossy(line);
        let s = s.trim();
        if s.is_empty() || s.starts_with('#') {
            continue;
        }
        if super::sensorlog::is_header(s) {
            return Ok(Format::Sensorlog);
        }
        if super::phyphox::is_header(s) {
            return Ok(Format::Phyphox);
        }
        let first = s
            .split([',', ';', '\t'])
            .next()
            .unwrap_or("")
            .trim()
            .to_lowercase();
        if first == "t" || first == "time" || first.starts_with("t[") || first.starts_with("time[")
        {
            return Ok(Format::Csv);
        }
        let fields: Vec<&str> = s.split(',').collect();
        let numeric = fields.iter().all(|f| f.trim().parse::<f64>().is_ok());
        if fields.len() == 7 && (numeric || first.starts_with("t_ns")) {
            return Ok(Format::Oxford);
        }
        break;
    }
    Err(Error::invalid(
        path,
        "cannot tell the format from the content; name the format (oxford, sle, senslogs, ilc, csv, folder, sensorlog, phyphox, sensorlogger)",
    ))
}
