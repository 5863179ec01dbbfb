//! Attitude on the Inria walks: calibration from the phone's calibration recordings, the EKF
//! against motion capture (generous floors; measured figures in the docs), and the
//! commands' outputs and errors. The fixtures hold 40 s of one walk and the d1 calibration
//! recordings; the six whole walks are in the data sets.

mod common;
use common::{data, f, fixtures, pdr};
use std::path::{Path, PathBuf};

fn att() -> PathBuf {
    data().join("attitude")
}

fn calibrate(set: &str, dir: &Path) -> String {
    calibrate_in(&att(), set, dir)
}

fn calibrate_in(root: &Path, set: &str, dir: &Path) -> String {
    let out = dir.join(format!("mag_{set}.toml"));
    let rec = root.join(format!("calib_mag_Nexus5_{set}"));
    let r = pdr(&[
        "calibrate",
        rec.to_str().unwrap(),
        "--sensor",
        "mag",
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    // Measured: 7.1 % → 1.4 % (d1), 6.8 % → 1.4 % (d2).
    assert!(f(&v["residual_before"]) > 0.05, "{v}");
    assert!(f(&v["residual_after"]) < 0.03, "{v}");
    // The hard-iron offset is about (60, −36…−80, 410) µT.
    assert!((f(&v["offset"][2]) - 410.0).abs() < 15.0, "{v}");
    out.display().to_string()
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn ekf_against_motion_capture() {
    let dir = tempfile::tempdir().unwrap();
    // The benchmark pairs NoDist walks with calibration set d1 and Dist walks with d2.
    for (dist, set, floor) in [("NoDist", "d1", 4.0), ("Dist", "d2", 10.0)] {
        let calib = calibrate(set, dir.path());
        let walks: Vec<String> = ["Texting", "Swinging", "FrontPocket"]
            .iter()
            .map(|m| {
                att()
                    .join(format!("Thibaud_Nexus5_{dist}_{m}"))
                    .display()
                    .to_string()
            })
            .collect();
        let mut args = vec![
            "eval",
            "attitude",
            "--declination",
            "1.47",
            "--json",
            "--calib",
            &calib,
        ];
        args.extend(walks.iter().map(String::as_str));
        let r = pdr(&args);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        let mean = f(&v["summary"]["pdr_mean_angle_deg"]);
        // Measured: 2.12° (NoDist), 6.11° (Dist) with the attitude smoothed backward; the
        // forward filter 2.37° and 8.41°.
        assert!(mean <= floor, "{dist}: mean angle error {mean}°");
        for rec in v["recordings"].as_array().unwrap() {
            let ours = f(&rec["pdr"]["angle_deg"]["mean"]);
            let rv = f(&rec["rotation_vector"]["angle_deg"]["mean"]);
            assert!(
                ours < rv,
                "{}: pdr {ours}° vs rotation vector {rv}°",
                rec["name"]
            );
            assert!(rec["pdr"]["frames"].as_u64().unwrap() > 5000);
        }
    }
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn thesis_preset_runs_and_is_worse() {
    let w = att().join("Thibaud_Nexus5_NoDist_Swinging");
    let w = w.to_str().unwrap();
    let get = |preset: &str| {
        let r = pdr(&[
            "eval",
            "attitude",
            w,
            "--declination",
            "1.47",
            "--attitude-preset",
            preset,
            "--json",
        ]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        f(&v["summary"]["pdr_mean_angle_deg"])
    };
    let (thesis, default) = (get("thesis"), get("default"));
    // Measured: 12.0° and 2.5°.
    assert!(
        default < 5.0 && thesis > default,
        "thesis {thesis}°, default {default}°"
    );
}

/// The fixture's 40 s of the NoDist texting walk, with the fixture's d1 calibration.
#[test]
fn ekf_and_headings_on_the_fixture_walk() {
    let root = fixtures().join("attitude");
    let dir = tempfile::tempdir().unwrap();
    let calib = calibrate_in(&root, "d1", dir.path());
    let w = root.join("Thibaud_Nexus5_NoDist_Texting");
    let w = w.to_str().unwrap();
    let args = ["--declination", "1.47", "--json", "--calib", &calib, w];
    let r = pdr(&[&["eval", "attitude"], &args[..]].concat());
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let rec = &v["recordings"][0];
    // Measured: pdr 3.0°, the phone's rotation vector 3.7°, 2060 frames.
    let ours = f(&rec["pdr"]["angle_deg"]["mean"]);
    let rv = f(&rec["rotation_vector"]["angle_deg"]["mean"]);
    assert!(
        ours < 5.0 && ours < rv,
        "pdr {ours}° vs rotation vector {rv}°"
    );
    assert!(rec["pdr"]["frames"].as_u64().unwrap() > 1900);
    let r = pdr(&[&["eval", "headings"], &args[..]].concat());
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let rec = &v["recordings"][0];
    // Measured: 54 steps, mean 19.0°, median 18.3° (texting holds the phone ~15° off).
    let mean = f(&rec["abs_error_deg"]["mean"]);
    assert!(mean < 30.0, "{rec}");
    assert!(rec["steps"].as_u64().unwrap() >= 45, "{rec}");
}

#[test]
fn attitude_csv_and_errors() {
    let w = fixtures().join("attitude/Thibaud_Nexus5_NoDist_Texting");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("att.csv");
    let r = pdr(&[
        "attitude",
        w.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--euler",
        "--rate",
        "50",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // No comment line: the CSV loads with any reader and no options; provenance on stderr.
    assert!(r.stderr.contains("magnetic north"), "{}", r.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,qw,qx,qy,qz,yaw_deg,pitch_deg,roll_deg")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    // The fixture's 40 s at 50 Hz.
    assert!((1950..2010).contains(&rows.len()), "{} rows", rows.len());
    for r in &rows {
        let n = (r[1] * r[1] + r[2] * r[2] + r[3] * r[3] + r[4] * r[4]).sqrt();
        assert!((n - 1.0).abs() < 1e-5);
    }
    // Texting: the phone lies nearly flat, so pitch and roll stay small.
    let flat = rows
        .iter()
        .filter(|r| r[6].abs() < 30.0 && r[7].abs() < 30.0)
        .count();
    assert!(flat as f64 > 0.95 * rows.len() as f64);

    // A bad calibration file names the file and line; a recording without a gyroscope says so.
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "sensor = \"magnetometer\"\nmethod = \"ellipsoid\"\noffset = [1, 2]\n",
    )
    .unwrap();
    let r = pdr(&[
        "attitude",
        w.to_str().unwrap(),
        "--calib",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("bad.toml:"), "{}", r.stderr);
    let ox = fixtures().join("oxford-steps/optimisation/Pixel_Jamie_Hard_InHand_1");
    let r = pdr(&["attitude", ox.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("gyroscope"), "{}", r.stderr);
}

#[test]
fn gyro_bias_from_the_still_recording() {
    // The fixture holds the recording's first 12 s.
    let rec = fixtures().join("attitude/calib_gyr_Nexus5_d1");
    let r = pdr(&[
        "calibrate",
        rec.to_str().unwrap(),
        "--sensor",
        "gyro",
        "--json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    // Android's own drift estimate for this phone: z about 0.07 rad/s.
    assert!((f(&v["offset"][2]) - 0.07).abs() < 0.01, "{v}");
    assert!(f(&v["still_s"]) > 10.0);
    assert!(f(&v["residual_after"]) < 0.005);
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn step_headings_against_the_walking_direction() {
    let dir = tempfile::tempdir().unwrap();
    for (dist, set) in [("NoDist", "d1"), ("Dist", "d2")] {
        let calib = calibrate(set, dir.path());
        let walks: Vec<String> = ["Texting", "Swinging", "FrontPocket"]
            .iter()
            .map(|m| {
                att()
                    .join(format!("Thibaud_Nexus5_{dist}_{m}"))
                    .display()
                    .to_string()
            })
            .collect();
        let mut args = vec![
            "eval",
            "headings",
            "--declination",
            "1.47",
            "--json",
            "--calib",
            &calib,
        ];
        args.extend(walks.iter().map(String::as_str));
        let r = pdr(&args);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        for rec in v["recordings"].as_array().unwrap() {
            // Measured: mean 10–18°, median 8.5–15.4° (texting holds the phone ~15° off).
            let mean = f(&rec["abs_error_deg"]["mean"]);
            let median = f(&rec["abs_error_deg"]["median"]);
            assert!(
                mean < 30.0 && median < 22.0,
                "{}: {mean}° / {median}°",
                rec["name"]
            );
            assert!(rec["steps"].as_u64().unwrap() >= 25, "{rec}");
        }
    }
}

/// `pdr attitude` reads only the files it needs of a Senslogs folder (not the rotation
/// vector, the linear acceleration or the motion capture): the library's `read_wanted`
/// gives the same streams it uses, and the attitude is the same.
#[test]
fn reading_only_the_wanted_streams_changes_nothing_it_uses() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/attitude/Thibaud_Nexus5_NoDist_Texting");
    let all = pdr::io::read(&dir, None).unwrap();
    let some = pdr::io::read_wanted(&dir, None, &pdr::io::Want::attitude()).unwrap();
    assert!(all.stream(pdr::SensorKind::RotationVector).is_some());
    assert!(all.truth.orientation.is_some());
    assert!(some.stream(pdr::SensorKind::RotationVector).is_none());
    assert!(some.stream(pdr::SensorKind::LinearAcceleration).is_none());
    assert!(some.truth.orientation.is_none());
    let run = |rec: &pdr::Recording| {
        let inputs = pdr::attitude::inputs(rec, &[]).unwrap();
        pdr::attitude::estimate(&inputs, &Default::default())
            .unwrap()
            .q
    };
    assert_eq!(run(&all), run(&some));
    // Without calibration files an uncalibrated stream is read only where the calibrated
    // one is missing.
    let least = pdr::io::read_wanted(&dir, None, &pdr::io::Want::attitude_with(false)).unwrap();
    assert!(
        least
            .stream(pdr::SensorKind::GyroscopeUncalibrated)
            .is_none()
    );
    assert!(
        some.stream(pdr::SensorKind::GyroscopeUncalibrated)
            .is_some()
    );
    assert_eq!(run(&all), run(&least));
}

/// The bias-injection test: 0.05 rad/s added to every axis of the six Senslogs
/// walks' gyroscope. The filters run forward (`smooth_heading` off) unless said. With the
/// bias state (`--attitude-preset uncalibrated`) the mean angle error rises by under 1° over
/// the clean run (measured 7.43° clean → 7.34° biased over the six walks); so it does with
/// the default filter, which runs the bias state alongside and takes its attitude once it
/// has found a bias over `gyro_bias_switch` (7.29° → 7.85°: the first 10-15 s of each walk
/// are the filter's without); without that second filter (which learns the bias only at
/// rest and while standing) it is a failure (7.29° → 35.1°). The default settings, which
/// smooth the attitude backward too: 4.64° → 5.18°.
#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn an_injected_gyroscope_bias_is_learnt_by_the_default_filter() {
    use pdr::eval::attitude::{AttitudeEval, score_recording};
    let walks: Vec<PathBuf> = ["NoDist", "Dist"]
        .iter()
        .flat_map(|d| {
            ["Texting", "Swinging", "FrontPocket"]
                .map(|m| att().join(format!("Thibaud_Nexus5_{d}_{m}")))
        })
        .collect();
    let mean = |settings: pdr::attitude::EkfSettings, bias: f64| -> f64 {
        let e = AttitudeEval {
            settings,
            skip_s: 5.0,
            ..Default::default()
        };
        let errs: Vec<f64> = walks
            .iter()
            .map(|w| {
                let mut rec = pdr::io::read(w, None).unwrap();
                for s in rec.devices[0].streams.iter_mut().filter(|s| {
                    matches!(
                        s.kind,
                        pdr::SensorKind::Gyroscope | pdr::SensorKind::GyroscopeUncalibrated
                    )
                }) {
                    for (i, v) in s.data.iter_mut().enumerate() {
                        // The first three columns are the rates (an uncalibrated stream's
                        // last three its bias estimate).
                        if i % s.columns.len() < 3 {
                            *v += bias;
                        }
                    }
                }
                score_recording(&rec, &e, false).unwrap().pdr.angle_deg.mean
            })
            .collect();
        errs.iter().sum::<f64>() / errs.len() as f64
    };
    let forward = |s: pdr::attitude::EkfSettings| pdr::attitude::EkfSettings {
        smooth_heading: false,
        ..s
    };
    let state = forward(pdr::attitude::EkfSettings::preset("uncalibrated").unwrap());
    let (clean, biased) = (mean(state.clone(), 0.0), mean(state, 0.05));
    assert!(
        biased - clean < 1.0,
        "with the bias state: {clean:.2}° → {biased:.2}°"
    );
    assert!(clean < 8.0, "clean with the bias state: {clean:.2}°");
    // The whole accelerometer gain teaches the bias the walker's accelerations.
    let whole = forward(pdr::attitude::EkfSettings {
        gyro_bias_acc_gain: 1.0,
        ..pdr::attitude::EkfSettings::uncalibrated()
    });
    let whole_biased = mean(whole, 0.05);
    assert!(
        whole_biased > biased,
        "the whole gain {whole_biased:.2}° against {biased:.2}°"
    );
    let default = forward(pdr::attitude::EkfSettings::default());
    let (clean, biased) = (mean(default.clone(), 0.0), mean(default, 0.05));
    assert!(
        biased - clean < 1.0,
        "the default filter: {clean:.2}° → {biased:.2}°"
    );
    assert!(clean < 7.5, "the default filter, clean: {clean:.2}°");
    let smoothed = pdr::attitude::EkfSettings::default();
    let (s_clean, s_biased) = (mean(smoothed.clone(), 0.0), mean(smoothed, 0.05));
    assert!(
        s_biased - s_clean < 1.0,
        "the default settings: {s_clean:.2}° → {s_biased:.2}°"
    );
    // The backward pass takes a third off the forward filter's error.
    assert!(
        s_clean < clean - 1.5,
        "smoothed {s_clean:.2}° against forward {clean:.2}°"
    );
    let single = forward(pdr::attitude::EkfSettings {
        gyro_bias_switch: 0.0,
        ..Default::default()
    });
    let (clean, biased) = (mean(single.clone(), 0.0), mean(single, 0.05));
    assert!(
        biased - clean > 10.0,
        "without the second filter: {clean:.2}° → {biased:.2}°"
    );
}
