//! Every reader, fed a truncated, a garbled and an empty file, exits with code 2 and a
//! message `file:line: ...` on stderr, and never panics.

mod common;
use common::*;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

fn gunzip(p: &Path) -> Vec<u8> {
    let mut out = Vec::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(p).unwrap())
        .read_to_end(&mut out)
        .unwrap();
    out
}

fn gzip(data: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(data).unwrap();
    e.finish().unwrap()
}

/// Replaces the line in the middle of `text` with junk.
fn garble(text: &[u8]) -> Vec<u8> {
    let s = String::from_utf8_lossy(text);
    let lines: Vec<&str> = s.lines().collect();
    let mid = lines.len() / 2;
    let mut out = String::new();
    for (i, l) in lines.iter().enumerate() {
        out.push_str(if i == mid {
            "\u{1}\u{7f}#%&garbled line%%"
        } else {
            l
        });
        out.push('\n');
    }
    out.into_bytes()
}

/// Cuts `text` in the middle of a line, one byte after its first separator.
fn cut_mid_line(text: &[u8], sep: u8) -> Vec<u8> {
    let mut i = text.len() / 2;
    while text[i] != b'\n' {
        i += 1;
    }
    let mut j = i + 1;
    let mut seps = 0;
    while seps < 1 {
        if text[j] == sep {
            seps += 1;
        }
        j += 1;
    }
    text[..j + 1].to_vec()
}

/// Flips bytes inside the compressed data.
fn corrupt_gz(gz: &[u8]) -> Vec<u8> {
    let mut g = gz.to_vec();
    let m = g.len() / 2;
    for b in &mut g[m..m + 16] {
        *b ^= 0x5a;
    }
    g
}

fn expect_line_error(path: &Path, format: &str, file_in_msg: &str) -> String {
    let r = pdr(&["info", "--format", format, path.to_str().unwrap()]);
    assert_eq!(r.code, 2, "{}: {}", path.display(), r.stderr);
    let msg = r.stderr.trim().to_string();
    let at = msg
        .find(&format!("{file_in_msg}:"))
        .unwrap_or_else(|| panic!("message does not name {file_in_msg}: {msg}"));
    let rest = &msg[at + file_in_msg.len() + 1..];
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    assert!(
        !digits.is_empty() && rest[digits.len()..].starts_with(": "),
        "no line number in: {msg}"
    );
    msg
}

struct Case {
    tmp: tempfile::TempDir,
}

impl Case {
    fn new() -> Case {
        Case {
            tmp: tempfile::tempdir().unwrap(),
        }
    }
    fn write(&self, name: &str, data: &[u8]) -> PathBuf {
        let p = self.tmp.path().join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, data).unwrap();
        p
    }
}

/// Runs the three bad inputs for a single-file format whose text lines use `sep`.
fn single_file(format: &str, name: &str, text: &[u8], sep: u8) {
    let c = Case::new();
    let gz = gzip(text);
    let p = c.write(&format!("{name}.gz"), &gz[..gz.len() / 2]);
    let m = expect_line_error(&p, format, &format!("{name}.gz"));
    assert!(m.contains("truncated"), "{m}");
    let p = c.write(name, &cut_mid_line(text, sep));
    expect_line_error(&p, format, name);
    let p = c.write(&format!("g_{name}"), &garble(text));
    expect_line_error(&p, format, &format!("g_{name}"));
    let p = c.write(&format!("c_{name}.gz"), &corrupt_gz(&gz));
    expect_line_error(&p, format, &format!("c_{name}.gz"));
    let p = c.write(&format!("e_{name}"), b"");
    let m = expect_line_error(&p, format, &format!("e_{name}"));
    assert!(m.contains("empty"), "{m}");
    let p = c.write(&format!("e_{name}.gz"), &gzip(b""));
    expect_line_error(&p, format, &format!("e_{name}.gz"));
    // Auto-detection on the garbled file must not panic either.
    let r = pdr(&[
        "info",
        c.tmp.path().join(format!("g_{name}")).to_str().unwrap(),
    ]);
    assert_ne!(r.code, 0);
}

#[test]
fn ilc() {
    let text = gunzip(&fixture(
        "ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz",
    ));
    single_file("ilc", "trace.txt", &text, b'\t');
}

#[test]
fn sle() {
    let text = sle_json(15.1, 24, 1.8, 1.7).into_bytes();
    let c = Case::new();
    let gz = gzip(&text);
    let p = c.write("w.json.gz", &gz[..gz.len() / 2]);
    expect_line_error(&p, "sle", "w.json.gz");
    let p = c.write("w.json", &text[..text.len() / 2]);
    let m = expect_line_error(&p, "sle", "w.json");
    assert!(m.contains("ends early"), "{m}");
    let mut g = text.clone();
    let m = g.len() / 2;
    g[m..m + 5].copy_from_slice(b"x]#!{");
    let p = c.write("g.json", &g);
    expect_line_error(&p, "sle", "g.json");
    let p = c.write("e.json", b"");
    expect_line_error(&p, "sle", "e.json");
    let p = c.write("c.json.gz", &corrupt_gz(&gz));
    expect_line_error(&p, "sle", "c.json.gz");
}

#[test]
fn oxford_single_file() {
    let mut text = String::new();
    for i in 0..3000u64 {
        let t = 583718602288785 + i * 5_000_000;
        let z = 9.8 + (i as f64 * 0.3).sin();
        text.push_str(&format!(
            "{t},0.12,0.34,{z:.5},{},{},{}\n",
            i / 90,
            i / 100,
            i / 95
        ));
    }
    single_file(
        "oxford",
        "user1_armband_1506423438471.csv",
        text.as_bytes(),
        b',',
    );
}

#[test]
fn csv() {
    let mut text = String::from("t,ax,ay,az,gx,gy,gz\n");
    for i in 0..3000 {
        text.push_str(&format!(
            "{:.3},0.1,0.2,9.8,0.01,0.02,0.03\n",
            i as f64 * 0.01
        ));
    }
    single_file("csv", "log.csv", text.as_bytes(), b',');
    let c = Case::new();
    let p = c.write("h.csv", b"t,ax,ay,az\n");
    let r = pdr(&["info", p.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("no samples"), "{}", r.stderr);
}

/// For folder formats: copy the real files, then spoil one of them.
fn folder_case(src: &Path, files: &[&str], spoil: &str, sep: u8, format: &str) {
    let text = gunzip(&src.join(format!("{spoil}.gz")));
    let gz = std::fs::read(src.join(format!("{spoil}.gz"))).unwrap();
    type Spoiler = fn(&[u8], &[u8], u8) -> (String, Vec<u8>);
    let spoilers: [Spoiler; 5] = [
        |_, gz, _| (".gz".into(), gz[..gz.len() / 2].to_vec()),
        |t, _, s| (String::new(), cut_mid_line(t, s)),
        |t, _, _| (String::new(), garble(t)),
        |_, gz, _| (".gz".into(), corrupt_gz(gz)),
        |_, _, _| (String::new(), Vec::new()),
    ];
    for spoiler in spoilers {
        let c = Case::new();
        for f in files {
            if *f != spoil {
                c.write(
                    &format!("rec/{f}.gz"),
                    &std::fs::read(src.join(format!("{f}.gz"))).unwrap(),
                );
            }
        }
        let (ext, bytes) = spoiler(&text, &gz, sep);
        c.write(&format!("rec/{spoil}{ext}"), &bytes);
        expect_line_error(&c.tmp.path().join("rec"), format, &format!("{spoil}{ext}"));
        // Auto-detection too.
        let r = pdr(&["info", c.tmp.path().join("rec").to_str().unwrap()]);
        assert_eq!(r.code, 2, "{}", r.stderr);
    }
}

#[test]
fn oxford_folder() {
    let src = fixture("oxford-steps/optimisation/Samsung_Jamie_Hard_InHand_1");
    let files = ["accelerometer.csv", "stepcounter.csv"];
    folder_case(&src, &files, "accelerometer.csv", b',', "oxford");
    folder_case(&src, &files, "stepcounter.csv", b',', "oxford");
}

#[test]
fn senslogs_folder() {
    let src = fixture("attitude/Thibaud_Nexus5_NoDist_Texting");
    let files = ["accelerometer.txt", "magnetometer.txt", "groundtruth.csv"];
    folder_case(&src, &files, "magnetometer.txt", b' ', "senslogs");
    folder_case(&src, &files, "groundtruth.csv", b',', "senslogs");
}

#[test]
fn missing_things_are_named() {
    let c = Case::new();
    let p = c.write("empty_dir/.keep", b"");
    let r = pdr(&["info", p.parent().unwrap().to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--format"), "{}", r.stderr);
    let r = pdr(&["info", "/no/such/recording.txt"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("/no/such/recording.txt: "),
        "{}",
        r.stderr
    );
    let r = pdr(&["info", "--format", "bogus", "x"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("unknown format 'bogus'"), "{}", r.stderr);
    // A stage that needs a sensor names it and lists what there is.
    let rec = pdr::io::read(
        &fixture("oxford-steps/optimisation/Samsung_Jamie_Hard_InHand_1"),
        None,
    )
    .unwrap();
    let e = rec
        .require(pdr::SensorKind::Gyroscope)
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("this needs a gyroscope stream, but the recording has only: accelerometer"),
        "{e}"
    );
}

/// The commands added with steps, attitude, maps and tracking: broken inputs give exit 2 and
/// a message naming the file (and line) and what was wrong, never a panic (`pdr()` checks).
#[test]
fn new_commands_report_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ox = common::fixture("oxford-steps/optimisation/Pixel_Jamie_Hard_InHand_1");
    let ox = ox.to_str().unwrap();
    let att = common::fixture("attitude/Thibaud_Nexus5_NoDist_Texting");
    let att = att.to_str().unwrap();
    let ilc = common::fixture("ilc/site1/B1/path_data_files/5dda14b6c5b77e0006b1753d.txt.gz");
    let ilc = ilc.to_str().unwrap();

    // A map spec whose image is not a PNG.
    std::fs::write(d.join("bad.png"), "not a png").unwrap();
    let spec = d.join("bad.toml");
    std::fs::write(&spec, "image = \"bad.png\"\nwidth_m = 10\n").unwrap();
    let r = common::pdr(&["map", spec.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("bad.png: cannot read the floor image"),
        "{}",
        r.stderr
    );

    // A reference orientation with a word for a number, on line 3.
    let gt = d.join("gt.csv");
    std::fs::write(&gt, "t,qw,qx,qy,qz\n0.0,1,0,0,0\n0.1,1,zero,0,0\n").unwrap();
    let r = common::pdr(&["eval", "attitude", att, "--truth", gt.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr
            .contains("gt.csv:3: qx must be a number, found 'zero'"),
        "{}",
        r.stderr
    );

    // Calibrating a sensor the recording lacks names it.
    let r = common::pdr(&["calibrate", ox, "--sensor", "mag"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("needs a magnetometer stream"),
        "{}",
        r.stderr
    );

    // Fitting step lengths on a walk without a true distance.
    let r = common::pdr(&["fit-steps", ox, "-o", d.join("p.toml").to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("has no true walked distance"),
        "{}",
        r.stderr
    );

    // An unknown key in the filter settings points at its own line, not a longer key's.
    let pf = d.join("pf.toml");
    std::fs::write(&pf, "particles = 100\nparticle = 3\n").unwrap();
    let r = common::pdr(&[
        "track",
        ilc,
        "--map",
        "auto",
        "--pf-settings",
        pf.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("pf.toml:2: ") && r.stderr.contains("`particle`"),
        "{}",
        r.stderr
    );

    // Headings and tracks need their ground truth; the messages say which.
    let r = common::pdr(&["eval", "headings", ox]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("has no reference trajectory"),
        "{}",
        r.stderr
    );
    let r = common::pdr(&["eval", "track", ox, "--no-map"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("waypoints"), "{}", r.stderr);
}

#[test]
fn simulate_events_and_outputs_report_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("walk");
    // Out-of-range minutes, an unknown settings key (at its line), a bad route point.
    let r = common::pdr(&["simulate", "--minutes", "0", "-o", out.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--minutes"), "{}", r.stderr);
    let s = d.join("sim.toml");
    std::fs::write(&s, "cadence_hz = 1.7\nstride = 2\n").unwrap();
    let r = common::pdr(&[
        "simulate",
        "--settings",
        s.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("sim.toml:2"), "{}", r.stderr);
    let r = common::pdr(&[
        "simulate",
        "--route",
        "2,10;here",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("'here'"), "{}", r.stderr);
    // Events: a missing recording, a bad --watch-offset, a batch with one broken folder.
    let r = common::pdr(&["events", d.join("nothing").to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("no such file"), "{}", r.stderr);
    let r = common::pdr(&["simulate", "--minutes", "1", "-o", out.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = common::pdr(&["events", out.to_str().unwrap(), "--watch-offset", "soon"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--watch-offset"), "{}", r.stderr);
    let broken = d.join("broken");
    std::fs::create_dir_all(&broken).unwrap();
    std::fs::write(
        broken.join("phone.csv"),
        "t,ax,ay,az\n0,0,0,9.8\n0.01,0,zero,9.8\n",
    )
    .unwrap();
    let r = common::pdr(&[
        "eval",
        "events",
        out.to_str().unwrap(),
        broken.to_str().unwrap(),
        "--csv",
        d.join("events.csv").to_str().unwrap(),
    ]);
    assert_eq!(r.code, 1, "one of two recordings failed");
    let rows = std::fs::read_to_string(d.join("events.csv")).unwrap();
    assert_eq!(
        rows.lines().count(),
        2,
        "header + the good recording: {rows}"
    );
    assert!(rows.starts_with("minutes,name,"), "{rows}");
    assert!(r.stderr.contains("phone.csv:3"), "{}", r.stderr);
    assert!(
        r.stdout.contains("door"),
        "the good one is still reported: {}",
        r.stdout
    );
}

/// A time gap costs nothing (issue 17, item 1): rows at 0, 0.01 s, then 10⁶ s made the
/// resampler fill the gap sample by sample (10 s and 1.6 GB for `pdr steps`); now the gap
/// is a break and every command finishes at once.
#[test]
fn a_huge_time_gap_is_a_break() {
    let c = Case::new();
    let p = c.write(
        "gap.csv",
        b"t,ax,ay,az,gx,gy,gz,mx,my,mz\n0.00,0,0,9.8,0,0,0,20,0,-40\n0.01,0,0,9.8,0,0,0,20,0,-40\n1000000,0,0,9.8,0,0,0,20,0,-40\n1000000.01,0,0,9.8,0,0,0,20,0,-40\n",
    );
    let p = p.to_str().unwrap();
    for cmd in [
        vec!["steps", p, "-o", "-"],
        vec!["attitude", p, "-o", "-"],
        vec!["track", p, "--no-map", "--start", "0,0", "-o", "-"],
        vec!["events", p, "-o", "-"],
    ] {
        let t = std::time::Instant::now();
        let r = pdr(&cmd);
        assert_eq!(r.code, 0, "{cmd:?}: {}", r.stderr);
        assert!(
            t.elapsed().as_secs_f64() < 3.0,
            "{cmd:?} took {:?}",
            t.elapsed()
        );
    }
}
