//! Replays a recording through the streaming [`pdr::tracker::Tracker`] one sample at a
//! time, as a phone app would feed it, and prints each position as soon as it is known.
//!
//! ```sh
//! cargo run --release --example live -- [RECORDING] [FLOOR]
//! ```
//! Default: an ILC trace from the test fixtures on its floor plan. Without a floor (`-`)
//! only the step-and-heading position is printed.

use std::path::PathBuf;
use std::sync::Arc;

use pdr::filter::StartSpec;
use pdr::pipeline::{self, Options};
use pdr::tracker::{MapSetup, Tracker, Update};

fn main() -> Result<(), pdr::Error> {
    let mut args = std::env::args().skip(1);
    let fixture = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ilc/site1/B1");
    let trace = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| fixture.join("path_data_files/5dda14b6c5b77e0006b1753d.txt.gz"));
    let floor = match args.next() {
        Some(f) if f == "-" => None,
        Some(f) => Some(PathBuf::from(f)),
        None => Some(fixture),
    };
    let rec = pdr::io::read(&trace, None)?;
    let o = Options::default();
    let mut setup = pipeline::setup_for(&rec, &o);
    // The first surveyed point, when the recording has one; else 0,0.
    setup.start = StartSpec::FirstWaypoint.resolve(&rec).ok();
    if let Some(f) = &floor {
        setup.map = Some(MapSetup {
            map: Arc::new(pdr::map::load(f)?),
            extra_landmarks: Vec::new(),
            building: None,
        });
    }
    let mut tracker = Tracker::new(setup)?;

    // The samples in time order, as a phone delivers them.
    let inputs = pdr::attitude::run::select(&rec, &o.calibs)?;
    let mut samples: Vec<(f64, u8, [f64; 3])> = Vec::new();
    for (k, s) in [(0u8, &inputs.gyro), (1, &inputs.acc), (2, &inputs.mag)] {
        samples.extend(s.rows().map(|(t, r)| (t, k, [r[0], r[1], r[2]])));
    }
    samples.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));

    println!("# {} ({} samples)", rec.name, samples.len());
    println!("t_s,source,x_m,y_m,heading_deg");
    let print = |updates: Vec<Update>| {
        for u in updates {
            let (source, p) = match u {
                Update::Filtered(p) => ("filter", p),
                Update::DeadReckoned(p) if floor.is_none() => ("shs", p),
                _ => continue,
            };
            println!(
                "{:.2},{source},{:.2},{:.2},{:.1}",
                p.t,
                p.x,
                p.y,
                p.heading.to_degrees()
            );
        }
    };
    for (t, k, v) in samples {
        print(match k {
            0 => tracker.push_gyro(t, v),
            1 => tracker.push_accel(t, v),
            _ => tracker.push_mag(t, v),
        });
    }
    print(tracker.finish()?);
    Ok(())
}
