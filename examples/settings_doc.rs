//! Writes docs/settings.md: every setting's default, unit and meaning, from the settings
//! structs' defaults and their doc comments (`cargo run --example settings_doc >
//! docs/settings.md`). `tests/examples.rs` checks that the file is what this prints.

use std::path::Path;

/// The doc comment of each `pub` field of `pub struct name` in the source file `path`.
fn field_docs(path: &Path, name: &str) -> Vec<(String, String)> {
    let src = std::fs::read_to_string(path).expect("source file");
    let start = src
        .find(&format!("pub struct {name} {{"))
        .unwrap_or_else(|| panic!("no struct {name} in {}", path.display()));
    let end = start + src[start..].find("\n}").expect("end of struct");
    let mut out = Vec::new();
    let mut doc: Vec<&str> = Vec::new();
    for line in src[start..end].lines().skip(1) {
        let t = line.trim();
        if let Some(d) = t.strip_prefix("///") {
            doc.push(d.trim());
        } else if let Some(rest) = t.strip_prefix("pub ") {
            if let Some((field, _)) = rest.split_once(':') {
                out.push((field.trim().to_string(), doc.join(" ")));
            }
            doc.clear();
        } else if !t.starts_with("#[") {
            doc.clear();
        }
    }
    out
}

/// The unit, from the key's suffix or the doc comment's wording.
fn unit(key: &str, doc: &str) -> &'static str {
    for (suffix, u) in [
        ("_hz", "Hz"),
        ("_s", "s"),
        ("_m", "m"),
        ("_deg", "°"),
        ("_ut", "µT"),
        ("_pct", "%"),
        ("_mps", "m/s"),
    ] {
        if key.ends_with(suffix) {
            return u;
        }
    }
    for (pat, u) in [
        ("m/s²", "m/s²"),
        ("rad/√s", "rad/√s"),
        ("rad/s", "rad/s"),
        ("µT", "µT"),
        ("degrees", "°"),
        (", Hz", "Hz"),
        (", m.", "m"),
        (", s.", "s"),
        ("minutes", "min"),
        ("fraction", "1"),
    ] {
        if doc.contains(pat) {
            return u;
        }
    }
    ""
}

/// A default as the tables show it: numbers with up to 6 significant digits.
fn value(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => "(none)".into(),
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Bool(b) => b.to_string(),
        serde_json::Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            if x == x.trunc() && x.abs() < 1e15 {
                format!("{}", x as i64)
            } else {
                let digits = 5 - x.abs().log10().floor() as i32;
                let s = format!("{:.*}", digits.max(0) as usize, x);
                s.trim_end_matches('0').trim_end_matches('.').to_string()
            }
        }
        serde_json::Value::Array(a) => {
            let items: Vec<String> = a.iter().map(|x| x.to_string()).collect();
            format!("`[{}]`", items.join(", "))
        }
        serde_json::Value::Object(m) if m.is_empty() => "(none)".into(),
        other => format!("`{other}`"),
    }
}

/// One table: the settings struct `name` (in `file`), its defaults and, when given, a
/// preset's values.
fn table<T: serde::Serialize>(file: &str, name: &str, default: &T, preset: Option<&T>) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let docs = field_docs(&root.join(file), name);
    let d = serde_json::to_value(default).expect("json");
    let p = preset.map(|p| serde_json::to_value(p).expect("json"));
    let mut out = String::from("| setting | default | ");
    out.push_str(if p.is_some() { "thesis preset | " } else { "" });
    out.push_str("unit | meaning |\n|---|---|");
    out.push_str(if p.is_some() { "---|" } else { "" });
    out.push_str("---|---|\n");
    let map = d.as_object().expect("a struct");
    for (k, v) in map {
        let meaning = docs
            .iter()
            .find(|(f, _)| f == k)
            .map(|(_, d)| d.replace('|', "\\|"))
            .unwrap_or_default();
        out.push_str(&format!("| `{k}` | {} | ", value(v)));
        if let Some(p) = &p {
            out.push_str(&format!("{} | ", value(&p[k])));
        }
        // A switch has no unit, whatever its text mentions.
        let u = if v.is_boolean() {
            ""
        } else {
            unit(k, &meaning)
        };
        out.push_str(&format!("{u} | {meaning} |\n"));
    }
    out
}

pub fn generate() -> String {
    use pdr::attitude::EkfSettings;
    use pdr::settings::{EventSettings, HeadingSettings, LengthSettings};
    use pdr::steps::DetectorSettings;
    let mut o = String::from(
        "# Settings

Every stage's settings, with their defaults, units and meaning (the way x-io's Fusion
documents its settings). This file is generated from the code: the defaults from the
settings structs, the meanings from their doc comments (`cargo run --example settings_doc >
docs/settings.md`; a test checks that it is up to date).

## One settings file (`--settings FILE`)

`pdr track`, `pdr eval track` and `pdr report` take one TOML file with a table per stage:
`[steps]`, `[length]`, `[attitude]`, `[heading]`, `[filter]` and `[events]`, each with the
keys below. Write only the keys you change; a key pdr does not know is an error at its line,
and every value has lower and upper bounds (a value out of them is refused with its key):

```toml
[steps]
walk_std = 0.5

[filter]
particles = 800
heading_sd_deg = 6
```

Options on the command line win over the file (`--step-preset`, `--attitude-preset`, the
per-stage files `--step-settings`, `--attitude-settings` and `--pf-settings` (a table's keys
without the header), `--particles`, `--seed`, `--smooth`, `--heading-method`,
`--declination`, `--wrist`, `--watch-offset`, `--profile`). In the library the same file is
`pdr::Settings::load`.

## Step detector (`[steps]`; `--step-settings FILE`, preset `--step-preset default|stop-and-go|thesis`)

The `stop-and-go` preset is the default with `burst_steps = 3` and `walk_lookahead = true`: \
it finds the first step after standing and the short walks between pauses (recall 0.996 on \
simulated stop-and-go walks, against 0.892 by default; Oxford unchanged, 1.31 %), but on the \
ILC mall traces it moves the particle filter by ±0.2 m between seeds, so it is not the \
default yet.

",
    );
    o.push_str(&table(
        "src/steps/detector.rs",
        "DetectorSettings",
        &DetectorSettings::default(),
        Some(&DetectorSettings::thesis()),
    ));
    o.push_str(
        "\n## Step length (`[length]`; `--profile FILE` from `pdr fit-steps` replaces it)\n\n",
    );
    o.push_str(&table(
        "src/settings.rs",
        "LengthSettings",
        &LengthSettings::default(),
        None,
    ));
    o.push_str("\nA walker's height comes from `--height`, else the recording, else `height_m`.\n");
    o.push_str("\n## Attitude filter (`[attitude]`; `--attitude-settings FILE`, preset `--attitude-preset default|uncalibrated|thesis`; `uncalibrated` is `default` with `gyro_bias_sd` 0.05, `gyro_bias_walk` 1e-5)\n\n");
    o.push_str(&table(
        "src/attitude/ekf.rs",
        "EkfSettings",
        &EkfSettings::default(),
        Some(&EkfSettings::thesis()),
    ));
    o.push_str("\n## Step headings (`[heading]`)\n\n");
    o.push_str(&table(
        "src/settings.rs",
        "HeadingSettings",
        &HeadingSettings::default(),
        None,
    ));
    o.push_str("\n## Particle filter (`[filter]`; `--pf-settings FILE`)\n\n");
    o.push_str(&table(
        "src/filter/particle.rs",
        "PfSettings",
        &pdr::filter::PfSettings::default(),
        None,
    ));
    o.push_str("\n## Landmark events (`[events]`)\n\n");
    o.push_str(&table(
        "src/events/source.rs",
        "EventSettings",
        &EventSettings::default(),
        None,
    ));
    o.push_str("\n## Walk simulator (`pdr simulate --settings FILE`, its own file)\n\n");
    o.push_str(&table(
        "src/sim/mod.rs",
        "SimSettings",
        &pdr::sim::SimSettings::default(),
        None,
    ));
    o.push_str(
        "
## Step-length profile (`--profile FILE`, written by `pdr fit-steps`)

| key | meaning |
|---|---|
| `model` | `tian` (K·h·√F, Tian et al. 2016), `weinberg` (K·(Amax−Amin)^¼, Weinberg 2002) or `constant` (K metres per step) |
| `k` | the fitted K (least squares over the walks' total distances) |
| `height_m` | the person's height, m, when the profile is for one person (tian) |
| `per_person` | per-person K values, by the recordings' `person` metadata |

Without a profile pdr uses Tian with K = 0.3076 (fitted on the 180 SLE `test_path1` walks)
and a height of 1.70 m unless the recording states one.
",
    );
    o
}

#[allow(dead_code)]
fn main() {
    print!("{}", generate());
}
