//! The fuzz harness's short run (issue 17): a few thousand mutated inputs of every format
//! and map kind through the readers and the pipeline, with an allocation count per case.
//! Alone in its test binary, so that the counting allocator sees one case at a time. The
//! long run: `cargo run --release --example fuzz -- --cases 1000000`.

#[path = "common/fuzz.rs"]
mod fuzz;

use fuzz::{CountingAlloc, Limits};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

#[test]
fn mutants_of_every_format_end_in_ok_or_a_typed_error() {
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let seeds = fuzz::seeds(&fixtures);
    let dir = tempfile::tempdir().unwrap();
    // Generous for the debug build: the limits catch a hang or a runaway allocation, not
    // a slow case.
    let limits = Limits {
        time: std::time::Duration::from_secs(20),
        memory_base: 256 << 20,
        memory_per_input_byte: 200,
    };
    CountingAlloc::set_hard_limit(8 << 30);
    let cases: u64 = std::env::var("PDR_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let t0 = std::time::Instant::now();
    let tally = fuzz::campaign(&seeds, 0, cases, &dir.path().join("case"), &limits, false);
    eprintln!(
        "{}{} cases in {:.1} s",
        fuzz::table(&tally),
        cases as usize * seeds.len(),
        t0.elapsed().as_secs_f64()
    );
    let failures: Vec<String> = tally
        .iter()
        .flat_map(|(name, t)| {
            t.failures
                .iter()
                .map(move |(c, what, f)| format!("{name} case {c} ({what}): {f}"))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
    // The campaign is not vacuous: every seed reads as it is most of the time, and every
    // seed's mutants hit errors.
    for (name, t) in &tally {
        let errors: usize = t.errors.values().sum();
        assert!(
            t.ok > 0 && errors > 0,
            "{name}: {} ok, {errors} errors",
            t.ok
        );
    }
}
