//! What `pdr info` reports about a recording: per stream the sample count, median rate,
//! duration, largest gap and value ranges, and which ground truth the file carries.
//! The JSON keys of [`RecordingSummary`] are stable (documented in the README).

use std::collections::BTreeMap;

use serde::Serialize;

use std::path::Path;

use crate::error::Result;
use crate::io::Format;
use crate::recording::{Recording, Stream};

#[derive(Clone, Debug, Serialize)]
pub struct RecordingSummary {
    pub path: String,
    pub name: String,
    pub format: Format,
    pub devices: Vec<DeviceSummary>,
    pub ground_truth: TruthSummary,
    pub metadata: MetaSummary,
    pub notes: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct DeviceSummary {
    pub name: String,
    pub model: Option<String>,
    pub streams: Vec<StreamSummary>,
}

#[derive(Clone, Debug, Serialize)]
pub struct StreamSummary {
    pub sensor: String,
    pub unit: String,
    pub samples: usize,
    /// 1 / median of the positive sample intervals.
    pub rate_hz: Option<f64>,
    pub t_first: f64,
    pub t_last: f64,
    pub duration_s: f64,
    pub largest_gap_s: Option<f64>,
    /// Samples whose timestamp equals the previous one.
    pub duplicate_timestamps: usize,
    pub columns: Vec<ColumnRange>,
}

#[derive(Clone, Debug, Serialize)]
pub struct ColumnRange {
    pub name: String,
    pub min: f64,
    pub max: f64,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct TruthSummary {
    pub steps: Option<usize>,
    pub waypoints: Option<usize>,
    /// The straight lines between consecutive waypoints on one floor, m, where the
    /// recording states no walked distance: the distance `pdr fit-steps` fits on then.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waypoint_lines_m: Option<f64>,
    pub orientation: Option<usize>,
    pub positions: Option<usize>,
    pub distance_m: Option<f64>,
    pub events: Option<usize>,
    /// Labelled activity segments per label, in order of first appearance.
    pub activities: Option<Vec<(String, usize)>>,
}

#[derive(Clone, Debug, Serialize)]
pub struct MetaSummary {
    pub person_height_m: Option<f64>,
    pub carrying_mode: Option<String>,
    pub extra: BTreeMap<String, String>,
}

impl StreamSummary {
    pub fn of(s: &Stream) -> StreamSummary {
        let mut st = StreamStats::new(s.kind, &s.columns);
        for (t, r) in s.rows() {
            st.push(t, r);
        }
        st.summary()
    }
}

/// A [`StreamSummary`] gathered sample by sample (nothing kept but the statistics: the
/// median interval from how often each interval came, see [`crate::math::MedianCount`]).
#[derive(Clone, Debug)]
pub struct StreamStats {
    kind: crate::recording::SensorKind,
    columns: Vec<String>,
    samples: usize,
    t_first: f64,
    last: Option<f64>,
    duplicates: usize,
    largest_gap: Option<f64>,
    intervals: crate::math::MedianCount,
    min: Vec<f64>,
    max: Vec<f64>,
}

impl StreamStats {
    pub fn new(kind: crate::recording::SensorKind, columns: &[String]) -> StreamStats {
        StreamStats {
            kind,
            columns: columns.to_vec(),
            samples: 0,
            t_first: f64::NAN,
            last: None,
            duplicates: 0,
            largest_gap: None,
            intervals: Default::default(),
            min: vec![f64::INFINITY; columns.len()],
            max: vec![f64::NEG_INFINITY; columns.len()],
        }
    }

    /// The next sample (time, one value per column).
    pub fn push(&mut self, t: f64, v: &[f64]) {
        match self.last {
            Some(p) => {
                let d = t - p;
                self.duplicates += usize::from(d == 0.0);
                self.largest_gap = Some(self.largest_gap.map_or(d, |g| g.max(d)));
                if d > 0.0 {
                    self.intervals.push(d);
                }
            }
            None => self.t_first = t,
        }
        self.last = Some(t);
        self.samples += 1;
        for (c, &x) in v.iter().enumerate().take(self.columns.len()) {
            self.min[c] = self.min[c].min(x);
            self.max[c] = self.max[c].max(x);
        }
    }

    pub fn is_empty(&self) -> bool {
        self.samples == 0
    }

    pub fn summary(&self) -> StreamSummary {
        let t_last = self.last.unwrap_or(f64::NAN);
        StreamSummary {
            sensor: self.kind.name().to_string(),
            unit: self.kind.unit().to_string(),
            samples: self.samples,
            rate_hz: self.intervals.median().map(|m| 1.0 / m),
            t_first: self.t_first,
            t_last,
            duration_s: t_last - self.t_first,
            largest_gap_s: self.largest_gap,
            duplicate_timestamps: self.duplicates,
            columns: self
                .columns
                .iter()
                .zip(self.min.iter().zip(&self.max))
                .map(|(name, (&min, &max))| ColumnRange {
                    name: name.clone(),
                    min,
                    max,
                })
                .collect(),
        }
    }
}

pub use crate::math::median;

/// One pdr CSV file's devices summarised as it streams (what [`crate::io::csv::parse`]
/// keeps: the streams with samples, in column-group order), with the rest of what it reads.
fn csv_summary(path: &Path) -> Result<(Recording, Vec<DeviceSummary>)> {
    let lines = crate::io::text::open_lines(path)?;
    let (mut reader, rec) = crate::io::csv::CsvReader::new(path, lines)?;
    let kinds = reader.kinds();
    let mut stats: Vec<StreamStats> = kinds
        .iter()
        .map(|&k| StreamStats::new(k, &Stream::for_kind(k).columns))
        .collect();
    while reader.next_row(&mut |kind, t, v| {
        let i = kinds
            .iter()
            .position(|&k| k == kind)
            .expect("a group's kind");
        stats[i].push(t, v);
    })? {}
    let streams: Vec<StreamSummary> = stats
        .iter()
        .filter(|s| !s.is_empty())
        .map(StreamStats::summary)
        .collect();
    if streams.is_empty() {
        return Err(crate::Error::invalid(path, "no samples after the header"));
    }
    // The samples are the first device's.
    let mut streams = Some(streams);
    let devices = rec
        .devices
        .iter()
        .map(|d| DeviceSummary {
            name: d.name.clone(),
            model: d.model.clone(),
            streams: streams.take().unwrap_or_default(),
        })
        .collect();
    Ok((rec, devices))
}

impl RecordingSummary {
    pub fn of(r: &Recording) -> RecordingSummary {
        let t = &r.truth;
        RecordingSummary {
            path: r.source.display().to_string(),
            name: r.name.clone(),
            format: r.format,
            devices: r
                .devices
                .iter()
                .map(|d| DeviceSummary {
                    name: d.name.clone(),
                    model: d.model.clone(),
                    streams: d.streams.iter().map(StreamSummary::of).collect(),
                })
                .collect(),
            ground_truth: TruthSummary {
                steps: t.steps.as_ref().map(Vec::len),
                waypoints: t.waypoints.as_ref().map(Vec::len),
                // Said where it is the walk of known length (no distance stated).
                waypoint_lines_m: t
                    .waypoints
                    .as_deref()
                    .filter(|_| t.distance_m.is_none())
                    .and_then(crate::steps::KnownDistance::from_waypoints)
                    .map(|k| k.distance_m),
                orientation: t.orientation.as_ref().map(Vec::len),
                positions: t
                    .orientation
                    .as_ref()
                    .map(|o| o.iter().filter(|p| p.position.is_some()).count())
                    .filter(|&n| n > 0),
                distance_m: t.distance_m,
                events: t.events.as_ref().map(Vec::len),
                activities: t.activities.as_ref().map(|a| {
                    let mut counts: Vec<(String, usize)> = Vec::new();
                    for s in a {
                        match counts.iter_mut().find(|(l, _)| *l == s.label) {
                            Some(c) => c.1 += 1,
                            None => counts.push((s.label.clone(), 1)),
                        }
                    }
                    counts
                }),
            },
            metadata: MetaSummary {
                person_height_m: r.meta.person_height_m,
                carrying_mode: r.meta.carrying_mode.clone(),
                extra: r.meta.extra.clone(),
            },
            notes: r.notes.clone(),
        }
    }

    /// [`RecordingSummary::of`] a recording read as it streams (pdr's CSV and recording
    /// folders): the statistics gathered sample by sample, nothing kept, in memory that
    /// does not grow with the recording; the same summary as read whole. `None` for a
    /// format that does not stream.
    pub fn streamed(path: &Path, format: Option<Format>) -> Result<Option<RecordingSummary>> {
        if !(path.is_file() || path.is_dir()) {
            return Ok(None);
        }
        let format = match format {
            Some(f) => f,
            None => crate::io::detect::detect(path)?,
        };
        let mut rec = match format {
            Format::Csv => Recording::new(path, Format::Csv),
            Format::Folder => Recording::new(path, Format::Folder),
            _ => return Ok(None),
        };
        let mut devices = Vec::new();
        if format == Format::Csv {
            let (r, d) = csv_summary(path)?;
            (rec.meta, rec.notes, rec.truth) = (r.meta, r.notes, r.truth);
            devices.extend(d);
        } else {
            let phone = crate::io::text::find_in(path, "phone.csv").ok_or_else(|| {
                crate::Error::invalid(path, "no phone.csv (or phone.csv.gz) here")
            })?;
            let (r, d) = csv_summary(&phone)?;
            (rec.meta, rec.notes) = (r.meta, r.notes);
            devices.extend(d.into_iter().map(|d| DeviceSummary {
                name: "phone".into(),
                ..d
            }));
            if let Some(watch) = crate::io::text::find_in(path, "watch.csv") {
                let (w, d) = csv_summary(&watch)?;
                devices.extend(d.into_iter().map(|d| DeviceSummary {
                    name: "watch".into(),
                    ..d
                }));
                rec.notes
                    .extend(w.notes.into_iter().map(|n| format!("watch: {n}")));
            }
        }
        for n in &mut rec.notes {
            if n.len() > crate::error::MAX_QUOTED {
                *n = crate::error::bounded(n);
            }
        }
        let mut s = RecordingSummary::of(&rec);
        s.devices = devices;
        if format == Format::Folder {
            let c = crate::io::folder::truth_counts(path)?;
            s.ground_truth = TruthSummary {
                steps: c.steps,
                waypoints: c.waypoints,
                distance_m: c.distance_m,
                events: c.events,
                ..Default::default()
            };
        }
        Ok(Some(s))
    }

    /// The readable table `pdr info` prints.
    pub fn to_text(&self) -> String {
        use std::fmt::Write;
        let mut o = String::new();
        let _ = writeln!(o, "{}  ({})", self.path, self.format);
        for d in &self.devices {
            let model = d
                .model
                .as_deref()
                .map(|m| format!(" — {m}"))
                .unwrap_or_default();
            let _ = writeln!(o, "  device {}{model}", d.name);
            if let Some(t0) = d.streams.iter().map(|s| s.t_first).reduce(f64::min) {
                let _ = writeln!(o, "    first sample at t = {t0:.3} s (the file's clock)");
            }
            let _ = writeln!(
                o,
                "    {:<34} {:>8} {:>8} {:>10} {:>9}  ranges",
                "stream [unit]", "samples", "rate Hz", "duration s", "max gap s"
            );
            for s in &d.streams {
                let ranges: Vec<String> = s
                    .columns
                    .iter()
                    .map(|c| format!("{} {}..{}", c.name, num(c.min), num(c.max)))
                    .collect();
                let _ = writeln!(
                    o,
                    "    {:<34} {:>8} {:>8} {:>10.2} {:>9}  {}",
                    format!("{} [{}]", s.sensor, s.unit),
                    s.samples,
                    s.rate_hz.map_or("-".into(), |r| format!("{r:.2}")),
                    s.duration_s,
                    s.largest_gap_s.map_or("-".into(), |g| format!("{g:.3}")),
                    ranges.join("  ")
                );
                if s.duplicate_timestamps > 0 {
                    let _ = writeln!(
                        o,
                        "    {:<34} {} samples repeat the previous timestamp",
                        "", s.duplicate_timestamps
                    );
                }
            }
        }
        let g = &self.ground_truth;
        let mut truth = Vec::new();
        if let Some(n) = g.steps {
            truth.push(format!("{n} step instants"));
        }
        if let Some(n) = g.waypoints {
            truth.push(match g.waypoint_lines_m {
                Some(d) => {
                    format!("{n} waypoints ({d:.1} m of straight lines between them on one floor)")
                }
                None => format!("{n} waypoints"),
            });
        }
        if let Some(n) = g.orientation {
            truth.push(format!("{n} reference orientations"));
        }
        if let Some(n) = g.positions {
            truth.push(format!("{n} reference positions"));
        }
        if let Some(d) = g.distance_m {
            truth.push(format!("walked distance {d} m"));
        }
        if let Some(n) = g.events {
            truth.push(format!("{n} events"));
        }
        if let Some(a) = &g.activities {
            let list: Vec<String> = a.iter().map(|(l, n)| format!("{n} {l}")).collect();
            truth.push(format!("activity segments ({})", list.join(", ")));
        }
        let _ = writeln!(
            o,
            "  ground truth: {}",
            if truth.is_empty() {
                "none".into()
            } else {
                truth.join(", ")
            }
        );
        let m = &self.metadata;
        let mut meta: Vec<String> = Vec::new();
        if let Some(h) = m.person_height_m {
            meta.push(format!("height {h} m"));
        }
        if let Some(c) = &m.carrying_mode {
            meta.push(format!("carried {c}"));
        }
        for (k, v) in &m.extra {
            let v = v.replace('\n', " ");
            let v: String = if v.chars().count() > 60 {
                v.chars().take(60).chain("…".chars()).collect()
            } else {
                v
            };
            meta.push(format!("{k}={v}"));
        }
        if !meta.is_empty() {
            let _ = writeln!(o, "  metadata:");
            for m in meta {
                let _ = writeln!(o, "    {m}");
            }
        }
        for n in &self.notes {
            let _ = writeln!(o, "  note: {n}");
        }
        o
    }
}

/// Compact number formatting for ranges.
fn num(v: f64) -> String {
    if v == 0.0 || (v.abs() >= 0.01 && v.abs() < 1e5) {
        format!("{v:.2}")
    } else {
        format!("{v:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::SensorKind;

    #[test]
    fn stream_statistics() {
        let mut s = Stream::new(SensorKind::Pressure, &["p"]);
        for (t, v) in [
            (0.0, 1.0),
            (0.01, 3.0),
            (0.01, 2.0),
            (0.02, -1.0),
            (0.12, 0.0),
        ] {
            s.push(t, &[v]);
        }
        let m = StreamSummary::of(&s);
        assert_eq!(m.samples, 5);
        assert_eq!(m.duplicate_timestamps, 1);
        assert!((m.rate_hz.unwrap() - 100.0).abs() < 1e-9);
        assert!((m.largest_gap_s.unwrap() - 0.1).abs() < 1e-12);
        assert_eq!((m.columns[0].min, m.columns[0].max), (-1.0, 3.0));
        assert!((m.duration_s - 0.12).abs() < 1e-12);
    }

    #[test]
    fn medians() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&mut []), None);
    }
}
