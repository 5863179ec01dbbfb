//! What every batch command does with its results: split successes from failures, say
//! what was skipped, show progress, and pick the exit code.

use std::path::PathBuf;

use pdr::Error;

/// Prints a failure list at the end of a batch and returns the exit code. Recordings that
/// lack the ground truth the evaluation needs are skipped (said on stderr), not failures,
/// unless every recording was: a folder of mixed recordings evaluates what it can.
pub fn batch_code(failures: &[(PathBuf, Error)], total: usize) -> u8 {
    let (skipped, failed): (Vec<_>, Vec<_>) = failures
        .iter()
        .partition(|(_, e)| matches!(e, Error::NoTruth { .. }));
    for (_, e) in &failed {
        crate::common::print_error(e);
    }
    if !skipped.is_empty() && skipped.len() < total {
        eprintln!(
            "skipped {} recording(s) without the ground truth to evaluate against:",
            skipped.len()
        );
        for (_, e) in &skipped {
            eprintln!("  {e}");
        }
    }
    if failures.len() == total {
        for (_, e) in skipped.iter().filter(|_| failed.is_empty()) {
            eprintln!("{e}");
        }
        2
    } else if failed.is_empty() {
        0
    } else {
        eprintln!("{} of {total} recordings failed", failed.len());
        1
    }
}

pub use pdr::eval::batch::{failures_json, partition, skipped_json};

/// The exit code of a batch command: its own, or a setup error printed and 2.
pub fn finish_batch(r: Result<u8, Error>) -> u8 {
    r.unwrap_or_else(|e| {
        crate::common::print_error(&e);
        2
    })
}

/// A progress bar for one long particle-filter run (`particles` of them, from 100 000 on,
/// with a map) on stderr when it is a terminal; `None` otherwise.
pub fn work_bar(particles: usize, map: bool, what: &str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !map || particles < 100_000 || !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = indicatif::ProgressBar::new(0);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} {elapsed} (eta {eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    Some(pb)
}

/// A progress bar for a batch of `n` recordings on stderr, drawn only when stderr is a
/// terminal (quiet when piped or in CI).
pub fn progress(n: usize, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() || n < 2 {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(n as u64);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}
