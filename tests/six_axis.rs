//! Six-axis recordings (no magnetometer): every command runs, the heading is relative, the
//! particle filter learns the heading offset from the walls.

mod common;
use common::{f, pdr};

#[test]
fn a_walk_without_its_magnetometer_goes_through_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("walk");
    let w = out.to_str().unwrap();
    let r = pdr(&["simulate", "--minutes", "3", "--seed", "1", "-o", w]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let map = out.join("map.toml");
    let m = map.to_str().unwrap();
    // Attitude: six-axis, said so.
    let r = pdr(&["attitude", w, "--ignore-sensor", "magnetometer"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.lines().count() > 10_000, "{}", r.stdout.len());
    // Events and steps need no magnetometer either.
    for cmd in ["events", "steps"] {
        let r = pdr(&[cmd, w, "--ignore-sensor", "mag"]);
        assert_eq!(r.code, 0, "{cmd}: {}", r.stderr);
    }
    // The particle filter: the same walk with and without the magnetometer.
    let mean = |extra: &[&str]| {
        let mut a = vec!["eval", "track", w, "--map", m, "--json"];
        a.extend_from_slice(extra);
        f(&common::pdr_json(&a)["pooled"]["filter"]["all"]["mean"])
    };
    let nine = mean(&[]);
    let six = mean(&["--ignore-sensor", "magnetometer"]);
    // Measured (seed 1): 1.90 m with the magnetometer, 4.32 m without; a filter that did
    // not learn the offset walks off the map's corridors (> 10 m).
    assert!(nine < 3.0, "nine-axis {nine} m");
    assert!(six < 7.0, "six-axis {six} m (nine-axis {nine} m)");
    // Without a map a start heading turns the relative path: it leaves in that direction,
    // turned from the nine-axis path by the start heading less the first measured one.
    let path = |extra: &[&str]| -> Vec<Vec<f64>> {
        let mut a = vec!["track", w, "--no-map"];
        a.extend_from_slice(extra);
        let r = pdr(&a);
        assert_eq!(r.code, 0, "{}", r.stderr);
        common::csv_rows(&r.stdout)
    };
    let six = path(&["--ignore-sensor", "mag", "--start", "0,0,90"]);
    let nine = path(&["--start", "0,0"]);
    assert_eq!(six[0][3], 90.0, "{:?}", six[0]);
    let bearing = |rows: &[Vec<f64>]| {
        let r = rows.iter().find(|r| r[1].hypot(r[2]) > 2.0).unwrap();
        (r[1] - rows[0][1]).atan2(r[2] - rows[0][2]).to_degrees()
    };
    let turned = bearing(&six) - bearing(&nine);
    let expect = 90.0 - nine[0][3];
    let d = (turned - expect + 540.0).rem_euclid(360.0) - 180.0;
    assert!(d.abs() < 10.0, "turned {turned}°, expected {expect}°");
    // With the magnetometer a given start heading wins too: the nine-axis path is the
    // six-axis one (same turn), and the tracker says by how much it turned it.
    let r = pdr(&["track", w, "--no-map", "--start", "0,0,90"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("start heading 90.0° given"),
        "{}",
        r.stderr
    );
    let nine_turned = common::csv_rows(&r.stdout);
    assert_eq!(nine_turned[0][3], 90.0, "{:?}", nine_turned[0]);
    let d = (bearing(&nine_turned) - bearing(&nine) - expect + 540.0).rem_euclid(360.0) - 180.0;
    assert!(
        d.abs() < 1.0,
        "nine-axis turned by {d}° off the start heading"
    );
    // An unknown sensor name is a usage error that lists the names.
    let r = pdr(&["steps", w, "--ignore-sensor", "compass"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("magnetometer, gyroscope"), "{}", r.stderr);
}
