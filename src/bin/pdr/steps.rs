//! `pdr steps REC [--preset P] [--settings S] [--profile P] [--height H] [-o steps.csv] [--json]`

use std::path::PathBuf;

use pdr::steps::detector::detect_streamed;
use pdr::steps::{Profile, detect_steps};

#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  pdr steps demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz\n  pdr steps demo/ilc-F2/5dda5a8b9191710006b573da.txt.gz --step-preset thesis --json\n  pdr simulate -o walk && pdr fit-steps walk --model tian -o tian.toml\n  pdr steps walk --profile tian.toml -o steps.csv\n\n\
The CSV has the header t,frequency_hz,acc_range,length_m: t in seconds on the recording's clock \
(the step's peak), the step frequency from the interval to the previous step (empty after a pause), \
the acceleration range within the step (m/s²) and the length from the profile (empty without one)."
)]
pub struct Args {
    /// The recording (file or folder).
    pub path: PathBuf,
    #[arg(long, default_value = "auto", value_name = "NAME")]
    pub format: crate::InputFormat,
    #[command(flatten)]
    pub step: crate::common::StepOpts,
    /// A step-length profile from `pdr fit-steps`; without one, lengths stay empty.
    #[arg(long, value_name = "FILE")]
    pub profile: Option<PathBuf>,
    /// The walker's height in metres (Tian model), overriding the recording's and profile's.
    #[arg(long, value_name = "METRES", value_parser = crate::height)]
    pub height: Option<f64>,
    /// Write the steps as CSV to this file.
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Print a JSON summary (count, cadence, distance) instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: Args) -> u8 {
    crate::common::finish(go(a))
}

fn go(a: Args) -> pdr::Result<()> {
    crate::common::check_ext(a.output.as_deref(), &["csv"])?;
    let settings = a.step.load()?;
    let kinds = [pdr::SensorKind::Accelerometer, pdr::SensorKind::Gyroscope];
    let (rec, mut steps) = match crate::common::open_samples(&a.path, a.format.0, &kinds)? {
        Some(mut s) => {
            let steps = detect_streamed(s.source.as_mut(), &s.kinds, &settings)?;
            (s.rec, steps)
        }
        None => {
            let rec = crate::common::read(&a.path, a.format.0)?;
            let steps = detect_steps(&rec, &settings)?;
            (rec, steps)
        }
    };
    if let Some(p) = &a.profile {
        let prof = Profile::load(p)?;
        let person = rec.meta.extra.get("person").map(String::as_str);
        prof.apply(&mut steps, a.height.or(rec.meta.person_height_m), person)?;
    }
    if a.output.is_some() {
        let opt = |v: Option<f64>| v.map(|x| format!("{x:.4}")).unwrap_or_default();
        let mut text = String::from("t,frequency_hz,acc_range,length_m\n");
        for s in &steps {
            text.push_str(&format!(
                "{:.4},{},{:.4},{}\n",
                s.t,
                opt(s.frequency_hz),
                s.acc_range,
                opt(s.length_m)
            ));
        }
        crate::common::write_output(a.output.as_deref(), &text, "the steps")?;
    }
    let freqs: Vec<f64> = steps.iter().filter_map(|s| s.frequency_hz).collect();
    let mut f2 = freqs.clone();
    let cadence = pdr::summary::median(&mut f2);
    // The first step after each pause has no length (see `LengthModel::terms`).
    let distance: Option<f64> = a
        .profile
        .is_some()
        .then(|| steps.iter().filter_map(|s| s.length_m).sum());
    let duration = match (steps.first(), steps.last()) {
        (Some(a), Some(b)) => b.t - a.t,
        _ => 0.0,
    };
    if a.json {
        let v = serde_json::json!({
            "path": rec.source.display().to_string(),
            "count": steps.len(),
            "cadence_hz": cadence,
            "walking_s": duration,
            "distance_m": distance,
            "true_steps": rec.truth.steps.as_ref().map(Vec::len),
            "true_distance_m": rec.truth.distance_m,
            "preset": a.step.preset_name(),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!("{}", rec.source.display());
        println!("  steps        {}", steps.len());
        if let Some(c) = cadence {
            println!("  cadence      {c:.2} Hz (median)");
        }
        println!("  first..last  {duration:.1} s");
        if let Some(d) = distance {
            println!("  distance     {d:.2} m");
        }
        if let Some(t) = &rec.truth.steps {
            println!("  true steps   {}", t.len());
        }
        if let Some(d) = rec.truth.distance_m {
            println!("  true distance {d:.2} m");
        }
        if let Some(o) = &a.output {
            println!("  written      {}", o.display());
        }
    }
    Ok(())
}
