//! Floors from the barometer end to end (issue 14): a simulated walk whose pressure is
//! rewritten to climb one storey by stairs and ride two down by lift gets those floor
//! changes, a `floor` column in its trajectory, and the note that says them.

mod common;
use common::pdr;

/// A simulated walk (phone at 100 Hz, pressure at 10 Hz) with `height(t)` (m) added to its
/// pressure column.
fn walk_with_height(dir: &std::path::Path, height: impl Fn(f64) -> f64) -> std::path::PathBuf {
    let out = dir.join("walk");
    let r = pdr(&[
        "simulate",
        "--minutes",
        "2",
        "--seed",
        "4",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let phone = out.join("phone.csv");
    let text = std::fs::read_to_string(&phone).unwrap();
    let mut lines = Vec::new();
    let mut col = None;
    for line in text.lines() {
        if line.starts_with('#') {
            lines.push(line.to_string());
            continue;
        }
        let mut f: Vec<String> = line.split(',').map(str::to_string).collect();
        match col {
            None => col = f.iter().position(|c| c.starts_with("p[")),
            Some(c) => {
                if let (Ok(t), Ok(p)) = (f[0].parse::<f64>(), f[c].parse::<f64>()) {
                    let z = height(t);
                    f[c] = format!(
                        "{:.4}",
                        p * (-z / pdr::signal::barometer::SCALE_HEIGHT_M).exp()
                    );
                }
            }
        }
        lines.push(f.join(","));
    }
    assert!(col.is_some(), "the simulated phone has a pressure column");
    std::fs::write(&phone, lines.join("\n") + "\n").unwrap();
    out
}

/// `pdr simulate --floors 3` for 3 minutes (seed 2) into `dir/tower`, and its run.
fn tower(dir: &std::path::Path) -> (std::path::PathBuf, common::Run) {
    let out = dir.join("tower");
    let r = pdr(&[
        "simulate",
        "--floors",
        "3",
        "--minutes",
        "3",
        "--seed",
        "2",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    (out, r)
}

/// Every gyroscope, accelerometer, magnetometer and pressure sample of `rec` pushed into
/// `tr` in time order (ties in that order), then `finish`: all the updates.
fn replay(tr: &mut pdr::tracker::Tracker, rec: &pdr::Recording) -> Vec<pdr::tracker::Update> {
    use pdr::SensorKind::{Accelerometer, Gyroscope, Magnetometer, Pressure};
    let mut samples: Vec<(f64, usize, Vec<f64>)> = Vec::new();
    for (k, kind) in [Gyroscope, Accelerometer, Magnetometer, Pressure]
        .into_iter()
        .enumerate()
    {
        for (t, v) in rec.stream(kind).unwrap().rows() {
            samples.push((t, k, v.to_vec()));
        }
    }
    samples.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut ups = Vec::new();
    for (t, k, v) in samples {
        ups.extend(match k {
            0 => tr.push_gyro(t, [v[0], v[1], v[2]]),
            1 => tr.push_accel(t, [v[0], v[1], v[2]]),
            2 => tr.push_mag(t, [v[0], v[1], v[2]]),
            _ => tr.push_pressure(t, v[0]),
        });
    }
    ups.extend(tr.finish().unwrap());
    ups
}

#[test]
fn stairs_up_and_a_lift_down_make_floor_changes_on_every_pose() {
    let dir = tempfile::tempdir().unwrap();
    let ramp = |t: f64, a: f64, d: f64| ((t - a) / d).clamp(0.0, 1.0);
    // Up one 3.5 m storey over 20 s from t = 30 s, down two (7 m) in 8 s from t = 80 s.
    let walk = walk_with_height(dir.path(), |t| {
        3.5 * ramp(t, 30.0, 20.0) - 7.0 * ramp(t, 80.0, 8.0)
    });
    let traj = dir.path().join("t.csv");
    let r = pdr(&[
        "track",
        walk.to_str().unwrap(),
        "--no-map",
        "--start",
        "0,0",
        "--start-floor",
        "2",
        "-o",
        traj.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("start on floor 2, changes +1 at") && r.stderr.contains("-2 at"),
        "{}",
        r.stderr
    );
    let text = std::fs::read_to_string(&traj).unwrap();
    assert!(text.starts_with("t,x,y,heading,floor\n"), "{text}");
    let floor_at = |t0: f64| -> i64 {
        text.lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f[0].parse::<f64>().unwrap() <= t0)
            .last()
            .map(|f| f[4].parse().unwrap())
            .unwrap()
    };
    assert_eq!(floor_at(20.0), 2);
    assert_eq!(floor_at(70.0), 3);
    assert_eq!(floor_at(110.0), 1);
    // The same walk without touching its pressure: one floor throughout.
    let flat = tempfile::tempdir().unwrap();
    let walk = walk_with_height(flat.path(), |_| 0.0);
    let r = pdr(&[
        "track",
        walk.to_str().unwrap(),
        "--no-map",
        "--start",
        "0,0",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("start on floor 0, no floor change"),
        "{}",
        r.stderr
    );
    assert!(
        r.stdout.lines().skip(1).all(|l| l.ends_with(",0")),
        "{}",
        r.stdout
    );
}

#[test]
fn a_bad_start_floor_is_an_error_not_a_panic() {
    let r = pdr(&[
        "track",
        common::fixture("ilc/site1").to_str().unwrap(),
        "--no-map",
        "--start-floor",
        "two",
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("--start-floor"), "{}", r.stderr);
}

/// The streaming tracker: pressure samples pushed between the others give floor changes as
/// they become certain, and the poses after them carry the new floor.
#[test]
fn the_streaming_tracker_follows_the_floors() {
    use pdr::tracker::{Tracker, Update};
    let dir = tempfile::tempdir().unwrap();
    let ramp = |t: f64, a: f64, d: f64| ((t - a) / d).clamp(0.0, 1.0);
    let walk = walk_with_height(dir.path(), |t| -3.5 * ramp(t, 40.0, 15.0));
    let rec = pdr::io::read(&walk, None).unwrap();
    let mut setup = pdr::pipeline::setup_for(&rec, &Default::default());
    setup.start_floor = Some(1);
    let mut tr = Tracker::new(setup).unwrap();
    let ups = replay(&mut tr, &rec);
    let changes: Vec<_> = ups
        .iter()
        .filter_map(|u| match u {
            Update::FloorChange(c) => Some(*c),
            _ => None,
        })
        .collect();
    assert_eq!(changes.len(), 1, "{changes:?}");
    assert_eq!(changes[0].floors, -1);
    assert!((changes[0].t() - 47.5).abs() < 6.0, "{:?}", changes[0]);
    assert_eq!(tr.floor(), Some(0));
    let floors: Vec<(f64, i32)> = ups
        .iter()
        .filter_map(|u| match u {
            Update::DeadReckoned(p) => Some((p.t, p.floor.unwrap())),
            _ => None,
        })
        .collect();
    assert!(
        floors.iter().filter(|p| p.0 < 40.0).all(|p| p.1 == 1),
        "{floors:?}"
    );
    assert!(
        floors.iter().filter(|p| p.0 > 75.0).all(|p| p.1 == 0),
        "{floors:?}"
    );
}

/// `pdr simulate --floors 3`: a walk between three stacked floors by stairs and lift, its
/// true floors in truth_positions.csv, and the barometer's floor track scored against them
/// (measured on seeds 1-20, 5 minutes, with the map: hit rate 0.997).
#[test]
fn a_simulated_walk_between_floors_is_tracked_floor_by_floor() {
    let dir = tempfile::tempdir().unwrap();
    let (out, r) = tower(dir.path());
    assert!(
        r.stderr.contains("floor changes over 3 floors"),
        "{}",
        r.stderr
    );
    let truth = std::fs::read_to_string(out.join("truth_positions.csv")).unwrap();
    assert!(truth.starts_with("t,x,y,heading,floor\n"));
    let floors: Vec<i32> = truth
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    let changes = floors.windows(2).filter(|w| w[0] != w[1]).count();
    assert!(changes >= 2, "{changes} floor changes");
    assert!(floors.iter().all(|f| (0..3).contains(f)));
    let r = pdr(&["eval", "track", out.to_str().unwrap(), "--no-map", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let f = &v["pooled_floors"]["shs"]["all"];
    assert!(f["hit_rate"].as_f64().unwrap() >= 0.95, "{f}");
    // The barometer's changes: those the steps show, and maybe a last ride that no step
    // follows.
    let found = v["recordings"][0]["floor_changes"].as_u64().unwrap() as usize;
    assert!(
        (changes..=changes + 1).contains(&found),
        "{found} for {changes}: {}",
        v["recordings"][0]
    );
    // Out of range is an error, not a panic.
    let r = pdr(&[
        "simulate",
        "--floors",
        "9",
        "-o",
        dir.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("floors"), "{}", r.stderr);
}

/// The simulator's building.toml: `pdr map` lists and draws its floors, and the particle
/// filter tracks through it, changing floor at the stairs and the lift with the barometer.
#[test]
fn the_particle_filter_walks_through_a_building() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = tower(dir.path());
    let spec = out.join("building.toml");
    let svg = dir.path().join("b.svg");
    let r = pdr(&[
        "map",
        spec.to_str().unwrap(),
        "--render",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("3 floors") && r.stdout.contains("stairs"),
        "{}",
        r.stdout
    );
    for k in 0..3 {
        assert!(dir.path().join(format!("b_floor{k}.svg")).is_file());
    }
    let traj = dir.path().join("t.csv");
    let r = pdr(&[
        "track",
        out.to_str().unwrap(),
        "--map",
        "auto",
        "-o",
        traj.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("building: ") && r.stderr.contains("floor 0 → 1"),
        "{}",
        r.stderr
    );
    let text = std::fs::read_to_string(&traj).unwrap();
    assert!(
        text.lines().skip(1).all(|l| !l.ends_with(',')),
        "every pose has a floor"
    );
    let r = pdr(&[
        "eval",
        "track",
        out.to_str().unwrap(),
        "--map",
        "auto",
        "--json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let f = &v["pooled_floors"]["filter"]["all"];
    assert!(f["hit_rate"].as_f64().unwrap() >= 0.95, "{f}");
    let p75 = v["pooled"]["filter"]["all"]["p75"].as_f64().unwrap();
    assert!(p75 < 6.0, "filter p75 {p75}");
    // A start floor the building does not have is an error.
    let r = pdr(&[
        "track",
        out.to_str().unwrap(),
        "--map",
        "auto",
        "--start-floor",
        "7",
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("floor 7"), "{}", r.stderr);
}

/// The streaming tracker through the simulator's building: the particles follow the
/// barometer's floor changes through the connectors as in the batch run, and its filtered
/// poses carry the particles' most probable floor.
#[test]
fn the_streaming_tracker_walks_through_a_building() {
    use pdr::tracker::{MapSetup, Tracker, Update};
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = tower(dir.path());
    let rec = pdr::io::read(&out, None).unwrap();
    let building =
        std::sync::Arc::new(pdr::map::load_building(&out.join("building.toml")).unwrap());
    let truth = rec.truth.waypoints.clone().unwrap();
    let start_floor = truth[0].floor.unwrap();
    let mut setup = pdr::pipeline::setup_for(&rec, &Default::default());
    setup.start = Some(pdr::filter::StartSpec::FirstWaypoint.resolve(&rec).unwrap());
    setup.start_floor = Some(start_floor);
    setup.map = Some(MapSetup::in_building(building.clone(), start_floor).unwrap());
    let err = MapSetup::in_building(building, 9)
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("no floor 9"), "{err}");
    let mut tr = Tracker::new(setup).unwrap();
    let ups = replay(&mut tr, &rec);
    let changes = ups
        .iter()
        .filter(|u| matches!(u, Update::FloorChange(c) if c.via.is_some()))
        .count();
    assert!(changes >= 2, "{changes} classified floor changes");
    let poses: Vec<pdr::Pose> = ups
        .iter()
        .filter_map(|u| match u {
            Update::Filtered(p) => Some(*p),
            _ => None,
        })
        .collect();
    // At each waypoint, the last filtered pose before it: on the true floor nearly always
    // (the change is known 8 s after the climb), and near the truth.
    let (mut hits, mut n, mut errs) = (0, 0, Vec::new());
    for w in &truth {
        let Some(p) = poses.iter().rev().find(|p| p.t <= w.t) else {
            continue;
        };
        n += 1;
        hits += (p.floor == w.floor) as usize;
        errs.push((p.x - w.x).hypot(p.y - w.y));
    }
    errs.sort_by(f64::total_cmp);
    let p75 = errs[errs.len() * 3 / 4];
    let rate = hits as f64 / n as f64;
    // Measured (seed 2, 3 minutes): hit rate 0.86 (the lag), p75 2.7 m.
    assert!(rate >= 0.75, "floor hit rate {rate} over {n}");
    assert!(p75 < 6.0, "p75 {p75} m");
}

/// Bad floor input: a simulated folder whose true floor is not a whole number, a storey out
/// of range and a broken building spec are errors that say where, not panics.
#[test]
fn bad_floor_input_is_an_error_that_says_where() {
    let dir = tempfile::tempdir().unwrap();
    let walk = walk_with_height(dir.path(), |_| 0.0);
    std::fs::write(
        walk.join("truth_positions.csv"),
        "t,x,y,heading,floor\n1.0,2.0,3.0,0.0,0\n2.0,2.5,3.0,0.0,1.5\n",
    )
    .unwrap();
    let r = pdr(&["info", walk.to_str().unwrap()]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("truth_positions.csv:3:") && r.stderr.contains("whole floor"),
        "{}",
        r.stderr
    );
    let r = pdr(&[
        "track",
        walk.to_str().unwrap(),
        "--no-map",
        "--storey",
        "0.2",
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("events.storey_m"), "{}", r.stderr);
    let b = dir.path().join("b.toml");
    std::fs::write(
        &b,
        "[[floors]]\nindex = 0\nmap = \"nowhere.toml\"\nlevel = 3\n",
    )
    .unwrap();
    let r = pdr(&["map", b.to_str().unwrap()]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("b.toml") && r.stderr.contains("level"),
        "{}",
        r.stderr
    );
}
