//! Attitude filter throughput on one core: a real Inria walk (gyroscope and accelerometer
//! at 200 Hz, magnetometer at 50 Hz) repeated to about 3 million samples, all sensors
//! counted. Target: ≥ 5 million samples/s.
//!
//! `cargo bench --bench attitude`

mod common;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pdr::attitude::{EkfSettings, estimate, inputs};

fn detector(c: &mut Criterion) {
    let walk = "attitude/Thibaud_Nexus5_NoDist_Texting";
    let p = common::data(walk, walk);
    let rec = pdr::io::read(&p, None).expect("read the Inria walk");
    let one = inputs(&rec, &[]).expect("inputs");
    // Repeat the walk, each copy after the previous one, so the streams stay in order.
    let copies = 50;
    let mut all = one.clone();
    let span = 130.0;
    for k in 1..copies {
        for (dst, src) in [
            (&mut all.gyro, &one.gyro),
            (&mut all.acc, &one.acc),
            (&mut all.mag, &one.mag),
        ] {
            for i in 0..src.len() {
                dst.push(src.t[i] + k as f64 * span, src.row(i));
            }
        }
    }
    let n = all.gyro.len() + all.acc.len() + all.mag.len();
    let mut g = c.benchmark_group("attitude");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n as u64));
    for (name, s) in [
        ("default", EkfSettings::default()),
        ("thesis", EkfSettings::thesis()),
    ] {
        g.bench_function(name, |b| b.iter(|| estimate(&all, &s).unwrap().t.len()));
    }
    g.finish();
}

criterion_group!(benches, detector);
criterion_main!(benches);
