//! The walk simulator end to end: its folder reads like any recording, and the pipeline
//! tracks it on the floor plan it wrote.

mod common;
use common::{f, pdr};

#[test]
fn a_simulated_walk_goes_through_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("walk");
    let r = pdr(&[
        "simulate",
        "--minutes",
        "5",
        "--seed",
        "1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    for f in [
        "phone.csv",
        "watch.csv",
        "truth_positions.csv",
        "truth_steps.csv",
        "truth_events.csv",
        "sim.toml",
        "map.toml",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let info = common::info_json(&out);
    assert_eq!(info["format"], "folder");
    assert_eq!(info["devices"].as_array().unwrap().len(), 2);
    // Steps against the simulator's heel strikes.
    let r = pdr(&["eval", "steps", out.to_str().unwrap(), "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let err = f(&v["recordings"][0]["count_error_pct"]).abs();
    assert!(err < 20.0, "step count error {err} %");
    // Tracking on the written map, with and without the true door events.
    let map = out.join("map.toml");
    let ev = out.join("truth_events.csv");
    let mean = |extra: &[&str]| {
        let mut a = vec![
            "eval",
            "track",
            out.to_str().unwrap(),
            "--map",
            map.to_str().unwrap(),
            "--json",
        ];
        a.extend_from_slice(extra);
        let r = pdr(&a);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        (
            f(&v["pooled"]["filter"]["all"]["mean"]),
            f(&v["pooled"]["shs"]["all"]["mean"]),
        )
    };
    let (pf, shs) = mean(&[]);
    let (with, _) = mean(&["--events", ev.to_str().unwrap()]);
    // Measured (seed 1): filter 2.08 m, SHS 7.20 m; with the true door events 1.63 m.
    assert!(pf < 0.8 * shs, "filter {pf} m vs SHS {shs} m");
    assert!(with < pf, "with door events {with} m, without {pf} m");
    // Bad input: a route through a wall.
    let other = dir.path().join("other");
    let r = pdr(&[
        "simulate",
        "--route",
        "2,10;8.05,4",
        "-o",
        other.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("no walkable path"), "{}", r.stderr);
    // An existing walk is not overwritten without --force; the flags win over the file.
    let before = std::fs::read(out.join("phone.csv")).unwrap();
    let r = pdr(&["simulate", "--minutes", "1", "-o", out.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--force"), "{}", r.stderr);
    assert_eq!(std::fs::read(out.join("phone.csv")).unwrap(), before);
    let settings = dir.path().join("sim.toml");
    std::fs::write(&settings, "minutes = 3.0\nseed = 5\n").unwrap();
    let r = pdr(&[
        "simulate",
        "--minutes",
        "1",
        "--settings",
        settings.to_str().unwrap(),
        "--force",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let info = common::info_json(&out);
    let dur = f(&common::stream(&info, "accelerometer")["duration_s"]);
    assert!(
        dur < 90.0,
        "--minutes 1 must win over the file's 3: {dur} s"
    );
    let written = std::fs::read_to_string(out.join("sim.toml")).unwrap();
    assert!(written.contains("seed = 5"), "{written}");
}

/// A recording whose phone stops for a while (a dropped connection, the app paused): the
/// steps there are lost, and `track` says so with the gap's time and length.
#[test]
fn a_gap_in_the_samples_is_told() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("walk");
    let r = pdr(&["simulate", "--minutes", "1", "-o", out.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let track = || pdr(&["track", out.to_str().unwrap(), "--no-map", "-o", "-"]);
    let r = track();
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(!r.stderr.contains("stops for"), "{}", r.stderr);
    // Every sample from 20 s to 32 s out.
    let phone = out.join("phone.csv");
    let text = std::fs::read_to_string(&phone).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| {
            l.split(',')
                .next()
                .and_then(|t| t.parse::<f64>().ok())
                .is_none_or(|t| !(20.0..32.0).contains(&t))
        })
        .collect();
    std::fs::write(&phone, kept.join("\n") + "\n").unwrap();
    let r = track();
    assert_eq!(r.code, 0, "{}", r.stderr);
    let said = format!(
        "warning: {}: the accelerometer stops for 12.0 s at t = 20.0 s",
        out.display()
    );
    assert!(r.stderr.contains(&said), "{}", r.stderr);
}
