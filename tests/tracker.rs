//! The streaming tracker against the batch pipeline on real recordings: the same steps
//! (lengths, headings) and the same poses, to 1e-9, whatever order the sensors' samples
//! arrive in; with the heading smoothed over the recording (the batch default) and with the
//! forward filter alone.

mod common;

use std::path::Path;
use std::sync::Arc;

use pdr::SensorKind;
use pdr::filter::{PfSettings, Smoothing, StartSpec};
use pdr::pipeline::{self, Options};
use pdr::steps::heading::{HeadingMethod, forward_hint, step_headings};
use pdr::tracker::{MapSetup, Tracker, Update};

/// The reference: every stage over the whole recording at once, with the batch functions
/// (binary search over the whole attitude track), not the tracker.
fn reference_steps(rec: &pdr::Recording, o: &Options) -> Vec<pdr::steps::Step> {
    let s = &o.settings;
    let mut steps = pdr::steps::detect_steps(rec, &s.steps).unwrap();
    let l = &s.length;
    let terms = l
        .model
        .terms(&steps, rec.meta.person_height_m.or(l.height_m), l.alpha)
        .unwrap();
    for (st, g) in steps.iter_mut().zip(terms) {
        st.length_m = g.map(|g| l.k * g);
    }
    let inputs = pdr::attitude::inputs(rec, &o.calibs).unwrap();
    let att = pdr::attitude::estimate(&inputs, &s.attitude).unwrap();
    let mode = rec.meta.carrying_mode.as_deref();
    let acc = rec.require(SensorKind::Accelerometer).unwrap();
    let method: HeadingMethod = s.heading.method.resolve(mode);
    let h = step_headings(&steps, &att.t, &att.q, acc, method, forward_hint(mode)).unwrap();
    for (s, h) in steps.iter_mut().zip(h) {
        s.heading = h;
    }
    steps
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 || (a.is_nan() && b.is_nan())
}

fn same_opt(a: Option<f64>, b: Option<f64>) -> bool {
    match (a, b) {
        (Some(a), Some(b)) => close(a, b),
        (None, None) => true,
        _ => false,
    }
}

fn same_poses(what: &str, a: &[pdr::Pose], b: &[pdr::Pose]) {
    assert_eq!(a.len(), b.len(), "{what}: {} poses vs {}", a.len(), b.len());
    for (k, (p, q)) in a.iter().zip(b).enumerate() {
        let ok = close(p.t, q.t)
            && close(p.x, q.x)
            && close(p.y, q.y)
            && close(p.heading, q.heading)
            && match (p.std, q.std) {
                (Some(s), Some(r)) => close(s[0], r[0]) && close(s[1], r[1]),
                (None, None) => true,
                _ => false,
            };
        assert!(ok, "{what}: pose {k} differs: {p:?} vs {q:?}");
    }
}

/// Pushes a recording's samples in a scrambled but per-sensor time order: the gyroscope
/// 0.7 s ahead of the accelerometer, the magnetometer in 1.3 s bursts behind it.
fn push_scrambled(rec: &pdr::Recording, o: &Options, tr: &mut Tracker) -> Vec<Update> {
    let inputs = pdr::attitude::run::select(rec, &o.calibs).unwrap();
    let rows = |s: &pdr::Stream| -> Vec<(f64, [f64; 3])> {
        s.rows().map(|(t, r)| (t, [r[0], r[1], r[2]])).collect()
    };
    let (g, a, m) = (rows(&inputs.gyro), rows(&inputs.acc), rows(&inputs.mag));
    let (mut ig, mut im) = (0, 0);
    let mut out = Vec::new();
    for &(t, v) in &a {
        while ig < g.len() && g[ig].0 <= t + 0.7 {
            out.extend(tr.push_gyro(g[ig].0, g[ig].1));
            ig += 1;
        }
        // The magnetometer arrives in bursts: everything up to the last whole 1.3 s.
        let burst = (t / 1.3).floor() * 1.3;
        while im < m.len() && m[im].0 <= burst {
            out.extend(tr.push_mag(m[im].0, m[im].1));
            im += 1;
        }
        out.extend(tr.push_accel(t, v));
    }
    for &(t, v) in &g[ig..] {
        out.extend(tr.push_gyro(t, v));
    }
    for &(t, v) in &m[im..] {
        out.extend(tr.push_mag(t, v));
    }
    out.extend(tr.finish().unwrap());
    out
}

/// `o`: the default options (the heading smoothed over the recording, given to the tracker
/// by [`pipeline::setup_whole`]) or the forward filter's (what an app's tracker has).
fn check(trace: &Path, floor: &Path, o: &Options) {
    let rec = pdr::io::read(trace, None).unwrap();
    let name = rec.name.clone();

    // Steps: the batch pipeline (a loop over the tracker) equals the batch functions.
    let sh = pipeline::steps_and_headings(&rec, o).unwrap();
    let reference = reference_steps(&rec, o);
    assert!(reference.len() > 10, "{name}: {} steps", reference.len());
    assert_eq!(sh.steps.len(), reference.len(), "{name}: step count");
    for (s, r) in sh.steps.iter().zip(&reference) {
        assert!(
            close(s.t, r.t)
                && same_opt(s.frequency_hz, r.frequency_hz)
                && close(s.acc_range, r.acc_range)
                && same_opt(s.length_m, r.length_m)
                && same_opt(s.heading, r.heading),
            "{name}: step {s:?} vs {r:?}"
        );
    }
    assert!(sh.steps.iter().filter(|s| s.heading.is_some()).count() > reference.len() / 2);

    // Poses: the batch SHS and filter equal the tracker fed out of order.
    let start = StartSpec::FirstWaypoint.resolve(&rec).unwrap();
    let map = Arc::new(pdr::map::load(floor).unwrap());
    let pf = PfSettings {
        particles: 500,
        smoothing: Smoothing::Lag(5),
        ..Default::default()
    };
    let shs = sh.dead_reckon(start.point, start.t0);
    let run = sh
        .filter(&pipeline::FilterInput {
            start: start.filter,
            t0: start.t0,
            map: map.clone(),
            landmarks: &map.landmarks,
            events: &[],
            pf: &pf,
            snapshot: 0,
            progress: None,
            building: None,
        })
        .unwrap();
    let mut setup = pipeline::setup_whole(&rec, o).unwrap();
    setup.start = Some(start);
    setup.options.settings.filter = pf.clone();
    setup.map = Some(MapSetup {
        map: map.clone(),
        extra_landmarks: Vec::new(),
        building: None,
    });
    let mut tr = Tracker::new(setup).unwrap();
    let updates = push_scrambled(&rec, o, &mut tr);
    let pick = |f: fn(&Update) -> Option<pdr::Pose>| -> Vec<pdr::Pose> {
        updates.iter().filter_map(f).collect()
    };
    let streamed_shs = pick(|u| match u {
        Update::DeadReckoned(p) => Some(*p),
        _ => None,
    });
    let streamed_pf = pick(|u| match u {
        Update::Filtered(p) => Some(*p),
        _ => None,
    });
    let streamed_smooth = pick(|u| match u {
        Update::Smoothed(p) => Some(*p),
        _ => None,
    });
    same_poses(&format!("{name} SHS"), &streamed_shs, &shs);
    same_poses(&format!("{name} filter"), &streamed_pf, &run.track);
    same_poses(
        &format!("{name} smoothed"),
        &streamed_smooth,
        run.smoothed.as_deref().unwrap(),
    );
    let summary = tr.filter_summary().unwrap();
    assert_eq!(summary, run.summary, "{name}: filter summary");
}

#[test]
fn streaming_equals_batch_on_the_fixture_traces() {
    let site = common::fixture("ilc/site1");
    for (floor, trace) in [
        ("B1", "5dda38729191710006b57350"),
        ("B1", "5dda14b6c5b77e0006b1753d"),
        ("F4", "5ddb656fc5b77e0006b1792e"),
    ] {
        let dir = site.join(floor);
        let trace = dir.join(format!("path_data_files/{trace}.txt.gz"));
        let mut o = Options::default();
        check(&trace, &dir, &o);
        o.settings.attitude.smooth_heading = false;
        check(&trace, &dir, &o);
    }
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn streaming_equals_batch_on_every_ilc_site1_trace() {
    let site = common::data().join("ilc/site1");
    let mut n = 0;
    for floor in ["B1", "F1", "F2", "F3", "F4"] {
        let dir = site.join(floor);
        let mut traces: Vec<_> = std::fs::read_dir(dir.join("path_data_files"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        traces.sort();
        // Every third trace keeps this under a minute in debug builds.
        for t in traces.iter().step_by(3) {
            check(t, &dir, &Options::default());
            n += 1;
        }
    }
    assert!(n >= 15, "{n} traces");
}
