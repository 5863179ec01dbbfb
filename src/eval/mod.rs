//! Evaluation against ground truth: metrics only, no I/O.

pub mod attitude;
pub mod batch;
pub mod distance;
pub mod events;
pub mod explain;
pub mod heading;
pub mod seeds;
pub mod steps;
pub mod track;

use std::collections::BTreeMap;

use serde::Serialize;

/// A batch evaluation's rows as CSV (`--csv FILE`): one row per recording, its JSON object
/// flattened (nested keys joined by `_`; arrays left out), columns in first-seen order.
pub fn rows_csv<T: serde::Serialize>(rows: &[T]) -> String {
    fn flat(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, v) in m {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}_{k}")
                    };
                    flat(&key, v, out);
                }
            }
            serde_json::Value::Array(_) => {}
            serde_json::Value::Null => out.push((prefix.to_string(), String::new())),
            serde_json::Value::String(s) => out.push((prefix.to_string(), s.replace(',', ";"))),
            other => out.push((prefix.to_string(), other.to_string())),
        }
    }
    let flats: Vec<Vec<(String, String)>> = rows
        .iter()
        .map(|r| {
            let mut out = Vec::new();
            flat(
                "",
                &serde_json::to_value(r).unwrap_or(serde_json::Value::Null),
                &mut out,
            );
            out
        })
        .collect();
    let mut cols: Vec<String> = Vec::new();
    for f in &flats {
        for (k, _) in f {
            if !cols.contains(k) {
                cols.push(k.clone());
            }
        }
    }
    let mut text = cols.join(",") + "\n";
    for f in &flats {
        let line: Vec<&str> = cols
            .iter()
            .map(|c| {
                f.iter()
                    .find(|(k, _)| k == c)
                    .map(|(_, v)| v.as_str())
                    .unwrap_or("")
            })
            .collect();
        text.push_str(&line.join(","));
        text.push('\n');
    }
    text
}

/// Rows grouped by carrying mode (`unknown` where a recording does not say), in name order.
pub fn by_carrying_mode<T>(
    rows: &[T],
    mode: impl Fn(&T) -> Option<&str>,
) -> BTreeMap<String, Vec<&T>> {
    let mut out: BTreeMap<String, Vec<&T>> = BTreeMap::new();
    for r in rows {
        out.entry(mode(r).unwrap_or("unknown").to_string())
            .or_default()
            .push(r);
    }
    out
}

/// The statistics every evaluation prints (as the evo tool does). Of no values, `n` is 0
/// and every statistic NaN (`null` in JSON, `-` in tables): never a made-up 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stats {
    pub n: usize,
    pub mean: f64,
    pub median: f64,
    pub rmse: f64,
    pub p75: f64,
    pub p90: f64,
    pub max: f64,
}

impl Default for Stats {
    fn default() -> Self {
        Stats::empty()
    }
}

impl Stats {
    /// The statistics of nothing: n = 0, every value NaN.
    pub fn empty() -> Stats {
        Stats {
            n: 0,
            mean: f64::NAN,
            median: f64::NAN,
            rmse: f64::NAN,
            p75: f64::NAN,
            p90: f64::NAN,
            max: f64::NAN,
        }
    }

    /// Statistics of `v` (NaNs are ignored). Percentiles interpolate linearly.
    pub fn of(v: &[f64]) -> Stats {
        Self::of_owned(v.iter().copied().filter(|x| !x.is_nan()).collect())
    }

    /// [`Stats::of`] sorting `s` in place (no copy of a long list).
    pub fn of_owned(mut s: Vec<f64>) -> Stats {
        s.retain(|x| !x.is_nan());
        if s.is_empty() {
            return Stats::empty();
        }
        s.sort_by(f64::total_cmp);
        let n = s.len();
        let pct = |p: f64| {
            let r = p * (n - 1) as f64;
            let (i, f) = (r.floor() as usize, r - r.floor());
            if i + 1 < n {
                s[i] * (1.0 - f) + s[i + 1] * f
            } else {
                s[i]
            }
        };
        Stats {
            n,
            mean: s.iter().sum::<f64>() / n as f64,
            median: pct(0.5),
            rmse: (s.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt(),
            p75: pct(0.75),
            p90: pct(0.9),
            max: s[n - 1],
        }
    }
}

/// A number for a table: `-` when it is not finite (a statistic of no data), else the
/// number with the caller's width and precision.
#[derive(Clone, Copy, Debug)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0.is_finite() {
            std::fmt::Display::fmt(&self.0, f)
        } else {
            f.pad("-")
        }
    }
}

/// The mean of `v`, NaN when empty.
pub fn mean(v: impl IntoIterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x;
        n += 1;
    }
    if n == 0 { f64::NAN } else { s / n as f64 }
}

#[cfg(test)]
mod tests {
    #[test]
    fn no_data_is_null_and_dash_never_zero() {
        let s = Stats::of(&[]);
        assert_eq!(s.n, 0);
        let v = serde_json::to_value(s).unwrap();
        assert!(v["mean"].is_null() && v["p75"].is_null(), "{v}");
        assert_eq!(
            format!("{:>6.2}|{:.1}", Num(s.mean), Num(2.25)),
            "     -|2.2"
        );
        assert!(mean([]).is_nan());
        assert_eq!(mean([1.0, 2.0]), 1.5);
    }

    use super::*;

    #[test]
    fn known_statistics() {
        let s = Stats::of(&[1.0, 2.0, 3.0, 4.0, f64::NAN]);
        assert_eq!(s.n, 4);
        assert_eq!(s.mean, 2.5);
        assert_eq!(s.median, 2.5);
        assert!((s.rmse - 7.5f64.sqrt()).abs() < 1e-12);
        assert!((s.p75 - 3.25).abs() < 1e-12);
        assert!((s.p90 - 3.7).abs() < 1e-12);
        assert_eq!(s.max, 4.0);
    }
}
