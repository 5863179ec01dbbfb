//! Whole-process `pdr attitude` against a minimal peer: a runner built on the `vqf-rs`
//! crate (Laidig & Seel 2023's VQF) that reads only the three Senslogs files it needs
//! (gyroscope, accelerometer, magnetometer), runs the filter and writes `t,qw,qx,qy,qz`
//! as pdr does. Both run as processes on the same walk, alternately, 20 times each; the
//! medians and their ratio are printed (target: pdr ≤ 0.8× the runner's time).
//!
//! `cargo bench --bench peer` (the runner is this same binary, started with
//! `PDR_PEER_RUNNER=DIR OUT`; `PDR_PEER_BIN=path/to/pdr` times another pdr build).

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

mod common;

/// `name` or `name.gz` in `dir`, as text.
fn text(dir: &Path, name: &str) -> String {
    let plain = dir.join(name);
    let mut out = String::new();
    if plain.is_file() {
        std::fs::File::open(&plain)
            .unwrap()
            .read_to_string(&mut out)
            .unwrap();
    } else {
        let gz = std::fs::File::open(dir.join(format!("{name}.gz"))).unwrap();
        flate2::read::MultiGzDecoder::new(gz)
            .read_to_string(&mut out)
            .unwrap();
    }
    out
}

/// Rows of `t v1 v2 v3 ...` (the first three values).
fn rows(text: &str) -> Vec<(f64, [f64; 3])> {
    text.lines()
        .filter_map(|l| {
            let mut f = l.split_ascii_whitespace().map(|x| x.parse::<f64>());
            let t = f.next()?.ok()?;
            let v = [f.next()?.ok()?, f.next()?.ok()?, f.next()?.ok()?];
            Some((t, v))
        })
        .collect()
}

/// The peer: VQF over the three streams merged in time order, one output row per
/// gyroscope sample.
fn runner(dir: &Path, out: &Path) {
    let gyr = rows(&text(dir, "gyroscope.txt"));
    let acc = rows(&text(dir, "accelerometer.txt"));
    let mag = rows(&text(dir, "magnetometer.txt"));
    let rate = |r: &[(f64, [f64; 3])]| (r[r.len() - 1].0 - r[0].0) / (r.len() - 1) as f64;
    let mut vqf = vqf_rs::VQF::new(rate(&gyr), Some(rate(&acc)), Some(rate(&mag)), None);
    let mut w = std::io::BufWriter::new(std::fs::File::create(out).unwrap());
    writeln!(w, "t,qw,qx,qy,qz").unwrap();
    let (mut a, mut m) = (0, 0);
    for (k, &(t, g)) in gyr.iter().enumerate() {
        while a < acc.len() && acc[a].0 <= t {
            vqf.update_acc(acc[a].1);
            a += 1;
        }
        while m < mag.len() && mag[m].0 <= t {
            vqf.update_mag(mag[m].1);
            m += 1;
        }
        let dt = if k == 0 { rate(&gyr) } else { t - gyr[k - 1].0 };
        vqf.update_gyr_with_ts(g, dt.max(1e-4));
        let q = vqf.quat_9d();
        writeln!(w, "{t:.5},{:.6},{:.6},{:.6},{:.6}", q.0, q.1, q.2, q.3).unwrap();
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    if let Ok(dir) = std::env::var("PDR_PEER_RUNNER") {
        let out = std::env::args().nth(1).expect("the output path");
        runner(Path::new(&dir), Path::new(&out));
        return;
    }
    // `cargo bench` passes `--bench`; a `cargo test` of benches runs nothing.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let walk = "attitude/Thibaud_Nexus5_NoDist_Texting";
    let dir = common::data(walk, walk);
    let tmp = std::env::temp_dir().join(format!("pdr-peer-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let me = std::env::current_exe().unwrap();
    // PDR_PEER_BIN: another pdr binary (e.g. an older build, to compare).
    let pdr = std::env::var_os("PDR_PEER_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_pdr")));
    let run = |cmd: &mut Command| {
        let t0 = Instant::now();
        let st = cmd.output().unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        t0.elapsed().as_secs_f64()
    };
    let (mut ours, mut peer) = (Vec::new(), Vec::new());
    for _ in 0..20 {
        ours.push(run(Command::new(&pdr)
            .arg("attitude")
            .arg(&dir)
            .arg("-o")
            .arg(tmp.join("pdr.csv"))));
        peer.push(run(Command::new(&me)
            .env("PDR_PEER_RUNNER", &dir)
            .arg(tmp.join("vqf.csv"))));
    }
    let bytes: u64 = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter_map(|e| e.metadata().ok().map(|m| m.len()))
        .sum();
    let (o, p) = (median(ours), median(peer));
    println!(
        "peer/attitude {}: pdr attitude {:.1} ms, vqf-rs runner {:.1} ms (median of 20, alternating); ratio {:.2} (target ≤ 0.8); {} kB of files",
        dir.display(),
        o * 1e3,
        p * 1e3,
        o / p,
        bytes / 1000
    );
    let _ = std::fs::remove_dir_all(&tmp);
}
