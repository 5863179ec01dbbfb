//! What a new user trips over in the first hour (issue 11), each defect with its test: the
//! outputs, the option checks and the messages.

mod common;
use common::{fixture, fixtures, pdr};

const B1: &str = "ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz";

#[test]
fn evals_on_a_folder_without_recordings_say_so_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("notes.md"), "no recordings here").unwrap();
    let d = dir.path().to_str().unwrap();
    let prof = tempfile::NamedTempFile::new().unwrap();
    std::fs::write(prof.path(), "model = \"tian\"\nk = 0.3\n").unwrap();
    for args in [
        vec!["eval", "steps", d],
        vec![
            "eval",
            "distance",
            d,
            "--profile",
            prof.path().to_str().unwrap(),
        ],
        vec!["eval", "attitude", d],
        vec!["eval", "headings", d],
        vec!["eval", "track", d, "--no-map"],
        vec!["eval", "events", d],
        vec!["fit-steps", d, "-o", "x.toml"],
    ] {
        let r = pdr(&args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stdout);
        assert!(
            r.stderr.contains("no recordings found"),
            "{args:?}: {}",
            r.stderr
        );
        assert!(r.stdout.is_empty(), "{args:?} printed {}", r.stdout);
    }
}

#[test]
fn numeric_options_are_checked_and_negative_values_accepted() {
    let rec = fixture(B1);
    let rec = rec.to_str().unwrap();
    for (start, msg) in [
        ("9999,9999", "outside the map"),
        ("nan,nan", "not a finite number"),
        ("inf,0", "not a finite number"),
        ("100,100", "inside a wall"),
        ("3;4", "first-waypoint, anywhere, x,y"),
    ] {
        let r = pdr(&["track", rec, "--map", "auto", "--start", start]);
        assert_eq!(r.code, 2, "--start {start}");
        assert!(r.stderr.contains(msg), "--start {start}: {}", r.stderr);
    }
    // A negative start is a value, not a flag (it is off this map: the message says where
    // the map is, which shows the value was read).
    let r = pdr(&["track", rec, "--map", "auto", "--start", "-3.5,2"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("(-3.50, 2.00) is outside the map"),
        "{}",
        r.stderr
    );
    let r = pdr(&["track", rec, "--no-map", "--start", "-3.5,2", "-o", "-"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.lines().nth(1).unwrap().contains(",-3.500,2.000,"),
        "{}",
        r.stdout
    );
    let r = pdr(&["track", rec, "--no-map", "--declination", "-2.5", "-o", "-"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    for (flag, v) in [
        ("--declination", "nan"),
        ("--declination", "400"),
        ("--height", "170"),
        ("--height", "0.1"),
        ("--particles", "0"),
    ] {
        let r = pdr(&["track", rec, "--map", "auto", flag, v]);
        assert_eq!(r.code, 2, "{flag} {v}");
        assert!(
            r.stderr.contains(&format!("'{v}'")),
            "{flag} {v}: {}",
            r.stderr
        );
    }
    let r = pdr(&["steps", rec, "--height", "170"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("in metres"), "{}", r.stderr);
}

#[test]
fn output_csvs_load_without_options_and_dash_is_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let att = fixture("attitude/Thibaud_Nexus5_NoDist_Texting");
    let out = dir.path().join("att.csv");
    let r = pdr(&[
        "attitude",
        att.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("t,qw,qx,qy,qz\n"), "{}", &text[..40]);
    assert!(!text.lines().any(|l| l.starts_with('#')));
    assert!(r.stderr.contains("wrote the attitude to"), "{}", r.stderr);
    // `-o -` is standard output for every command that writes a file.
    let rec = fixture(B1);
    let rec = rec.to_str().unwrap();
    for args in [
        vec!["steps", rec, "-o", "-"],
        vec!["track", rec, "--no-map", "-o", "-"],
        vec!["events", rec, "-o", "-"],
        vec!["attitude", rec, "-o", "-"],
    ] {
        let r = pdr(&args);
        assert_eq!(r.code, 0, "{args:?}: {}", r.stderr);
        assert!(r.stdout.starts_with("t,"), "{args:?}: {}", r.stdout);
    }
    assert!(
        !std::path::Path::new("-").exists(),
        "a file named '-' was written"
    );
}

#[test]
fn track_says_what_it_wrote_and_refuses_unknown_extensions() {
    let dir = tempfile::tempdir().unwrap();
    let rec = fixture(B1);
    let rec = rec.to_str().unwrap();
    let out = dir.path().join("traj.csv");
    let r = pdr(&["track", rec, "--map", "auto", "-o", out.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("wrote the trajectory to"), "{}", r.stderr);
    // Measured: 61 steps, mean 4.53 m at the 9 later waypoints.
    assert!(r.stderr.contains("61 steps"), "{}", r.stderr);
    assert!(
        r.stderr.contains("error at the 9 later waypoints"),
        "{}",
        r.stderr
    );
    let bad = dir.path().join("out.xyz");
    let r = pdr(&["track", rec, "--no-map", "-o", bad.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains(".csv, .tum or .geojson"), "{}", r.stderr);
    assert!(!bad.exists());
    for args in [
        vec!["steps", rec, "-o", "s.txt"],
        vec!["attitude", rec, "-o", "a.json"],
    ] {
        let r = pdr(&args);
        assert_eq!(r.code, 2, "{args:?}");
        assert!(
            r.stderr.contains("name the file so"),
            "{args:?}: {}",
            r.stderr
        );
    }
    // Plots are SVG: a .png name is refused before any work.
    let r = pdr(&["track", rec, "--map", "auto", "--plot", "t.png"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("plots are written as SVG"),
        "{}",
        r.stderr
    );
    let r = pdr(&["demo", "--plot", "demo.png"]);
    assert_eq!(r.code, 2);
}

#[test]
fn eval_track_tables_label_every_column() {
    let site = fixtures().join("ilc/site1");
    let r = pdr(&["eval", "track", site.to_str().unwrap(), "--no-map"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let out = &r.stdout;
    // Without a map, the caption names the SHS only.
    assert!(out.contains("(SHS: step-and-heading, no map)"), "{out}");
    assert!(!out.contains("PF"), "{out}");
    // A per-recording table, then the pooled one whose header names the mean.
    assert!(out.contains("5dda38729191710006b57350"), "{out}");
    let header = out.lines().find(|l| l.contains("median")).unwrap();
    assert!(
        header.contains("mean") && header.contains("p75"),
        "{header}"
    );
}

#[test]
fn flags_win_over_settings_files() {
    let dir = tempfile::tempdir().unwrap();
    let pf = dir.path().join("pf.toml");
    std::fs::write(&pf, "particles = 300\nseed = 9\n").unwrap();
    let rec = fixture("ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz");
    let particles = |extra: &[&str]| {
        let mut a = vec![
            "eval",
            "track",
            rec.to_str().unwrap(),
            "--map",
            "auto",
            "--json",
            "--pf-settings",
            pf.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        let r = pdr(&a);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        common::f(&v["recordings"][0]["mean_particles"])
    };
    assert_eq!(particles(&[]), 300.0);
    assert!(particles(&["--particles", "5000"]) > 1000.0);
}

#[test]
fn a_byte_order_mark_is_ignored_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let bom = "\u{feff}";
    let mut csv = format!("{bom}t,ax,ay,az,gx,gy,gz\n");
    for i in 0..500 {
        csv.push_str(&format!(
            "{:.2},0.1,0.2,9.8,0.01,0.02,0.03\n",
            i as f64 * 0.01
        ));
    }
    let p = dir.path().join("walk.csv");
    std::fs::write(&p, &csv).unwrap();
    for fmt in ["auto", "csv"] {
        let r = pdr(&["info", "--format", fmt, p.to_str().unwrap(), "--json"]);
        assert_eq!(r.code, 0, "--format {fmt}: {}", r.stderr);
        assert!(r.stdout.contains("\"samples\": 500"), "{}", r.stdout);
    }
    // An ILC trace, gzipped after the mark.
    let ilc = fixture("ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz");
    let mut text = String::new();
    use std::io::{Read, Write};
    flate2::read::GzDecoder::new(std::fs::File::open(&ilc).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    gz.write_all(format!("{bom}{text}").as_bytes()).unwrap();
    let p = dir.path().join("trace.txt.gz");
    std::fs::write(&p, gz.finish().unwrap()).unwrap();
    let r = pdr(&["info", p.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("4 waypoints"), "{}", r.stdout);
    // Settings and events files.
    let s = dir.path().join("s.toml");
    std::fs::write(&s, format!("{bom}walk_std = 0.5\n")).unwrap();
    let r = pdr(&[
        "steps",
        p.to_str().unwrap(),
        "--step-settings",
        s.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let ev = dir.path().join("ev.csv");
    std::fs::write(&ev, format!("{bom}t,type\n1574581116,door\n")).unwrap();
    let r = pdr(&[
        "track",
        p.to_str().unwrap(),
        "--map",
        fixtures().join("ilc/site1/B1").to_str().unwrap(),
        "--events",
        ev.to_str().unwrap(),
        "-o",
        "-",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn events_start_at_the_recording_and_speak_one_vocabulary() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("walk");
    let r = pdr(&["simulate", "--minutes", "1", "-o", sim.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = pdr(&["events", sim.to_str().unwrap(), "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let events = v["events"].as_array().unwrap();
    assert!(!events.is_empty());
    for e in events {
        // The CSV's column is `type`: so is the JSON key.
        assert!(e["type"].is_string() && e.get("kind").is_none(), "{e}");
        assert!(
            common::f(&e["t"]) >= 0.0,
            "an event before the first sample: {e}"
        );
    }
    // Types without truth (turns, on this simulator) have no precision or recall.
    let r = pdr(&["eval", "events", sim.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(!r.stdout.contains("NaN"), "{}", r.stdout);
    let turn = r.stdout.lines().find(|l| l.starts_with("turn_"));
    assert!(turn.is_none_or(|l| l.contains("no truth")), "{}", r.stdout);
    let r = pdr(&["eval", "events", sim.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    for (k, c) in v["pooled"].as_object().unwrap() {
        if c["truth"] == 0 {
            assert!(
                c["recall"].is_null() && c["precision"].is_null(),
                "{k}: {c}"
            );
        }
    }
}

#[test]
fn a_batch_skips_recordings_without_truth_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    // An Oxford walk with foot-switch truth, and a plain CSV without any.
    let ox = fixture("oxford-steps/optimisation/Samsung_Jamie_Hard_InHand_1");
    let dst = dir.path().join("Samsung_Jamie_Hard_InHand_1");
    std::fs::create_dir(&dst).unwrap();
    for f in std::fs::read_dir(&ox).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, dst.join(f.file_name().unwrap())).unwrap();
    }
    let mut csv = String::from("t,ax,ay,az\n");
    for i in 0..300 {
        csv.push_str(&format!("{:.2},0,0,9.81\n", i as f64 * 0.01));
    }
    std::fs::write(dir.path().join("plain.csv"), csv).unwrap();
    // A folder with only a step counter (the Oxford set's _Patient folders) is no recording.
    let patient = dir.path().join("_Patient_1");
    std::fs::create_dir(&patient).unwrap();
    std::fs::copy(
        dst.join("stepcounter.csv.gz"),
        patient.join("stepcounter.csv.gz"),
    )
    .unwrap();
    let r = pdr(&["eval", "steps", dir.path().to_str().unwrap(), "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["recordings"].as_array().unwrap().len(), 1);
    assert_eq!(v["skipped"].as_array().unwrap().len(), 1);
    assert!(
        r.stderr.contains("plain.csv: has no ground-truth steps"),
        "{}",
        r.stderr
    );
    // Named alone, the recording without truth is an error.
    let r = pdr(&[
        "eval",
        "steps",
        dir.path().join("plain.csv").to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
}

#[test]
fn motion_capture_positions_are_waypoints() {
    let rec = fixture("attitude/Thibaud_Nexus5_NoDist_Texting");
    let rec = rec.to_str().unwrap();
    let v = common::info_json(std::path::Path::new(rec));
    // 40 s of 60 Hz motion capture, one waypoint per second.
    assert_eq!(v["ground_truth"]["waypoints"], 41);
    let r = pdr(&[
        "eval",
        "track",
        rec,
        "--no-map",
        "--declination",
        "1.47",
        "--json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let shs = &v["pooled"]["shs"]["all"];
    // Measured: mean 1.6 m over 40 positions (a texting walk in a 10 m room).
    assert_eq!(shs["n"], 40);
    assert!(common::f(&shs["mean"]) < 3.0, "{shs}");
    let r = pdr(&["track", rec, "--no-map", "-o", "-"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn a_trace_on_another_floors_map_is_warned_about() {
    let rec = fixture("ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz");
    let f4 = fixtures().join("ilc/site1/F4");
    let r = pdr(&[
        "track",
        rec.to_str().unwrap(),
        "--map",
        f4.to_str().unwrap(),
        "--start",
        "100,100",
        "-o",
        "-",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("made on floor B1, but the map is floor F4"),
        "{}",
        r.stderr
    );
    let r = pdr(&["track", rec.to_str().unwrap(), "--map", "auto", "-o", "-"]);
    assert!(!r.stderr.contains("warning"), "{}", r.stderr);
}

#[test]
fn library_errors_are_sentences() {
    let rec = fixture("attitude/Thibaud_Nexus5_NoDist_Texting");
    let r = pdr(&[
        "attitude",
        rec.to_str().unwrap(),
        "--lat",
        "45.2",
        "--lon",
        "5.7",
        "--date",
        "2035-01-01",
    ]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr
            .contains("date outside of model validity range (2020-01-01 to 2029-12-31)"),
        "{}",
        r.stderr
    );
    assert!(!r.stderr.contains("{"), "debug output: {}", r.stderr);
    let r = pdr(&[
        "attitude",
        rec.to_str().unwrap(),
        "--lat",
        "45",
        "--lon",
        "5",
        "--date",
        "May 5",
    ]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("YYYY-MM-DD") && !r.stderr.contains("--date"),
        "{}",
        r.stderr
    );
}

#[test]
fn one_set_of_flag_names_and_step_settings_reach_tracking() {
    let rec = fixture(B1);
    let rec = rec.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("steps.toml");
    // A stricter walk detector (std over 0.8 s above 3 m/s²) finds fewer steps.
    std::fs::write(&s, "walk_std = 3.0\n").unwrap();
    let count = |extra: &[&str]| {
        let mut a = vec!["track", rec, "--no-map", "-o", "-"];
        a.extend_from_slice(extra);
        let r = pdr(&a);
        assert_eq!(r.code, 0, "{extra:?}: {}", r.stderr);
        r.stdout.lines().count()
    };
    let (default, strict) = (count(&[]), count(&["--step-settings", s.to_str().unwrap()]));
    assert!(
        strict < default,
        "--step-settings did not reach the detector: {strict} vs {default}"
    );
    // The same flag names in every command; the old ambiguous ones are refused with a tip.
    for cmd in [
        vec!["steps", rec, "--step-preset", "thesis"],
        vec!["eval", "steps", "x", "--step-preset", "thesis"],
        vec![
            "track",
            rec,
            "--no-map",
            "--step-preset",
            "thesis",
            "--attitude-preset",
            "thesis",
        ],
        vec!["attitude", rec, "--attitude-preset", "thesis"],
        vec!["eval", "headings", "x", "--heading-method", "axis"],
        vec!["eval", "track", "x", "--no-map", "--heading-method", "axis"],
    ] {
        let r = pdr(&[&cmd[..], &["--help"]].concat());
        assert_eq!(r.code, 0, "{cmd:?}: {}", r.stderr);
    }
    let r = pdr(&["track", rec, "--no-map", "--preset", "thesis"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("unexpected argument '--preset'"),
        "{}",
        r.stderr
    );
}

#[test]
fn a_calibration_the_recording_cannot_support_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("acc.toml");
    // The phone lying still in one orientation: an accelerometer ellipsoid is not defined.
    let still = fixture("attitude/calib_gyr_Nexus5_d1");
    let r = pdr(&[
        "calibrate",
        still.to_str().unwrap(),
        "--sensor",
        "acc",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2, "{}", r.stdout);
    assert!(r.stderr.contains("too few orientations"), "{}", r.stderr);
    assert!(r.stderr.contains("each face up and down"), "{}", r.stderr);
    assert!(!out.exists(), "no calibration may be written");
    // A figure-eight recording covers the sphere: measured coverage 0.21 (1/3 is even).
    let mag = fixture("attitude/calib_mag_Nexus5_d1");
    let r = pdr(&[
        "calibrate",
        mag.to_str().unwrap(),
        "--sensor",
        "mag",
        "--json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let c = common::f(&v["coverage"]);
    assert!((0.1..=1.0 / 3.0).contains(&c), "coverage {c}");
}

#[test]
fn track_plots_without_a_map_too() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("shs.svg");
    let rec = fixture("attitude/Thibaud_Nexus5_NoDist_Texting");
    let r = pdr(&[
        "track",
        rec.to_str().unwrap(),
        "--no-map",
        "--plot",
        svg.to_str().unwrap(),
        "-o",
        "-",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let plot = std::fs::read_to_string(&svg).unwrap();
    // Measured: 1.38 m at the 40 later motion-capture positions (the forward heading alone
    // 1.55 m; 1.62 m with a 1.75 m walker).
    assert!(
        plot.contains("on a blank metric grid: mean error step-and-heading 1.38 m at 40 waypoints"),
        "{}",
        &plot[..plot.len().min(400)]
    );
    assert!(!plot.contains("particle filter"));
}
