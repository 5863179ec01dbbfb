//! Commands that stream (issue 16): `pdr steps`, `pdr attitude`, `pdr track` and `pdr
//! events` read pdr's CSV and recording folders sample by sample, with memory that does not
//! grow with the recording, and write what the batch path (the recording read whole) writes.

mod common;
use common::pdr;

/// The batch path, forced: `--ignore-sensor` asks for another view of the recording, which
/// the streaming readers do not give (a sensor the simulator does not write changes
/// nothing else).
const BATCH: [&str; 2] = ["--ignore-sensor", "linear_acceleration"];

/// A pdr CSV of `rows` at 100 Hz whose vertical acceleration bumps like a walk's, each row
/// ending in `rest` (the other columns of `header`).
fn walking(header: &str, rows: usize, rest: &str) -> String {
    let mut text = format!("{header}\n");
    for i in 0..rows {
        let t = i as f64 / 100.0;
        let bump = 9.8 + 2.0 * (t * 11.3).sin();
        text += &format!("{t:.2},0.1,0.2,{bump:.3}{rest}\n");
    }
    text
}

fn run(args: &[&str]) -> common::Run {
    let r = pdr(args);
    assert_eq!(r.code, 0, "pdr {args:?}: {}", r.stderr);
    r
}

#[test]
fn streaming_writes_what_the_batch_path_writes() {
    let dir = tempfile::tempdir().unwrap();
    // Three floors: a barometer (kept whole while streaming), a watch (not read).
    let walk = dir.path().join("walk");
    let w = walk.to_str().unwrap();
    run(&[
        "simulate",
        "--building",
        "--minutes",
        "3",
        "--seed",
        "4",
        "-o",
        w,
    ]);
    // One floor: `track` writes each pose as it is final (with the barometer's floors).
    let office = dir.path().join("office");
    let o = office.to_str().unwrap();
    run(&["simulate", "--minutes", "3", "--seed", "5", "-o", o]);
    // A smoothed heading needs the recording whole: the forward filter's streams.
    let fwd = dir.path().join("forward.toml");
    std::fs::write(&fwd, "[attitude]\nsmooth_heading = false\n").unwrap();
    let fwd_att = dir.path().join("forward-attitude.toml");
    std::fs::write(&fwd_att, "smooth_heading = false\n").unwrap();
    for cmd in [
        &["track", o, "--map", "auto", "--smooth", "off"][..],
        &["track", o, "--map", "auto", "--smooth", "4"][..],
        &["track", o, "--map", "auto", "--start", "3,10,80"][..],
        &["track", o, "--no-map", "--start", "3,10,80"][..],
        &["track", o, "--no-map", "--start-floor", "2"][..],
        &["track", o, "--no-map", "--output-format", "tum"][..],
        &[
            "track",
            w,
            "--no-map",
            "--start",
            "1,2,30",
            "--start-floor",
            "1",
        ][..],
        &["steps", w][..],
        &["attitude", w, "--euler"][..],
        &["track", w, "--no-map"][..],
        &["track", w, "--map", "auto", "--smooth", "5"][..],
        // The watch read alongside, its clock estimated or given; the phone as the wrist.
        &["events", w][..],
        &["events", w, "--watch-offset", "0.3"][..],
        &["events", w, "--wrist", "phone"][..],
    ] {
        let out = |batch: bool| {
            let o = dir
                .path()
                .join(format!("{}-{}-{batch}.csv", cmd[0], cmd.len()));
            let mut a: Vec<&str> = if batch { BATCH.to_vec() } else { vec![] };
            a.extend_from_slice(cmd);
            match cmd[0] {
                "track" => a.extend(["--settings", fwd.to_str().unwrap()]),
                "attitude" => a.extend(["--attitude-settings", fwd_att.to_str().unwrap()]),
                _ => {}
            }
            a.extend(["-o", o.to_str().unwrap()]);
            let r = run(&a);
            (std::fs::read_to_string(&o).unwrap(), r.stderr)
        };
        let (streamed, notes) = out(false);
        let (batch, batch_notes) = out(true);
        let least = if cmd[0] == "events" { 10 } else { 100 };
        assert!(streamed.lines().count() > least, "{cmd:?}: {streamed}");
        assert_eq!(streamed, batch, "pdr {cmd:?}");
        let strip = |s: &str| {
            s.lines()
                .filter(|l| !l.contains(".csv"))
                .map(str::to_string)
                .collect::<Vec<_>>()
        };
        if cmd[0] == "events" {
            assert_eq!(strip(&notes), strip(&batch_notes));
            assert!(
                notes.contains("watch clock offset") == (cmd.len() == 2),
                "{notes}"
            );
        }
        if cmd[0] == "track" {
            assert_eq!(strip(&notes), strip(&batch_notes));
            assert!(notes.contains("floors from the barometer"), "{notes}");
        }
    }
}

/// `pdr info` summarises pdr's CSV and recording folders as they stream: the same table and
/// JSON as read whole (the median rate from the intervals' counts, the ground truth counted).
#[test]
fn info_streams_what_the_batch_path_summarises() {
    let dir = tempfile::tempdir().unwrap();
    let walk = dir.path().join("walk");
    let w = walk.to_str().unwrap();
    run(&[
        "simulate",
        "--building",
        "--minutes",
        "2",
        "--seed",
        "3",
        "-o",
        w,
    ]);
    let phone = walk.join("phone.csv");
    for args in [
        &["info", w][..],
        &["info", w, "--json"][..],
        &["info", phone.to_str().unwrap(), "--json"][..],
    ] {
        let streamed = run(args).stdout;
        let mut a = BATCH.to_vec();
        a.extend_from_slice(args);
        assert_eq!(streamed, run(&a).stdout, "pdr {args:?}");
        assert!(streamed.contains("pressure"), "{streamed}");
    }
}

/// An 8-hour recording (phone 100 Hz + watch 50 Hz, 361 MB of text) through `info`, `steps`,
/// `attitude`, `track --no-map`, `track --map auto` (the particle filter, no smoothing) and
/// `events` (the watch alongside) in a 400 MB address space: read whole they need 0.57,
/// 1.0, 0.98, ~1 and 0.98 GB. Measured peak (resident): 7.2, 6.6, 8.1, 8.8 and 13 MB, each
/// within 10 % of the 30-minute recording's (docs/commands.md).
#[test]
#[ignore = "simulates 8 hours (about 30 s and 360 MB of disk)"]
fn eight_hours_stream_in_flat_memory() {
    let dir = tempfile::tempdir().unwrap();
    let walk = dir.path().join("day");
    let w = walk.to_str().unwrap();
    run(&["simulate", "--minutes", "480", "-o", w]);
    let bin = env!("CARGO_BIN_EXE_pdr");
    let info = std::process::Command::new("sh")
        .args([
            "-c",
            &format!("ulimit -v 400000 && exec '{bin}' info '{w}' --json"),
        ])
        .output()
        .unwrap();
    assert!(
        info.status.success(),
        "info in 400 MB: {}",
        String::from_utf8_lossy(&info.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    let samples = json["devices"][0]["streams"][0]["samples"]
        .as_u64()
        .unwrap();
    assert!(
        samples > 2_880_000,
        "{samples} samples in 8 hours at 100 Hz"
    );
    for (cmd, extra) in [
        ("steps", ""),
        ("attitude", ""),
        ("track", "--no-map"),
        ("track", "--map auto --smooth off"),
        ("events", ""),
    ] {
        let out = dir.path().join(format!("{cmd}.csv"));
        let script = format!(
            "ulimit -v 400000 && exec '{bin}' {cmd} '{w}' {extra} -o '{}'",
            out.display()
        );
        let r = std::process::Command::new("sh")
            .args(["-c", &script])
            .output()
            .unwrap();
        assert!(
            r.status.success(),
            "{cmd} {extra} in 400 MB: {}",
            String::from_utf8_lossy(&r.stderr)
        );
        let rows = std::fs::read_to_string(&out).unwrap().lines().count();
        // About 1.8 steps a second while walking; the attitude at 100 Hz; a few events a
        // minute.
        assert!(
            rows > if cmd == "events" { 2_000 } else { 20_000 },
            "{cmd}: {rows} rows"
        );
        if cmd == "attitude" {
            assert!(rows > 2_800_000, "{rows} attitude rows");
        }
    }
}

/// A file broken deep inside, read as it streams: the same message as read whole (file,
/// line, what was wrong), exit 2, no panic, and no half-written output left behind.
#[test]
fn a_broken_row_while_streaming_is_reported_and_leaves_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = walking(
        "t,ax,ay,az,gx,gy,gz,mx,my,mz",
        4000,
        ",0.01,0.02,0.03,20,0,-40",
    );
    text += "40.00,0.1,0.2,oops,0.01,0.02,0.03,20,0,-40\n";
    let p = dir.path().join("broken.csv");
    std::fs::write(&p, &text).unwrap();
    let p = p.to_str().unwrap();
    let out = dir.path().join("out.csv");
    let o = out.to_str().unwrap();
    for cmd in [
        vec!["steps", p, "-o", o],
        vec!["attitude", p, "-o", o],
        vec!["track", p, "--no-map", "--start", "0,0", "-o", o],
        vec!["events", p, "-o", o],
    ] {
        let r = pdr(&cmd);
        assert_eq!(r.code, 2, "{cmd:?}: {}", r.stderr);
        assert!(
            r.stderr
                .contains("broken.csv:4002: az must be a number, found 'oops'"),
            "{cmd:?}: {}",
            r.stderr
        );
        let mut batch = BATCH.to_vec();
        batch.extend_from_slice(&cmd);
        let b = pdr(&batch);
        let msg = |s: &str| {
            s.lines()
                .find(|l| l.contains("broken.csv:"))
                .map(str::to_string)
        };
        assert_eq!(msg(&r.stderr), msg(&b.stderr), "{cmd:?}");
        assert!(!out.exists(), "{cmd:?} left {o}");
    }
}

/// A recording without the gyroscope `track` needs, by header or by samples: the batch
/// path's message, exit 2, no output left (the streamed run checks the header first and
/// the samples at the end).
#[test]
fn a_missing_sensor_while_streaming_is_the_batch_message() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let o = out.to_str().unwrap();
    for (name, header, gyro) in [
        ("nogyro.csv", "t,ax,ay,az", ""),
        ("emptygyro.csv", "t,ax,ay,az,gx,gy,gz", ",,,"),
    ] {
        let text = walking(header, 3000, gyro);
        let p = dir.path().join(name);
        std::fs::write(&p, &text).unwrap();
        let cmd = [
            "track",
            p.to_str().unwrap(),
            "--no-map",
            "--start",
            "0,0",
            "-o",
            o,
        ];
        let r = pdr(&cmd);
        assert_eq!(r.code, 2, "{name}: {}", r.stderr);
        assert!(
            r.stderr
                .contains("needs a gyroscope stream, but the recording has only: accelerometer"),
            "{name}: {}",
            r.stderr
        );
        let mut batch = BATCH.to_vec();
        batch.extend_from_slice(&cmd);
        assert_eq!(r.stderr, pdr(&batch).stderr, "{name}");
        assert!(!out.exists(), "{name} left {o}");
    }
}
