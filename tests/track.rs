//! The step-and-heading trajectory on the shared ILC traces, scored at the waypoints.

mod common;
use common::{data, f, fixture, fixtures, pdr};

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn shs_beats_the_organisers_pdr_on_site1() {
    let site = data().join("ilc/site1");
    let r = pdr(&[
        "eval",
        "track",
        site.to_str().unwrap(),
        "--no-map",
        "--json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["recordings"].as_array().unwrap().len(), 125);
    let all = &v["pooled"]["shs"]["all"];
    assert_eq!(all["n"].as_u64(), Some(1036));
    // Measured: mean 4.86, median 3.76, p75 6.52, p90 9.63 m; the organisers' PDR without a
    // map: 7.90, 5.96, 10.07, 16.52 m.
    assert!(f(&all["mean"]) < 6.5, "{all}");
    assert!(f(&all["p75"]) < 8.5, "{all}");
    for fl in ["B1", "F1", "F2", "F3", "F4"] {
        let s = &v["pooled"]["shs"][format!("floor {fl}")];
        assert!(f(&s["mean"]) < 7.9, "{fl}: {s}");
    }
}

#[test]
fn track_csv_and_start_errors() {
    let rec = fixture("ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("traj.csv");
    let r = pdr(&[
        "track",
        rec.to_str().unwrap(),
        "--no-map",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x,y,heading"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    // 42 s of walking at about 1.8 steps/s, plus the start row.
    assert!((50..100).contains(&rows.len()), "{} rows", rows.len());
    assert!(rows.windows(2).all(|w| w[1][0] >= w[0][0]));
    let r = pdr(&["track", rec.to_str().unwrap(), "--no-map", "--start", "3;4"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--start"), "{}", r.stderr);
    let r = pdr(&["track", rec.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--no-map"), "{}", r.stderr);
    let r = pdr(&[
        "track",
        rec.to_str().unwrap(),
        "--map",
        "auto",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    // The ILC floor's outline places the map on Earth: WGS84 columns too.
    assert!(
        text.starts_with("t,x,y,heading,std_x,std_y,lat,lon\n"),
        "{}",
        &text[..80]
    );
    // ILC's frame (lon0, lat0 at the plan's corner, y north): the rows' latitudes grow
    // with y by 1/111.3 km per metre.
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let (a, b) = (&rows[0], rows.last().unwrap());
    let dlat_m = (b[6] - a[6]).to_radians() * 6_378_137.0;
    assert!((dlat_m - (b[2] - a[2])).abs() < 0.01, "{a:?} {b:?}");
    let r = pdr(&[
        "track",
        rec.to_str().unwrap(),
        "--map",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("floor_info.json"), "{}", r.stderr);
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn particle_filter_on_the_floor_plans() {
    let site = data().join("ilc/site1");
    let dir = tempfile::tempdir().unwrap();
    let cdf = dir.path().join("cdf.svg");
    let r = pdr(&[
        "eval",
        "track",
        site.to_str().unwrap(),
        "--map",
        "auto",
        "--json",
        "--plot-cdf",
        cdf.to_str().unwrap(),
        "--csv",
        dir.path().join("per.csv").to_str().unwrap(),
        "--jobs",
        "2",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let per = std::fs::read_to_string(dir.path().join("per.csv")).unwrap();
    assert_eq!(per.lines().count(), 126, "header + one row per recording");
    assert!(per.starts_with("name,floor,n,shs_mean"));
    let svg = std::fs::read_to_string(&cdf).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("PF: median"),
        "CDF plot"
    );
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let pf = &v["pooled"]["filter"]["all"];
    let shs = &v["pooled"]["shs"]["all"];
    let sm = &v["pooled"]["smoothed"]["all"];
    // Measured (seed 1): mean 2.61, median 1.87, p75 3.24 m; smoothed (the backward paths
    // near the most probable path) 2.38, 1.73, 3.01 (SHS 4.63, 3.62, 6.18). Before the
    // heading noise grew with the step's turn: 2.87 / 3.58 and 2.60 / 3.22.
    assert!(f(&pf["p75"]) <= 4.0, "{pf}");
    assert!(f(&sm["p75"]) <= 3.6, "{sm}");
    // Offline, with the whole walk known, the smoother beats the filter.
    assert!(
        f(&sm["p75"]) < f(&pf["p75"]) - 0.1,
        "smoothed {sm} vs filter {pf}"
    );
    assert!(
        f(&sm["mean"]) < f(&pf["mean"]) - 0.1,
        "smoothed {sm} vs filter {pf}"
    );
    assert!(
        f(&pf["mean"]) < 0.8 * f(&shs["mean"]),
        "filter {pf} vs SHS {shs}"
    );
    assert_eq!(pf["n"], shs["n"]);
    assert_eq!(sm["n"], shs["n"]);
    for fl in ["B1", "F1", "F2", "F3", "F4"] {
        let k = format!("floor {fl}");
        let (p, s) = (&v["pooled"]["filter"][&k], &v["pooled"]["shs"][&k]);
        assert!(f(&p["mean"]) < f(&s["mean"]), "{fl}: filter {p} vs SHS {s}");
    }
    // Deterministic for a seed.
    let again = pdr(&[
        "eval",
        "track",
        site.join("F2").to_str().unwrap(),
        "--map",
        "auto",
        "--json",
        "--seed",
        "7",
    ]);
    let plots = dir.path().join("plots");
    let again2 = pdr(&[
        "eval",
        "track",
        site.join("F2").to_str().unwrap(),
        "--map",
        "auto",
        "--json",
        "--seed",
        "7",
        "--plot-dir",
        plots.to_str().unwrap(),
    ]);
    assert_eq!(again.stdout, again2.stdout);
    // One trajectory plot per recording.
    let svgs = std::fs::read_dir(&plots).unwrap().count();
    assert_eq!(svgs, 25);
}

/// The fixtures' three ILC traces (two floors): the filter beats the step-and-heading path,
/// the same seed gives the same figures, and the per-recording outputs are written.
#[test]
fn eval_track_on_the_fixture_traces() {
    let site = fixtures().join("ilc/site1");
    let dir = tempfile::tempdir().unwrap();
    let run = |extra: &[&str]| {
        let mut a = vec![
            "eval",
            "track",
            site.to_str().unwrap(),
            "--map",
            "auto",
            "--json",
        ];
        a.extend_from_slice(extra);
        let r = pdr(&a);
        assert_eq!(r.code, 0, "{}", r.stderr);
        r.stdout
    };
    let csv = dir.path().join("per.csv");
    let plots = dir.path().join("plots");
    let cdf = dir.path().join("cdf.svg");
    let out = run(&[
        "--csv",
        csv.to_str().unwrap(),
        "--plot-dir",
        plots.to_str().unwrap(),
        "--plot-cdf",
        cdf.to_str().unwrap(),
    ]);
    assert_eq!(out, run(&[]), "the same seed gives the same figures");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["recordings"].as_array().unwrap().len(), 3);
    let (pf, shs) = (&v["pooled"]["filter"]["all"], &v["pooled"]["shs"]["all"]);
    // 9 + 3 + 20 scored waypoints. Measured: filter mean 5.41 m, SHS 5.44 m; on B1 3.62 m
    // and 5.13 m (the F4 trace is one of site1's hard ones: 6.48 against 5.62).
    assert_eq!(shs["n"].as_u64(), Some(32));
    assert!(f(&pf["mean"]) < 7.0, "{pf}");
    let (pf, shs) = (
        &v["pooled"]["filter"]["floor B1"],
        &v["pooled"]["shs"]["floor B1"],
    );
    assert!(
        f(&pf["mean"]) < 0.85 * f(&shs["mean"]),
        "B1: filter {pf} vs SHS {shs}"
    );
    let per = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(per.lines().count(), 4, "header + one row per recording");
    assert_eq!(std::fs::read_dir(&plots).unwrap().count(), 3);
    assert!(
        std::fs::read_to_string(&cdf)
            .unwrap()
            .contains("PF: median")
    );
}

/// `--explain DIR` on the fixture traces: one JSON and one SVG per recording, the along- and
/// cross-track parts add up to each waypoint's error, the breakdown is printed and in the
/// JSON, and the scores are those of the run without it.
#[test]
fn eval_track_explains_its_errors() {
    let site = fixtures().join("ilc/site1");
    let dir = tempfile::tempdir().unwrap();
    let why = dir.path().join("why");
    let base = ["eval", "track", site.to_str().unwrap(), "--map", "auto"];
    let mut a = base.to_vec();
    a.extend(["--explain", why.to_str().unwrap()]);
    let table = pdr(&a);
    assert_eq!(table.code, 0, "{}", table.stderr);
    assert!(table.stdout.contains("error breakdown"), "{}", table.stdout);
    let mut files: Vec<String> = std::fs::read_dir(&why)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files.len(), 6, "{files:?}");
    assert!(files.iter().filter(|f| f.ends_with(".svg")).count() == 3);
    let mut n = 0;
    for f in files.iter().filter(|f| f.ends_with(".json")) {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(why.join(f)).unwrap()).unwrap();
        // SHS, filter, smoothed.
        let walks = v.as_array().unwrap();
        assert_eq!(walks.len(), 3, "{f}");
        for w in walks {
            for p in w["waypoints"].as_array().unwrap() {
                let (e, al, cr) = (
                    p["error_m"].as_f64().unwrap(),
                    p["along_m"].as_f64().unwrap(),
                    p["cross_m"].as_f64().unwrap(),
                );
                assert!((al.hypot(cr) - e).abs() < 1e-9, "{f}: {p}");
                n += 1;
            }
        }
    }
    assert_eq!(n, 3 * 32);
    let mut j = a.clone();
    j.push("--json");
    let with: serde_json::Value = serde_json::from_str(&pdr(&j).stdout).unwrap();
    let mut plain = base.to_vec();
    plain.push("--json");
    let without: serde_json::Value = serde_json::from_str(&pdr(&plain).stdout).unwrap();
    assert_eq!(with["pooled"], without["pooled"]);
    let b = with["explain"].as_array().unwrap();
    assert_eq!(b.len(), 3);
    for m in b {
        let shares: f64 = m["tail_causes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c[1].as_f64().unwrap())
            .sum();
        assert!((shares - 1.0).abs() < 1e-9, "{m}");
        let p75 = m["p75_m"].as_f64().unwrap();
        // Each part alone is at most the whole.
        assert!(m["p75_along_only_m"].as_f64().unwrap() <= p75 + 1e-9, "{m}");
        assert!(m["p75_cross_only_m"].as_f64().unwrap() <= p75 + 1e-9, "{m}");
    }
}

/// Door events logged at every third waypoint of a real trace, with "doors" mapped at those
/// waypoints: the filter's error must drop well below the run without them.
#[test]
fn landmark_events_lower_the_error_on_a_real_trace() {
    let rec = fixture("ilc/site1/F4/path_data_files/5ddb656fc5b77e0006b1792e.txt.gz");
    let text = {
        use std::io::Read;
        let mut s = String::new();
        flate2::read::GzDecoder::new(std::fs::File::open(&rec).unwrap())
            .read_to_string(&mut s)
            .unwrap();
        s
    };
    let mut wps: Vec<(i64, String, String)> = text
        .lines()
        .filter(|l| l.contains("\tTYPE_WAYPOINT\t"))
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            (f[0].parse().unwrap(), f[2].to_string(), f[3].to_string())
        })
        .collect();
    wps.sort_by_key(|w| w.0);
    let dir = tempfile::tempdir().unwrap();
    let (ev, lm) = (dir.path().join("events.csv"), dir.path().join("doors.csv"));
    let (mut e, mut l) = ("t,type\n".to_string(), "x,y,type\n".to_string());
    for w in wps.iter().skip(2).step_by(3) {
        e.push_str(&format!("{},door\n", w.0));
        l.push_str(&format!("{},{},door\n", w.1, w.2));
    }
    std::fs::write(&ev, e).unwrap();
    std::fs::write(&lm, l).unwrap();
    let mean = |extra: &[&str]| {
        let mut args = vec![
            "eval",
            "track",
            rec.to_str().unwrap(),
            "--map",
            "auto",
            "--json",
        ];
        args.extend_from_slice(extra);
        let r = pdr(&args);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        f(&v["pooled"]["filter"]["all"]["mean"])
    };
    let without = mean(&[]);
    let with = mean(&[
        "--events",
        ev.to_str().unwrap(),
        "--landmarks",
        lm.to_str().unwrap(),
    ]);
    // Measured: 6.78 m without, 1.97 m with.
    assert!(
        with < 0.7 * without,
        "with events {with} m, without {without} m"
    );
    // A broken events file is reported at its line.
    std::fs::write(&ev, "t,type\n12,door\nlater,door\n").unwrap();
    let r = pdr(&[
        "track",
        rec.to_str().unwrap(),
        "--map",
        "auto",
        "--events",
        ev.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("events.csv:3"), "{}", r.stderr);
}

/// The TUM file holds the same trajectory as the CSV: times, positions, and the heading
/// as a rotation about the up axis.
#[test]
fn tum_output_matches_the_csv() {
    let rec = fixture("ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz");
    let dir = tempfile::tempdir().unwrap();
    let (csv, tum) = (dir.path().join("t.csv"), dir.path().join("t.tum"));
    for out in [&csv, &tum] {
        let r = pdr(&[
            "track",
            rec.to_str().unwrap(),
            "--map",
            "auto",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(r.code, 0, "{}", r.stderr);
    }
    let rows = |p: &std::path::Path, sep: char| -> Vec<Vec<f64>> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(sep).map(|x| x.parse().unwrap()).collect())
            .collect()
    };
    let (c, t) = (rows(&csv, ','), rows(&tum, ' '));
    assert_eq!(c.len(), t.len());
    assert!(c.len() > 50);
    for (c, t) in c.iter().zip(&t) {
        assert_eq!(t.len(), 8);
        assert!((c[0] - t[0]).abs() < 1e-3 && (c[1] - t[1]).abs() < 1e-3);
        assert!((c[2] - t[2]).abs() < 1e-3 && t[3] == 0.0);
        // Back from the quaternion: yaw from east, counter-clockwise → azimuth.
        let yaw = 2.0 * t[6].atan2(t[7]);
        let az = (90.0 - yaw.to_degrees()).rem_euclid(360.0);
        let d = (az - c[3].rem_euclid(360.0) + 540.0).rem_euclid(360.0) - 180.0;
        assert!(d.abs() < 0.05, "azimuth {az} vs {}", c[3]);
    }
}

/// GeoJSON output on an ILC floor: a LineString in lon/lat that maps back onto the CSV's
/// metres by the data README's formula (floor outline's bounding box, R = 6378137 m).
#[test]
fn geojson_output_is_in_lon_lat() {
    let floor = fixture("ilc/site1/F4");
    let rec = floor.join("path_data_files/5ddb656fc5b77e0006b1792e.txt.gz");
    let dir = tempfile::tempdir().unwrap();
    let (csv, gj) = (dir.path().join("t.csv"), dir.path().join("t.geojson"));
    for out in [&csv, &gj] {
        let r = pdr(&[
            "track",
            rec.to_str().unwrap(),
            "--map",
            "auto",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(r.code, 0, "{}", r.stderr);
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&gj).unwrap()).unwrap();
    let coords = v["features"][0]["geometry"]["coordinates"]
        .as_array()
        .unwrap()
        .clone();
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(floor.join("geojson_map.json")).unwrap())
            .unwrap();
    let outline = plan["features"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["geometry"]["type"] == "MultiPolygon")
        .unwrap();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for poly in outline["geometry"]["coordinates"].as_array().unwrap() {
        for ring in poly.as_array().unwrap() {
            for p in ring.as_array().unwrap() {
                for k in 0..2 {
                    lo[k] = lo[k].min(f(&p[k]));
                    hi[k] = hi[k].max(f(&p[k]));
                }
            }
        }
    }
    let (r, phi) = (6378137.0f64, ((lo[1] + hi[1]) / 2.0).to_radians());
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), coords.len());
    for (row, c) in rows.iter().zip(&coords) {
        let x = (f(&c[0]) - lo[0]).to_radians() * r * phi.cos();
        let y = (f(&c[1]) - lo[1]).to_radians() * r;
        assert!(
            (x - row[1]).abs() < 0.01 && (y - row[2]).abs() < 0.01,
            "{x},{y} vs {row:?}"
        );
    }
    // Without a map there is no geographic reference: a clear error.
    let r = pdr(&[
        "track",
        rec.to_str().unwrap(),
        "--no-map",
        "-o",
        gj.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("geographic reference"), "{}", r.stderr);
}

/// One settings file for the whole pipeline: its keys change the run, the flags win over
/// it, and a bad key or value is refused with the file, the line or the key.
#[test]
fn one_settings_file_and_flags_over_it() {
    let rec = fixture("ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz");
    let rec = rec.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("pdr.toml");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "track",
            rec,
            "--map",
            "auto",
            "--settings",
            s.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        pdr(&args)
    };
    std::fs::write(
        &s,
        "[filter]\nparticles = 300\nseed = 4\n[length]\nk = 0.25\n",
    )
    .unwrap();
    let a = run(&[]);
    assert_eq!(a.code, 0, "{}", a.stderr);
    // The same settings given as flags give the same trajectory...
    let b = pdr(&[
        "track",
        rec,
        "--map",
        "auto",
        "--particles",
        "300",
        "--seed",
        "4",
    ]);
    assert_ne!(a.stdout, b.stdout, "k = 0.25 changed nothing");
    // ... and a flag wins over the file.
    let c = run(&["--seed", "5"]);
    assert_eq!(c.code, 0, "{}", c.stderr);
    assert_ne!(a.stdout, c.stdout, "--seed did not win over the file");
    std::fs::write(&s, "[filter]\nparticles = 300\n\n[steps]\nwalk_stdd = 1\n").unwrap();
    let e = run(&[]);
    assert_eq!(e.code, 2);
    assert!(
        e.stderr.contains("pdr.toml:5") && e.stderr.contains("walk_stdd"),
        "{}",
        e.stderr
    );
    std::fs::write(&s, "[filter]\nparticles = 100000000000000\n").unwrap();
    let e = run(&[]);
    assert_eq!(e.code, 2);
    assert!(e.stderr.contains("filter.particles"), "{}", e.stderr);
}

/// `--start-time T` starts the walk at T: nothing before it moves the estimate; a time
/// outside the recording is an error that says its span.
#[test]
fn a_start_time_holds_the_estimate_until_then() {
    let f = common::fixture("ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz");
    let rows = |extra: &[&str]| -> Vec<Vec<f64>> {
        let mut a = vec!["track", f.to_str().unwrap(), "--no-map", "--start", "0,0"];
        a.extend_from_slice(extra);
        let r = common::pdr(&a);
        assert_eq!(r.code, 0, "{}", r.stderr);
        common::csv_rows(&r.stdout)
    };
    let all = rows(&[]);
    let t = all[0][0] + 17.0;
    let late = rows(&["--start-time", &t.to_string()]);
    assert_eq!(late[0][0], t);
    assert_eq!((late[0][1], late[0][2]), (0.0, 0.0));
    // The path after the start: the same steps as the whole walk's from then on.
    let moved = late.iter().filter(|r| r[1].hypot(r[2]) > 0.0).count();
    let after = all.iter().filter(|r| r[0] > t).count();
    assert!(
        moved > 10 && moved <= after,
        "{moved} moving rows, {after} steps after {t}"
    );
    let r = common::pdr(&[
        "track",
        f.to_str().unwrap(),
        "--no-map",
        "--start",
        "0,0",
        "--start-time",
        "5",
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("outside the recording"), "{}", r.stderr);
}

/// `--declination auto`: the World Magnetic Model at the ILC floor's place on the trace's
/// day (Hangzhou, November 2019: the bundled models start in 2020, so their first day), and
/// a note saying why not where the place is unknown.
#[test]
fn declination_auto_says_what_it_used() {
    let rec = fixture("ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz");
    let r = pdr(&[
        "track",
        rec.to_str().unwrap(),
        "--map",
        "auto",
        "--declination",
        "auto",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let note = r
        .stderr
        .lines()
        .find(|l| l.contains("declination"))
        .unwrap_or_default();
    assert!(
        note.contains("World Magnetic Model at 30.29") && note.contains("on 2020-01-01"),
        "{note}"
    );
    // About -5.7° (WMM2020 at Hangzhou).
    let d: f64 = note
        .split("declination ")
        .nth(1)
        .and_then(|s| s.split('°').next())
        .unwrap()
        .parse()
        .unwrap();
    assert!((d + 5.7).abs() < 0.3, "{note}");
    let r = pdr(&[
        "track",
        rec.to_str().unwrap(),
        "--no-map",
        "--declination",
        "auto",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("place is unknown"), "{}", r.stderr);
    let r = pdr(&[
        "track",
        rec.to_str().unwrap(),
        "--no-map",
        "--declination",
        "east",
    ]);
    assert_eq!(r.code, 2, "{}", r.stderr);
}

/// `--seeds` runs once per seed: each seed's figures are that seed's own run's, and the
/// figures over the seeds their mean and sample sd.
#[test]
fn eval_track_over_seeds_agrees_with_the_single_seed_runs() {
    let site = fixture("ilc/site1");
    let base = [
        "eval",
        "track",
        site.to_str().unwrap(),
        "--map",
        "auto",
        "--json",
    ];
    let json = |extra: &[&str]| -> serde_json::Value {
        let mut a = base.to_vec();
        a.extend(extra);
        let r = pdr(&a);
        assert_eq!(r.code, 0, "{}", r.stderr);
        serde_json::from_str(&r.stdout).expect("JSON")
    };
    let over = json(&["--seeds", "1-2"]);
    assert_eq!(over["seeds"], serde_json::json!([1, 2]));
    let mut means = Vec::new();
    for (i, seed) in ["1", "2"].iter().enumerate() {
        let one = json(&["--seed", seed]);
        for m in ["shs", "filter", "smoothed"] {
            for k in ["mean", "p75"] {
                let (a, b) = (
                    over["per_seed"][i][m][k].as_f64().unwrap(),
                    one["pooled"][m]["all"][k].as_f64().unwrap(),
                );
                assert!((a - b).abs() < 1e-9, "seed {seed} {m} {k}: {a} vs {b}");
            }
        }
        means.push(one["pooled"]["filter"]["all"]["mean"].as_f64().unwrap());
    }
    let f = &over["over_seeds"]["filter"]["all"]["mean"];
    let mean = (means[0] + means[1]) / 2.0;
    let sd = (means[0] - means[1]).abs() / 2f64.sqrt();
    assert!((f["mean"].as_f64().unwrap() - mean).abs() < 1e-9, "{f}");
    assert!((f["sd"].as_f64().unwrap() - sd).abs() < 1e-9, "{f}");
    // The table names every group; --seed beside --seeds is an error, not a silent choice.
    let mut a = base[..5].to_vec();
    a.extend(["--seeds", "1,3"]);
    let t = pdr(&a);
    assert_eq!(t.code, 0, "{}", t.stderr);
    assert!(
        t.stdout.contains("over 2 seed(s)") && t.stdout.contains("walked > 50 m"),
        "{}",
        t.stdout
    );
    let mut bad = base[..5].to_vec();
    bad.extend(["--seeds", "3-1"]);
    let r = pdr(&bad);
    assert_eq!(r.code, 2, "{}", r.stdout);
    assert!(
        r.stderr.contains("'3-1'") && r.stderr.contains("a range goes up"),
        "{}",
        r.stderr
    );
    a.extend(["--seed", "2"]);
    let clash = pdr(&a);
    assert_eq!(clash.code, 2, "{}", clash.stdout);
    assert!(
        clash.stderr.contains("cannot be used with"),
        "{}",
        clash.stderr
    );
}
