//! The IPIN 2023 logfiles of `../shared/data/ipin2023` (issue 13): pdr reads them directly,
//! with the POSI waypoints in metres and their floors, and evaluates them.

mod common;

#[test]
#[ignore = "needs the data sets: ../shared/data/ipin2023"]
fn the_ipin_trials_read_and_evaluate() {
    let dir = common::data().join("ipin2023/trials");
    let paths = pdr::io::find_recordings(std::slice::from_ref(&dir)).unwrap();
    assert_eq!(paths.len(), 25);
    for p in &paths {
        let rec = pdr::io::read(p, None).unwrap();
        assert_eq!(rec.format, pdr::Format::Ipin);
        let w = rec.truth.waypoints.as_ref().unwrap();
        assert!(
            w.len() >= 10 && w.iter().all(|w| w.floor.is_some()),
            "{}",
            rec.name
        );
        // The walks stay within a museum: under 200 m from the first point.
        assert!(w.iter().all(|w| w.x.hypot(w.y) < 200.0), "{}", rec.name);
        for k in [
            "accelerometer",
            "gyroscope",
            "magnetometer",
            "rotation_vector",
            "pressure",
        ] {
            let s = rec.stream(pdr::SensorKind::from_name(k).unwrap()).unwrap();
            assert!(s.len() > 1000 || k == "pressure", "{} {k}", rec.name);
        }
        let model = rec.devices[0].model.as_deref().unwrap_or("");
        assert!(
            model.contains("SM-A520F") || model.contains("SM-G930F"),
            "{model}"
        );
    }
    let r = common::pdr(&["eval", "track", dir.to_str().unwrap(), "--no-map", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["recordings"].as_array().unwrap().len(), 25);
    assert!(v["pooled"]["shs"]["all"]["n"].as_u64().unwrap() > 300);
    // The bias learnt while standing, the field reset after the recalibration (7.93 m
    // without them, T25 repetition 3 alone 40.0 → 4.7 m), the bias-learning filter alongside
    // (4.45 / 5.73 m) and the attitude smoothed backward: measured 3.50 / 4.48 m, no walk
    // worse than 7.6 m mean (issue 13's targets 4.0 / 5.0 m, 12 m).
    let mean = v["pooled"]["shs"]["all"]["mean"].as_f64().unwrap();
    let p75 = v["pooled"]["shs"]["all"]["p75"].as_f64().unwrap();
    assert!(mean < 4.3 && p75 < 5.4, "pooled mean {mean}, p75 {p75}");
    for r in v["recordings"].as_array().unwrap() {
        let m = r["stats"]["shs"]["mean"].as_f64().unwrap();
        assert!(m < 12.0, "{}: mean {m}", r["name"]);
    }
    let t25r3 = v["recordings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"] == "IPIN2023_T3_TrainingTrial25_repetition03")
        .unwrap();
    let m = t25r3["stats"]["shs"]["mean"].as_f64().unwrap();
    assert!(m < 8.0, "T25 repetition 3: mean {m}");
    // T25 repetition 4's gyroscope has a bias that neither rest nor standing teach: the
    // bias-learning filter takes over (measured 2.42 m mean, 2.58 forward only; 6.04
    // without it) and says so.
    let name = "IPIN2023_T3_TrainingTrial25_repetition04";
    let t25r4 = v["recordings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"] == name)
        .unwrap();
    let m = t25r4["stats"]["shs"]["mean"].as_f64().unwrap();
    assert!(m < 4.0, "T25 repetition 4: mean {m}");
    let path = dir.join(format!("{name}.txt.gz"));
    let r = common::pdr(&["track", path.to_str().unwrap(), "--no-map", "-o", "-"]);
    assert!(
        r.stderr
            .contains("the attitude filter with a bias state took over"),
        "{}",
        r.stderr
    );
    // Floors from the barometer alone (issue 14): every waypoint of the 24 one-floor walks
    // on its floor, and the walk down two floors and back twice (measured: all 11 right,
    // four changes of 5.6-5.8 m).
    for r in v["recordings"].as_array().unwrap() {
        let name = r["name"].as_str().unwrap();
        let hit = r["floors"]["shs"]["hit_rate"].as_f64().unwrap();
        if name.contains("Trial52") {
            assert!(hit >= 0.9, "{name}: floor hit rate {hit}");
            assert_eq!(r["floor_changes"], 4, "{name}");
        } else {
            assert_eq!(hit, 1.0, "{name}");
            assert_eq!(r["floor_changes"], 0, "{name}");
        }
    }
    // The trajectory in WGS84 too: it starts on the first POSI's latitude and longitude
    // (TrainingTrial01 repetition 1: 49.461316433032, 11.110964442580).
    let one = dir.join("IPIN2023_T3_TrainingTrial01_repetition01.txt.gz");
    let r = common::pdr(&["track", one.to_str().unwrap(), "--no-map"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mut lines = r.stdout.lines();
    assert_eq!(lines.next(), Some("t,x,y,heading,floor,lat,lon"));
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((first[5] - 49.461316433032).abs() < 1e-7, "{first:?}");
    assert!((first[6] - 11.110964442580).abs() < 1e-7, "{first:?}");
    // The declination at the museum on the logfile's day (README: about +4.0°).
    let r = common::pdr(&[
        "track",
        one.to_str().unwrap(),
        "--no-map",
        "--declination",
        "auto",
    ]);
    assert!(
        r.stderr.contains("declination 4.0") && r.stderr.contains("on 2023-06-14"),
        "{}",
        r.stderr
    );
    let ipin = v["pooled_floors"]["shs"]["all"]["ipin_p75"]
        .as_f64()
        .unwrap();
    assert!(ipin < 12.0, "IPIN score {ipin}");
}

/// The handling phase: every logfile opens with ~35 s of figure-eight calibration waving,
/// then standing, before the first POSI. The handling gate keeps most of its peaks from
/// counting as steps (measured: 959 ungated → 5 over the 25 logfiles, at most 2 a
/// logfile; the rate tests alone 371, with the smooth test 148, with the holds 75, with
/// the yaw test 34, with the first steps judged on the first full window 12, and on the
/// window a second later too 5); the walks after the first POSI lose none: 3826 steps
/// either way. Issue 13 asks for at most 3 a logfile.
#[test]
#[ignore = "needs the data sets: ../shared/data/ipin2023"]
fn the_calibration_waving_is_mostly_not_steps() {
    let dir = common::data().join("ipin2023/trials");
    let paths = pdr::io::find_recordings(std::slice::from_ref(&dir)).unwrap();
    let on = pdr::steps::DetectorSettings::default();
    let off = pdr::steps::DetectorSettings {
        handling_rate2: 0.0,
        handling_rate3: 0.0,
        handling_smooth_rate3: 0.0,
        handling_hold_s: 0.0,
        handling_smooth_hold_s: 0.0,
        handling_yaw_sd: 0.0,
        ..on.clone()
    };
    let (mut before, mut walk) = ([0usize; 2], [0usize; 2]);
    let mut most = 0;
    for p in &paths {
        let rec = pdr::io::read(p, None).unwrap();
        let t0 = rec.truth.waypoints.as_ref().unwrap()[0].t;
        for (i, s) in [&on, &off].into_iter().enumerate() {
            let steps = pdr::steps::detect_steps(&rec, s).unwrap();
            let n = steps.iter().filter(|s| s.t < t0).count();
            if i == 0 {
                most = most.max(n);
            }
            before[i] += n;
            walk[i] += steps.iter().filter(|s| s.t >= t0).count();
        }
    }
    assert!(
        before[1] > 800,
        "ungated: {} steps before the walks",
        before[1]
    );
    assert!(
        before[0] <= paths.len() / 2 && (before[0] as f64) < 0.02 * before[1] as f64 && most <= 3,
        "gated {} of {} steps before the walks, {most} in one logfile",
        before[0],
        before[1]
    );
    assert!(
        walk[0] as f64 >= 0.998 * walk[1] as f64,
        "the walks keep their steps: {} of {}",
        walk[0],
        walk[1]
    );
}

/// Step lengths calibrated on training logfiles: `pdr fit-steps` takes the lines between the
/// POSI on one floor as walks of known length. Fitted on repetitions 01-02 (and T52), scored
/// on repetitions 03-04: measured K 0.270 (the default 0.3076 walks these walkers 10 % long
/// against the POSI), `--no-map` mean / p75 3.84 / 4.92 → 3.04 / 4.26 m. Each trial scored
/// with K fitted on the other six: 3.50 / 4.48 → 2.89 / 3.73 m (K 0.273-0.276).
#[test]
#[ignore = "needs the data sets: ../shared/data/ipin2023"]
fn step_lengths_fitted_on_other_logfiles_shorten_the_walks() {
    let dir = common::data().join("ipin2023/trials");
    let paths = pdr::io::find_recordings(std::slice::from_ref(&dir)).unwrap();
    let (train, test): (Vec<String>, Vec<String>) = paths
        .iter()
        .map(|p| p.display().to_string())
        .partition(|p| !p.contains("repetition03") && !p.contains("repetition04"));
    assert_eq!((train.len(), test.len()), (13, 12));
    let tmp = tempfile::tempdir().unwrap();
    let prof = tmp.path().join("ipin.toml");
    let prof = prof.to_str().unwrap();
    let mut args = vec!["fit-steps", "--height", "1.70", "-o", prof];
    args.extend(train.iter().map(String::as_str));
    let r = common::pdr(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let p = pdr::steps::Profile::load(std::path::Path::new(prof)).unwrap();
    assert!((0.24..0.29).contains(&p.k), "K {}", p.k);
    let score = |profile: Option<&str>| {
        let mut args = vec!["eval", "track", "--no-map", "--json"];
        if let Some(p) = profile {
            args.extend(["--profile", p]);
        }
        args.extend(test.iter().map(String::as_str));
        let r = common::pdr(&args);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        v["pooled"]["shs"]["all"]["mean"].as_f64().unwrap()
    };
    let (default, fitted) = (score(None), score(Some(prof)));
    assert!(
        fitted < default - 0.5 && fitted < 3.4,
        "the fitted profile {fitted:.2} m against the default's {default:.2} m"
    );
}
