//! Shared plumbing for the text readers: loading a file (gunzipping it when it starts with
//! the gzip magic, whatever its name), iterating lines with their numbers, and parsing
//! numbers with errors that say file, line, what was expected and what was found.

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::recording::{SensorKind, Stream};

/// Reads a whole file into memory, decompressing gzip transparently.
///
/// A truncated or corrupt gzip stream is an error (naming the line where the readable text
/// ends), never silently shortened data. An empty file is an error too.
pub fn load(path: &Path) -> Result<Vec<u8>> {
    let raw = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    decode(path, raw)
}

/// At most the first `n` bytes of a file's content, decompressed when it is gzip (only
/// that much is decompressed): what format sniffing looks at. A file that is empty, or
/// gzip that is corrupt within them, is an error as for [`load`].
pub fn head(path: &Path, n: usize) -> Result<Vec<u8>> {
    let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut magic = [0u8; 2];
    let got = f.read(&mut magic).map_err(|e| Error::io(path, e))?;
    let mut raw = magic[..got].to_vec();
    if got == 2 && magic == [0x1f, 0x8b] {
        let rest = std::io::Read::chain(&magic[..], f);
        let mut out = Vec::with_capacity(n);
        let mut dec = flate2::read::MultiGzDecoder::new(rest).take(n as u64);
        if let Err(e) = dec.read_to_end(&mut out) {
            return Err(Error::parse(
                path,
                memchr::memchr_iter(b'\n', &out).count() + 1,
                format!("the gzip data is truncated or corrupt ({e}); the text stops here"),
            ));
        }
        if out.is_empty() {
            return Err(Error::parse(
                path,
                1,
                "expected data, found an empty file (gzip of 0 bytes)",
            ));
        }
        return Ok(strip_bom(out));
    }
    f.take(n.saturating_sub(got) as u64)
        .read_to_end(&mut raw)
        .map_err(|e| Error::io(path, e))?;
    decode(path, raw)
}

/// The UTF-8 byte-order mark some editors (and Excel) put at the start of a text file.
const BOM: &[u8] = b"\xEF\xBB\xBF";

/// `data` without a leading UTF-8 byte-order mark.
pub fn strip_bom(mut data: Vec<u8>) -> Vec<u8> {
    if data.starts_with(BOM) {
        data.drain(..BOM.len());
    }
    data
}

/// A whole text file (settings, map specs, landmarks) as UTF-8, byte-order mark removed.
pub fn read_text(path: &Path) -> Result<String> {
    let raw = strip_bom(std::fs::read(path).map_err(|e| Error::io(path, e))?);
    String::from_utf8(raw).map_err(|e| {
        let line =
            memchr::memchr_iter(b'\n', &e.as_bytes()[..e.utf8_error().valid_up_to()]).count() + 1;
        Error::parse(path, line, "expected UTF-8 text, found bytes that are not")
    })
}

/// Like [`load`] for bytes already in memory; `path` is only used in messages. A leading
/// UTF-8 byte-order mark is removed (after decompression).
pub fn decode(path: &Path, raw: Vec<u8>) -> Result<Vec<u8>> {
    decode_raw(path, raw).map(strip_bom)
}

/// The most a gzip file may inflate to: 4 GiB in all, and beyond 256 MiB at most
/// [`MAX_RATIO`] times its compressed size (sensor text compresses 5-20:1; a bomb 1000:1).
pub const MAX_INFLATED: usize = 4 << 30;
pub const MAX_RATIO: usize = 200;

fn max_inflated(compressed: usize) -> usize {
    (256usize << 20)
        .max(compressed.saturating_mul(MAX_RATIO))
        .min(MAX_INFLATED)
}

fn decode_raw(path: &Path, raw: Vec<u8>) -> Result<Vec<u8>> {
    if raw.is_empty() {
        return Err(Error::parse(
            path,
            1,
            "expected data, found an empty file (0 bytes)",
        ));
    }
    if raw.len() >= 2 && raw[0] == 0x1f && raw[1] == 0x8b {
        let mut out = Vec::with_capacity(raw.len() * 4);
        // MultiGzDecoder: `cat a.gz b.gz` is a valid gzip file too.
        let dec = flate2::read::MultiGzDecoder::new(&raw[..]);
        // A file is held whole: inflating is capped, so that a gzip bomb (megabytes that
        // inflate to gigabytes) is an error that says so, not an exhausted memory.
        let cap = max_inflated(raw.len());
        if let Err(e) = dec.take(cap as u64 + 1).read_to_end(&mut out) {
            let line = memchr::memchr_iter(b'\n', &out).count() + 1;
            return Err(Error::parse(
                path,
                line,
                format!("the gzip data is truncated or corrupt ({e}); the text stops here"),
            ));
        }
        if out.len() > cap {
            return Err(Error::invalid(
                path,
                format!(
                    "inflates to more than {} MB from {} kB (over {MAX_RATIO}:1, or above {} MB in all): not a recording pdr reads whole; split it",
                    cap >> 20,
                    raw.len() >> 10,
                    MAX_INFLATED >> 20
                ),
            ));
        }
        if out.is_empty() {
            return Err(Error::parse(
                path,
                1,
                "expected data, found an empty file (gzip of 0 bytes)",
            ));
        }
        Ok(out)
    } else {
        Ok(raw)
    }
}

/// Finds `name` or `name.gz` in `dir`.
pub fn find_in(dir: &Path, name: &str) -> Option<PathBuf> {
    let p = dir.join(name);
    if p.is_file() {
        return Some(p);
    }
    let gz = dir.join(format!("{name}.gz"));
    gz.is_file().then_some(gz)
}

/// The `.csv` (or `.csv.gz`) files in `dir` whose first line `header` accepts, sorted
/// (the folder layouts of the phone apps' exports).
pub fn csv_files_with_header(dir: &Path, header: impl Fn(&str) -> bool) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<_> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let n = p.to_string_lossy().to_lowercase();
            (n.ends_with(".csv") || n.ends_with(".csv.gz"))
                && load(p)
                    .ok()
                    .and_then(|d| {
                        lines(&d)
                            .next()
                            .map(|(_, l)| header(&String::from_utf8_lossy(l)))
                    })
                    .unwrap_or(false)
        })
        .collect();
    v.sort();
    v
}

/// Every CSV (`.csv`, `.csv.gz`) directly in `dir` can be read: a member that exists but
/// is empty, or gzip that is cut, is an error naming it, not a sensor silently missing
/// (sniffing with [`csv_files_with_header`] passes over such files; reading must not).
pub fn members_readable(dir: &Path) -> Result<()> {
    let rd = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut paths: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        let n = p.to_string_lossy().to_lowercase();
        if p.is_file() && (n.ends_with(".csv") || n.ends_with(".csv.gz")) {
            load(&p)?;
        }
    }
    Ok(())
}

/// The files a CSV-export reader reads at `path`: a file as it is, or the members of a
/// folder that `header` accepts, each checked readable ([`members_readable`]); none is an
/// error saying which export (`what`) was looked for.
pub fn export_files(
    path: &Path,
    header: impl Fn(&str) -> bool,
    what: &str,
) -> Result<Vec<PathBuf>> {
    let files = if path.is_dir() {
        members_readable(path)?;
        csv_files_with_header(path, header)
    } else {
        vec![path.to_path_buf()]
    };
    if files.is_empty() {
        return Err(Error::invalid(path, format!("no {what} CSV files here")));
    }
    Ok(files)
}

/// Lines of a byte buffer with 1-based numbers; `\r\n` endings are accepted.
pub fn lines(data: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    let mut start = 0usize;
    let mut n = 0usize;
    let mut ends = memchr::memchr_iter(b'\n', data);
    std::iter::from_fn(move || {
        if start >= data.len() {
            return None;
        }
        let end = ends.next().unwrap_or(data.len());
        let mut line = &data[start..end];
        start = end + 1;
        n += 1;
        if let [rest @ .., b'\r'] = line {
            line = rest;
        }
        Some((n, line))
    })
}

/// Lines from a reader, one at a time with bounded memory (the streaming readers'): the
/// line number from 1 and the line without its `\n` (and `\r`). A read error (truncated
/// gzip) is a parse error at the line it stops.
pub struct LineReader<R> {
    path: std::path::PathBuf,
    input: R,
    buf: Vec<u8>,
    n: usize,
    /// Bytes of the reader's buffer the last line took (consumed at the next call).
    pending: usize,
}

impl<R: std::io::BufRead> LineReader<R> {
    pub fn new(path: &Path, input: R) -> Self {
        LineReader {
            path: path.to_path_buf(),
            input,
            buf: Vec::with_capacity(256),
            n: 0,
            pending: 0,
        }
    }

    pub fn next_line(&mut self) -> Result<Option<(usize, &[u8])>> {
        let corrupt = |e: std::io::Error, n: usize, path: &Path| {
            Error::parse(
                path,
                n + 1,
                format!("the gzip data is truncated or corrupt ({e}); the text stops here"),
            )
        };
        self.input.consume(std::mem::take(&mut self.pending));
        // A line within the reader's buffer is handed out from it, uncopied (an in-memory
        // file is one buffer); one that runs past it is gathered in `buf`.
        let found = {
            let avail = self
                .input
                .fill_buf()
                .map_err(|e| corrupt(e, self.n, &self.path))?;
            if avail.is_empty() {
                return Ok(None);
            }
            memchr::memchr(b'\n', avail)
        };
        let line: &[u8] = if let Some(i) = found {
            self.pending = i + 1;
            // The same buffered bytes again (no read).
            &self
                .input
                .fill_buf()
                .map_err(|e| corrupt(e, self.n, &self.path))?[..i]
        } else {
            self.buf.clear();
            self.input
                .read_until(b'\n', &mut self.buf)
                .map_err(|e| corrupt(e, self.n, &self.path))?;
            match self.buf.as_slice() {
                [rest @ .., b'\n'] => rest,
                all => all,
            }
        };
        self.n += 1;
        let mut line = line;
        if let [rest @ .., b'\r'] = line {
            line = rest;
        }
        if self.n == 1 && line.starts_with(BOM) {
            line = &line[BOM.len()..];
        }
        Ok(Some((self.n, line)))
    }
}

/// A text file's lines, read as they are needed (gzip decompressed on the way): for
/// readers that stream. An empty file is an error as for [`load`].
pub fn open_lines(path: &Path) -> Result<LineReader<Box<dyn std::io::BufRead + Send>>> {
    let mut f = std::io::BufReader::with_capacity(
        1 << 16,
        std::fs::File::open(path).map_err(|e| Error::io(path, e))?,
    );
    let head = std::io::BufRead::fill_buf(&mut f).map_err(|e| Error::io(path, e))?;
    if head.is_empty() {
        return Err(Error::parse(
            path,
            1,
            "expected data, found an empty file (0 bytes)",
        ));
    }
    let input: Box<dyn std::io::BufRead + Send> = if head.starts_with(&[0x1f, 0x8b]) {
        let mut gz =
            std::io::BufReader::with_capacity(1 << 16, flate2::read::MultiGzDecoder::new(f));
        // As read whole: a gzip of nothing is an empty file (a corrupt one is told at the
        // line where its text stops).
        if std::io::BufRead::fill_buf(&mut gz).is_ok_and(|b| b.is_empty()) {
            return Err(Error::parse(
                path,
                1,
                "expected data, found an empty file (gzip of 0 bytes)",
            ));
        }
        Box::new(gz)
    } else {
        Box::new(f)
    };
    Ok(LineReader::new(path, input))
}

/// Each line of `data` split into fields in one scan for separators and newlines together
/// (fields are short: one search per field beats a line search and then a field search):
/// `f(line number from 1, the line, its fields)`. `seps` are the field separators (one or
/// two bytes, e.g. a tab, or a space and a tab); with `skip_empty` runs of separators count
/// as one and lines without fields are skipped (whitespace-separated text), else every
/// field is kept, empty or not. A `\r` before the newline is not part of the line. The
/// first error `f` returns stops the scan.
pub fn split_lines<'a>(
    data: &'a [u8],
    seps: &[u8],
    skip_empty: bool,
    mut f: impl FnMut(usize, &'a [u8], &[&'a [u8]]) -> Result<()>,
) -> Result<()> {
    let (a, b) = match *seps {
        [a] => (a, a),
        [a, b] => (a, b),
        _ => panic!("split_lines takes one or two separators"),
    };
    let mut hits = memchr::memchr3_iter(a, b, b'\n', data);
    let mut fields: Vec<&'a [u8]> = Vec::with_capacity(16);
    let (mut start, mut ln) = (0usize, 0usize);
    while start < data.len() {
        ln += 1;
        fields.clear();
        let mut from = start;
        let end = loop {
            match hits.next() {
                Some(i) if data[i] != b'\n' => {
                    if !skip_empty || i > from {
                        fields.push(&data[from..i]);
                    }
                    from = i + 1;
                }
                Some(i) => break i,
                None => break data.len(),
            }
        };
        let line_end = if end > start && data[end - 1] == b'\r' {
            end - 1
        } else {
            end
        };
        let last = &data[from.min(line_end)..line_end];
        if !skip_empty || !last.is_empty() {
            fields.push(last);
        }
        let line = &data[start..line_end];
        start = end + 1;
        if skip_empty && fields.is_empty() {
            continue;
        }
        f(ln, line, &fields)?;
    }
    Ok(())
}

/// Shortens a field for an error message.
pub fn show(field: &[u8]) -> String {
    let s = String::from_utf8_lossy(field);
    if s.chars().count() > 40 {
        format!("'{}…'", s.chars().take(40).collect::<String>())
    } else {
        format!("'{s}'")
    }
}

/// Parses a finite f64. NaN and infinities are rejected: a sensor value that is not a
/// number is a broken line, and letting it through would poison every filter after it.
#[inline]
pub fn parse_f64(path: &Path, line: usize, field: &[u8], what: &str) -> Result<f64> {
    // Most fields are plain decimals: the fast path inline, the rest out of line.
    match simple_decimal(field) {
        Some(v) => Ok(v),
        None => parse_f64_slow(path, line, field, what),
    }
}

#[cold]
#[inline(never)]
fn parse_f64_slow(path: &Path, line: usize, field: &[u8], what: &str) -> Result<f64> {
    // The bytes straight to the float (fast-float2: Lemire's algorithm, correctly
    // rounded as the standard parser, 2-3x faster and no UTF-8 check); a field it refuses
    // gets the standard parser (Unicode spaces around it) before it is an error.
    let f = field.trim_ascii();
    let v = simple_decimal(f)
        .or_else(|| fast_float2::parse::<f64, _>(f).ok())
        .or_else(|| {
            std::str::from_utf8(field)
                .ok()
                .and_then(|s| s.trim().parse::<f64>().ok())
        });
    match v {
        Some(v) if v.is_finite() => Ok(v),
        Some(_) => Err(Error::parse(
            path,
            line,
            format!("{what} must be a finite number, found {}", show(field)),
        )),
        None => Err(Error::parse(
            path,
            line,
            format!("{what} must be a number, found {}", show(field)),
        )),
    }
}

/// Parses an integer (timestamps in ns or ms must stay exact until converted).
pub fn parse_i64(path: &Path, line: usize, field: &[u8], what: &str) -> Result<i64> {
    digits(field.trim_ascii())
        .or_else(|| {
            std::str::from_utf8(field)
                .ok()
                .and_then(|s| s.trim().parse::<i64>().ok())
        })
        .ok_or_else(|| {
            Error::parse(
                path,
                line,
                format!("{what} must be an integer, found {}", show(field)),
            )
        })
}

/// A plain decimal (`-0.74057007`, `9.81`, `12`: an optional sign, at most 15 digits, at
/// most one point, no exponent) by Clinger's fast path (Clinger 1990): the digits as an
/// integer m < 10^15 < 2^53 and 10^k (k ≤ 15) are exact doubles, so one IEEE division gives
/// the correctly rounded value, the same as any correct parser. Else `None`.
#[inline]
fn simple_decimal(f: &[u8]) -> Option<f64> {
    const POW10: [f64; 16] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
    ];
    let (neg, body) = match f.first()? {
        b'-' => (true, &f[1..]),
        b'+' => (false, &f[1..]),
        _ => (false, f),
    };
    let (mut m, mut n, mut frac, mut point) = (0u64, 0usize, 0usize, false);
    for &b in body {
        let d = b.wrapping_sub(b'0');
        if d <= 9 {
            m = m * 10 + d as u64;
            n += 1;
            frac += point as usize;
            if n > 15 {
                return None;
            }
        } else if b == b'.' && !point {
            point = true;
        } else {
            return None;
        }
    }
    if n == 0 {
        return None;
    }
    let v = m as f64 / POW10[frac];
    Some(if neg { -v } else { v })
}

/// A run of 1-18 ASCII digits as an integer (cannot overflow), else `None` (the caller
/// then tries the standard parser: signs, longer numbers).
fn digits(f: &[u8]) -> Option<i64> {
    if f.is_empty() || f.len() > 18 {
        return None;
    }
    let mut v = 0i64;
    for &b in f {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v * 10 + d as i64;
    }
    Some(v)
}

/// Appends a sample after checking that time does not go backwards.
///
/// pdr's rule: within one stream timestamps must be non-decreasing. Equal timestamps
/// (duplicates) are kept; the resampler averages them. A timestamp earlier than the one
/// before is an error at that line, because silently reordering would hide a broken clock.
pub fn push_checked(
    stream: &mut Stream,
    path: &Path,
    line: usize,
    t: f64,
    values: &[f64],
) -> Result<()> {
    if let Some(&last) = stream.t.last()
        && t < last
    {
        return Err(Error::parse(
            path,
            line,
            format!(
                "{} timestamps must not decrease, found {t} s after {last} s",
                stream.kind
            ),
        ));
    }
    if let Some(why) = implausible(stream.kind, t, values) {
        return Err(Error::parse(path, line, why));
    }
    stream.push(t, values);
    Ok(())
}

/// The largest magnitude a value of each kind may have, in pdr's units: beyond it the value
/// is not a measurement (a phone's sensors saturate far below) but a broken line, and one
/// such value would poison every filter after it (a gyroscope sample of 1e308 rad/s makes
/// every later quaternion NaN). Bounds on each value column, after unit conversion.
pub fn bound(kind: SensorKind) -> (f64, &'static str) {
    use SensorKind as K;
    match kind {
        K::Accelerometer | K::AccelerometerUncalibrated | K::LinearAcceleration => (2000.0, "m/s²"),
        K::Gyroscope | K::GyroscopeUncalibrated => (100.0, "rad/s"),
        K::Magnetometer | K::MagnetometerUncalibrated => (10_000.0, "µT"),
        K::RotationVector => (10.0, "(unitless)"),
        K::Orientation => (100.0, "rad"),
        K::Pressure => (2000.0, "hPa"),
        K::StepCounter => (1e9, "steps"),
    }
}

/// Timestamps beyond this many seconds from zero are not a clock (Unix time is ~2e9 s).
pub const MAX_ABS_T: f64 = 1e12;

/// Why a sample cannot be a measurement (see [`bound`]), or `None`.
pub fn implausible(kind: SensorKind, t: f64, values: &[f64]) -> Option<String> {
    if t.is_nan() || t.abs() > MAX_ABS_T {
        return Some(format!(
            "{kind} time stamp {t} s is not a clock reading (|t| must be under {MAX_ABS_T} s)"
        ));
    }
    let (max, unit) = bound(kind);
    values
        .iter()
        .find(|v| v.is_nan() || v.abs() > max)
        .map(|v| {
            format!("{kind} value {v} {unit} is beyond any sensor (|value| at most {max} {unit})")
        })
}

/// Every sample of every stream of `rec` within [`bound`] (for readers that build streams
/// without `push_checked`); the error names the stream and the sample's time.
pub fn check_plausible(rec: &crate::recording::Recording) -> Result<()> {
    for d in &rec.devices {
        for s in &d.streams {
            for i in 0..s.len() {
                if let Some(why) = implausible(s.kind, s.t[i], s.row(i)) {
                    return Err(Error::invalid(
                        &rec.source,
                        format!("{why}, in {}'s sample at t = {} s", d.name, s.t[i]),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Appends `x` with `decimals` digits after the point, exactly as `format!("{x:.decimals$}")`
/// writes it (round half to even on the exact binary value, a `-` on negative values and
/// on −0), without its formatting machinery: scaled to an integer when that is exact
/// (away from a half, well inside f64's integers), else by `format!`. Output files of
/// sensor rates are most of a command's time spent writing.
pub fn push_fixed(out: &mut String, x: f64, decimals: usize) {
    use std::fmt::Write;
    const POW10: [f64; 10] = [1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];
    if decimals < POW10.len() && x.is_finite() {
        let scale = POW10[decimals];
        // |y − |x|·scale| ≤ ½ ulp(y) < 0.001 below 1e13: a fraction 0.01 away from ½ rounds
        // the same as the exact product.
        let y = x.abs() * scale;
        if y < 1e13 && (y.fract() - 0.5).abs() > 0.01 {
            let n = y.round() as u64;
            let p = 10u64.pow(decimals as u32);
            let mut buf = [0u8; 40];
            let mut i = buf.len();
            let mut frac = n % p;
            for _ in 0..decimals {
                i -= 1;
                buf[i] = b'0' + (frac % 10) as u8;
                frac /= 10;
            }
            if decimals > 0 {
                i -= 1;
                buf[i] = b'.';
            }
            let mut int = n / p;
            loop {
                i -= 1;
                buf[i] = b'0' + (int % 10) as u8;
                int /= 10;
                if int == 0 {
                    break;
                }
            }
            if x.is_sign_negative() {
                i -= 1;
                buf[i] = b'-';
            }
            out.push_str(std::str::from_utf8(&buf[i..]).expect("ASCII digits"));
            return;
        }
    }
    let _ = write!(out, "{x:.decimals$}");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_export_folder_gives_its_members_or_says_none_is_there() {
        let dir = tempfile::tempdir().unwrap();
        let ok = |l: &str| l.starts_with("time");
        let e = export_files(dir.path(), ok, "phyphox")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no phyphox CSV files here"), "{e}");
        std::fs::write(dir.path().join("b.csv"), "time,x\n0,1\n").unwrap();
        std::fs::write(dir.path().join("a.csv"), "time,y\n0,1\n").unwrap();
        std::fs::write(dir.path().join("notes.csv"), "other\n").unwrap();
        let names: Vec<String> = export_files(dir.path(), ok, "phyphox")
            .unwrap()
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["a.csv", "b.csv"]);
        // A member cut short (empty gzip) is an error naming it, not a sensor missing.
        std::fs::write(dir.path().join("c.csv.gz"), b"").unwrap();
        let e = export_files(dir.path(), ok, "phyphox")
            .unwrap_err()
            .to_string();
        assert!(e.contains("c.csv.gz"), "{e}");
        // A file is read as it is.
        let f = dir.path().join("b.csv");
        assert_eq!(export_files(&f, ok, "phyphox").unwrap(), [f]);
    }

    #[test]
    fn push_fixed_writes_what_format_writes() {
        let mut r = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            r ^= r << 13;
            r ^= r >> 7;
            r ^= r << 17;
            r
        };
        let mut specials = vec![
            0.0,
            -0.0,
            0.5,
            1.5,
            2.5,
            -0.5,
            0.125,
            0.0625,
            1e-9,
            -1e-9,
            0.0000005,
            0.0000015,
            123.4565,
            1e12,
            9.999_999_5,
            -9.999_999_5,
            1e15,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.30000000000000004,
            1657539922.061,
        ];
        for _ in 0..200_000 {
            let bits = next();
            let v = match bits % 4 {
                0 => f64::from_bits(next()),
                1 => (next() as i64 as f64) * 1e-12,
                2 => ((next() % 2_000_000) as f64 - 1e6) / 1e3 + 0.0005,
                _ => (next() % 100_000_000) as f64 / 1e8 - 0.5,
            };
            specials.push(v);
        }
        for v in specials {
            for d in [0usize, 1, 3, 4, 5, 6, 9, 12] {
                let mut s = String::new();
                push_fixed(&mut s, v, d);
                assert_eq!(s, format!("{v:.d$}"), "{v:e} at {d} decimals");
            }
        }
    }

    #[test]
    fn fast_number_parsing_gives_the_standard_parsers_values_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::SmallRng::seed_from_u64(7);
        let p = Path::new("x.txt");
        for i in 0..200_000 {
            // Decimals of 1-18 digits with the point anywhere (or none), signs, and some
            // exponents: both the fast path and the fallback.
            let digits = rng.random_range(1..=18);
            let mut s: String = (0..digits)
                .map(|_| char::from(b'0' + rng.random_range(0..10u8)))
                .collect();
            if rng.random_bool(0.8) {
                s.insert(rng.random_range(0..=s.len()), '.');
            }
            if rng.random_bool(0.3) {
                s.insert(0, '-');
            }
            if i % 10 == 0 {
                s.push_str(&format!("e{}", rng.random_range(-30..30)));
            }
            let want: f64 = s.parse().unwrap();
            let got = parse_f64(p, 1, s.as_bytes(), "v").unwrap();
            assert_eq!(got.to_bits(), want.to_bits(), "{s}");
        }
        for (s, want) in [("-0", -0.0f64), ("1.", 1.0), (".5", 0.5), (" 2.5\t", 2.5)] {
            let got = parse_f64(p, 1, s.as_bytes(), "v").unwrap();
            assert_eq!(got.to_bits(), want.to_bits(), "{s}");
        }
        for bad in [".", "-", "+", "1.2.3", "1,5", "", "nan", "inf", "0x10"] {
            assert!(parse_f64(p, 3, bad.as_bytes(), "v").is_err(), "{bad}");
        }
        assert_eq!(
            parse_i64(p, 1, b"1574417727123", "t").unwrap(),
            1574417727123
        );
        assert_eq!(parse_i64(p, 1, b" -42 ", "t").unwrap(), -42);
        assert!(parse_i64(p, 1, b"12a", "t").is_err());
    }

    #[test]
    fn lines_are_numbered_and_crlf_stripped() {
        let v: Vec<_> = lines(b"a\r\nb\n\nc").collect();
        assert_eq!(
            v,
            vec![
                (1, &b"a"[..]),
                (2, &b"b"[..]),
                (3, &b""[..]),
                (4, &b"c"[..])
            ]
        );
    }

    #[test]
    fn truncated_gzip_is_an_error_with_a_line() {
        use std::io::Write;
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
        for i in 0..2000 {
            writeln!(enc, "{i},1.0,2.0,3.0").unwrap();
        }
        let gz = enc.finish().unwrap();
        let cut = gz[..gz.len() / 2].to_vec();
        let err = decode(Path::new("x.csv.gz"), cut).unwrap_err().to_string();
        assert!(err.starts_with("x.csv.gz:"), "{err}");
        assert!(err.contains("truncated"), "{err}");
        // Only the trailer missing is still an error (CRC and length are checked).
        let cut = gz[..gz.len() - 4].to_vec();
        assert!(decode(Path::new("x.gz"), cut).is_err());
        let whole = decode(Path::new("x.gz"), gz).unwrap();
        assert_eq!(lines(&whole).count(), 2000);
    }

    #[test]
    fn numbers() {
        let p = Path::new("f");
        assert_eq!(
            parse_f64(p, 1, b"-2.4762287E-4", "x").unwrap(),
            -2.4762287e-4
        );
        assert!(
            parse_f64(p, 3, b"NaN", "ax")
                .unwrap_err()
                .to_string()
                .contains("f:3: ax must be a finite number, found 'NaN'")
        );
        assert!(parse_f64(p, 1, b"1.2.3", "x").is_err());
        assert_eq!(
            parse_i64(p, 1, b"1574581114351", "t").unwrap(),
            1574581114351
        );
    }
}
