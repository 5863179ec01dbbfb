//! The library's modules import only the stages below them (the data flows one way:
//! recording → readers → attitude → steps → events → filter → pipeline → evaluation →
//! reports). A new back-edge fails here, with the file and the line.

use std::path::{Path, PathBuf};

/// The layers, lowest first: a module may use any module before it in this list, never one
/// after it (nor itself through `crate::`, which is fine and not checked).
const LAYERS: [&str; 19] = [
    "error",
    "math",
    "pose",
    "recording",
    "signal",
    "io",
    "config",
    "map",
    "attitude",
    "steps",
    "sim",
    "events",
    "filter",
    "settings",
    "tracker",
    "pipeline",
    "summary",
    "eval",
    "report",
];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The `crate::module` paths a line of code uses (comments left out).
fn uses(line: &str) -> Vec<String> {
    let code = line.split("//").next().unwrap_or("");
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + 7..];
        let name: String = after
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if !name.is_empty() {
            out.push(name);
        }
        rest = after;
    }
    // `use crate::{a, b}` lists several.
    if let Some(i) = code.find("crate::{") {
        let list = &code[i + 8..];
        for item in list.split([',', '}']) {
            let name: String = item
                .trim()
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}

#[test]
fn modules_import_only_the_layers_below_them() {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    files.sort();
    let layer = |m: &str| LAYERS.iter().position(|l| *l == m);
    let mut bad = Vec::new();
    let mut checked = 0;
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        if first == "bin" || first == "lib.rs" {
            continue;
        }
        let module = first.trim_end_matches(".rs").to_string();
        let own = layer(&module)
            .unwrap_or_else(|| panic!("src/{module}: add the module to LAYERS in this test"));
        let text = std::fs::read_to_string(f).unwrap();
        for (n, line) in text.lines().enumerate() {
            // Unit tests may use anything.
            if line.trim_start().starts_with("#[cfg(test)]") {
                break;
            }
            if line.trim_start().starts_with("//") {
                continue;
            }
            for used in uses(line) {
                if used == module {
                    continue;
                }
                checked += 1;
                match layer(&used) {
                    Some(l) if l < own => {}
                    // Items of the crate root (re-exports such as `crate::Error`).
                    None if used.chars().next().is_some_and(|c| c.is_uppercase()) => {}
                    _ => bad.push(format!(
                        "src/{}:{}: {module} uses crate::{used}",
                        rel.display(),
                        n + 1
                    )),
                }
            }
        }
    }
    assert!(
        checked > 200,
        "only {checked} uses found: is the parser right?"
    );
    assert!(bad.is_empty(), "back-edges:\n{}", bad.join("\n"));
}
