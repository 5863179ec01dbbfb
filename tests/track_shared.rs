//! The step-and-heading trajectory on the shared ILC traces, scored at the waypoints.

mod common;
use common::{data, f, pdr};

#[test]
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
    let rec = data().join("ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz");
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
    assert!(text.starts_with("t,x,y,heading,std_x,std_y\n"));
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
fn particle_filter_on_the_floor_plans() {
    let site = data().join("ilc/site1");
    let r = pdr(&[
        "eval",
        "track",
        site.to_str().unwrap(),
        "--map",
        "auto",
        "--json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let pf = &v["pooled"]["filter"]["all"];
    let shs = &v["pooled"]["shs"]["all"];
    let sm = &v["pooled"]["smoothed"]["all"];
    // Measured (seed 1): mean 2.90, median 2.04, p75 3.63 m; smoothed 2.81, 2.00, 3.62
    // (SHS 4.86, 3.76, 6.52).
    assert!(f(&pf["p75"]) <= 5.0, "{pf}");
    assert!(f(&sm["p75"]) <= 5.0, "{sm}");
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
    let again2 = pdr(&[
        "eval",
        "track",
        site.join("F2").to_str().unwrap(),
        "--map",
        "auto",
        "--json",
        "--seed",
        "7",
    ]);
    assert_eq!(again.stdout, again2.stdout);
}
