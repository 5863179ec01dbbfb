//! `pdr steps REC [--preset P] [--settings S] [--profile P] [--height H] [-o steps.csv] [--json]`

use std::path::PathBuf;

use pdr::steps::detector::detect_streamed_each;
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
    // A folder's ground truth counted, not kept (a simulated day has a position per step).
    let streamed = crate::common::open_samples(&a.path, a.format.0, &kinds, false)?;
    let (rec, mut source) = match streamed {
        Some(s) => (s.rec, Some((s.source, s.kinds))),
        None => (crate::common::read(&a.path, a.format.0)?, None),
    };
    let (true_steps, true_distance) = if source.is_some() && rec.format == pdr::Format::Folder {
        let c = pdr::io::folder::truth_counts(&a.path)?;
        (c.steps, c.distance_m)
    } else {
        (rec.truth.steps.as_ref().map(Vec::len), rec.truth.distance_m)
    };
    let length = match &a.profile {
        Some(p) => {
            let person = rec.meta.extra.get("person").map(String::as_str);
            Some(Profile::load(p)?.for_walker(a.height.or(rec.meta.person_height_m), person)?)
        }
        None => None,
    };
    // Rows are written as the steps come; only how often each frequency came is kept (the
    // median).
    let mut out = match &a.output {
        Some(o) => {
            let mut out = crate::common::OutputStream::create(Some(o))?;
            out.write("t,frequency_hz,acc_range,length_m\n")?;
            Some(out)
        }
        None => None,
    };
    let (mut count, mut freqs, mut first, mut last, mut total) =
        (0usize, pdr::math::MedianCount::default(), None, None, 0.0);
    let mut row = String::new();
    let mut each = |mut s: pdr::steps::Step| -> pdr::Result<()> {
        if let Some(l) = &length {
            s.length_m = l.of(&s);
        }
        count += 1;
        if let Some(f) = s.frequency_hz {
            freqs.push(f);
        }
        first.get_or_insert(s.t);
        last = Some(s.t);
        total += s.length_m.unwrap_or(0.0);
        if let Some(out) = &mut out {
            let opt = |v: Option<f64>| v.map(|x| format!("{x:.4}")).unwrap_or_default();
            row.clear();
            row.push_str(&format!(
                "{:.4},{},{:.4},{}\n",
                s.t,
                opt(s.frequency_hz),
                s.acc_range,
                opt(s.length_m)
            ));
            out.write(&row)?;
        }
        Ok(())
    };
    let found = match &mut source {
        Some((src, kinds)) => detect_streamed_each(src.as_mut(), kinds, &settings, &mut each),
        None => detect_steps(&rec, &settings).and_then(|st| st.into_iter().try_for_each(&mut each)),
    };
    if let Err(e) = found {
        if let Some(o) = out {
            o.abandon();
        }
        return Err(e);
    }
    if let Some(o) = out {
        o.finish("the steps")?;
    }
    let cadence = freqs.median();
    // The first step after each pause has no length (see `LengthModel::terms`).
    let distance: Option<f64> = a.profile.is_some().then_some(total);
    let duration = match (first, last) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    if a.json {
        let v = serde_json::json!({
            "path": rec.source.display().to_string(),
            "count": count,
            "cadence_hz": cadence,
            "walking_s": duration,
            "distance_m": distance,
            "true_steps": true_steps,
            "true_distance_m": true_distance,
            "preset": a.step.preset_name(),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("json"));
    } else {
        println!("{}", rec.source.display());
        println!("  steps        {count}");
        if let Some(c) = cadence {
            println!("  cadence      {c:.2} Hz (median)");
        }
        println!("  first..last  {duration:.1} s");
        if let Some(d) = distance {
            println!("  distance     {d:.2} m");
        }
        if let Some(t) = true_steps {
            println!("  true steps   {t}");
        }
        if let Some(d) = true_distance {
            println!("  true distance {d:.2} m");
        }
        if let Some(o) = &a.output {
            println!("  written      {}", o.display());
        }
    }
    Ok(())
}
