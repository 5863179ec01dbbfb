//! The HTML report: self-contained, with the floor plan, the slider's data and the tables.
//! (`.ci/browser` opens it in headless Chromium.)

mod common;
use common::{fixture, pdr};

#[test]
fn report_is_one_self_contained_page() {
    let rec = fixture("ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.html");
    let r = pdr(&[
        "report",
        rec.to_str().unwrap(),
        "--map",
        "auto",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    for needle in [
        "data:image/png;base64,",
        "id=\"step\"",
        "\"snapshots\"",
        "Errors at the waypoints",
        "particle filter",
        "Error CDF",
        "Step detection",
        "Attitude",
        "pdr 0.",
        "<h3>Settings</h3>",
        "<code>heading_sd_deg</code>",
    ] {
        assert!(html.contains(needle), "missing {needle}");
    }
    // The view is cropped to the map (B1: 320 m × 232 m; SVG y is −y), however far the
    // step-and-heading path drifts.
    let a = html.find("id=\"floor\" viewBox=\"").unwrap() + 21;
    let vb: Vec<f64> = html[a..]
        .split('"')
        .next()
        .unwrap()
        .split(' ')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(vb[0] >= 0.0 && vb[0] + vb[2] <= 320.1, "{vb:?}");
    assert!(vb[1] >= -231.8 && vb[1] + vb[3] <= 0.0, "{vb:?}");
    // Nothing to fetch: the only URL is the SVG namespace.
    let urls = html.matches("http").count();
    let ns = html.matches("http://www.w3.org/2000/svg").count();
    assert_eq!(urls, ns, "the report must not load anything");
    // The slider has one snapshot per step.
    let v: serde_json::Value = {
        let a = html
            .find("<script id=\"data\" type=\"application/json\">")
            .unwrap();
        let s = &html[a..];
        let b = s.find('>').unwrap() + 1;
        let e = s.find("</script>").unwrap();
        serde_json::from_str(&s[b..e]).unwrap()
    };
    let n = v["snapshots"].as_array().unwrap().len();
    assert!(n > 50 && n == v["track"].as_array().unwrap().len(), "{n}");
    // A recording with a reference orientation gets the attitude error section (the map is
    // any floor here); a bad --window is refused.
    let att = fixture("attitude/Thibaud_Nexus5_NoDist_Texting");
    let floor = fixture("ilc/site1/B1");
    let r = pdr(&[
        "report",
        att.to_str().unwrap(),
        "--map",
        floor.to_str().unwrap(),
        "--start",
        "264.8,194.3",
        "--window",
        "20:30",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(html.contains("Attitude error against the reference"));
    assert!(html.contains("Step detection, 20.0–30.0 s"));
    let r = pdr(&[
        "report",
        rec.to_str().unwrap(),
        "--map",
        "auto",
        "--window",
        "30:20",
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--window"), "{}", r.stderr);
    // A report needs a map or --no-map.
    let r = pdr(&["report", rec.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--map"), "{}", r.stderr);
}

/// Without a map: the step-and-heading path on a metric grid, the errors at the
/// motion-capture positions, and the attitude error against the reference; one time base.
#[test]
fn report_without_a_map() {
    let att = fixture("attitude/Thibaud_Nexus5_NoDist_Texting");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.html");
    let r = pdr(&[
        "report",
        att.to_str().unwrap(),
        "--no-map",
        "--declination",
        "1.47",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let html = std::fs::read_to_string(&out).unwrap();
    for needle in [
        "Trajectory (no map",
        " m</text>",
        "Errors at the waypoints",
        "Attitude error against the reference",
        "heading (clockwise from north)",
        "seconds since the recording",
    ] {
        assert!(html.contains(needle), "missing {needle}");
    }
    assert!(
        !html.contains("data:image/png"),
        "no floor plan without a map"
    );
    assert!(!html.contains("particle filter</th>"));
    // The slider's times count from the first sample (not the file's clock).
    let a = html.find("\"track\":[[").unwrap() + 10;
    let t: f64 = html[a..].split(',').next().unwrap().parse().unwrap();
    assert!((0.0..5.0).contains(&t), "first slider time {t}");
}
