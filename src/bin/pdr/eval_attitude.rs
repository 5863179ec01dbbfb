//! `pdr eval attitude REC...`: pdr's EKF and the phone's rotation vector against a
//! reference orientation.

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::attitude::{self, quat};
use pdr::eval::attitude::{AttitudeErrors, AttitudeScore, errors};
use pdr::recording::SensorKind;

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

#[derive(serde::Serialize)]
struct Row {
    name: String,
    path: String,
    carrying_mode: Option<String>,
    pdr: AttitudeScore,
    rotation_vector: Option<AttitudeScore>,
    inputs: Vec<String>,
    filter: attitude::EkfStats,
    #[serde(skip)]
    series: Option<Series>,
}

/// What the plot needs: heading over time of each.
struct Series {
    t: Vec<f64>,
    pdr: Vec<f64>,
    rv: Vec<(f64, f64)>,
    truth: Vec<(f64, f64)>,
    pdr_err: AttitudeErrors,
}

pub fn run(a: AttitudeArgs) -> u8 {
    let (settings, calibs) = match a.opts.load() {
        Ok(v) => v,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    let truth_file = match a.truth.as_deref().map(pdr::io::senslogs::read_groundtruth) {
        Some(Err(e)) => {
            eprintln!("{e}");
            return 2;
        }
        Some(Ok(t)) => Some(t),
        None => None,
    };
    let declination = match a.north.declination() {
        Ok(d) => d.map_or(0.0, |d| d.0),
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    let corr = quat::about_up(-declination.to_radians());
    let paths = match crate::common::expand(&a.paths) {
        Ok(p) => p,
        Err(c) => return c,
    };
    let results: Vec<pdr::Result<Row>> = paths
        .par_iter()
        .progress_with(crate::common::progress(paths.len(), "recordings"))
        .enumerate()
        .map(|(k, p)| {
            let rec = pdr::io::read(p, a.format.0)?;
            let reference = truth_file
                .clone()
                .or_else(|| rec.truth.orientation.clone())
                .ok_or_else(|| {
                    pdr::Error::no_truth(
                        p,
                        "has no reference orientation; give one with --truth groundtruth.csv",
                    )
                })?;
            let inputs = attitude::inputs(&rec, &calibs)?;
            let track = attitude::estimate(&inputs, &settings)?;
            let e = errors(&track.t, &track.q, &reference, &corr, a.skip);
            let rv = rec.stream(SensorKind::RotationVector).map(|s| {
                let t = s.t.clone();
                let q: Vec<_> = (0..s.len())
                    .map(|i| {
                        let r = s.row(i);
                        nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                            r[0], r[1], r[2], r[3],
                        ))
                    })
                    .collect();
                (t, q)
            });
            let rv_score = rv
                .as_ref()
                .map(|(t, q)| errors(t, q, &reference, &corr, a.skip).score());
            let series = (k == 0 && a.plot.is_some()).then(|| {
                let fwd = nalgebra::Vector3::y();
                let heading = |q: &nalgebra::UnitQuaternion<f64>| {
                    quat::azimuth_of(&(corr * q), &fwd).to_degrees()
                };
                let every = (track.t.len() / 4000).max(1);
                Series {
                    t: track.t.iter().step_by(every).copied().collect(),
                    pdr: track.q.iter().step_by(every).map(heading).collect(),
                    rv: rv
                        .as_ref()
                        .map(|(t, q)| {
                            let every = (t.len() / 4000).max(1);
                            t.iter()
                                .zip(q)
                                .step_by(every)
                                .map(|(t, q)| (*t, heading(q)))
                                .collect()
                        })
                        .unwrap_or_default(),
                    truth: reference
                        .iter()
                        .map(|r| {
                            let q = nalgebra::UnitQuaternion::from_quaternion(
                                nalgebra::Quaternion::new(r.q[0], r.q[1], r.q[2], r.q[3]),
                            );
                            (r.t, quat::azimuth_of(&q, &fwd).to_degrees())
                        })
                        .collect(),
                    pdr_err: e.clone(),
                }
            });
            if e.t.is_empty() {
                return Err(pdr::Error::invalid(
                    p,
                    "the estimate and the reference do not overlap (after --skip)",
                ));
            }
            Ok(Row {
                name: rec.name.clone(),
                path: p.display().to_string(),
                carrying_mode: rec.meta.carrying_mode.clone(),
                pdr: e.score(),
                rotation_vector: rv_score,
                inputs: inputs.notes,
                filter: track.stats,
                series,
            })
        })
        .collect();
    let (rows, failures) = crate::common::partition(&paths, results);
    if let Err(e) = crate::common::write_rows_csv(a.csv.as_deref(), &rows) {
        eprintln!("{e}");
        return 2;
    }
    let mean_of = |f: &dyn Fn(&Row) -> Option<f64>| {
        let v: Vec<f64> = rows.iter().filter_map(f).collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let summary = serde_json::json!({
        "recordings": rows.len(),
        "pdr_mean_angle_deg": mean_of(&|r| Some(r.pdr.angle_deg.mean)),
        "pdr_mean_yaw_deg": mean_of(&|r| Some(r.pdr.yaw_deg.mean)),
        "rotation_vector_mean_angle_deg": mean_of(&|r| r.rotation_vector.as_ref().map(|s| s.angle_deg.mean)),
        "rotation_vector_mean_yaw_deg": mean_of(&|r| r.rotation_vector.as_ref().map(|s| s.yaw_deg.mean)),
    });
    if a.json {
        let v = serde_json::json!({
            "preset": a.opts.attitude_preset.as_deref().unwrap_or("default"),
            "settings": settings,
            "declination_deg": declination,
            "skip_s": a.skip,
            "recordings": rows,
            "summary": summary,
            "failed": crate::common::failures_json(&failures),
            "skipped": crate::common::skipped_json(&failures),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!(
            "{:<36} {:>6} | {:>26} | {:>26}",
            "", "", "pdr: angle / yaw (deg)", "rotation vector: angle / yaw"
        );
        println!(
            "{:<36} {:>6} | {:>7} {:>6} {:>5} {:>5} | {:>7} {:>6} {:>5} {:>5}",
            "recording", "frames", "mean", "med", "p90", "yaw", "mean", "med", "p90", "yaw"
        );
        for r in &rows {
            let p = &r.pdr;
            print!(
                "{:<36} {:>6} | {:>7.2} {:>6.2} {:>5.1} {:>5.2} |",
                r.name,
                p.frames,
                p.angle_deg.mean,
                p.angle_deg.median,
                p.angle_deg.p90,
                p.yaw_deg.mean
            );
            match &r.rotation_vector {
                Some(v) => println!(
                    " {:>7.2} {:>6.2} {:>5.1} {:>5.2}",
                    v.angle_deg.mean, v.angle_deg.median, v.angle_deg.p90, v.yaw_deg.mean
                ),
                None => println!("       -"),
            }
        }
        let f = |v: &serde_json::Value| v.as_f64().map_or("-".to_string(), |x| format!("{x:.2}"));
        println!(
            "\npreset {}, declination {} deg, first {} s skipped",
            a.opts.attitude_preset.as_deref().unwrap_or("default"),
            declination,
            a.skip
        );
        println!(
            "mean over recordings: pdr angle {} yaw {} | rotation vector angle {} yaw {}",
            f(&summary["pdr_mean_angle_deg"]),
            f(&summary["pdr_mean_yaw_deg"]),
            f(&summary["rotation_vector_mean_angle_deg"]),
            f(&summary["rotation_vector_mean_yaw_deg"])
        );
    }
    if let Some(out) = &a.plot
        && let Some(r) = rows.iter().find(|r| r.series.is_some())
    {
        let s = r.series.as_ref().expect("checked");
        let res = pdr::report::plot_headings(
            out,
            &format!(
                "{}: heading of the phone's y axis (azimuth from north)",
                r.name
            ),
            (&s.t, &s.pdr),
            &s.rv,
            &s.truth,
            (&s.pdr_err.t, &s.pdr_err.yaw_deg),
        );
        match res {
            Ok(()) => eprintln!("plot written to {}", out.display()),
            Err(e) => {
                eprintln!("{e}");
                return 2;
            }
        }
    }
    crate::common::batch_code(&failures, paths.len())
}

#[derive(serde::Serialize)]
struct HeadingRow {
    name: String,
    carrying_mode: Option<String>,
    method: pdr::steps::heading::HeadingMethod,
    #[serde(flatten)]
    score: pdr::eval::heading::HeadingScore,
}

type Failures = Vec<(std::path::PathBuf, pdr::Error)>;

pub fn headings(a: HeadingsArgs) -> u8 {
    let res = (|| -> pdr::Result<(Vec<HeadingRow>, Failures, usize)> {
        let (settings, calibs) = a.opts.load()?;
        let declination = a.north.declination()?.map_or(0.0, |d| d.0);
        let corr = quat::about_up(-declination.to_radians());
        let paths = pdr::io::find_recordings(&a.paths)?;
        let results: Vec<pdr::Result<HeadingRow>> = paths
            .par_iter()
            .progress_with(crate::common::progress(paths.len(), "recordings"))
            .map(|p| {
                let rec = pdr::io::read(p, a.format.0)?;
                let reference = rec.truth.orientation.clone().ok_or_else(|| {
                    pdr::Error::no_truth(
                        p,
                        "has no reference trajectory to evaluate headings against",
                    )
                })?;
                let inputs = attitude::inputs(&rec, &calibs)?;
                let track = attitude::estimate(&inputs, &settings)?;
                let q: Vec<_> = track.q.iter().map(|q| corr * q).collect();
                let steps =
                    pdr::steps::detect_steps(&rec, &pdr::steps::DetectorSettings::default())?;
                let method = a.heading_method.resolve(rec.meta.carrying_mode.as_deref());
                let acc = rec.require(SensorKind::Accelerometer)?;
                let hint = pdr::steps::heading::forward_hint(rec.meta.carrying_mode.as_deref());
                let h =
                    pdr::steps::heading::step_headings(&steps, &track.t, &q, acc, method, hint)?;
                let w: Vec<(f64, f64)> = steps.iter().map(pdr::steps::heading::window).collect();
                Ok(HeadingRow {
                    name: rec.name.clone(),
                    carrying_mode: rec.meta.carrying_mode.clone(),
                    method,
                    score: pdr::eval::heading::score(&w, &h, &reference),
                })
            })
            .collect();
        let (rows, failures) = crate::common::partition(&paths, results);
        crate::common::write_rows_csv(a.csv.as_deref(), &rows)?;
        Ok((rows, failures, paths.len()))
    })();
    let (rows, failures, total) = match res {
        Ok(v) => v,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    if a.json {
        let v = serde_json::json!({
            "recordings": rows,
            "failed": crate::common::failures_json(&failures),
            "skipped": crate::common::skipped_json(&failures),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!(
            "{:<36} {:<13} {:<6} {:>6} {:>8} {:>8} {:>6} {:>8}",
            "recording", "mode", "method", "steps", "mean", "median", "p90", "signed"
        );
        for r in &rows {
            let s = &r.score;
            println!(
                "{:<36} {:<13} {:<6} {:>6} {:>8.1} {:>8.1} {:>6.1} {:>+8.1}",
                r.name,
                r.carrying_mode.as_deref().unwrap_or("-"),
                format!("{:?}", r.method).to_lowercase(),
                s.steps,
                s.abs_error_deg.mean,
                s.abs_error_deg.median,
                s.abs_error_deg.p90,
                s.mean_signed_deg
            );
        }
        println!("\nstep heading error against the reference walking direction, degrees");
    }
    crate::common::batch_code(&failures, total)
}
