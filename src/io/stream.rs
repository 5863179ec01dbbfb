//! Recordings read sample by sample, with memory that does not grow with the recording:
//! what the commands that can stream (`pdr steps`, `pdr track --no-map`) read.
//!
//! [`open`] reads the small parts first (metadata, notes, ground truth) into a
//! [`Recording`] without samples, then hands out the samples of the sensors asked for, row
//! by row in file order. Formats with a streaming reader: pdr's CSV and pdr's recording
//! folder (its `phone.csv`; the watch is not read). Others return `None`: read them whole
//! with [`super::read`].

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::recording::{Recording, SensorKind, Stream};

/// How long a merge waits for a silent sensor, s (a recording may lack samples for a
/// while): as the streaming tracker does.
pub const MAX_WAIT_S: f64 = 2.0;

/// One sensor sample, in pdr's units; `v[..n]` are its values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub kind: SensorKind,
    pub t: f64,
    pub v: [f64; 4],
    pub n: usize,
}

impl Sample {
    /// The first three values (a vector sensor's axes).
    pub fn xyz(&self) -> [f64; 3] {
        [self.v[0], self.v[1], self.v[2]]
    }
}

/// Where samples come from, a row (of one or several sensors) at a time.
pub trait SampleSource: Send {
    /// Appends the next row's samples to `out`; `false` at the end.
    fn next_row(&mut self, out: &mut Vec<Sample>) -> Result<bool>;
}

impl<R: std::io::BufRead + Send> SampleSource for super::csv::CsvReader<R> {
    fn next_row(&mut self, out: &mut Vec<Sample>) -> Result<bool> {
        super::csv::CsvReader::next_row(self, &mut |kind, t, v| {
            let mut s = Sample {
                kind,
                t,
                v: [0.0; 4],
                n: v.len(),
            };
            s.v[..v.len()].copy_from_slice(v);
            out.push(s);
        })
    }
}

/// What a streamed run keeps of a recording's samples: each stream's first and last (and,
/// where asked, every sample of some kinds), for the notes and summaries that name them.
pub struct Ends {
    kinds: Vec<SensorKind>,
    first: Vec<Stream>,
    last: Vec<Option<Sample>>,
    whole: Vec<SensorKind>,
}

impl Ends {
    /// For the sensors `kinds`; those in `whole` are kept sample by sample.
    pub fn new(kinds: &[SensorKind], whole: &[SensorKind]) -> Ends {
        Ends {
            kinds: kinds.to_vec(),
            first: kinds.iter().map(|&k| Stream::for_kind(k)).collect(),
            last: vec![None; kinds.len()],
            whole: whole.to_vec(),
        }
    }

    /// A sample: kept when it is its stream's first (or of a kind kept whole), else
    /// remembered as the last. `false` for a sensor not asked for.
    pub fn see(&mut self, s: &Sample) -> bool {
        let Some(i) = self.kinds.iter().position(|&k| k == s.kind) else {
            return false;
        };
        if self.first[i].is_empty() || self.whole.contains(&s.kind) {
            self.first[i].push(s.t, &s.v[..s.n]);
        } else {
            self.last[i] = Some(*s);
        }
        true
    }

    /// The streams kept so far, without the last samples (those with a sample).
    pub fn firsts(&self) -> Vec<Stream> {
        self.first
            .iter()
            .filter(|k| !k.is_empty())
            .cloned()
            .collect()
    }

    /// The streams with a sample: the first, the last and those kept whole.
    pub fn into_streams(self) -> Vec<Stream> {
        self.first
            .into_iter()
            .zip(self.last)
            .filter_map(|(mut k, l)| {
                if let Some(l) = l {
                    k.push(l.t, &l.v[..l.n]);
                }
                (!k.is_empty()).then_some(k)
            })
            .collect()
    }
}

/// A recording opened for streaming: everything but the samples, and their source.
pub struct Streamed {
    /// Metadata, notes, ground truth and the devices (without streams).
    pub rec: Recording,
    /// The sensors the source gives (of those asked for).
    pub kinds: Vec<SensorKind>,
    pub source: Box<dyn SampleSource>,
}

/// Above this size on disk, a command that would read a recording whole to smooth its
/// heading ([`crate::attitude::smooth`]) streams it instead, in bounded memory, with the
/// forward filter's heading: 64 MiB of pdr's CSV is about two hours at 100 Hz, a gigabyte
/// read whole.
pub const WHOLE_MAX_BYTES: u64 = 64 << 20;

/// Whether a command that can stream `path` should read it whole instead, to smooth its
/// heading: with `smooth_heading` (the setting), up to [`WHOLE_MAX_BYTES`] on disk.
pub fn whole_for_smoothing(path: &Path, smooth_heading: bool) -> bool {
    smooth_heading && size_on_disk(path) <= WHOLE_MAX_BYTES
}

/// The size on disk of what [`open`] would stream: the file, or a recording folder's
/// `phone.csv`; 0 when there is nothing to stream.
pub fn size_on_disk(path: &Path) -> u64 {
    let file = if path.is_dir() {
        super::text::find_in(path, "phone.csv")
    } else {
        Some(path.to_path_buf())
    };
    file.and_then(|f| std::fs::metadata(f).ok())
        .map_or(0, |m| m.len())
}

/// Opens `path` for streaming the samples of `kinds` (the others are not parsed); `None`
/// when its format has no streaming reader. With `truth` a folder's ground truth is read
/// too (a simulated walk's is a position per step: read it only when it is used).
pub fn open(
    path: &Path,
    format: Option<Format>,
    kinds: &[SensorKind],
    truth: bool,
) -> Result<Option<Streamed>> {
    if !(path.is_file() || path.is_dir()) {
        return Ok(None);
    }
    let format = match format {
        Some(f) => f,
        None => super::detect::detect(path)?,
    };
    let (csv_path, folder) = match format {
        Format::Csv => (path.to_path_buf(), false),
        Format::Folder => (
            super::text::find_in(path, "phone.csv")
                .ok_or_else(|| Error::invalid(path, "no phone.csv (or phone.csv.gz) here"))?,
            true,
        ),
        _ => return Ok(None),
    };
    let lines = super::text::open_lines(&csv_path)?;
    let (mut reader, phone) = super::csv::CsvReader::new(&csv_path, lines)?;
    reader.only(kinds);
    let rec = if folder {
        let mut rec = Recording::new(path, Format::Folder);
        rec.meta = phone.meta;
        rec.notes = phone.notes;
        rec.devices = phone.devices;
        if super::text::find_in(path, "watch.csv").is_some() {
            rec.notes
                .push("watch.csv not read (this command streams the phone alone)".into());
        }
        if truth {
            super::folder::read_truth(path, &mut rec)?;
        }
        rec
    } else {
        phone
    };
    Ok(Some(Streamed {
        kinds: reader.kinds(),
        rec,
        source: Box::new(reader),
    }))
}

/// The second device's samples of `kinds`, on its own clock, for a recording folder with a
/// `watch.csv`; `None` for other formats or without a watch.
pub fn open_watch(
    path: &Path,
    format: Option<Format>,
    kinds: &[SensorKind],
) -> Result<Option<Box<dyn SampleSource>>> {
    let format = match format {
        Some(f) => f,
        None if path.is_dir() => super::detect::detect(path)?,
        None => return Ok(None),
    };
    let Some(watch) = (format == Format::Folder)
        .then(|| super::text::find_in(path, "watch.csv"))
        .flatten()
    else {
        return Ok(None);
    };
    let (mut reader, _) = super::csv::CsvReader::new(&watch, super::text::open_lines(&watch)?)?;
    reader.only(kinds);
    Ok(Some(Box::new(reader)))
}

/// The first `secs` of each of `kinds` from `source` (each from its own first sample), as
/// streams: rows are read until every sensor is past its first `secs` or the source ends.
pub fn read_head(
    source: &mut dyn SampleSource,
    kinds: &[SensorKind],
    secs: f64,
) -> Result<Vec<crate::recording::Stream>> {
    let mut out: Vec<crate::recording::Stream> = kinds
        .iter()
        .map(|&k| crate::recording::Stream::xyz(k))
        .collect();
    let mut done = vec![false; kinds.len()];
    let mut row = Vec::new();
    while !done.iter().all(|&d| d) {
        row.clear();
        let more = source.next_row(&mut row)?;
        for s in &row {
            let Some(i) = kinds.iter().position(|&k| k == s.kind) else {
                continue;
            };
            match out[i].t.first() {
                Some(&t0) if s.t - t0 > secs => done[i] = true,
                _ => out[i].push(s.t, &s.v[..s.n.min(3)]),
            }
        }
        if !more {
            break;
        }
    }
    Ok(out)
}

/// Merges samples of several sensors that arrive roughly in time order into exact time
/// order (ties go to the sensor listed first), waiting for a sensor that has no sample
/// queued unless the others are `max_wait_s` ahead: what a batch reader's sorted streams
/// give, with bounded memory for files whose rows interleave the sensors.
#[derive(Debug)]
pub struct TimeMerge {
    kinds: Vec<SensorKind>,
    queues: Vec<std::collections::VecDeque<Sample>>,
    max_wait_s: f64,
}

impl TimeMerge {
    pub fn new(kinds: &[SensorKind], max_wait_s: f64) -> Self {
        TimeMerge {
            kinds: kinds.to_vec(),
            queues: kinds.iter().map(|_| Default::default()).collect(),
            max_wait_s,
        }
    }

    /// Queues a sample (of a sensor not listed: dropped).
    pub fn push(&mut self, s: Sample) {
        if let Some(i) = self.kinds.iter().position(|&k| k == s.kind) {
            self.queues[i].push_back(s);
        }
    }

    /// The next sample in time order, if it is known to be next; with `all` (the input has
    /// ended) whatever is left.
    pub fn pop(&mut self, all: bool) -> Option<Sample> {
        let mut best: Option<(f64, usize)> = None;
        let mut blocked = false;
        let newest = self
            .queues
            .iter()
            .filter_map(|q| q.back().map(|s| s.t))
            .fold(f64::NEG_INFINITY, f64::max);
        for (i, q) in self.queues.iter().enumerate() {
            match q.front() {
                Some(s) if best.is_none_or(|(bt, _)| s.t < bt) => best = Some((s.t, i)),
                Some(_) => {}
                None => blocked = true,
            }
        }
        let (t, i) = best?;
        if blocked && !all && newest - t < self.max_wait_s {
            return None;
        }
        self.queues[i].pop_front()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(kind: SensorKind, t: f64) -> Sample {
        Sample {
            kind,
            t,
            v: [t; 4],
            n: 3,
        }
    }

    #[test]
    fn the_merge_orders_by_time_and_ties_by_the_list() {
        use SensorKind::{Accelerometer as A, Gyroscope as G};
        let mut m = TimeMerge::new(&[G, A], 5.0);
        let mut out = Vec::new();
        // Rows give the accelerometer first; the gyroscope wins ties.
        for t in [0.0, 0.01, 0.02] {
            m.push(s(A, t));
            m.push(s(G, t));
            while let Some(x) = m.pop(false) {
                out.push((x.kind, x.t));
            }
        }
        while let Some(x) = m.pop(true) {
            out.push((x.kind, x.t));
        }
        assert_eq!(
            out,
            vec![
                (G, 0.0),
                (A, 0.0),
                (G, 0.01),
                (A, 0.01),
                (G, 0.02),
                (A, 0.02)
            ]
        );
        // A silent sensor holds the others back only up to max_wait_s.
        let mut m = TimeMerge::new(&[G, A], 1.0);
        m.push(s(A, 0.0));
        assert!(m.pop(false).is_none());
        m.push(s(A, 1.5));
        assert_eq!(m.pop(false).map(|x| x.t), Some(0.0));
    }
}
