//! The Oxford step-counter data set (Salvi et al. 2018).
//!
//! Two layouts:
//! - a folder `<Phone>_<User>_<Floor>_<Mode>_<n>/` with `accelerometer.csv(.gz)`
//!   (`t_ns, accuracy, ax, ay, az`, no header) and `stepcounter.csv(.gz)` (`t_ns, right,
//!   left` foot-switch states). Ground-truth steps are the 0→1 transitions of either foot,
//!   the first row being only a baseline (the rule of the data set's own `stats.js`);
//! - a single file `t_ns, ax, ay, az, app_steps, gt_steps, hw_steps` with cumulative
//!   counters: each increment of `gt_steps` is a ground-truth step at that row's time; the
//!   app and hardware counters become a `step_counter` stream (columns `app`, `hardware`).
//!
//! Timestamps are nanoseconds since boot, converted to seconds (`ns / 1e9`), not re-based.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::text::{self, parse_f64, parse_i64, push_checked};
use crate::recording::{Device, Recording, SensorKind, Stream};

/// A folder with `accelerometer.csv` or `stepcounter.csv`.
pub fn looks_like(dir: &Path) -> bool {
    super::text::find_in(dir, "accelerometer.csv").is_some()
        || super::text::find_in(dir, "stepcounter.csv").is_some()
}

/// The single-file layout: seven comma-separated numbers (or a `t_ns,...` header).
pub fn sniff(head: &[u8]) -> bool {
    super::registry::first_line(head).is_some_and(|s| {
        let fields: Vec<&str> = s.split(',').collect();
        let numeric = fields.iter().all(|f| f.trim().parse::<f64>().is_ok());
        fields.len() == 7 && (numeric || fields[0].trim().to_lowercase().starts_with("t_ns"))
    })
}

pub fn read(path: &Path) -> Result<Recording> {
    if path.is_dir() {
        read_folder(path)
    } else {
        let data = text::load(path)?;
        parse_single(path, &data)
    }
}

const NOTE_TIME: &str = "timestamps: ns since boot in the file, seconds here (ns / 1e9)";

fn split_csv(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|&b| b == b',').map(|f| f.trim_ascii())
}

fn read_folder(dir: &Path) -> Result<Recording> {
    let acc_path = text::find_in(dir, "accelerometer.csv").ok_or_else(|| {
        Error::invalid(
            dir,
            "an oxford folder needs accelerometer.csv (or .csv.gz); it is missing",
        )
    })?;
    let mut rec = Recording::new(dir, Format::Oxford);
    let data = text::load(&acc_path)?;
    let mut acc = Stream::xyz(SensorKind::Accelerometer);
    let mut fields: Vec<&[u8]> = Vec::with_capacity(8);
    for (ln, line) in text::lines(&data) {
        if line.is_empty() {
            continue;
        }
        fields.clear();
        fields.extend(split_csv(line));
        if fields.len() < 5 {
            return Err(Error::parse(
                &acc_path,
                ln,
                format!(
                    "expected 5 fields (t_ns,accuracy,ax,ay,az), found {}",
                    fields.len()
                ),
            ));
        }
        let ns = parse_i64(&acc_path, ln, fields[0], "the timestamp (ns)")?;
        let v = [
            parse_f64(&acc_path, ln, fields[2], "ax")?,
            parse_f64(&acc_path, ln, fields[3], "ay")?,
            parse_f64(&acc_path, ln, fields[4], "az")?,
        ];
        push_checked(&mut acc, &acc_path, ln, ns as f64 / 1e9, &v)?;
    }
    if acc.is_empty() {
        return Err(Error::invalid(&acc_path, "no accelerometer samples"));
    }

    if let Some(sc_path) = text::find_in(dir, "stepcounter.csv") {
        let steps = foot_switch_steps(&sc_path)?;
        let span = acc.t[acc.len() - 1] - acc.t[0];
        // Walking gives 1.5-2 steps/s; a flat log (the patient recordings) gives almost
        // none, and then there is no ground truth to speak of.
        if (steps.len() as f64) < 0.1 * span {
            rec.notes.push(format!(
                "the foot-switch log has only {} steps in {span:.0} s: no usable ground truth, ignored",
                steps.len()
            ));
        } else {
            rec.truth.steps = Some(steps);
        }
    }
    let mut phone = Device::new("phone");
    let tokens: Vec<&str> = rec.name.split('_').collect();
    if tokens.len() == 5 && !tokens[0].is_empty() {
        phone.model = Some(tokens[0].to_string());
        rec.meta.extra.insert("user".into(), tokens[1].to_string());
        rec.meta
            .extra
            .insert("floor".into(), tokens[2].to_lowercase());
        rec.meta.carrying_mode = Some(normalise_mode(tokens[3]));
    }
    for (file, key) in [("metadata.txt", "metadata"), ("notes.txt", "notes")] {
        if let Some(p) = text::find_in(dir, file)
            && let Ok(b) = text::load(&p)
        {
            let s = String::from_utf8_lossy(&b).trim().to_string();
            rec.meta.extra.insert(key.into(), s);
        }
    }
    phone.streams.push(acc);
    rec.devices.push(phone);
    rec.notes.push(NOTE_TIME.into());
    Ok(rec)
}

/// `InHand` → `in_hand`, `Backpocket` → `back_pocket`, `ArmBand` → `armband`.
fn normalise_mode(m: &str) -> String {
    match m.to_lowercase().as_str() {
        "inhand" => "in_hand".into(),
        "backpocket" => "back_pocket".into(),
        "frontpocket" => "front_pocket".into(),
        "neckpouch" => "neck_pouch".into(),
        "swingingarm" => "swinging_arm".into(),
        other => other.to_string(),
    }
}

/// Heel strikes from the foot-switch log: 0→1 transitions of either pad.
fn foot_switch_steps(path: &Path) -> Result<Vec<f64>> {
    let data = text::load(path)?;
    let mut steps = Vec::new();
    let mut prev: Option<(i64, i64)> = None;
    let mut last_t = f64::NEG_INFINITY;
    for (ln, line) in text::lines(&data) {
        if line.is_empty() {
            continue;
        }
        let f: Vec<&[u8]> = split_csv(line).collect();
        if f.len() < 3 {
            return Err(Error::parse(
                path,
                ln,
                format!("expected 3 fields (t_ns,right,left), found {}", f.len()),
            ));
        }
        let t = parse_i64(path, ln, f[0], "the timestamp (ns)")? as f64 / 1e9;
        if t < last_t {
            return Err(Error::parse(
                path,
                ln,
                format!("timestamps must not decrease, found {t} s after {last_t} s"),
            ));
        }
        last_t = t;
        let r = parse_i64(path, ln, f[1], "the right-foot state")?;
        let l = parse_i64(path, ln, f[2], "the left-foot state")?;
        for v in [r, l] {
            if v != 0 && v != 1 {
                return Err(Error::parse(
                    path,
                    ln,
                    format!("a foot state must be 0 or 1, found {v}"),
                ));
            }
        }
        if let Some((pr, pl)) = prev {
            let n = usize::from(pr == 0 && r == 1) + usize::from(pl == 0 && l == 1);
            steps.extend(std::iter::repeat_n(t, n));
        }
        prev = Some((r, l));
    }
    if prev.is_none() {
        return Err(Error::invalid(path, "no foot-switch rows"));
    }
    Ok(steps)
}

/// The single-file layout `t_ns,ax,ay,az,app_steps,gt_steps,hw_steps` (a header line is
/// allowed).
pub fn parse_single(path: &Path, data: &[u8]) -> Result<Recording> {
    let mut rec = Recording::new(path, Format::Oxford);
    let mut acc = Stream::xyz(SensorKind::Accelerometer);
    let mut counters = Stream::new(SensorKind::StepCounter, &["app", "hardware"]);
    let mut steps = Vec::new();
    let mut prev_gt: Option<i64> = None;
    let mut fields: Vec<&[u8]> = Vec::with_capacity(8);
    for (ln, line) in text::lines(data) {
        if line.is_empty() {
            continue;
        }
        fields.clear();
        fields.extend(split_csv(line));
        if ln == 1
            && fields
                .first()
                .is_some_and(|f| f.iter().any(u8::is_ascii_alphabetic))
        {
            continue; // header
        }
        if fields.len() < 7 {
            return Err(Error::parse(
                path,
                ln,
                format!(
                    "expected 7 fields (t_ns,ax,ay,az,app_steps,gt_steps,hw_steps), found {}",
                    fields.len()
                ),
            ));
        }
        let t = parse_i64(path, ln, fields[0], "the timestamp (ns)")? as f64 / 1e9;
        let v = [
            parse_f64(path, ln, fields[1], "ax")?,
            parse_f64(path, ln, fields[2], "ay")?,
            parse_f64(path, ln, fields[3], "az")?,
        ];
        push_checked(&mut acc, path, ln, t, &v)?;
        let app = parse_f64(path, ln, fields[4], "app_steps")?;
        let gt = parse_i64(path, ln, fields[5], "gt_steps")?;
        let hw = parse_f64(path, ln, fields[6], "hw_steps")?;
        counters.push(t, &[app, hw]);
        if let Some(p) = prev_gt
            && gt > p
        {
            steps.extend(std::iter::repeat_n(t, (gt - p) as usize));
        }
        prev_gt = Some(gt);
    }
    if acc.is_empty() {
        return Err(Error::invalid(path, "no accelerometer rows"));
    }
    let mut phone = Device::new("phone");
    phone.streams.push(acc);
    phone.streams.push(counters);
    rec.devices.push(phone);
    rec.truth.steps = Some(steps);
    rec.notes.push(NOTE_TIME.into());
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_file_counts_increments() {
        let s = "1000000000,0,0,9.8,0,0,0\n1010000000,0,0,9.8,0,1,0\n1020000000,0,0,9.8,1,1,1\n1030000000,0,0,9.8,1,3,1\n";
        let r = parse_single(Path::new("v.csv"), s.as_bytes()).unwrap();
        assert_eq!(r.truth.steps.as_ref().unwrap(), &vec![1.01, 1.03, 1.03]);
        assert_eq!(r.stream(SensorKind::Accelerometer).unwrap().len(), 4);
        assert_eq!(
            r.stream(SensorKind::StepCounter).unwrap().row(3),
            &[1.0, 1.0]
        );
    }

    #[test]
    fn modes_normalise() {
        assert_eq!(normalise_mode("Backpocket"), "back_pocket");
        assert_eq!(normalise_mode("ArmBand"), "armband");
    }
}
