//! `pdr fit-steps FILES... --model tian|power|weinberg [--per-person] -o profile.toml`

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::steps::LengthModel;
use pdr::steps::length::{FitWalk, fit};

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr simulate -o walk && pdr simulate --seed 2 -o walk2\n  pdr fit-steps walk walk2 --model tian -o tian.toml\n  pdr fit-steps walk walk2 --model weinberg --json\n  pdr fit-steps demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz --height 1.70  # on its waypoints\n\n\
Fits K by least squares on the total distance of each walk; power fits its exponent α too. A \
walk's distance is the one its ground truth states, else the straight lines between its \
consecutive waypoints on one floor (an IPIN logfile's POSI, an ILC trace), over the steps between \
them: waypoints at every turn make that the walked length. Tian and power need the walker's \
height (the recording's, else --height)."
)]
pub struct Args {
    /// Walks of known length, or folders to search for them.
    #[arg(required = true, value_name = "REC")]
    pub paths: Vec<PathBuf>,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    /// constant, tian (K·h·√F), power (K·h·F^α, α fitted too) or weinberg (K·(Amax−Amin)^¼).
    #[arg(long, default_value = "tian")]
    pub model: LengthModel,
    /// Also fit one K per person (by the recording's `person` metadata).
    #[arg(long)]
    pub per_person: bool,
    /// Height in metres for walks that do not state it (tian).
    #[arg(long, value_name = "METRES", value_parser = crate::height)]
    pub height: Option<f64>,
    #[command(flatten)]
    pub step: crate::common::StepOpts,
    /// Where to write the profile (TOML).
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Print the profile as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> u8 {
    let settings = match a.step.load() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    let paths = match pdr::io::find_recordings(&a.paths) {
        Ok(p) => p,
        Err(e) => {
            crate::common::print_error(&e);
            return 2;
        }
    };
    let results: Vec<Result<FitWalk, pdr::Error>> = paths
        .par_iter()
        .progress_with(crate::batch::progress(paths.len(), "recordings"))
        .map(|p| {
            let rec = crate::common::read(p, a.format.0)?;
            FitWalk::of_recording(a.model, &rec, &settings, a.height)
        })
        .collect();
    let (walks, failures) = crate::batch::partition(&paths, results);
    let profile = match fit(a.model, &walks, a.per_person, a.height) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{e}");
            crate::batch::batch_code(&failures, paths.len());
            return 2;
        }
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&profile).expect("json"));
    } else {
        println!("{}  on {} walks", profile.describe(), profile.walks);
        println!(
            "fit residual: rms {:.2} m, mean |error| {:.2} %",
            profile.residual_rms_m, profile.mean_abs_error_pct
        );
        for (p, k) in &profile.per_person {
            println!("  {p}: K = {k:.4}");
        }
    }
    if let Some(o) = &a.output {
        if let Err(e) = profile.save(o) {
            eprintln!("{e}");
            return 2;
        }
        if !a.json {
            println!("written {}", o.display());
        }
    }
    crate::batch::batch_code(&failures, paths.len())
}
