//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The full data sets: `PDR_DATA` (or the older `PDR_SHARED_DATA`), else `../shared/data`
/// beside the project root. Only `#[ignore = "needs the data sets: ..."]` tests use it; they
/// run with `cargo test -- --include-ignored`.
pub fn data() -> PathBuf {
    for var in ["PDR_DATA", "PDR_SHARED_DATA"] {
        if let Ok(p) = std::env::var(var) {
            return PathBuf::from(p);
        }
    }
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    assert!(
        p.is_dir(),
        "this test needs the data sets at {} (or PDR_DATA); see tests/fixtures/README.md",
        p.display()
    );
    p
}

/// The trimmed samples committed under `tests/fixtures/` (the same layout as the data sets,
/// see the README there): every plain `cargo test` uses these.
pub fn fixture(rel: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(rel);
    assert!(p.exists(), "missing fixture {}", p.display());
    p
}

/// The root of the fixtures, laid out like `data()`.
pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Runs the `pdr` binary and checks it never panicked.
pub fn pdr(args: &[&str]) -> Run {
    let out = Command::new(env!("CARGO_BIN_EXE_pdr"))
        .args(args)
        .output()
        .expect("run pdr");
    let r = Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(
        !r.stderr.contains("panicked"),
        "pdr {args:?} panicked:\n{}",
        r.stderr
    );
    r
}

/// Runs `pdr info --json PATH` and parses the JSON.
pub fn info_json(path: &std::path::Path) -> serde_json::Value {
    let r = pdr(&["info", "--json", path.to_str().unwrap()]);
    assert_eq!(r.code, 0, "pdr info {}: {}", path.display(), r.stderr);
    serde_json::from_str(&r.stdout).expect("valid JSON")
}

/// The stream summary of `sensor` on the first device.
pub fn stream<'a>(v: &'a serde_json::Value, sensor: &str) -> &'a serde_json::Value {
    v["devices"][0]["streams"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["sensor"] == sensor)
        .unwrap_or_else(|| panic!("no {sensor} stream"))
}

pub fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// A synthetic walk in the SLE data set's JSON layout (the set has no licence, so no real
/// walk is committed): `steps` steps at `cadence_hz` (vertical bounce of ±2.5 m/s², phone
/// upright-ish with 10° pitch), `path_length` metres, 100 Hz, with 1 s standing at each end.
pub fn sle_json(path_length: f64, steps: usize, cadence_hz: f64, height: f64) -> String {
    let fs = 100.0;
    let walk_s = steps as f64 / cadence_hz;
    let n = ((walk_s + 2.0) * fs) as usize;
    let (mut lx, mut ly, mut lz) = (vec![], vec![], vec![]);
    let (mut az, mut pitch, mut roll) = (vec![], vec![], vec![]);
    for i in 0..n {
        let t = i as f64 / fs - 1.0;
        let a = if (0.0..walk_s).contains(&t) {
            2.5 * (2.0 * std::f64::consts::PI * cadence_hz * t).sin()
        } else {
            0.0
        };
        lx.push(0.0);
        ly.push(0.3 * a);
        lz.push(a);
        az.push(45.0);
        pitch.push(-10.0);
        roll.push(0.0);
    }
    let arr = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.5}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    format!(
        "{{\"smartphone_position\":\"hand-reading\",\"walking_speed\":\"normal\",\
         \"path_length\":{path_length},\"height\":{height},\"leg_length\":0.9,\"gender\":\"female\",\
         \"sampling_frequency\":100,\
         \"linear_acceleration\":{{\"x\":[{}],\"y\":[{}],\"z\":[{}]}},\
         \"orientation\":{{\"x\":[{}],\"y\":[{}],\"z\":[{}]}}}}",
        arr(&lx),
        arr(&ly),
        arr(&lz),
        arr(&az),
        arr(&pitch),
        arr(&roll)
    )
}

/// Runs `pdr` with `args` (ending in `--json`), checks it succeeded and parses its output.
pub fn pdr_json(args: &[&str]) -> serde_json::Value {
    let r = pdr(args);
    assert_eq!(r.code, 0, "pdr {}: {}", args.join(" "), r.stderr);
    serde_json::from_str(&r.stdout).unwrap()
}

/// The data rows of a numeric CSV (the header skipped), as numbers.
pub fn csv_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect()
}
