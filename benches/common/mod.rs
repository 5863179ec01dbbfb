//! Where the benchmarks find their recordings: the data sets at `PDR_DATA` (or the older
//! `PDR_SHARED_DATA`, else `../shared/data` beside the project root), falling back to the
//! trimmed samples in `tests/fixtures` on a clone without them (then the figures are for
//! the fixture, which the bench prints).

use std::path::PathBuf;

/// `rel` in the data sets, or `fixture` under tests/fixtures when the data sets are absent.
pub fn data(rel: &str, fixture: &str) -> PathBuf {
    let root = ["PDR_DATA", "PDR_SHARED_DATA"]
        .iter()
        .find_map(|v| std::env::var(v).ok().map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    let p = root.join(rel);
    if p.exists() {
        return p;
    }
    let f = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(fixture);
    eprintln!(
        "bench: {} not found; using the fixture {}",
        p.display(),
        f.display()
    );
    f
}
