//! `pdr eval distance`: walked distance (step lengths from a profile) against the true
//! distance (the scoring and the table are `pdr::eval::distance`).

use std::path::PathBuf;

use indicatif::ParallelProgressIterator;
use rayon::prelude::*;

use pdr::eval::distance;
use pdr::steps::Profile;

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr simulate -o walk && pdr simulate --seed 2 -o walk2\n  pdr fit-steps walk --model tian -o tian.toml\n  pdr eval distance walk2 --profile tian.toml\n  pdr eval distance demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz  # pdr's own lengths\n\n\
The true distance is the one a recording states, else the straight lines between its consecutive \
waypoints on one floor, over the steps walked between them."
)]
pub struct DistanceArgs {
    #[command(flatten)]
    pub common: crate::eval_steps::Common,
    /// The step-length profile (from `pdr fit-steps`); default: pdr's own step lengths
    /// (Tian's model, K 0.3076, the walker 1.70 m tall where the recording does not say).
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
    /// Ignore per-person constants in the profile and use the global K.
    #[arg(long)]
    pub global_k: bool,
}

pub fn dist(a: DistanceArgs) -> u8 {
    crate::batch::finish_batch(go_dist(&a))
}

fn go_dist(a: &DistanceArgs) -> pdr::Result<u8> {
    let settings = a.common.step.load()?;
    let profile = match &a.profile {
        Some(p) => Profile::load(p)?,
        None => Profile::from(&pdr::settings::LengthSettings::default()),
    };
    let paths = pdr::io::find_recordings(&a.common.paths)?;
    let results: Vec<pdr::Result<distance::DistRow>> = paths
        .par_iter()
        .progress_with(crate::batch::progress(paths.len(), "recordings"))
        .map(|p| {
            let rec = crate::common::read(p, a.common.format.0)?;
            distance::score_recording(&rec, &settings, &profile, a.global_k)
        })
        .collect();
    let (rows, failures) = crate::batch::partition(&paths, results);
    crate::common::write_rows_csv(a.common.csv.as_deref(), &rows)?;
    if a.common.json {
        let mut v = serde_json::json!({
            "profile": profile,
            "recordings": rows,
            "failed": crate::batch::failures_json(&failures),
            "skipped": crate::batch::skipped_json(&failures),
        });
        if let (Some(m), serde_json::Value::Object(s)) =
            (v.as_object_mut(), distance::summary_json(&rows))
        {
            m.extend(s);
        }
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        let per_person = if !a.global_k && !profile.per_person.is_empty() {
            ", per-person K"
        } else {
            ""
        };
        let line = match &a.profile {
            Some(p) => format!(
                "profile {} ({}{per_person})",
                p.display(),
                profile.describe()
            ),
            None => format!("pdr's default step lengths ({})", profile.describe()),
        };
        print!("{}", distance::table(&rows, &line));
    }
    Ok(crate::batch::batch_code(&failures, paths.len()))
}
