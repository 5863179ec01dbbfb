//! `pdr info --json` on real recordings of each data set in ../shared/data gives the
//! stream counts, rates and ground truth that the data sets' READMEs state.

mod common;
use common::*;

use std::io::Read;

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn oxford_folder() {
    let v = info_json(&data().join("oxford-steps/optimisation/Pixel_Jamie_Hard_InHand_1"));
    assert_eq!(v["format"], "oxford");
    let acc = stream(&v, "accelerometer");
    // README: 66544 rows, 164.1 s, mean 405.4 Hz; regular dt 2.47 ms.
    assert_eq!(acc["samples"], 66544);
    assert!((f(&acc["duration_s"]) - 164.1).abs() < 0.1);
    assert!((f(&acc["rate_hz"]) - 405.4).abs() < 2.0);
    assert!(f(&acc["largest_gap_s"]) < 0.025, "gaps up to 22 ms");
    assert_eq!(v["ground_truth"]["steps"], 292);
    assert_eq!(v["metadata"]["carrying_mode"], "in_hand");

    let v = info_json(&data().join("oxford-steps/optimisation/Samsung_Jamie_Hard_InHand_1"));
    let acc = stream(&v, "accelerometer");
    assert_eq!(acc["samples"], 14537);
    assert!((f(&acc["rate_hz"]) - 100.0).abs() < 1.0);
    assert_eq!(v["ground_truth"]["steps"], 265);
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn oxford_ground_truth_matches_the_authors_stats_for_all_48() {
    let dir = data().join("oxford-steps/optimisation");
    let mut gz =
        flate2::read::GzDecoder::new(std::fs::File::open(dir.join("stats.csv.gz")).unwrap());
    let mut stats = String::new();
    gz.read_to_string(&mut stats).unwrap();
    let mut checked = 0;
    for line in stats.lines().skip(1) {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() < 7 || f[0].starts_with("_Patient") {
            continue;
        }
        let rec = pdr::io::read(&dir.join(f[0]), None).unwrap();
        let steps = rec.truth.steps.as_ref().unwrap().len();
        assert_eq!(steps.to_string(), f[6], "{}", f[0]);
        // Every ground-truth step lies inside the accelerometer time range.
        let acc = rec.require(pdr::SensorKind::Accelerometer).unwrap();
        let (t0, t1) = (acc.t[0], acc.t[acc.len() - 1]);
        assert!(
            rec.truth
                .steps
                .as_ref()
                .unwrap()
                .iter()
                .all(|&t| t >= t0 && t <= t1)
        );
        checked += 1;
    }
    assert_eq!(checked, 48);
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn sle_walk() {
    let v = info_json(
        &data().join("sle/person01/test_path1/pocket_position_normal_walking_speed.json.gz"),
    );
    assert_eq!(v["format"], "sle");
    for s in ["accelerometer", "linear_acceleration", "orientation"] {
        let st = stream(&v, s);
        assert_eq!(st["samples"], 2001);
        assert!((f(&st["rate_hz"]) - 100.0).abs() < 1e-6);
    }
    assert_eq!(v["ground_truth"]["distance_m"], 15.196);
    assert_eq!(v["metadata"]["person_height_m"], 1.7);
    assert_eq!(v["metadata"]["carrying_mode"], "pocket");
    assert_eq!(v["metadata"]["extra"]["person"], "person01");
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn sle_gravity_is_restored() {
    // README: mean |linear_acceleration + g_dev| is 9.86 m/s² (median over files), 9.6-12.7.
    let rec = pdr::io::read(
        &data().join("sle/person03/test_path1/hand-reading_position_fast_walking_speed.json.gz"),
        None,
    )
    .unwrap();
    let acc = rec.require(pdr::SensorKind::Accelerometer).unwrap();
    let mean: f64 = (0..acc.len()).map(|i| acc.vec3(i).norm()).sum::<f64>() / acc.len() as f64;
    assert!((9.5..12.8).contains(&mean), "{mean}");
    assert!(acc.len() >= 1000, "fast 15 m walk lasts at least 10 s");
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn senslogs_attitude_recording() {
    let v = info_json(&data().join("attitude/Thibaud_Nexus5_NoDist_Texting"));
    assert_eq!(v["format"], "senslogs");
    for (s, hz) in [
        ("accelerometer", 198.6),
        ("gyroscope", 198.6),
        ("gyroscope_uncalibrated", 198.6),
        ("magnetometer", 49.65),
        ("magnetometer_uncalibrated", 49.65),
        ("rotation_vector", 202.0),
    ] {
        let st = stream(&v, s);
        assert!(
            (f(&st["rate_hz"]) - hz).abs() < 0.5,
            "{s}: {}",
            st["rate_hz"]
        );
        assert!((f(&st["duration_s"]) - 120.0).abs() < 1.0, "{s}");
    }
    // index.csv: 7200 ground-truth rows from -0.963333 to 119.02 s.
    assert_eq!(v["ground_truth"]["orientation"], 7200);
    assert_eq!(v["ground_truth"]["positions"], 7200);
    assert_eq!(v["devices"][0]["model"], "LGE Nexus 5");

    let rec = pdr::io::read(
        &data().join("attitude/Thibaud_Nexus5_Dist_FrontPocket"),
        None,
    )
    .unwrap();
    let gt = rec.truth.orientation.as_ref().unwrap();
    assert_eq!(gt.len(), 6068);
    assert!((gt[0].t - 1.946667).abs() < 1e-6 && (gt[gt.len() - 1].t - 121.93).abs() < 1e-6);
    // The hard-iron offset sits in the uncalibrated magnetometer: raw - bias = calibrated.
    let raw = rec
        .require(pdr::SensorKind::MagnetometerUncalibrated)
        .unwrap();
    let r = raw.row(0);
    let cal = rec.require(pdr::SensorKind::Magnetometer).unwrap();
    if (raw.t[0] - cal.t[0]).abs() < 1e-9 {
        assert!((r[0] - r[3] - cal.row(0)[0]).abs() < 1e-3);
    }
    assert!(r[5] > 300.0, "z hard iron about 410 µT");
}

#[test]
fn ilc_trace() {
    let v = info_json(&fixture(
        "ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz",
    ));
    assert_eq!(v["format"], "ilc");
    for s in [
        "accelerometer",
        "gyroscope",
        "magnetometer",
        "rotation_vector",
        "accelerometer_uncalibrated",
        "gyroscope_uncalibrated",
        "magnetometer_uncalibrated",
    ] {
        let st = stream(&v, s);
        assert_eq!(st["samples"], 525, "{s}");
        assert!((f(&st["rate_hz"]) - 50.0).abs() < 0.5, "{s}");
        assert!((f(&st["duration_s"]) - 10.4).abs() < 0.06, "{s}");
    }
    assert_eq!(v["ground_truth"]["waypoints"], 4);
    assert_eq!(v["devices"][0]["model"], "OPPO PBCM10");
    assert_eq!(v["metadata"]["extra"]["floor"], "B1");
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn ilc_all_125_traces_match_the_table() {
    let root = data().join("ilc");
    let tsv = std::fs::read_to_string(root.join("traces.tsv")).unwrap();
    let mut n = 0;
    for line in tsv.lines().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        let path = root
            .join("site1")
            .join(f[0])
            .join("path_data_files")
            .join(f[1]);
        let rec = pdr::io::read(&path, None).unwrap();
        let wp = rec.truth.waypoints.as_ref().unwrap();
        assert_eq!(wp.len().to_string(), f[3], "{}", f[1]);
        assert!(wp.windows(2).all(|w| w[0].t <= w[1].t), "sorted");
        let acc = rec.require(pdr::SensorKind::Accelerometer).unwrap();
        let dur = acc.t[acc.len() - 1] - acc.t[0];
        assert!(
            (dur - f[2].parse::<f64>().unwrap()).abs() < 0.051,
            "{}: {dur}",
            f[1]
        );
        // Path length of the waypoint polyline, as the table gives it.
        let len: f64 = wp
            .windows(2)
            .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
            .sum();
        assert!(
            (len - f[4].parse::<f64>().unwrap()).abs() < 0.051,
            "{}: {len}",
            f[1]
        );
        n += 1;
    }
    assert_eq!(n, 125);
}

#[test]
fn demo_runs_on_the_bundled_sample() {
    let r = pdr(&["demo", "--info", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["ground_truth"]["waypoints"], 18);
    // What `pdr fit-steps` would fit on (`pdr eval distance` on the trace: 96.12 m).
    let lines = v["ground_truth"]["waypoint_lines_m"].as_f64().unwrap();
    assert!((lines - 96.12).abs() < 0.01, "{lines} m");
    assert_eq!(stream(&v, "accelerometer")["samples"], 4363);
    let r = pdr(&["demo", "--info"]);
    assert!(r.stdout.contains("18 waypoints"), "{}", r.stdout);
    // The tracking demo: errors at the 17 later waypoints and a plot.
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("demo.svg");
    let r = pdr(&["demo", "--plot", svg.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("17 later waypoints"), "{}", r.stdout);
    let line = |k: &str| -> Vec<f64> {
        r.stdout
            .lines()
            .find(|l| l.starts_with(k))
            .unwrap_or_else(|| panic!("no '{k}' in {}", r.stdout))
            .split_whitespace()
            .filter_map(|x| x.parse().ok())
            .collect()
    };
    // A typical site1 walk (F2): measured filter mean 2.38 m, SHS 6.16 m.
    let (pf, shs) = (line("particle filter"), line("step-and-heading"));
    assert!(pf[0] < 3.5 && pf[0] < 0.6 * shs[0], "{pf:?} vs {shs:?}");
    // The plot tells its story: name and errors in the title, the true path, the ends.
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.starts_with("<svg"));
    let title = format!(
        "5dda5a8b9191710006b573da on ILC site1 F2: mean error particle filter {:.2} m",
        pf[0]
    );
    for needle in [
        title.as_str(),
        "true path (waypoints in time order)",
        "\nstart\n",
        "\nend\n",
    ] {
        assert!(plot.contains(needle), "no '{needle}' in the demo plot");
    }
}

#[test]
fn several_paths_give_an_array_and_exit_1_when_some_fail() {
    let a = fixture("ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz");
    let a = a.to_str().unwrap();
    let r = pdr(&["info", "--json", a, "no/such/file.txt", a]);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("no/such/file.txt: "), "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v.as_array().unwrap().len(), 2);
}

#[test]
fn fixture_recordings_read_as_their_formats() {
    // The fixtures' first 40 s of two Oxford walks (405 Hz and 100 Hz phones).
    let v = info_json(&fixture(
        "oxford-steps/optimisation/Pixel_Jamie_Hard_InHand_1",
    ));
    assert_eq!(v["format"], "oxford");
    let acc = stream(&v, "accelerometer");
    assert_eq!(acc["samples"], 16187);
    assert!((f(&acc["rate_hz"]) - 405.6).abs() < 1.0);
    assert_eq!(v["ground_truth"]["steps"], 70);
    assert_eq!(v["metadata"]["carrying_mode"], "in_hand");
    let v = info_json(&fixture(
        "oxford-steps/optimisation/Samsung_Jamie_Hard_InHand_1",
    ));
    assert_eq!(stream(&v, "accelerometer")["samples"], 4001);
    assert_eq!(v["ground_truth"]["steps"], 70);
    // Senslogs: every stream at its rate, the motion-capture reference, the device.
    let v = info_json(&fixture("attitude/Thibaud_Nexus5_NoDist_Texting"));
    assert_eq!(v["format"], "senslogs");
    for (s, hz) in [
        ("accelerometer", 198.6),
        ("gyroscope", 198.6),
        ("magnetometer_uncalibrated", 49.65),
        ("rotation_vector", 202.3),
    ] {
        let st = stream(&v, s);
        assert!(
            (f(&st["rate_hz"]) - hz).abs() < 0.5,
            "{s}: {}",
            st["rate_hz"]
        );
        assert!((f(&st["duration_s"]) - 39.6).abs() < 0.5, "{s}");
    }
    assert_eq!(v["ground_truth"]["orientation"], 2458);
    assert_eq!(v["devices"][0]["model"], "LGE Nexus 5");
    // ILC: the longest fixture trace, on F4.
    let v = info_json(&fixture(
        "ilc/site1/F4/path_data_files/5ddb656fc5b77e0006b1792e.txt.gz",
    ));
    assert_eq!(stream(&v, "gyroscope")["samples"], 5338);
    assert_eq!(v["ground_truth"]["waypoints"], 21);
    assert_eq!(v["metadata"]["extra"]["floor"], "F4");
}

#[test]
fn synthetic_sle_walk() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir
        .path()
        .join("hand-reading_position_normal_walking_speed.json");
    std::fs::write(&p, sle_json(15.2, 24, 1.8, 1.7)).unwrap();
    let v = info_json(&p);
    assert_eq!(v["format"], "sle");
    // 24 steps at 1.8 Hz plus 2 s standing: 1533 samples at 100 Hz.
    for s in ["accelerometer", "linear_acceleration", "orientation"] {
        let st = stream(&v, s);
        assert_eq!(st["samples"], 1533, "{s}");
        assert!((f(&st["rate_hz"]) - 100.0).abs() < 1e-6);
    }
    assert_eq!(v["ground_truth"]["distance_m"], 15.2);
    assert_eq!(v["metadata"]["person_height_m"], 1.7);
    // Gravity restored from the angles: |a| is g while standing.
    let rec = pdr::io::read(&p, None).unwrap();
    let acc = rec.require(pdr::SensorKind::Accelerometer).unwrap();
    assert!((acc.vec3(0).norm() - 9.80665).abs() < 1e-3);
}
