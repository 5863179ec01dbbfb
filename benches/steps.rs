//! Step-detector throughput on one core: a real Oxford recording (in the pocket, ~100 Hz)
//! repeated to 10 million samples, pushed sample by sample. Target: ≥ 20 million samples/s.
//!
//! `cargo bench --bench steps`

mod common;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pdr::recording::SensorKind;
use pdr::steps::{DetectorSettings, StepDetector};

const SAMPLES: usize = 10_000_000;

fn samples() -> Vec<(f64, [f64; 3])> {
    let p = common::data(
        "oxford-steps/optimisation/Pixel_Jamie_Hard_BackPocket_1",
        "oxford-steps/optimisation/Pixel_Jamie_Hard_InHand_1",
    );
    let rec = pdr::io::read(&p, None).expect("read the Oxford recording");
    let acc = rec
        .require(SensorKind::Accelerometer)
        .expect("accelerometer");
    let span = acc.t[acc.len() - 1] - acc.t[0] + 0.01;
    let mut out = Vec::with_capacity(SAMPLES);
    let mut copy = 0;
    while out.len() < SAMPLES {
        for i in 0..acc.len().min(SAMPLES - out.len()) {
            let r = acc.row(i);
            out.push((acc.t[i] + copy as f64 * span, [r[0], r[1], r[2]]));
        }
        copy += 1;
    }
    out
}

fn detector(c: &mut Criterion) {
    let data = samples();
    let mut g = c.benchmark_group("step_detector");
    g.sample_size(10);
    g.throughput(Throughput::Elements(data.len() as u64));
    for (name, settings) in [
        ("default", DetectorSettings::default()),
        ("thesis", DetectorSettings::thesis()),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut d = StepDetector::new(settings.clone()).unwrap();
                let mut steps = Vec::new();
                for &(t, a) in &data {
                    d.push(t, a, &mut steps);
                }
                d.finish(&mut steps);
                steps.len()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, detector);
criterion_main!(benches);
