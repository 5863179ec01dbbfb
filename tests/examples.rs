//! Every example in `--help`, the README and docs/ runs as written: each example line is
//! run by `sh` in a fresh folder that holds the repository's `tests/` and `demo/` (so
//! paths read as from the project root), with this build's `pdr` first on the PATH.
//! Examples that use the full data sets (`../shared/data/...`) run in the ignored test.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

const COMMANDS: &[&[&str]] = &[
    &[],
    &["info"],
    &["demo"],
    &["steps"],
    &["fit-steps"],
    &["calibrate"],
    &["attitude"],
    &["map"],
    &["track"],
    &["events"],
    &["report"],
    &["simulate"],
    &["eval", "steps"],
    &["eval", "distance"],
    &["eval", "attitude"],
    &["eval", "headings"],
    &["eval", "track"],
    &["eval", "events"],
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh folder laid out like the project root (and `../shared/data` beside it when
/// `data` is given).
fn workdir(data: Option<&Path>) -> tempfile::TempDir {
    let t = tempfile::tempdir().unwrap();
    let w = t.path().join("pdr");
    std::fs::create_dir(&w).unwrap();
    for d in ["tests", "demo"] {
        std::os::unix::fs::symlink(root().join(d), w.join(d)).unwrap();
    }
    if let Some(d) = data {
        std::fs::create_dir(t.path().join("shared")).unwrap();
        std::os::unix::fs::symlink(d, t.path().join("shared/data")).unwrap();
    }
    t
}

/// Runs the example lines in order in one fresh folder; panics with the failing line.
fn run_all(what: &str, lines: &[String], data: Option<&Path>) {
    let t = workdir(data);
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_pdr"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for line in lines {
        let out = Command::new("sh")
            .arg("-c")
            .arg(line)
            .current_dir(t.path().join("pdr"))
            .env("PATH", &path)
            .output()
            .expect("run sh");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success() && !stderr.contains("panicked"),
            "{what}: `{line}` failed ({}):\n{stderr}",
            out.status
        );
    }
}

/// The example lines of a `--help` text: the block after `Example:` / `Examples:`.
fn help_examples(help: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    for l in help.lines() {
        if l.starts_with("Example") {
            inside = true;
            continue;
        }
        if inside {
            if l.trim().is_empty() {
                break;
            }
            // One command per line: a wrapped or stray line would not run as written.
            assert!(
                l.starts_with("  pdr ") || l.starts_with("  for "),
                "not an example line (wrapped?): {l:?}"
            );
            out.push(l.trim().to_string());
        }
    }
    out
}

#[test]
fn every_help_example_runs() {
    for cmd in COMMANDS {
        let r = common::pdr(&[*cmd, &["--help"][..]].concat());
        assert_eq!(r.code, 0);
        let ex = help_examples(&r.stdout);
        assert!(
            !ex.is_empty(),
            "pdr {} --help has no examples",
            cmd.join(" ")
        );
        run_all(&format!("pdr {} --help", cmd.join(" ")), &ex, None);
    }
}

/// The `pdr ...` lines of the ```sh blocks of a Markdown file (`cargo` lines are the
/// build's, not examples to run here).
fn doc_examples(file: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(file).unwrap();
    let mut out = Vec::new();
    let mut inside = false;
    for l in text.lines() {
        if l.starts_with("```") {
            inside = l.trim() == "```sh";
            continue;
        }
        let l = l.trim();
        if inside && (l.starts_with("pdr ") || l.starts_with("for ")) {
            out.push(l.to_string());
        }
    }
    out
}

fn doc_files() -> Vec<PathBuf> {
    let mut v = vec![root().join("README.md")];
    if let Ok(rd) = std::fs::read_dir(root().join("docs")) {
        let mut d: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "md"))
            .collect();
        d.sort();
        v.extend(d);
    }
    v
}

#[test]
fn every_doc_example_without_the_data_sets_runs() {
    for f in doc_files() {
        let ex: Vec<String> = doc_examples(&f)
            .into_iter()
            .filter(|l| !l.contains("../shared/data"))
            .collect();
        run_all(&f.display().to_string(), &ex, None);
    }
}

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn every_doc_example_on_the_data_sets_runs() {
    let data = common::data();
    for f in doc_files() {
        let ex: Vec<String> = doc_examples(&f)
            .into_iter()
            .filter(|l| l.contains("../shared/data"))
            .collect();
        run_all(&f.display().to_string(), &ex, Some(&data));
    }
}

#[path = "../examples/settings_doc.rs"]
mod settings_doc;

/// docs/settings.md is what `cargo run --example settings_doc` makes of the settings
/// structs' defaults and doc comments, so that it cannot drift from the code.
#[test]
fn the_settings_docs_are_generated_from_the_code() {
    let doc = std::fs::read_to_string(root().join("docs/settings.md")).unwrap();
    let generated = settings_doc::generate();
    assert!(
        doc == generated,
        "docs/settings.md is out of date: run `cargo run --example settings_doc > docs/settings.md`"
    );
    // Every key of the one settings file is in it.
    let v = serde_json::to_value(pdr::Settings::default()).unwrap();
    for (table, keys) in v.as_object().unwrap() {
        for k in keys.as_object().unwrap().keys() {
            assert!(
                doc.contains(&format!("| `{k}` |")),
                "[{table}] {k} is not documented"
            );
        }
    }
}
