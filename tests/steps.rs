//! Steps on the shared real data: accuracy floors (generous, so CI stays stable; the
//! targets and measured figures are in the README) and the commands' outputs.

mod common;
use common::{data, f, fixture, pdr};

fn eval_json(args: &[&str]) -> serde_json::Value {
    let r = pdr(args);
    assert_eq!(r.code, 0, "pdr {args:?}: {}", r.stderr);
    serde_json::from_str(&r.stdout).expect("JSON")
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn oxford_counts_default_and_thesis() {
    let ox = data().join("oxford-steps/optimisation");
    let ox = ox.to_str().unwrap();
    // The four _Patient folders lack data (three, not recordings then) or truth (one,
    // skipped and said): the README's example runs with exit 0.
    let r = pdr(&["eval", "steps", ox, "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["recordings"].as_array().unwrap().len(), 48);
    assert_eq!(v["failed"].as_array().unwrap().len(), 0);
    assert_eq!(v["skipped"].as_array().unwrap().len(), 1);
    assert!(
        r.stderr.contains("_Patient_3: has no ground-truth steps"),
        "{}",
        r.stderr
    );
    let s = &v["summary"];
    let mean = f(&s["abs_count_error_pct"]["mean"]);
    let max = f(&s["abs_count_error_pct"]["max"]);
    let f1 = f(&s["pooled_f1"]);
    // Measured: mean 1.35 %, max 6.7 %, pooled F1 0.982.
    assert!(mean <= 3.0, "default mean |count error| {mean} %");
    assert!(max <= 10.0, "default worst recording {max} %");
    assert!(f1 >= 0.95, "default pooled F1 {f1}");

    let r = pdr(&["eval", "steps", ox, "--step-preset", "thesis", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let mean_t = f(&v["summary"]["abs_count_error_pct"]["mean"]);
    // Measured: 12.9 % (the thesis pipeline undercounts with its 1.2 sd threshold).
    assert!(
        (8.0..18.0).contains(&mean_t),
        "thesis preset mean |count error| {mean_t} %"
    );
    assert!(
        mean_t > 3.0 * mean,
        "the default must beat the thesis clearly"
    );
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn sle_distance_with_one_global_k() {
    let dir = tempfile::tempdir().unwrap();
    let sle = data().join("sle");
    let walks = |path: &str, persons: std::ops::RangeInclusive<u32>| -> Vec<String> {
        persons
            .map(|p| {
                sle.join(format!("person{p:02}/{path}"))
                    .display()
                    .to_string()
            })
            .collect()
    };
    let (train, test) = (walks("test_path1", 1..=15), walks("test_path2", 1..=5));
    // Fit on the 15 m walks, score on the 108 m ones (the data set's protocol).
    let run = |model: &str| -> serde_json::Value {
        let profile = dir.path().join(format!("{model}.toml"));
        let mut args: Vec<&str> = vec!["fit-steps", "--model", model, "-o"];
        args.push(profile.to_str().unwrap());
        args.extend(train.iter().map(String::as_str));
        let r = pdr(&args);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let text = std::fs::read_to_string(&profile).unwrap();
        assert!(
            text.contains(&format!("model = \"{model}\"")) && text.contains("walks = 180"),
            "{text}"
        );
        let mut args = vec!["eval", "distance", "--json", "--profile"];
        args.push(profile.to_str().unwrap());
        args.extend(test.iter().map(String::as_str));
        let v = eval_json(&args);
        assert_eq!(v["recordings"].as_array().unwrap().len(), 60);
        v
    };
    let trend = |v: &serde_json::Value| {
        let s = |sp: &str| f(&v["per_walking_speed"][sp]["mean_signed_error_pct"]);
        s("fast") - s("slow")
    };
    let v = run("tian");
    let mean = f(&v["summary"]["abs_error_pct"]["mean"]);
    // Measured: 5.4 % (K = 0.308); signed −2.2 % slow, −3.1 % normal, −6.7 % fast.
    assert!(mean <= 8.0, "test_path2 mean |distance error| {mean} %");
    for mode in ["bag", "hand_reading", "hand_swinging", "pocket"] {
        let m = f(&v["per_carrying_mode"][mode]["abs_error_pct"]["mean"]);
        assert!(m <= 10.0, "{mode}: {m} %");
    }
    let tian_trend = trend(&v);
    assert!(tian_trend < -2.5, "Tian's fast − slow {tian_trend:+.2} %");
    // The speed trend: the power model (α fitted, 0.64) follows cadence. Measured: 5.0 %;
    // signed −3.5 % slow, −2.2 % normal, −4.1 % fast (fast − slow −0.6 %).
    let v = run("power");
    let mean = f(&v["summary"]["abs_error_pct"]["mean"]);
    assert!(mean <= 6.0, "power: mean |distance error| {mean} %");
    let power_trend = trend(&v);
    assert!(
        power_trend.abs() < 2.0 && power_trend.abs() < tian_trend.abs() / 3.0,
        "power's fast − slow {power_trend:+.2} % (Tian {tian_trend:+.2} %)"
    );
}

/// Walks whose truth is surveyed waypoints (here two ILC traces): `fit-steps` and `eval
/// distance` take the straight lines between consecutive waypoints on one floor as the
/// walked distance, over the steps between them.
#[test]
fn waypoints_are_walks_of_known_length() {
    let dir_in = fixture("ilc/site1/B1/path_data_files");
    let traces = dir_in.to_str().unwrap();
    // The lines between the waypoints, as the reader gives them.
    let mut lines = 0.0;
    for e in std::fs::read_dir(&dir_in).unwrap() {
        let rec = pdr::io::read(&e.unwrap().path(), None).unwrap();
        let w = rec.truth.waypoints.unwrap();
        assert!(rec.truth.distance_m.is_none() && w.len() > 2);
        lines += w
            .windows(2)
            .filter(|p| p[0].floor == p[1].floor)
            .map(|p| (p[1].x - p[0].x).hypot(p[1].y - p[0].y))
            .sum::<f64>();
    }
    // pdr's own step lengths when no profile is given.
    let v = eval_json(&["eval", "distance", traces, "--json"]);
    let rows = v["recordings"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let truth: f64 = rows.iter().map(|r| f(&r["true_m"])).sum();
    assert!((truth - lines).abs() < 1e-9, "{truth} against {lines}");
    assert!((40.0..60.0).contains(&truth), "{truth} m");
    assert_eq!(f(&v["profile"]["k"]), 0.3076);

    let tmp = tempfile::tempdir().unwrap();
    let prof = tmp.path().join("k.toml");
    let prof = prof.to_str().unwrap();
    let r = pdr(&["fit-steps", traces, "--height", "1.70", "-o", prof]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v = eval_json(&["eval", "distance", traces, "--profile", prof, "--json"]);
    let k = f(&v["profile"]["k"]);
    // Measured: 0.267 (the default 0.3076 walks these 8 % long).
    assert!((0.22..0.30).contains(&k), "K {k}");
    // Least squares on the same stretches: the residuals are orthogonal to the estimates.
    let (mut dot, mut norm) = (0.0, 0.0);
    for r in v["recordings"].as_array().unwrap() {
        let (est, truth) = (f(&r["estimated_m"]), f(&r["true_m"]));
        dot += (truth - est) * est;
        norm += est * est;
    }
    assert!(dot.abs() < 1e-9 * norm, "residual · estimate {dot}");

    // A recording with neither a distance nor waypoints says so.
    let ox = fixture("oxford-steps/optimisation/Pixel_Jamie_Hard_InHand_1");
    let r = pdr(&["fit-steps", ox.to_str().unwrap(), "--height", "1.7"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr
            .contains("has no true walked distance (nor two waypoints on one floor)"),
        "{}",
        r.stderr
    );
}

#[test]
fn steps_csv_and_json_summary() {
    let rec = fixture("oxford-steps/optimisation/Pixel_Jamie_Hard_InHand_1");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("steps.csv");
    let r = pdr(&["steps", rec.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,frequency_hz,acc_range,length_m"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // The fixture's first 40 s: 70 true steps (foot switches).
    assert!((66..=74).contains(&rows.len()), "{} steps", rows.len());
    assert!(rows.iter().all(|r| r.len() == 4 && r[3].is_empty()));
    let t: Vec<f64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    assert!(t.windows(2).all(|w| w[1] > w[0] + 0.2));

    let r = pdr(&["steps", rec.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let cadence = f(&v["cadence_hz"]);
    assert!((1.5..2.5).contains(&cadence), "cadence {cadence}");
    assert_eq!(v["count"].as_u64().unwrap() as usize, rows.len());
}

#[test]
fn bad_settings_and_profiles_are_reported() {
    let rec = fixture("oxford-steps/optimisation/Pixel_Jamie_Hard_InHand_1");
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("s.toml");
    // `pdr steps REC FLAG s.toml` with `text` in s.toml.
    let steps_with = |flag: &str, text: &str| {
        std::fs::write(&s, text).unwrap();
        pdr(&["steps", rec.to_str().unwrap(), flag, s.to_str().unwrap()])
    };
    let r = steps_with("--step-settings", "walk_std = 0.5\nlowpas_hz = 3\n");
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("s.toml") && r.stderr.contains("lowpas_hz"),
        "{}",
        r.stderr
    );
    let r = steps_with("--profile", "model = \"tian\"\nk = \"big\"\n");
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("s.toml:2"), "{}", r.stderr);
    // A profile fitted on many people states no height, nor does this recording.
    let r = steps_with("--profile", "model = \"tian\"\nk = 0.3\n");
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("needs the person's height")
            && r.stderr
                .contains("hint: give the walker's height with --height"),
        "{}",
        r.stderr
    );
    let r = pdr(&["steps", rec.to_str().unwrap(), "--step-preset", "fast"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("unknown preset"), "{}", r.stderr);
}

#[test]
fn eval_plot_draws_the_stages() {
    let rec = fixture("oxford-steps/optimisation/Samsung_Jamie_Hard_InHand_1");
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("stages.svg");
    let r = pdr(&[
        "eval",
        "steps",
        rec.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--plot-window",
        "20:32",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"), "not an SVG");
    for label in [
        "1. |a|",
        "2. peak picker",
        "3. score",
        "detected step",
        "true step",
    ] {
        assert!(text.contains(label), "no '{label}' in the plot");
    }
    // About 2 steps/s over 12 s: a red dot per detected step plus the legend's.
    let dots = text.matches("fill=\"#D62728\"").count();
    assert!(dots >= 20, "{dots} red marks");
    let r = pdr(&[
        "eval",
        "steps",
        rec.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--plot-window",
        "x",
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--plot-window"), "{}", r.stderr);
}

/// Synthetic walks of known length in the SLE layout (the real set has no licence): their
/// lengths follow Tian's model l = K·h·√F with K = 0.30, so fit-steps must find that K and
/// eval distance must score them within a few per cent.
#[test]
fn fit_steps_recovers_k_on_synthetic_walks() {
    let dir = tempfile::tempdir().unwrap();
    let (k, h) = (0.30, 1.7);
    let mut walks = vec![];
    for (i, (cadence, steps)) in [(1.5, 30), (1.7, 34), (1.9, 38), (2.1, 42)]
        .iter()
        .enumerate()
    {
        let len = *steps as f64 * k * h * f64::sqrt(*cadence);
        let p = dir.path().join(format!("w{i}_hand-reading.json"));
        std::fs::write(&p, common::sle_json(len, *steps, *cadence, h)).unwrap();
        walks.push(p.display().to_string());
    }
    let profile = dir.path().join("tian.toml");
    let mut args = vec![
        "fit-steps",
        "--model",
        "tian",
        "-o",
        profile.to_str().unwrap(),
    ];
    args.extend(walks.iter().map(String::as_str));
    let r = pdr(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(&profile).unwrap();
    let fitted: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("k = "))
        .unwrap_or_else(|| panic!("no k in {text}"))
        .parse()
        .unwrap();
    assert!((fitted - k).abs() < 0.02, "K = {fitted}");
    let mut args = vec![
        "eval",
        "distance",
        "--profile",
        profile.to_str().unwrap(),
        "--json",
    ];
    args.extend(walks.iter().map(String::as_str));
    let v = eval_json(&args);
    let mean = f(&v["summary"]["abs_error_pct"]["mean"]);
    assert!(mean < 5.0, "mean |distance error| {mean} %");
}

/// Simulated stop-and-go walks (pauses in rooms, doors): the `stop-and-go` preset finds the
/// first steps after standing and the short walks between pauses that the default misses.
#[test]
fn stop_and_go_preset_on_simulated_walks() {
    let dir = tempfile::tempdir().unwrap();
    for s in ["1", "2"] {
        let out = dir.path().join(format!("w{s}"));
        let r = pdr(&["simulate", "--seed", s, "-o", out.to_str().unwrap()]);
        assert_eq!(r.code, 0, "{}", r.stderr);
    }
    let recall = |preset: &str| {
        let v = eval_json(&[
            "eval",
            "steps",
            dir.path().to_str().unwrap(),
            "--step-preset",
            preset,
            "--json",
        ]);
        let rs = v["recordings"].as_array().unwrap();
        let sum = |k: &str| rs.iter().map(|r| f(&r[k])).sum::<f64>();
        (
            sum("matched") / sum("truth"),
            sum("matched") / sum("detected"),
        )
    };
    let (default, _) = recall("default");
    let (sag, precision) = recall("stop-and-go");
    // Measured on seeds 1-10: 0.892 by default, 0.996 (precision 0.984) with the preset.
    assert!(
        sag >= 0.98 && precision >= 0.95,
        "stop-and-go recall {sag}, precision {precision}"
    );
    assert!(default < sag, "default {default}");
}
