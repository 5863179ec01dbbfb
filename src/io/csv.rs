//! pdr's generic CSV, for users' own logs and for the simulator.
//!
//! ```text
//! # device: Pixel 7            <- optional `# key: value` lines before the header
//! # height_m: 1.75
//! # carrying_mode: in_hand
//! t,ax[g],ay[g],az[g],gx,gy,gz,mx,my,mz
//! 0.000,0.01,0.02,1.00,0.001,0.002,0.003,20.1,-3.2,-40.0
//! 0.005,0.01,0.02,1.01,,,,,,
//! ```
//!
//! - Delimiter: comma, semicolon or tab, taken from the header line.
//! - Column groups (all three axes or none): `ax,ay,az` accelerometer with gravity;
//!   `gx,gy,gz` gyroscope; `mx,my,mz` magnetometer; `lax,lay,laz` linear acceleration;
//!   `qw,qx,qy,qz` rotation vector (body to ENU); `p` (or `pressure`) barometer.
//!   Other columns are ignored (and listed in the notes).
//! - Units in brackets after the name; without one the SI default is assumed:
//!   `t` \[s\] (also ms, us, ns); accelerations \[m/s^2\] (also g = 9.80665 m/s²);
//!   gyroscope \[rad/s\] (also deg/s); magnetometer \[uT\] (also nT, mT, G);
//!   pressure \[hPa\] (also Pa, kPa, mbar).
//! - An empty group on a row means that sensor has no sample at that time, so sensors at
//!   different rates can share one file. A half-empty group is an error.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::sle::G;
use crate::io::text::{self, LineReader, parse_f64};
use crate::recording::{Device, Recording, SensorKind, Stream};

/// A header whose first column is `t` (or `t[unit]`, `time`, `time[unit]`).
pub fn sniff(head: &[u8]) -> bool {
    super::registry::first_line(head).is_some_and(|s| {
        let first = s
            .split([',', ';', '\t'])
            .next()
            .unwrap_or("")
            .trim()
            .to_lowercase();
        first == "t" || first == "time" || first.starts_with("t[") || first.starts_with("time[")
    })
}

pub fn read(path: &Path) -> Result<Recording> {
    let data = text::load(path)?;
    parse(path, &data)
}

struct Group {
    kind: SensorKind,
    names: &'static [&'static str],
    idx: Vec<usize>,
    scale: f64,
    /// The last timestamp read (they must not decrease).
    last: Option<f64>,
}

const GROUPS: [(SensorKind, &[&str]); 6] = [
    (SensorKind::Accelerometer, &["ax", "ay", "az"]),
    (SensorKind::Gyroscope, &["gx", "gy", "gz"]),
    (SensorKind::Magnetometer, &["mx", "my", "mz"]),
    (SensorKind::LinearAcceleration, &["lax", "lay", "laz"]),
    (SensorKind::RotationVector, &["qw", "qx", "qy", "qz"]),
    (SensorKind::Pressure, &["p"]),
];

/// `f` with a decimal comma as a point when `comma` (in `scratch`), else `f` itself.
fn decimal<'a>(f: &'a [u8], comma: bool, scratch: &'a mut Vec<u8>) -> &'a [u8] {
    if !comma || !f.contains(&b',') {
        return f;
    }
    scratch.clear();
    scratch.extend(f.iter().map(|&b| if b == b',' { b'.' } else { b }));
    scratch
}
/// Factor from the unit written in the header to pdr's unit for this kind.
fn unit_scale(kind: Option<SensorKind>, unit: &str) -> Option<f64> {
    let u = unit.trim().to_lowercase().replace(' ', "");
    use SensorKind::*;
    match kind {
        None => match u.as_str() {
            "" | "s" => Some(1.0),
            "ms" => Some(1e-3),
            "us" | "µs" => Some(1e-6),
            "ns" => Some(1e-9),
            _ => None,
        },
        Some(Accelerometer | LinearAcceleration) => match u.as_str() {
            "" | "m/s^2" | "m/s2" | "m/s²" | "ms^-2" => Some(1.0),
            "g" => Some(G),
            _ => None,
        },
        Some(Gyroscope) => match u.as_str() {
            "" | "rad/s" => Some(1.0),
            "deg/s" | "dps" | "°/s" => Some(std::f64::consts::PI / 180.0),
            _ => None,
        },
        Some(Magnetometer) => match u.as_str() {
            "" | "ut" | "µt" => Some(1.0),
            "nt" => Some(1e-3),
            "mt" => Some(1e3),
            "g" | "gauss" => Some(100.0),
            _ => None,
        },
        Some(Pressure) => match u.as_str() {
            "" | "hpa" | "mbar" => Some(1.0),
            "pa" => Some(1e-2),
            "kpa" => Some(10.0),
            _ => None,
        },
        Some(RotationVector) => matches!(u.as_str(), "" | "1").then_some(1.0),
        Some(_) => None,
    }
}

/// `ax[g]` → (`ax`, `g`).
fn split_unit(col: &str) -> (String, String) {
    let col = col.trim();
    match col.split_once('[') {
        Some((n, rest)) => (
            n.trim().to_lowercase(),
            rest.trim_end_matches(']').trim().to_string(),
        ),
        None => (col.to_lowercase(), String::new()),
    }
}

/// pdr's CSV read row by row with bounded memory: the header (metadata, columns, units)
/// when opened, then each row's samples in file order. [`parse`] is a loop over it.
pub struct CsvReader<R> {
    path: std::path::PathBuf,
    lines: LineReader<R>,
    delim: u8,
    comma: bool,
    ncols: usize,
    t_idx: usize,
    t_scale: f64,
    groups: Vec<Group>,
    scratch: Vec<u8>,
    /// The current row's field spans.
    fields: Vec<(usize, usize)>,
}

impl<R: std::io::BufRead> CsvReader<R> {
    /// Reads the metadata comments and the header. Returns the reader and the recording
    /// without samples: its metadata, notes and a `phone` device with no streams.
    pub fn new(path: &Path, input: LineReader<R>) -> Result<(CsvReader<R>, Recording)> {
        let mut lines = input;
        let mut rec = Recording::new(path, Format::Csv);
        let mut phone = Device::new("phone");
        // Metadata comments, then the header.
        let (hl, header) = loop {
            let Some((ln, line)) = lines.next_line()? else {
                return Err(Error::invalid(
                    path,
                    "no header line (expected e.g. 't,ax,ay,az')",
                ));
            };
            let s = String::from_utf8_lossy(line);
            let s = s.trim();
            if s.is_empty() {
                continue;
            }
            if let Some(c) = s.strip_prefix('#') {
                if let Some((k, v)) = c.split_once(':') {
                    let (k, v) = (k.trim().to_lowercase(), v.trim().to_string());
                    match k.as_str() {
                        "device" | "model" => phone.model = Some(v),
                        "height_m" | "height" => {
                            rec.meta.person_height_m = Some(v.parse().map_err(|_| {
                                Error::parse(
                                    path,
                                    ln,
                                    format!("height_m must be a number in metres, found '{v}'"),
                                )
                            })?)
                        }
                        "carrying_mode" => rec.meta.carrying_mode = Some(v),
                        "device_name" => phone.name = v,
                        _ => {
                            rec.meta.extra.insert(k, v);
                        }
                    }
                }
                continue;
            }
            break (ln, s.to_string());
        };
        let delim = [b',', b';', b'\t']
            .into_iter()
            .max_by_key(|d| header.bytes().filter(|b| b == d).count())
            .unwrap_or(b',');
        let cols: Vec<(String, String)> = header.split(delim as char).map(split_unit).collect();
        let find = |n: &str| {
            cols.iter()
                .position(|(c, _)| c == n || (n == "p" && c == "pressure"))
        };
        let t_idx = find("t").or_else(|| find("time")).ok_or_else(|| {
            Error::parse(
                path,
                hl,
                format!("the header needs a time column 't', found '{header}'"),
            )
        })?;
        let t_scale = unit_scale(None, &cols[t_idx].1).ok_or_else(|| {
            Error::parse(
                path,
                hl,
                format!(
                    "unknown time unit '[{}]'; use s, ms, us or ns",
                    cols[t_idx].1
                ),
            )
        })?;
        let mut groups: Vec<Group> = Vec::new();
        let mut used = vec![t_idx];
        for (kind, names) in GROUPS {
            let idx: Vec<Option<usize>> = names.iter().map(|n| find(n)).collect();
            if idx.iter().all(Option::is_none) {
                continue;
            }
            if idx.iter().any(Option::is_none) {
                return Err(Error::parse(
                    path,
                    hl,
                    format!("the {kind} needs all of the columns {}", names.join(",")),
                ));
            }
            let idx: Vec<usize> = idx.into_iter().flatten().collect();
            let unit = &cols[idx[0]].1;
            let scale = unit_scale(Some(kind), unit).ok_or_else(|| {
                Error::parse(
                    path,
                    hl,
                    format!(
                        "unknown unit '[{unit}]' for the {kind} (pdr uses {})",
                        kind.unit()
                    ),
                )
            })?;
            if !unit.is_empty() || kind == SensorKind::Accelerometer {
                let shown = if unit.is_empty() {
                    kind.unit()
                } else {
                    unit.as_str()
                };
                rec.notes.push(format!("{kind} read in {shown}"));
            }
            used.extend(&idx);
            groups.push(Group {
                kind,
                names,
                idx,
                scale,
                last: None,
            });
        }
        if groups.is_empty() {
            return Err(Error::parse(
                path,
                hl,
                format!(
                    "no sensor columns: expected ax,ay,az and/or gx,gy,gz, mx,my,mz; found '{header}'"
                ),
            ));
        }
        let ignored: Vec<&str> = (0..cols.len())
            .filter(|i| !used.contains(i))
            .map(|i| cols[i].0.as_str())
            .collect();
        if !ignored.is_empty() {
            rec.notes
                .push(format!("ignored columns: {}", ignored.join(", ")));
        }
        // `;`-separated files are the European spreadsheet export: a comma in a number is its
        // decimal separator (as phyphox writes them).
        let comma = delim == b';';
        if comma {
            rec.notes
                .push("semicolon-separated: a comma in a number is its decimal separator".into());
        }
        rec.devices.push(phone);
        Ok((
            CsvReader {
                path: path.to_path_buf(),
                lines,
                delim,
                comma,
                ncols: cols.len(),
                t_idx,
                t_scale,
                groups,
                scratch: Vec::new(),
                fields: Vec::with_capacity(cols.len()),
            },
            rec,
        ))
    }

    /// The sensors the file has columns for.
    pub fn kinds(&self) -> Vec<SensorKind> {
        self.groups.iter().map(|g| g.kind).collect()
    }

    /// Reads only these sensors' columns from now on (the others are not parsed).
    pub fn only(&mut self, kinds: &[SensorKind]) {
        self.groups.retain(|g| kinds.contains(&g.kind));
    }

    /// The next data row: `f(sensor, t, values)` for each sensor with a sample on it, in
    /// column-group order, values checked and in pdr's units. `false` at the end.
    pub fn next_row(&mut self, f: &mut dyn FnMut(SensorKind, f64, &[f64])) -> Result<bool> {
        let mut vals = [0f64; 4];
        loop {
            let Some((ln, line)) = self.lines.next_line()? else {
                return Ok(false);
            };
            if line.is_empty() || line[0] == b'#' {
                continue;
            }
            let path = &self.path;
            let fields = &mut self.fields;
            fields.clear();
            let mut at = 0;
            for f in line.split(|&b| b == self.delim) {
                // The field's span within the line, trimmed.
                let lead = f.len() - f.trim_ascii_start().len();
                let kept = f.trim_ascii().len();
                fields.push((at + lead, at + lead + kept));
                at += f.len() + 1;
            }
            if fields.len() != self.ncols {
                return Err(Error::parse(
                    path,
                    ln,
                    format!(
                        "expected {} fields like the header, found {}",
                        self.ncols,
                        fields.len()
                    ),
                ));
            }
            let field = |i: usize| &line[fields[i].0..fields[i].1];
            let t = parse_f64(
                path,
                ln,
                decimal(field(self.t_idx), self.comma, &mut self.scratch),
                "t",
            )? * self.t_scale;
            for g in self.groups.iter_mut() {
                let empty = g.idx.iter().filter(|&&i| field(i).is_empty()).count();
                if empty == g.idx.len() {
                    continue;
                }
                if empty > 0 {
                    return Err(Error::parse(
                        path,
                        ln,
                        format!(
                            "{} must all be given or all be empty, found {empty} empty",
                            g.names.join(",")
                        ),
                    ));
                }
                for (k, &i) in g.idx.iter().enumerate() {
                    vals[k] = parse_f64(
                        path,
                        ln,
                        decimal(field(i), self.comma, &mut self.scratch),
                        g.names[k],
                    )? * g.scale;
                }
                let v = &vals[..g.idx.len()];
                check_sample(g.kind, &mut g.last, path, ln, t, v)?;
                f(g.kind, t, v);
            }
            return Ok(true);
        }
    }
}

/// The checks `push_checked` makes, for a reader that keeps only the last timestamp.
fn check_sample(
    kind: SensorKind,
    last: &mut Option<f64>,
    path: &Path,
    line: usize,
    t: f64,
    values: &[f64],
) -> Result<()> {
    if let Some(l) = *last
        && t < l
    {
        return Err(Error::parse(
            path,
            line,
            format!("{kind} timestamps must not decrease, found {t} s after {l} s"),
        ));
    }
    if let Some(why) = text::implausible(kind, t, values) {
        return Err(Error::parse(path, line, why));
    }
    *last = Some(t);
    Ok(())
}

/// The whole file at once: a loop over [`CsvReader`].
pub fn parse(path: &Path, data: &[u8]) -> Result<Recording> {
    let (mut reader, mut rec) = CsvReader::new(path, LineReader::new(path, data))?;
    let mut streams: Vec<Stream> = reader.kinds().into_iter().map(Stream::for_kind).collect();
    let kinds = reader.kinds();
    while reader.next_row(&mut |kind, t, v| {
        let i = kinds
            .iter()
            .position(|&k| k == kind)
            .expect("a group's kind");
        streams[i].push(t, v);
    })? {}
    let phone = &mut rec.devices[0];
    for s in streams {
        if !s.is_empty() {
            phone.streams.push(s);
        }
    }
    if phone.streams.is_empty() {
        return Err(Error::invalid(path, "no samples after the header"));
    }
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_and_sparse_rows() {
        let s = "# height_m: 1.8\nt[ms];ax[g];ay[g];az[g];gx[deg/s];gy[deg/s];gz[deg/s];note\n\
                 0;0;0;1;180;0;0;a\n10;0;0;1;;;;b\n";
        let r = parse(Path::new("u.csv"), s.as_bytes()).unwrap();
        let a = r.stream(SensorKind::Accelerometer).unwrap();
        assert_eq!(a.len(), 2);
        assert_eq!(a.t[1], 0.01);
        assert!((a.row(0)[2] - 9.80665).abs() < 1e-12);
        let g = r.stream(SensorKind::Gyroscope).unwrap();
        assert_eq!(g.len(), 1);
        assert!((g.row(0)[0] - std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(r.meta.person_height_m, Some(1.8));
        assert!(r.notes.iter().any(|n| n == "ignored columns: note"));
    }

    #[test]
    fn errors_name_line_and_problem() {
        let e = |s: &str| {
            parse(Path::new("u.csv"), s.as_bytes())
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            e("t,ax,ay\n"),
            "u.csv:1: the accelerometer needs all of the columns ax,ay,az"
        );
        assert_eq!(
            e("t,ax,ay,az\n0,1,2,3\n1,1,,3\n"),
            "u.csv:3: ax,ay,az must all be given or all be empty, found 1 empty"
        );
        assert_eq!(
            e("t,ax,ay,az\n0,1,2\n"),
            "u.csv:2: expected 4 fields like the header, found 3"
        );
        assert!(e("t[h],ax,ay,az\n").contains("unknown time unit"));
        assert_eq!(
            e("t,ax,ay,az\n1,1,2,3\n0.5,1,2,3\n"),
            "u.csv:3: accelerometer timestamps must not decrease, found 0.5 s after 1 s"
        );
    }
}
