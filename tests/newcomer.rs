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
