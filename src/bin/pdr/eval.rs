//! `pdr eval steps|distance|attitude REC...`: accuracy against the recordings' ground truth.

use std::collections::BTreeMap;
use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::eval::{Num, Stats, distance, steps as step_eval};
use pdr::steps::{DetectorSettings, Profile, detect_steps};

#[derive(clap::Subcommand)]
pub enum EvalCommand {
    /// Step detection against ground-truth step instants (e.g. the Oxford data).
    Steps(StepsArgs),
    /// Walked distance (sum of step lengths from a profile) against the true distance
    /// (e.g. the SLE walks).
    Distance(DistanceArgs),
    /// Attitude against a reference orientation (e.g. the motion capture of the attitude
    /// data), pdr's filter and the phone's rotation vector side by side.
    Attitude(AttitudeArgs),
    /// Step headings (walking direction per step) against the reference trajectory's
    /// direction of motion (e.g. the motion capture of the attitude data).
    Headings(HeadingsArgs),
    /// Trajectories against ground-truth waypoints (e.g. the ILC traces).
    Track(Box<crate::eval_track::EvalArgs>),
    /// Detected events against the true ones (e.g. simulated walks).
    Events(crate::events::EvalArgs),
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr calibrate tests/fixtures/attitude/calib_mag_Nexus5_d1 --sensor mag -o mag.toml\n  pdr eval headings tests/fixtures/attitude --declination 1.47 --calib mag.toml\n\n\
Steps from the default detector, the attitude from the filter, one heading per step (--method: \
axis = the phone's top edge, pca = the principal axis of the horizontal acceleration over the \
last stride with the sign from the gait, auto = axis when the phone is held in front, pca \
otherwise). The reference is the azimuth of the reference trajectory's displacement over ±0.5 s \
around the step, where it moves faster than 0.3 m/s and has no gap."
)]
pub struct HeadingsArgs {
    /// Recordings with a reference trajectory (positions), or folders to search.
    #[arg(required = true, value_name = "REC")]
    pub paths: Vec<PathBuf>,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: crate::attitude::AttitudeOpts,
    #[command(flatten)]
    pub north: crate::attitude::North,
    /// Step heading method: auto, axis or pca.
    #[arg(long, default_value = "auto", value_name = "METHOD")]
    pub heading_method: pdr::steps::heading::HeadingMethod,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write one CSV row per recording (its JSON fields, flattened) to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Parallel jobs (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub jobs: Option<usize>,
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr eval attitude tests/fixtures/attitude --declination 1.47\n  pdr calibrate tests/fixtures/attitude/calib_mag_Nexus5_d1 --sensor mag -o mag.toml\n  pdr eval attitude tests/fixtures/attitude --calib mag.toml --plot yaw.svg\n\n\
Per recording and frame of the reference (slerp of the estimate, no extrapolation, no \
interpolation across gaps, the first --skip seconds of the common interval left out): the \
total angle error 2·acos|<q_est, q_ref>| and the heading error (the twist about Up of \
q_est·q_ref⁻¹), mean, median and p90 in degrees; the same for the phone's rotation vector \
when the recording has one. The summary averages the recordings' means."
)]
pub struct AttitudeArgs {
    /// Recordings, or folders to search for recordings.
    #[arg(required = true, value_name = "REC")]
    pub paths: Vec<PathBuf>,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub opts: crate::attitude::AttitudeOpts,
    /// The reference orientation (t,qw,qx,qy,qz CSV) when the recording has none.
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// North for pdr's estimate and the rotation vector, when the reference is relative to
    /// true north: --declination DEG, or --lat/--lon/--date (World Magnetic Model).
    #[command(flatten)]
    pub north: crate::attitude::North,
    /// Seconds left out at the start (filters converge).
    #[arg(long, default_value_t = 5.0, value_name = "S", value_parser = crate::non_negative)]
    pub skip: f64,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Draw the heading of pdr, the rotation vector and the reference over time for the
    /// first recording to this SVG file.
    #[arg(long, value_name = "FILE.svg", value_parser = crate::svg_path)]
    pub plot: Option<PathBuf>,
    /// Parallel jobs (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub jobs: Option<usize>,
    /// Also write one CSV row per recording (its JSON fields, flattened) to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct Common {
    /// Recordings, or folders to search for recordings.
    #[arg(required = true, value_name = "REC")]
    pub paths: Vec<PathBuf>,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub step: crate::common::StepOpts,
    /// Print JSON instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Parallel jobs (default: all cores).
    #[arg(long, value_name = "N", value_parser = crate::count)]
    pub jobs: Option<usize>,
    /// Also write one CSV row per recording (its JSON fields, flattened) to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr eval steps tests/fixtures/oxford-steps\n  pdr eval steps tests/fixtures/oxford-steps --step-preset thesis --json\n\n\
Per recording: true and detected counts, signed count error (%), and one-to-one matching of \
detected to true instants within --tolerance (greedy, nearest first): precision, recall, F1. \
Summary: mean and median absolute count error over recordings, the worst one, pooled F1, and \
the same per carrying mode."
)]
pub struct StepsArgs {
    #[command(flatten)]
    pub common: Common,
    /// Matching tolerance, seconds.
    #[arg(long, default_value_t = 0.2, value_parser = crate::positive)]
    pub tolerance: f64,
    /// Drop true steps closer than this to the previous one (foot-switch bounce), seconds;
    /// 0 evaluates against the truth as recorded.
    #[arg(long, default_value_t = 0.0, value_name = "S", value_parser = crate::non_negative)]
    pub truth_debounce: f64,
    /// Draw the detector's stages for one recording (the first, or --plot-recording) with
    /// detected and true steps to this SVG file (like thesis Fig. 3-1).
    #[arg(long, value_name = "FILE.svg", value_parser = crate::svg_path)]
    pub plot: Option<PathBuf>,
    /// Which recording to plot: the first whose name contains this text.
    #[arg(long, value_name = "TEXT", requires = "plot")]
    pub plot_recording: Option<String>,
    /// Plot window START:END in seconds since the recording's start (default: 12 s from
    /// 2 s before the first true or detected step).
    #[arg(long, value_name = "START:END", requires = "plot")]
    pub plot_window: Option<String>,
}

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr simulate -o walk && pdr simulate --seed 2 -o walk2\n  pdr fit-steps walk --model tian -o tian.toml\n  pdr eval distance walk2 --profile tian.toml"
)]
pub struct DistanceArgs {
    #[command(flatten)]
    pub common: Common,
    /// The step-length profile (from `pdr fit-steps`).
    #[arg(long, required = true, value_name = "FILE")]
    pub profile: PathBuf,
    /// Ignore per-person constants in the profile and use the global K.
    #[arg(long)]
    pub global_k: bool,
}

pub fn run(c: EvalCommand) -> u8 {
    let jobs = match &c {
        EvalCommand::Steps(a) => a.common.jobs,
        EvalCommand::Distance(a) => a.common.jobs,
        EvalCommand::Attitude(a) => a.jobs,
        EvalCommand::Headings(a) => a.jobs,
        EvalCommand::Track(a) => a.jobs,
        EvalCommand::Events(a) => a.jobs,
    };
    if let Some(j) = jobs {
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(j.max(1))
            .build_global();
    }
    match c {
        EvalCommand::Steps(a) => steps(a),
        EvalCommand::Distance(a) => dist(a),
        EvalCommand::Attitude(a) => crate::eval_attitude::run(a),
        EvalCommand::Headings(a) => crate::eval_attitude::headings(a),
        EvalCommand::Track(a) => crate::eval_track::eval(*a),
        EvalCommand::Events(a) => crate::events::eval(a),
    }
}

fn settings_or_exit(c: &Common) -> Result<DetectorSettings, u8> {
    c.step.load().map_err(|e| {
        eprintln!("{e}");
        2
    })
}

#[derive(serde::Serialize)]
struct StepRow {
    name: String,
    path: String,
    carrying_mode: Option<String>,
    #[serde(flatten)]
    score: step_eval::StepScore,
}

#[derive(serde::Serialize)]
struct StepGroup {
    recordings: usize,
    abs_count_error_pct: Stats,
    mean_signed_count_error_pct: f64,
    worst: Option<String>,
    pooled_f1: f64,
}

fn group(rows: &[&StepRow]) -> StepGroup {
    let abs: Vec<f64> = rows.iter().map(|r| r.score.count_error_pct.abs()).collect();
    let worst = rows
        .iter()
        .max_by(|a, b| {
            a.score
                .count_error_pct
                .abs()
                .total_cmp(&b.score.count_error_pct.abs())
        })
        .map(|r| r.name.clone());
    let scores: Vec<_> = rows.iter().map(|r| r.score).collect();
    StepGroup {
        recordings: rows.len(),
        abs_count_error_pct: Stats::of(&abs),
        mean_signed_count_error_pct: pdr::eval::mean(rows.iter().map(|r| r.score.count_error_pct)),
        worst,
        pooled_f1: step_eval::pooled_f1(&scores),
    }
}

fn steps(a: StepsArgs) -> u8 {
    let settings = match settings_or_exit(&a.common) {
        Ok(s) => s,
        Err(c) => return c,
    };
    let paths = match crate::common::expand(&a.common.paths) {
        Ok(p) => p,
        Err(c) => return c,
    };
    let results: Vec<Result<StepRow, pdr::Error>> = paths
        .par_iter()
        .progress_with(crate::common::progress(paths.len(), "recordings"))
        .map(|p| {
            let rec = pdr::io::read(p, a.common.format.0)?;
            let truth = rec.truth.steps.as_deref().ok_or_else(|| {
                pdr::Error::no_truth(p, "has no ground-truth steps to evaluate against")
            })?;
            let truth = step_eval::debounce(truth, a.truth_debounce);
            let det: Vec<f64> = detect_steps(&rec, &settings)?.iter().map(|s| s.t).collect();
            Ok(StepRow {
                name: rec.name.clone(),
                path: p.display().to_string(),
                carrying_mode: rec.meta.carrying_mode.clone(),
                score: step_eval::score(&det, &truth, a.tolerance),
            })
        })
        .collect();
    let (rows, failures) = crate::common::partition(&paths, results);
    if let Err(e) = crate::common::write_rows_csv(a.common.csv.as_deref(), &rows) {
        eprintln!("{e}");
        return 2;
    }
    if let Some(out) = &a.plot {
        let pick = rows.iter().find(|r| {
            a.plot_recording
                .as_deref()
                .is_none_or(|n| r.name.contains(n))
        });
        let res = match pick {
            Some(r) => plot(&a, &settings, r, out),
            None => Err(pdr::Error::Settings(
                "--plot-recording matches no evaluated recording".into(),
            )),
        };
        if let Err(e) = res {
            eprintln!("{e}");
            return 2;
        }
    }
    let all: Vec<&StepRow> = rows.iter().collect();
    let mut by_mode: BTreeMap<String, Vec<&StepRow>> = BTreeMap::new();
    for r in &rows {
        by_mode
            .entry(r.carrying_mode.clone().unwrap_or_else(|| "unknown".into()))
            .or_default()
            .push(r);
    }
    if a.common.json {
        let v = serde_json::json!({
            "preset": a.common.step.preset_name(),
            "tolerance_s": a.tolerance,
            "truth_debounce_s": a.truth_debounce,
            "settings": settings,
            "recordings": rows,
            "summary": group(&all),
            "per_carrying_mode": by_mode.iter().map(|(k, v)| (k.clone(), group(v))).collect::<BTreeMap<_, _>>(),
            "failed": crate::common::failures_json(&failures),
            "skipped": crate::common::skipped_json(&failures),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!(
            "{:<36} {:<13} {:>6} {:>8} {:>8} {:>6} {:>6} {:>6}",
            "recording", "mode", "true", "detected", "error %", "P", "R", "F1"
        );
        for r in &rows {
            let s = &r.score;
            println!(
                "{:<36} {:<13} {:>6} {:>8} {:>8.2} {:>6.3} {:>6.3} {:>6.3}",
                r.name,
                r.carrying_mode.as_deref().unwrap_or("-"),
                s.truth,
                s.detected,
                s.count_error_pct,
                s.precision,
                s.recall,
                s.f1
            );
        }
        let print_group = |label: &str, g: &StepGroup| {
            println!(
                "{:<24} {:>3} rec  |count error| mean {:>5.2} %  median {:>5.2} %  max {:>6.2} %  signed mean {:>+6.2} %  pooled F1 {:.3}",
                label,
                g.recordings,
                Num(g.abs_count_error_pct.mean),
                Num(g.abs_count_error_pct.median),
                Num(g.abs_count_error_pct.max),
                Num(g.mean_signed_count_error_pct),
                Num(g.pooled_f1)
            );
        };
        println!(
            "\npreset {}, tolerance ±{} s{}",
            a.common.step.preset_name(),
            a.tolerance,
            if a.truth_debounce > 0.0 {
                format!(", truth debounced at {} s", a.truth_debounce)
            } else {
                String::new()
            }
        );
        print_group("all", &group(&all));
        for (m, v) in &by_mode {
            print_group(m, &group(v));
        }
        if let Some(w) = group(&all).worst {
            println!("worst: {w}");
        }
    }
    crate::common::batch_code(&failures, paths.len())
}

fn plot(
    a: &StepsArgs,
    settings: &DetectorSettings,
    row: &StepRow,
    out: &std::path::Path,
) -> pdr::Result<()> {
    let rec = pdr::io::read(std::path::Path::new(&row.path), a.common.format.0)?;
    let acc = rec.require(pdr::SensorKind::Accelerometer)?;
    let mut d = pdr::steps::StepDetector::new(settings.clone())?.with_trace();
    let mut steps = Vec::new();
    for i in 0..acc.len() {
        let r = acc.row(i);
        d.push(acc.t[i], [r[0], r[1], r[2]], &mut steps);
    }
    d.finish(&mut steps);
    let trace = d.take_trace().expect("trace was requested");
    let det: Vec<f64> = steps.iter().map(|s| s.t).collect();
    let truth = rec
        .truth
        .steps
        .as_deref()
        .map(|t| step_eval::debounce(t, a.truth_debounce));
    let origin = acc.t[0];
    let window = match &a.plot_window {
        Some(w) => {
            let (s, e) = crate::common::parse_window(w, "--plot-window")?;
            (origin + s, origin + e)
        }
        None => {
            let first = truth
                .as_ref()
                .and_then(|t| t.first().copied())
                .or(det.first().copied())
                .unwrap_or(origin);
            let s = (first - 2.0).max(origin);
            (s, s + 12.0)
        }
    };
    let title = format!(
        "{} — preset {} ({} detected, {} true)",
        row.name,
        a.common.step.preset_name(),
        row.score.detected,
        row.score.truth
    );
    pdr::report::plot_step_stages(out, &title, &trace, &det, truth.as_deref(), window, origin)?;
    eprintln!("plot written to {}", out.display());
    Ok(())
}

#[derive(serde::Serialize)]
struct DistRow {
    name: String,
    path: String,
    carrying_mode: Option<String>,
    person: Option<String>,
    steps: usize,
    #[serde(flatten)]
    score: distance::DistanceScore,
}

fn dist(a: DistanceArgs) -> u8 {
    let settings = match settings_or_exit(&a.common) {
        Ok(s) => s,
        Err(c) => return c,
    };
    let profile = match Profile::load(&a.profile) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    let paths = match crate::common::expand(&a.common.paths) {
        Ok(p) => p,
        Err(c) => return c,
    };
    let results: Vec<Result<DistRow, pdr::Error>> = paths
        .par_iter()
        .progress_with(crate::common::progress(paths.len(), "recordings"))
        .map(|p| {
            let rec = pdr::io::read(p, a.common.format.0)?;
            let truth = rec.truth.distance_m.ok_or_else(|| {
                pdr::Error::no_truth(p, "has no true walked distance to evaluate against")
            })?;
            let mut st = detect_steps(&rec, &settings)?;
            let person = rec.meta.extra.get("person").cloned();
            let who = if a.global_k { None } else { person.as_deref() };
            profile
                .apply(&mut st, rec.meta.person_height_m, who)
                .map_err(|e| match e {
                    pdr::Error::Settings(m) => pdr::Error::invalid(p, m),
                    e => e,
                })?;
            let est: f64 = st.iter().filter_map(|s| s.length_m).sum();
            Ok(DistRow {
                name: rec.name.clone(),
                path: p.display().to_string(),
                carrying_mode: rec.meta.carrying_mode.clone(),
                person,
                steps: st.len(),
                score: distance::score(est, truth),
            })
        })
        .collect();
    let (rows, failures) = crate::common::partition(&paths, results);
    if let Err(e) = crate::common::write_rows_csv(a.common.csv.as_deref(), &rows) {
        eprintln!("{e}");
        return 2;
    }
    let stats = |rs: &[&DistRow]| {
        Stats::of(
            &rs.iter()
                .map(|r| r.score.error_pct.abs())
                .collect::<Vec<_>>(),
        )
    };
    let all: Vec<&DistRow> = rows.iter().collect();
    let mut by_mode: BTreeMap<String, Vec<&DistRow>> = BTreeMap::new();
    for r in &rows {
        by_mode
            .entry(r.carrying_mode.clone().unwrap_or_else(|| "unknown".into()))
            .or_default()
            .push(r);
    }
    if a.common.json {
        let v = serde_json::json!({
            "profile": profile,
            "recordings": rows,
            "summary": {"abs_error_pct": stats(&all), "mean_signed_error_pct": pdr::eval::mean(all.iter().map(|r| r.score.error_pct))},
            "per_carrying_mode": by_mode.iter().map(|(k, v)| (k.clone(), serde_json::json!({"abs_error_pct": stats(v)}))).collect::<BTreeMap<_, _>>(),
            "failed": crate::common::failures_json(&failures),
            "skipped": crate::common::skipped_json(&failures),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!(
            "{:<10} {:<48} {:>6} {:>9} {:>9} {:>8}",
            "person", "walk", "steps", "est. m", "true m", "error %"
        );
        for r in &rows {
            println!(
                "{:<10} {:<48} {:>6} {:>9.2} {:>9.2} {:>8.2}",
                r.person.as_deref().unwrap_or("-"),
                r.name,
                r.steps,
                r.score.estimated_m,
                r.score.true_m,
                r.score.error_pct
            );
        }
        println!(
            "\nprofile {} (model {}, K = {:.4}{})",
            a.profile.display(),
            profile.model.name(),
            profile.k,
            if !a.global_k && !profile.per_person.is_empty() {
                ", per-person K"
            } else {
                ""
            }
        );
        let s = stats(&all);
        println!(
            "{:<16} {:>3} walks  |error| mean {:>5.2} %  median {:>5.2} %  p90 {:>5.2} %  max {:>5.2} %",
            "all",
            s.n,
            Num(s.mean),
            Num(s.median),
            Num(s.p90),
            Num(s.max)
        );
        for (m, v) in &by_mode {
            let s = stats(v);
            println!(
                "{:<16} {:>3} walks  |error| mean {:>5.2} %  median {:>5.2} %  p90 {:>5.2} %  max {:>5.2} %",
                m,
                s.n,
                Num(s.mean),
                Num(s.median),
                Num(s.p90),
                Num(s.max)
            );
        }
    }
    crate::common::batch_code(&failures, paths.len())
}
