//! Track figures over several seeds of the particle filter (`pdr eval track --seeds`).
//!
//! One seed's pooled mean on ILC site1 moves by ±0.05-0.1 m from seed to seed (seeds 1-3
//! against 4-6: smoothed 2.54 / 3.16 against 2.44 / 3.04 m mean / p75), as much as most
//! changes to the filter do; a change is only measured by the mean over seeds, with the
//! spread beside it.

use serde::Serialize;

use super::Num;
use super::track::{METHODS, Pooled};

/// Seeds from a list such as `1-6`, `1,2,5` or `1-3,7` (in that order, repeats dropped).
pub fn parse_seeds(s: &str) -> std::result::Result<Vec<u64>, String> {
    let bad = || format!("'{s}' is not a list of seeds such as 1-6 or 1,2,5");
    let mut out: Vec<u64> = Vec::new();
    for part in s.split(',').map(str::trim) {
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (a.trim(), b.trim()),
            None => (part, part),
        };
        let (a, b): (u64, u64) = (a.parse().map_err(|_| bad())?, b.parse().map_err(|_| bad())?);
        if b < a || b - a >= 1000 {
            return Err(format!(
                "'{part}' in '{s}': a range goes up, over at most 1000 seeds"
            ));
        }
        for k in a..=b {
            if !out.contains(&k) {
                out.push(k);
            }
        }
    }
    if out.is_empty() {
        return Err(bad());
    }
    Ok(out)
}

/// One statistic over seeds: its mean, sample standard deviation, and range.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    pub mean: f64,
    pub sd: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    /// NaNs (a method or group a seed did not score) are left out; all NaN when none is left.
    pub fn of(v: &[f64]) -> Spread {
        let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return Spread {
                mean: f64::NAN,
                sd: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
            };
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = if v.len() > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        Spread {
            mean,
            sd,
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// A group's mean and p75 error over seeds, for one method.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SeedFigures {
    pub mean: Spread,
    pub p75: Spread,
}

/// The pooled figures of each seed's run, and each group's over the seeds.
#[derive(Clone, Debug, Serialize)]
pub struct OverSeeds {
    pub seeds: Vec<u64>,
    /// How many of [`METHODS`] were scored.
    #[serde(skip)]
    pub methods: usize,
    /// Per seed (as `seeds`) and method: the pooled mean and p75 of every waypoint.
    #[serde(skip)]
    pub per_seed: Vec<Vec<[f64; 2]>>,
    /// Per group (the pooled table's: all, each floor, distance walked) and method.
    #[serde(skip)]
    pub groups: Vec<(String, Vec<SeedFigures>)>,
}

impl OverSeeds {
    /// `runs`: each seed with the pooled scores of its run over the same recordings.
    pub fn of(runs: &[(u64, Pooled)]) -> OverSeeds {
        let methods = runs.iter().map(|(_, p)| p.methods).max().unwrap_or(0);
        let at = |p: &Pooled, group: &str, m: usize| {
            p.groups
                .iter()
                .find(|(g, _)| g == group)
                .and_then(|(_, s)| s.get(m))
                .map_or([f64::NAN; 2], |s| [s.mean, s.p75])
        };
        // Groups in the first run's order, then any a later run adds.
        let mut names: Vec<String> = Vec::new();
        for (_, p) in runs {
            for (g, _) in &p.groups {
                if !names.contains(g) {
                    names.push(g.clone());
                }
            }
        }
        let groups = names
            .into_iter()
            .map(|g| {
                let figs = (0..methods)
                    .map(|m| {
                        let v: Vec<[f64; 2]> = runs.iter().map(|(_, p)| at(p, &g, m)).collect();
                        SeedFigures {
                            mean: Spread::of(&v.iter().map(|x| x[0]).collect::<Vec<_>>()),
                            p75: Spread::of(&v.iter().map(|x| x[1]).collect::<Vec<_>>()),
                        }
                    })
                    .collect();
                (g, figs)
            })
            .collect();
        OverSeeds {
            seeds: runs.iter().map(|(s, _)| *s).collect(),
            methods,
            per_seed: runs
                .iter()
                .map(|(_, p)| (0..methods).map(|m| at(p, "all", m)).collect())
                .collect(),
            groups,
        }
    }

    /// `{seeds, per_seed: [{seed, method: {mean, p75}}], over_seeds: {method: {group:
    /// {mean: spread, p75: spread}}}}`.
    pub fn json(&self) -> serde_json::Value {
        let key = |m: usize| METHODS[m].0;
        let per_seed: Vec<serde_json::Value> = self
            .seeds
            .iter()
            .zip(&self.per_seed)
            .map(|(s, v)| {
                let mut o = serde_json::Map::new();
                o.insert("seed".into(), (*s).into());
                for (m, [mean, p75]) in v.iter().enumerate() {
                    o.insert(
                        key(m).into(),
                        serde_json::json!({"mean": finite(*mean), "p75": finite(*p75)}),
                    );
                }
                serde_json::Value::Object(o)
            })
            .collect();
        let mut over = serde_json::Map::new();
        for m in 0..self.methods {
            let g: serde_json::Map<String, serde_json::Value> = self
                .groups
                .iter()
                .map(|(g, f)| (g.clone(), spread_json(&f[m])))
                .collect();
            over.insert(key(m).into(), serde_json::Value::Object(g));
        }
        serde_json::json!({
            "seeds": self.seeds,
            "per_seed": per_seed,
            "over_seeds": over,
        })
    }

    /// Each seed's pooled mean / p75, then every group's mean over the seeds ± their sd.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let names = &METHODS[..self.methods];
        let mut o = String::new();
        let _ = writeln!(
            o,
            "error at waypoints over {} seed(s), metres: mean / p75 pooled over every waypoint",
            self.seeds.len()
        );
        let _ = write!(o, "{:<18}", "seed");
        for (_, name) in names {
            let _ = write!(o, " | {name:<21}");
        }
        o.push('\n');
        for (s, v) in self.seeds.iter().zip(&self.per_seed) {
            let _ = write!(o, "{s:<18}");
            for [mean, p75] in v {
                let _ = write!(o, " | {:>6.2} / {:<12.2}", Num(*mean), Num(*p75));
            }
            o.push('\n');
        }
        let _ = writeln!(o, "\nmean over the seeds ± their standard deviation");
        let _ = write!(o, "{:<18}", "group");
        for (_, name) in names {
            let _ = write!(o, " | {name:<21}");
        }
        o.push('\n');
        for (g, figs) in &self.groups {
            let _ = write!(o, "{g:<18}");
            for f in figs {
                let _ = write!(
                    o,
                    " | {:>4.2}±{:<4.2} / {:>4.2}±{:<4.2}",
                    Num(f.mean.mean),
                    Num(f.mean.sd),
                    Num(f.p75.mean),
                    Num(f.p75.sd)
                );
            }
            o.push('\n');
        }
        o
    }
}

fn finite(x: f64) -> serde_json::Value {
    if x.is_finite() {
        x.into()
    } else {
        serde_json::Value::Null
    }
}

fn spread_json(f: &SeedFigures) -> serde_json::Value {
    let s = |s: &Spread| serde_json::json!({"mean": finite(s.mean), "sd": finite(s.sd), "min": finite(s.min), "max": finite(s.max)});
    serde_json::json!({"mean": s(&f.mean), "p75": s(&f.p75)})
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::Stats;

    fn pooled(all: [f64; 2], floor: Option<[f64; 2]>) -> Pooled {
        let st = |[mean, p75]: [f64; 2]| Stats {
            n: 10,
            mean,
            median: mean,
            rmse: mean,
            p75,
            p90: p75,
            max: p75,
        };
        let mut groups = vec![("all".to_string(), vec![st([9.0, 9.0]), st(all)])];
        if let Some(f) = floor {
            groups.push(("floor F1".to_string(), vec![st([9.0, 9.0]), st(f)]));
        }
        Pooled {
            methods: 2,
            groups,
            floors: Vec::new(),
            recoveries: 0,
            wall_passes: 0,
            floor_changes: 0,
            recordings_with_floor_changes: 0,
        }
    }

    #[test]
    fn seed_lists_parse_ranges_and_reject_nonsense() {
        assert_eq!(parse_seeds("1-6").unwrap(), vec![1, 2, 3, 4, 5, 6]);
        assert_eq!(parse_seeds("1, 2,5").unwrap(), vec![1, 2, 5]);
        assert_eq!(parse_seeds("1-3,2,7").unwrap(), vec![1, 2, 3, 7]);
        assert_eq!(parse_seeds("4").unwrap(), vec![4]);
        for bad in ["", "a", "3-1", "1-", "1-2000", "1;2"] {
            assert!(parse_seeds(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn figures_over_seeds_are_the_mean_and_sample_sd_of_each_seed() {
        let runs = vec![
            (1, pooled([2.0, 3.0], Some([1.0, 2.0]))),
            (2, pooled([3.0, 4.0], None)),
            (3, pooled([4.0, 8.0], Some([3.0, 4.0]))),
        ];
        let o = OverSeeds::of(&runs);
        assert_eq!(o.seeds, vec![1, 2, 3]);
        assert_eq!(o.per_seed[1], vec![[9.0, 9.0], [3.0, 4.0]]);
        let all = &o.groups[0];
        assert_eq!(all.0, "all");
        assert!((all.1[1].mean.mean - 3.0).abs() < 1e-12);
        assert!((all.1[1].mean.sd - 1.0).abs() < 1e-12);
        assert!((all.1[1].p75.mean - 5.0).abs() < 1e-12);
        assert!((all.1[1].p75.sd - 7f64.sqrt()).abs() < 1e-12);
        assert_eq!((all.1[1].p75.min, all.1[1].p75.max), (3.0, 8.0));
        // A group one seed lacks is over the seeds that have it.
        let f1 = &o.groups[1];
        assert_eq!(f1.0, "floor F1");
        assert!((f1.1[1].mean.mean - 2.0).abs() < 1e-12);
        assert_eq!(f1.1[0].mean.sd, 0.0);
        let t = o.table();
        assert!(t.contains("3.00±1.00 / 5.00±2.65"), "{t}");
        let j = o.json();
        assert_eq!(j["over_seeds"]["filter"]["all"]["mean"]["mean"], 3.0);
        assert_eq!(j["per_seed"][2]["filter"]["p75"], 8.0);
    }
}
