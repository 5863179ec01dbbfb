//! Event detection on simulated walks with known events, and quiet on real walks that
//! open no doors; the filter with detected door events.

mod common;
use common::{data, f, fixture, fixtures, pdr};

fn simulate(dir: &std::path::Path, seed: &str) -> std::path::PathBuf {
    let out = dir.join(format!("walk{seed}"));
    let r = pdr(&[
        "simulate",
        "--minutes",
        "3",
        "--seed",
        seed,
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    out
}

#[test]
fn detectors_find_the_simulated_doors_and_stills_and_the_clock() {
    let dir = tempfile::tempdir().unwrap();
    for s in ["11", "12", "13"] {
        simulate(dir.path(), s);
    }
    let r = pdr(&["eval", "events", dir.path().to_str().unwrap(), "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let (door, still) = (&v["pooled"]["door"], &v["pooled"]["still"]);
    // Measured on 20 five-minute walks: door precision and recall 1.000, still 0.971 /
    // 0.980; clock offset within 1 ms.
    assert!(f(&door["truth"]) >= 10.0, "{door}");
    assert!(
        f(&door["precision"]) >= 0.9 && f(&door["recall"]) >= 0.9,
        "{door}"
    );
    assert!(
        f(&still["precision"]) >= 0.9 && f(&still["recall"]) >= 0.9,
        "{still}"
    );
    assert!(f(&v["max_abs_offset_error_s"]) < 0.05, "{v}");
    // The filter with detected door events beats the filter without (p75).
    let p75 = |extra: &[&str]| {
        let mut a = vec![
            "eval",
            "track",
            dir.path().to_str().unwrap(),
            "--map",
            "auto",
            "--json",
        ];
        a.extend_from_slice(extra);
        let r = pdr(&a);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        f(&v["pooled"]["filter"]["all"]["p75"])
    };
    let (without, detected) = (p75(&[]), p75(&["--events", "detect"]));
    // Measured on 20 walks (seeds 1-20): p75 4.36 m without, 2.53 m with detected doors.
    // On these few walks the gain is smaller (3.83 against 4.43 m): a generous floor.
    assert!(
        detected < 0.9 * without,
        "with detected doors {detected} m, without {without} m"
    );
}

/// Doors per minute detected on `paths` with the phone taken as the wrist.
fn false_doors(paths: &[std::path::PathBuf], min_minutes: f64) {
    let mut args = vec!["eval", "events", "--wrist", "phone", "--json"];
    args.extend(paths.iter().map(|p| p.to_str().unwrap()));
    let r = pdr(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let minutes = f(&v["minutes"]);
    let doors = v["pooled"]["door"]["detected"].as_f64().unwrap_or(0.0);
    assert!(minutes > min_minutes, "{minutes} minutes");
    assert!(
        doors / minutes <= 0.2,
        "{doors} false doors in {minutes:.1} minutes"
    );
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn the_door_detector_stays_quiet_on_real_walks() {
    // Real phones in hand, used as the wrist (no watch in these recordings): ILC F1 (25
    // traces, 17 minutes) and the six attitude walks (texting, swinging, pocket).
    let mut paths = vec![data().join("ilc/site1/F1")];
    for m in [
        "Dist_FrontPocket",
        "Dist_Swinging",
        "Dist_Texting",
        "NoDist_FrontPocket",
        "NoDist_Swinging",
        "NoDist_Texting",
    ] {
        paths.push(data().join(format!("attitude/Thibaud_Nexus5_{m}")));
    }
    // Measured: 0 doors in 29 minutes.
    false_doors(&paths, 20.0);
}

#[test]
fn no_false_doors_on_the_fixture_walks() {
    // Measured: 0 doors in 3.3 minutes.
    false_doors(
        &[
            fixtures().join("ilc/site1"),
            fixture("attitude/Thibaud_Nexus5_NoDist_Texting"),
        ],
        3.0,
    );
    // Without a watch and without --wrist phone, doors cannot be detected, and pdr says so.
    let rec = fixture("ilc/site1/F4/path_data_files/5ddb656fc5b77e0006b1792e.txt.gz");
    let r = pdr(&["events", rec.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("no watch"), "{}", r.stderr);
}

/// The detectors' thresholds are settings: a looser turn finds more turns.
#[test]
fn detector_thresholds_are_settings() {
    let rec = pdr::io::read(
        &common::fixture("ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz"),
        None,
    )
    .unwrap();
    let sh = pdr::pipeline::steps_and_headings(&rec, &Default::default()).unwrap();
    let turns = |s: &pdr::settings::EventSettings| {
        pdr::events::detect(&rec, &sh.steps, s)
            .unwrap()
            .events
            .iter()
            .filter(|e| e.kind.starts_with("turn"))
            .count()
    };
    let mut s = pdr::settings::EventSettings::default();
    let normal = turns(&s);
    s.turn_min_deg = 20.0;
    s.turn_within_s = 4.0;
    let loose = turns(&s);
    assert!(loose > normal, "{normal} turns, {loose} at 20° within 4 s");
    let bad = pdr::Settings::from_toml_str("[events]\nturn_min_deg = 0\n", "default");
    assert!(bad.unwrap_err().to_string().contains("events.turn_min_deg"));
}
