//! The fuzz harness's long run (issue 17): mutants of every format's seed and of maps
//! through the readers and the pipeline, with a counting allocator; prints the table of
//! cases per format and outcome, and every failure with its case number (a case is
//! reproducible from its number).
//!
//! ```text
//! cargo run --release --example fuzz -- --cases 1000000            # every seed
//! cargo run --release --example fuzz -- --cases 200000 --only ilc,csv --first 5000000
//! ```
//! Without arguments it runs 100 cases per seed (what CI runs).

#[path = "../tests/common/fuzz.rs"]
mod fuzz;

use fuzz::{CountingAlloc, Limits};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |k: &str| {
        args.iter()
            .position(|a| a == k)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let cases: u64 = get("--cases").and_then(|v| v.parse().ok()).unwrap_or(100);
    let first: u64 = get("--first").and_then(|v| v.parse().ok()).unwrap_or(0);
    let only = get("--only");
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let seeds: Vec<_> = fuzz::seeds(&fixtures)
        .into_iter()
        .filter(|s| {
            only.as_deref()
                .is_none_or(|o| o.split(',').any(|n| n == s.name))
        })
        .collect();
    let limits = Limits {
        time: std::time::Duration::from_secs(5),
        memory_base: 256 << 20,
        memory_per_input_byte: 200,
    };
    CountingAlloc::set_hard_limit(8 << 30);
    let dir = std::env::temp_dir().join(format!("pdr-fuzz-{}", std::process::id()));
    let t0 = std::time::Instant::now();
    let tally = fuzz::campaign(&seeds, first, cases, &dir, &limits, cases >= 10_000);
    let _ = std::fs::remove_dir_all(&dir);
    print!("{}", fuzz::table(&tally));
    println!(
        "{} cases ({} per seed from case {first}) in {:.0} s",
        cases as usize * seeds.len(),
        cases,
        t0.elapsed().as_secs_f64()
    );
    let mut failed = 0;
    for (name, t) in &tally {
        for (case, what, f) in &t.failures {
            println!("FAILURE {name} case {case} ({what}): {f}");
            failed += 1;
        }
    }
    if failed > 0 {
        std::process::exit(1);
    }
}
