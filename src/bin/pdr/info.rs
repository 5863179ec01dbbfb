//! `pdr info PATH... [--format F] [--json]`

use std::path::PathBuf;

use pdr::summary::RecordingSummary;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr info demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz\n  pdr info tests/fixtures/oxford-steps/optimisation/Pixel_Jamie_Hard_InHand_1 --json\n  pdr info tests/fixtures/attitude/* --json\n\n\
With several paths, a failing one is reported on stderr and the others still run (exit code 1). \
pdr's CSV and recording folders are summarised as they stream, in memory that hardly grows with \
the recording; other formats are read whole."
)]
pub struct Args {
    /// Recording files or folders (.gz is read transparently).
    #[arg(required = true, value_name = "PATH")]
    pub paths: Vec<PathBuf>,
    /// Input format: auto, oxford, sle, senslogs, ilc or csv.
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    /// Print JSON (one object per recording, an array for several) instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> u8 {
    let mut summaries = Vec::new();
    let mut failed = 0usize;
    for p in &a.paths {
        // pdr's CSV and recording folders are summarised as they stream (flat memory).
        let streamed = match crate::common::can_stream() {
            true => RecordingSummary::streamed(p, a.format.0),
            false => Ok(None),
        };
        let summary = match streamed {
            Ok(Some(s)) => Ok(s),
            Ok(None) => crate::common::read(p, a.format.0).map(|r| RecordingSummary::of(&r)),
            Err(e) => Err(e),
        };
        match summary {
            Ok(s) => summaries.push(s),
            Err(e) => {
                crate::common::print_error(&e);
                failed += 1;
            }
        }
    }
    print_summaries(&summaries, a.json, a.paths.len() > 1);
    match failed {
        0 => 0,
        n if n == a.paths.len() => 2,
        _ => 1,
    }
}

pub fn print_summaries(summaries: &[RecordingSummary], json: bool, as_array: bool) {
    if json {
        let out = if as_array {
            serde_json::to_string_pretty(summaries)
        } else if let Some(s) = summaries.first() {
            serde_json::to_string_pretty(s)
        } else {
            return;
        };
        println!("{}", out.expect("summaries serialise"));
    } else {
        for (i, s) in summaries.iter().enumerate() {
            if i > 0 {
                println!();
            }
            print!("{}", s.to_text());
        }
    }
}
