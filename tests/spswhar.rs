//! The sp-sw-har recordings (phone in a trouser pocket + watch, six axes, every sample
//! labelled): the reader, six-axis events and their scores against the labelled segments.

mod common;
use common::{f, pdr};

fn pooled(dir: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let mut a = vec!["eval", "events", dir.to_str().unwrap(), "--json"];
    a.extend_from_slice(extra);
    common::pdr_json(&a)["pooled"].clone()
}

#[test]
fn the_fixture_execution_has_its_turns_and_posture_changes() {
    let dir = common::fixture("sp-sw-har");
    let p = pooled(&dir, &[]);
    // One execution: stand up, two turns (left, right), sit down; every one found inside
    // its labelled segment, the turns in their directions.
    for (k, n) in [("stand_up", 1.0), ("sit_down", 1.0), ("turn", 2.0)] {
        assert_eq!(f(&p[k]["truth"]), n, "{k}: {p}");
        assert_eq!(f(&p[k]["matched"]), n, "{k}: {p}");
        assert_eq!(f(&p[k]["detected"]), n, "{k}: {p}");
    }
    assert_eq!(f(&p["turn"]["direction_right"]), 1.0);
    // The reader: both devices, no magnetometer, labels as segments.
    let rec = pdr::io::read(&dir.join("s01/s01_01_sw.csv.gz"), None).unwrap();
    assert_eq!(rec.name, "s01_01");
    assert_eq!(rec.devices.len(), 2);
    assert_eq!(rec.truth.activities.as_ref().unwrap().len(), 8);
    // Tracking without a map runs six-axis.
    let rec_path = dir.join("s01/s01_01_sp.csv.gz");
    let r = pdr(&[
        "track",
        rec_path.to_str().unwrap(),
        "--no-map",
        "--start",
        "0,0",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.lines().count() > 5, "{}", r.stdout);
    // A device the recording lacks is an error naming the file and what it has.
    let r = pdr(&["events", rec_path.to_str().unwrap(), "--device", "glasses"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("s01_01_sp.csv.gz") && r.stderr.contains("it has phone, watch"),
        "{}",
        r.stderr
    );
    // A broken line of the pair is an error at its file and line.
    let dir2 = tempfile::tempdir().unwrap();
    let bad = dir2.path().join("s09_09_sp.csv");
    std::fs::write(
        &bad,
        "x_acc,y_acc,z_acc,x_gyro,y_gyro,z_gyro,timestamp,label\n1,2,3,0,0,0,1000,SEATED\n1,2,x,0,0,0,1010,SEATED\n",
    )
    .unwrap();
    let r = pdr(&["info", bad.to_str().unwrap()]);
    assert_ne!(r.code, 0);
    assert!(r.stderr.contains("s09_09_sp.csv:3:"), "{}", r.stderr);
}

#[test]
#[ignore = "needs the data sets: ../shared/data/sp-sw-har"]
fn turns_and_posture_changes_on_every_execution() {
    let dir = common::data().join("sp-sw-har");
    let p = pooled(&dir, &[]);
    // Measured (s01-s12, 115 executions): turn recall 0.991, precision 0.996, direction
    // 0.996; stand_up 0.991 / 1.000, sit_down 0.930 / 1.000.
    assert_eq!(f(&p["turn"]["truth"]), 230.0);
    for (k, floor) in [("turn", 0.95), ("stand_up", 0.9), ("sit_down", 0.85)] {
        assert!(f(&p[k]["recall"]) >= floor, "{k}: {}", p[k]);
        assert!(f(&p[k]["precision"]) >= floor, "{k}: {}", p[k]);
    }
    assert!(f(&p["turn"]["direction_right"]) >= 0.95, "{}", p["turn"]);
    // The watch alone (measured: turn recall 0.896, precision 0.862, direction 0.995).
    let w = pooled(&dir, &["--device", "watch"]);
    assert!(f(&w["turn"]["recall"]) >= 0.8, "{}", w["turn"]);
    assert!(f(&w["turn"]["precision"]) >= 0.75, "{}", w["turn"]);
    // The watch's clock shifted by 1.5 s: recovered within 100 ms on 85 % of the
    // executions (82 % before the 0.5 s scale joined the correlation; within 50 ms on 75 %,
    // 71 % before; the devices' timestamps differ by ~30 ms).
    let r = pdr(&[
        "eval",
        "events",
        dir.to_str().unwrap(),
        "--json",
        "--shift-watch",
        "1.5",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let errs: Vec<f64> = v["recordings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| f(&r["offset_error_s"]).abs())
        .collect();
    let within = errs.iter().filter(|e| **e < 0.1).count() as f64 / errs.len() as f64;
    assert!(within >= 0.8, "{within}");
}
