//! `pdr eval track REC...`: the trajectories against the recordings' waypoints, pooled.

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::eval::explain::{WalkWhy, breakdown, breakdown_table, explain_run, scale_hint};
use pdr::eval::seeds::OverSeeds;
use pdr::eval::track::{RecordingScore, pool, score_run, waypoints_of};
use pdr::pipeline::{self, MapCache, TrackJob};

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr eval track tests/fixtures/ilc/site1 --map auto\n  pdr eval track tests/fixtures/ilc/site1 --no-map --csv per-recording.csv\n\n\
Errors at every ground-truth waypoint after the first (the estimate interpolated linearly at \
the waypoint's time), pooled over recordings and per floor, and by distance walked (along the \
waypoint polyline) 0–20 m, 20–50 m, > 50 m.\n\n\
--explain DIR takes each error apart (docs/evaluation.md): along and across the true direction \
of travel, the steps' heading against it, the distance walked against the polyline, and flags \
(missed_turn, phantom_turn, wall_pass, reseed, cloud_spread); it writes DIR/NAME.json and \
DIR/NAME.svg per recording and prints the pooled breakdown: the p75 with only the along- or \
cross-track part, and what the worst quarter of the waypoints is blamed on.\n\n\
--seeds 1-6 runs everything once per seed of the particle filter and prints each seed's pooled \
mean / p75 and every group's mean over the seeds ± their standard deviation: one seed's figures \
move by ±0.05-0.1 m on ILC site1, as much as most changes do, so compare changes over seeds."
)]
pub struct EvalArgs {
    /// Recordings with waypoints, or folders to search.
    #[arg(required = true, value_name = "REC")]
    pub paths: Vec<PathBuf>,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: crate::track_opts::TrackOpts,
    /// Print JSON instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Draw the pooled error CDF of each method (SHS, filter, smoothed) to SVG.
    #[arg(long, value_name = "FILE.svg", value_parser = crate::svg_path)]
    pub plot_cdf: Option<PathBuf>,
    /// Parallel jobs (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub jobs: Option<usize>,
    /// Also write one CSV row per recording (name, floor, n, and mean/median/p75/p90/max
    /// per method) to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Draw each recording's trajectories (filter, SHS) and waypoints on its floor plan,
    /// one SVG per recording in this folder (created if missing; needs --map).
    #[arg(long, value_name = "DIR", requires = "map")]
    pub plot_dir: Option<PathBuf>,
    /// Take each waypoint's error apart (along/cross track, heading, scale, events): one
    /// JSON and one SVG per recording in this folder (created if missing), and the pooled
    /// breakdown after the tables (in the JSON with --json).
    #[arg(long, value_name = "DIR")]
    pub explain: Option<PathBuf>,
    /// Run once per seed of the particle filter (a list: `1-6`, `1,2,5`) and print the
    /// figures over the seeds instead of one run's tables.
    #[arg(long, value_name = "LIST", value_parser = seed_list,
          conflicts_with_all = ["seed", "explain", "plot_dir", "csv", "plot_cdf"])]
    pub seeds: Option<SeedList>,
}

/// `--seeds`: one value holding the list (clap would take a `Vec` for repeated values).
#[derive(Clone, Debug)]
pub struct SeedList(pub Vec<u64>);

fn seed_list(s: &str) -> Result<SeedList, String> {
    pdr::eval::seeds::parse_seeds(s).map(SeedList)
}

pub fn eval(a: EvalArgs) -> u8 {
    match go(&a) {
        Ok(code) => code,
        Err(e) => {
            crate::common::print_error(&e);
            2
        }
    }
}

type Scored = (
    Vec<RecordingScore>,
    Vec<Vec<WalkWhy>>,
    Vec<(PathBuf, pdr::Error)>,
);

/// Every recording through `job`, in parallel: the scores, the explanations (with
/// --explain) and the recordings that failed.
fn run_all(a: &EvalArgs, job: &TrackJob, paths: &[PathBuf], maps: &MapCache) -> Scored {
    let results: Vec<pdr::Result<(RecordingScore, Vec<WalkWhy>)>> = paths
        .par_iter()
        .progress_with(crate::batch::progress(paths.len(), "recordings"))
        .map(|p| {
            let rec = crate::common::read(p, a.format.0)?;
            waypoints_of(&rec)?;
            let (map, building) = a.opts.place(&rec, maps)?;
            let run = pipeline::track_in(&rec, job, map.clone(), building)?;
            for w in &run.warnings {
                eprintln!("warning: {w}");
            }
            if let (Some(dir), Some(m)) = (&a.plot_dir, &map) {
                let out = dir.join(format!("{}.svg", rec.name));
                pdr::report::plot_run(&out, &rec, Some(m), &run)?;
            }
            let why = match &a.explain {
                Some(dir) => {
                    let why = explain_run(&rec, &run)?;
                    let json = dir.join(format!("{}.json", rec.name));
                    let text = serde_json::to_string_pretty(&why).expect("json");
                    std::fs::write(&json, text).map_err(|e| pdr::Error::io(&json, e))?;
                    if let Some(best) = why.last() {
                        pdr::report::plot_explain(&dir.join(format!("{}.svg", rec.name)), best)?;
                    }
                    why
                }
                None => Vec::new(),
            };
            Ok((score_run(&rec, &run)?, why))
        })
        .collect();
    let (both, failures) = crate::batch::partition(paths, results);
    let (rows, whys) = both.into_iter().unzip();
    (rows, whys, failures)
}

fn go(a: &EvalArgs) -> pdr::Result<u8> {
    let mut job = a.opts.job(pdr::filter::Smoothing::All)?;
    let paths = pdr::io::find_recordings(&a.paths)?;
    if !job.events.per_recording() && a.opts.events.is_some() && paths.len() != 1 {
        return Err(pdr::Error::Settings(
            "--events FILE belongs to one recording: give exactly one with it (or --events detect|truth)".into(),
        ));
    }
    for dir in [&a.plot_dir, &a.explain].into_iter().flatten() {
        std::fs::create_dir_all(dir).map_err(|e| pdr::Error::io(dir, e))?;
    }
    let maps = MapCache::default();
    if let Some(SeedList(seeds)) = &a.seeds {
        let mut runs = Vec::with_capacity(seeds.len());
        let mut code = 0;
        let mut reported: Option<Vec<PathBuf>> = None;
        for &seed in seeds {
            job.options.settings.filter.seed = seed;
            eprintln!("seed {seed}:");
            let (rows, _, failures) = run_all(a, &job, &paths, &maps);
            // The same recordings fail or lack truth under every seed: say so once, and
            // again only for a seed whose failures differ.
            let failed: Vec<PathBuf> = failures.iter().map(|(p, _)| p.clone()).collect();
            if reported.as_ref() != Some(&failed) {
                code = code.max(crate::batch::batch_code(&failures, paths.len()));
                reported = Some(failed);
            }
            if rows.is_empty() {
                return Ok(code);
            }
            runs.push((seed, pool(&rows)));
        }
        let over = OverSeeds::of(&runs);
        if a.json {
            println!(
                "{}",
                serde_json::to_string_pretty(&over.json()).expect("json")
            );
        } else {
            print!("{}", over.table());
        }
        return Ok(code);
    }
    let (rows, whys, failures) = run_all(a, &job, &paths, &maps);
    let explained = a.explain.as_ref().map(|_| breakdown(&whys));
    let pooled = pool(&rows);
    if let Some(out) = &a.plot_cdf {
        let title = format!(
            "position error CDF, {} recording(s), {} waypoints",
            rows.len(),
            pooled.n()
        );
        pdr::report::plot_error_cdf(out, &title, &pooled.curves(&rows))?;
        eprintln!("plot written to {}", out.display());
    }
    if let Some(out) = &a.csv {
        std::fs::write(out, pooled.rows_csv(&rows)).map_err(|e| pdr::Error::io(out, e))?;
    }
    if a.json {
        let mut v =
            pdr::eval::track::report_json(&rows, &pdr::eval::batch::Failure::all(&failures));
        if let Some(b) = &explained {
            v["explain"] = serde_json::to_value(b).expect("json");
        }
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        print!("{}", pooled.table(&rows));
        if let Some(b) = &explained {
            print!("\n{}", breakdown_table(b));
        }
    }
    // Only without a map: with one, the filter trims the scale against the walls itself
    // (a shorter K cost ILC site1's filter, docs/commands.md `fit-steps`).
    if let Some(h) = explained
        .as_deref()
        .filter(|_| a.opts.no_map)
        .and_then(scale_hint)
    {
        eprintln!("{h}");
    }
    Ok(crate::batch::batch_code(&failures, paths.len()))
}
