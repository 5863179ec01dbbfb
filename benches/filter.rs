//! Particle-filter throughput on one core, collision test included: a real ILC trace's
//! steps and headings on its own floor plan (F1), 5000 particles. Target: ≥ 20 million
//! particle-steps per second.
//!
//! `cargo bench --bench filter`

mod common;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pdr::filter::{ParticleFilter, PfSettings};
use pdr::pipeline::{Options, first_waypoint, steps_and_headings};

fn filter(c: &mut Criterion) {
    let site = common::data("ilc/site1/F1", "ilc/site1/F4");
    let map = pdr::map::load(&site).expect("floor");
    let trace = std::fs::read_dir(site.join("path_data_files"))
        .expect("traces")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .max_by_key(|p| std::fs::metadata(p).map(|m| m.len()).unwrap_or(0))
        .expect("a trace");
    let rec = pdr::io::read(&trace, None).expect("trace");
    let sh = steps_and_headings(&rec, &Options::default()).expect("steps");
    let (start, _) = first_waypoint(&rec).expect("waypoints");
    let steps: Vec<(f64, f64)> = sh
        .steps
        .iter()
        .filter_map(|s| Some((s.length_m?, s.heading?)))
        .collect();
    let particles = 5000;
    let mut g = c.benchmark_group("particle_filter");
    g.sample_size(10);
    g.throughput(Throughput::Elements((particles * steps.len()) as u64));
    g.bench_function("f1_5000", |b| {
        b.iter(|| {
            // A fixed count: the throughput is per particle-step.
            let s = PfSettings {
                particles,
                adaptive: false,
                ..Default::default()
            };
            let mut pf = ParticleFilter::new(s, start, &map.grid).unwrap();
            let mut last = None;
            for &(l, h) in &steps {
                last = Some(pf.step(l, h, &map.grid));
            }
            last
        })
    });
    g.finish();
}

criterion_group!(benches, filter);
criterion_main!(benches);
