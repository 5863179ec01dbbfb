//! The HTML report of one tracked recording (`pdr report`): everything [`super::html`]
//! draws, assembled from a run of [`crate::pipeline::track`].

use std::path::Path;

use crate::Recording;
use crate::error::Result;
use crate::eval::Stats;
use crate::eval::track::waypoint_errors;
use crate::map::FloorMap;
use crate::pipeline::TrackRun;
use crate::settings::Settings;

/// Writes the report of `run` (on `rec`, `map`, with `settings`) to `out`. `window` is the
/// step-detection window shown, seconds since the first sample (default: 12 s from the
/// middle of the walk); `command` the command line shown in the header.
pub fn write_track_report(
    out: &Path,
    rec: &Recording,
    map: Option<&FloorMap>,
    run: &TrackRun,
    settings: &Settings,
    window: Option<(f64, f64)>,
    command: &str,
) -> Result<()> {
    let (shs, events, sh) = (&run.shs, &run.events, &run.sh);
    let run = run.filter.as_ref();
    let tri = |v: &[crate::Pose]| v.iter().map(|p| (p.t, p.x, p.y)).collect::<Vec<_>>();
    let filter = run.as_ref().map(|r| tri(&r.track)).unwrap_or_default();
    let smoothed = run.as_ref().and_then(|r| r.smoothed.as_deref().map(tri));
    let shs3: Vec<_> = shs.iter().map(|p| (p.t, p.x, p.y)).collect();
    let wps = rec.truth.waypoints.as_deref().unwrap_or(&[]);
    let (mut tables, mut cdf) = (Vec::new(), Vec::new());
    if wps.len() >= 2 {
        let score = |name: &str, pts: Vec<crate::Pose>| {
            let e: Vec<f64> = waypoint_errors(&pts, wps)
                .iter()
                .map(|e| e.error_m)
                .collect();
            ((name.to_string(), Stats::of(&e)), (name.to_string(), e))
        };
        let mut add = |x: ((String, Stats), (String, Vec<f64>))| {
            tables.push(x.0);
            cdf.push(x.1);
        };
        add(score("step-and-heading", shs.clone()));
        if let Some(run) = &run {
            add(score("particle filter", run.track.to_vec()));
            if let Some(s) = &run.smoothed {
                add(score("smoothed", s.to_vec()));
            }
        }
    }
    // Events at the estimate's position when they happened (the filter's, else the SHS's).
    let path: Vec<(f64, f64, f64)> = if filter.is_empty() {
        shs.iter().map(|p| (p.t, p.x, p.y)).collect()
    } else {
        filter.clone()
    };
    let at = |t: f64| {
        let i = path.partition_point(|p| p.0 < t).min(path.len() - 1);
        (path[i].1, path[i].2)
    };
    let ev: Vec<_> = events
        .iter()
        .map(|e| {
            let (x, y) = at(e.t);
            (e.t, e.kind.clone(), x, y)
        })
        .collect();
    // Charts count seconds from the recording's first sample.
    let acc = rec.require(crate::SensorKind::Accelerometer)?;
    let ts = acc.t[0];
    let mut d = crate::steps::StepDetector::new(settings.steps.clone())?.with_trace();
    let mut steps = Vec::new();
    for i in 0..acc.len() {
        let r = acc.row(i);
        d.push(acc.t[i], [r[0], r[1], r[2]], &mut steps);
    }
    d.finish(&mut steps);
    let trace = d.take_trace().expect("trace was requested");
    let det: Vec<f64> = steps.iter().map(|s| s.t).collect();
    let (w0, w1) = match window {
        Some(w) => w,
        None => {
            let mid = 0.5 * (acc.t[acc.len() - 1] - ts);
            ((mid - 6.0).max(0.0), mid + 6.0)
        }
    };
    let stages = super::step_stages::step_stages_svg(
        (1000, 700),
        &format!("{} detected steps in all", det.len()),
        &trace,
        &det,
        rec.truth.steps.as_deref(),
        (ts + w0, ts + w1),
        ts,
    )?;
    // The attitude's error, when the recording has a reference orientation.
    let attitude_error = rec.truth.orientation.as_ref().map(|reference| {
        let e = crate::eval::attitude::errors(
            &sh.attitude_t,
            &sh.attitude_q,
            reference,
            &nalgebra::UnitQuaternion::identity(),
            5.0,
        );
        let every = e.t.len().div_ceil(3000).max(1);
        let pick = |v: &[f64]| -> Vec<(f64, f64)> {
            e.t.iter().zip(v).step_by(every).map(|(t, x)| (t - ts, *x)).collect()
        };
        (
            vec![
                ("angle error".to_string(), "#d62728".to_string(), pick(&e.angle_deg)),
                ("heading error".to_string(), "#1f77b4".to_string(), pick(&e.yaw_deg)),
            ],
            format!(
                "mean angle error {:.2}°, mean heading error {:.2}° over {} reference frames (the first 5 s left out; the map's north is the reference's)",
                crate::eval::Stats::of(&e.angle_deg).mean,
                crate::eval::Stats::of(&e.yaw_deg.iter().map(|x| x.abs()).collect::<Vec<_>>()).mean,
                e.t.len()
            ),
        )
    });
    // Attitude, at most ~3000 points.
    let every = sh.attitude_t.len().div_ceil(3000).max(1);
    let mut yaw = Vec::new();
    let mut pitch = Vec::new();
    let mut roll = Vec::new();
    for (t, q) in sh.attitude_t.iter().zip(&sh.attitude_q).step_by(every) {
        let (r, p, y) = q.euler_angles();
        let t = t - ts;
        // Heading as everywhere in pdr: degrees clockwise from north, 0..360 (the yaw is
        // counter-clockwise from east).
        let y = (90.0 - y.to_degrees()).rem_euclid(360.0);
        // Break the line where the heading wraps around 0/360°.
        if yaw
            .last()
            .is_some_and(|&(_, last): &(f64, f64)| (y - last).abs() > 180.0)
        {
            yaw.push((t, f64::NAN));
        }
        yaw.push((t, y));
        pitch.push((t, p.to_degrees()));
        roll.push((t, r.to_degrees()));
    }
    let attitude = vec![
        (
            "heading (clockwise from north)".to_string(),
            "#1f77b4".to_string(),
            yaw,
        ),
        ("pitch".to_string(), "#2ca02c".to_string(), pitch),
        ("roll".to_string(), "#d62728".to_string(), roll),
    ];
    let header = vec![
        ("recording".into(), rec.source.display().to_string()),
        ("format".into(), rec.format.to_string()),
        (
            "map".into(),
            match &map {
                Some(m) => format!("{} ({})", m.name, m.source.display()),
                None => "none (step-and-heading only)".into(),
            },
        ),
        (
            "time".into(),
            format!("seconds since the recording's first sample, t = {ts:.3} s on its own clock"),
        ),
        (
            "pdr".into(),
            format!("{} {}", env!("CARGO_PKG_NAME"), env!("CARGO_PKG_VERSION")),
        ),
        ("command".into(), command.to_string()),
    ];
    let mut header = header;
    if let Some(run) = &run {
        header.push((
            "filter".into(),
            format!(
                "{} steps, {:.0} particles per step on average, {} wall passes, {} re-seeds, {} of {} events used",
                run.track.len().saturating_sub(1),
                run.summary.mean_particles,
                run.summary.wall_passes,
                run.summary.recoveries,
                run.summary.events_used,
                events.len()
            ),
        ));
    }
    // The filter settings, one row each (only when a filter ran).
    let settings: Vec<(String, String)> = match (&run, serde_json::to_value(&settings.filter)) {
        (Some(_), Ok(serde_json::Value::Object(m))) => m
            .into_iter()
            .map(|(k, v)| {
                let v = match v {
                    serde_json::Value::String(s) => s,
                    serde_json::Value::Number(n) if n.is_f64() => {
                        let x = n.as_f64().unwrap_or(f64::NAN);
                        format!("{}", (x * 1e4).round() / 1e4)
                    }
                    v => v.to_string(),
                };
                (k, v)
            })
            .collect(),
        _ => Vec::new(),
    };
    let input = crate::report::html::ReportInput {
        title: format!("pdr report: {}", rec.name),
        header,
        settings,
        map,
        t0: ts,
        filter,
        smoothed,
        shs: shs3,
        waypoints: wps,
        events: ev,
        snapshots: run.as_ref().map_or(&[][..], |r| &r.snapshots[..]),
        step_stages: stages,
        step_window_s: (w0, w1),
        attitude,
        attitude_error,
        tables,
        cdf,
    };
    super::html::write_html(out, &input)
}
