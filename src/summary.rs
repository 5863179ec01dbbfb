//! What `pdr info` reports about a recording: per stream the sample count, median rate,
//! duration, largest gap and value ranges, and which ground truth the file carries.
//! The JSON keys of [`RecordingSummary`] are stable (documented in the README).

use std::collections::BTreeMap;

use serde::Serialize;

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
        let mut dts: Vec<f64> = s.t.windows(2).map(|w| w[1] - w[0]).collect();
        let duplicate_timestamps = dts.iter().filter(|&&d| d == 0.0).count();
        let largest_gap_s = dts.iter().copied().reduce(f64::max);
        dts.retain(|&d| d > 0.0);
        let rate_hz = median(&mut dts).map(|m| 1.0 / m);
        let columns = (0..s.width())
            .map(|c| {
                let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
                for r in s.data.chunks_exact(s.width()) {
                    min = min.min(r[c]);
                    max = max.max(r[c]);
                }
                ColumnRange {
                    name: s.columns[c].clone(),
                    min,
                    max,
                }
            })
            .collect();
        let t_first = s.t.first().copied().unwrap_or(f64::NAN);
        let t_last = s.t.last().copied().unwrap_or(f64::NAN);
        StreamSummary {
            sensor: s.kind.name().to_string(),
            unit: s.kind.unit().to_string(),
            samples: s.len(),
            rate_hz,
            t_first,
            t_last,
            duration_s: t_last - t_first,
            largest_gap_s,
            duplicate_timestamps,
            columns,
        }
    }
}

pub use crate::math::median;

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
            truth.push(format!("{n} waypoints"));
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
