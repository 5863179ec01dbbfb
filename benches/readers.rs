//! Reader throughput on realistic sizes: ~100 MB of ILC trace text (a real trace from
//! ../shared/data repeated with shifted timestamps), and ~50 MB of Senslogs accelerometer
//! text (the attitude set's, repeated the same way). Figures in docs/benchmarks.md.
//!
//! `cargo bench --bench readers`

use std::io::Read;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};

mod common;

/// A gzipped text file's text.
fn gunzip(p: &Path) -> String {
    let mut text = String::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(p).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    text
}

/// About `target` bytes of ILC text: the body of a real trace repeated, each copy shifted
/// in time past the previous one so the streams stay in time order.
pub fn big_ilc_text(target: usize) -> Vec<u8> {
    let p = common::data(
        "ilc/site1/B1/path_data_files/5dda257f9191710006b572b5.txt.gz",
        "ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz",
    );
    let text = gunzip(&p);
    let body: Vec<(i64, &str)> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let (t, rest) = l.split_once('\t')?;
            Some((t.parse().ok()?, rest))
        })
        .collect();
    let span =
        body.iter().map(|b| b.0).max().unwrap() - body.iter().map(|b| b.0).min().unwrap() + 1000;
    let mut out = String::with_capacity(target + text.len());
    let mut k = 0;
    while out.len() < target {
        for (t, rest) in &body {
            out.push_str(&format!("{}\t{rest}\n", t + k * span));
        }
        k += 1;
    }
    out.into_bytes()
}

/// About `target` bytes of Senslogs accelerometer text (`t x y z`, seconds), repeated with
/// shifted times.
pub fn big_senslogs_text(target: usize) -> Vec<u8> {
    let p = common::data(
        "attitude/Thibaud_Nexus5_NoDist_Texting/accelerometer.txt.gz",
        "attitude/Thibaud_Nexus5_NoDist_Texting/accelerometer.txt.gz",
    );
    let text = gunzip(&p);
    let body: Vec<(f64, &str)> = text
        .lines()
        .filter_map(|l| {
            let (t, rest) = l.split_once(' ')?;
            Some((t.parse().ok()?, rest))
        })
        .collect();
    let span = body.last().unwrap().0 - body[0].0 + 1.0;
    let mut out = String::with_capacity(target + text.len());
    let mut k = 0.0;
    while out.len() < target {
        for (t, rest) in &body {
            out.push_str(&format!("{:.9} {rest}\n", t + k * span));
        }
        k += 1.0;
    }
    out.into_bytes()
}

fn bench(c: &mut Criterion) {
    let sens = big_senslogs_text(50 << 20);
    let mut g = c.benchmark_group("readers");
    g.sample_size(10);
    g.throughput(Throughput::Bytes(sens.len() as u64));
    g.bench_function("senslogs_50MB", |b| {
        b.iter(|| {
            pdr::io::senslogs::parse_sensor(
                Path::new("accelerometer.txt"),
                &sens,
                pdr::SensorKind::Accelerometer,
                3,
            )
            .unwrap()
        })
    });
    g.finish();
    let text = big_ilc_text(100 << 20);
    let mut g = c.benchmark_group("readers");
    g.sample_size(10);
    g.throughput(Throughput::Bytes(text.len() as u64));
    g.bench_function("ilc_100MB", |b| {
        b.iter(|| pdr::io::ilc::parse(Path::new("big.txt"), &text).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
