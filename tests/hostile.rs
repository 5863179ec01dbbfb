//! Hostile input (issue 17): each defect a hostile user found, as a test that failed before
//! its fix. Every case must end in a typed error that says what was wrong (or a clean
//! result), never a panic, an abort, a hang or NaN in an output.

use std::path::Path;

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A metres GeoJSON floor `w` × `h` with one MultiPolygon outline, and its map spec.
fn vector_map(dir: &Path, ring: &str, cell_m: &str) -> std::path::PathBuf {
    write(
        dir,
        "plan.geojson",
        &format!(
            r#"{{"type":"FeatureCollection","features":[{{"type":"Feature","properties":{{}},"geometry":{{"type":"MultiPolygon","coordinates":[[[{ring}]]]}}}}]}}"#
        ),
    );
    write(
        dir,
        "map.toml",
        &format!("geojson = \"plan.geojson\"\n[vector]\ncrs = \"metres\"\ncell_m = {cell_m}\n"),
    )
}

fn map_error(spec: &Path) -> String {
    match std::panic::catch_unwind(|| pdr::map::load(spec)) {
        Ok(Ok(m)) => panic!(
            "{} loaded: {} × {} cells",
            spec.display(),
            m.grid.cols,
            m.grid.rows
        ),
        Ok(Err(e)) => e.to_string(),
        Err(_) => panic!("{} panicked", spec.display()),
    }
}

/// Defect 2: sizes that overflow `cols * rows` are errors, checked before allocating.
#[test]
fn huge_vector_floors_and_tiny_cells_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let square = "[0,0],[10,0],[10,10],[0,10],[0,0]";
    let wide = "[0,0],[4294967296,0],[4294967296,10],[0,10],[0,0]";
    let e = map_error(&vector_map(dir.path(), wide, "0.2"));
    assert!(e.contains("width is 4294967296 m"), "{e}");
    for cell in ["1e-300", "0", "-1", "inf", "nan"] {
        let e = map_error(&vector_map(dir.path(), square, cell));
        assert!(e.contains("cell_m"), "{cell}: {e}");
    }
    let e = map_error(&vector_map(
        dir.path(),
        "[0,0],[30000,0],[30000,30000],[0,30000],[0,0]",
        "0.2",
    ));
    assert!(e.contains("too many"), "{e}");
    // The same square at a sane cell size loads.
    assert!(pdr::map::load(&vector_map(dir.path(), square, "0.5")).is_ok());
}

/// Defect 9: infinite or absurd sizes, and maps with nowhere to walk, are errors.
#[test]
fn infinite_sizes_and_maps_without_a_free_cell_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let white = image::RgbaImage::from_pixel(20, 10, image::Rgba([255, 255, 255, 255]));
    white.save(dir.path().join("plan.png")).unwrap();
    for scale in [
        "width_m = inf",
        "meters_per_pixel = inf",
        "width_m = -3",
        "width_m = 1e300",
        "height_m = nan",
        "width_m = 2e-320",
    ] {
        let spec = write(
            dir.path(),
            "map.toml",
            &format!("image = \"plan.png\"\n{scale}\n"),
        );
        let e = map_error(&spec);
        assert!(
            e.contains("must be a positive number of metres"),
            "{scale}: {e}"
        );
    }
    let spec = write(
        dir.path(),
        "map.toml",
        "image = \"plan.png\"\nwidth_m = 20\n",
    );
    assert!(pdr::map::load(&spec).is_ok());
    // A 1×1 transparent image: no free cell.
    image::RgbaImage::from_pixel(1, 1, image::Rgba([0, 0, 0, 0]))
        .save(dir.path().join("dot.png"))
        .unwrap();
    let spec = write(dir.path(), "map.toml", "image = \"dot.png\"\nwidth_m = 1\n");
    assert!(map_error(&spec).contains("no walkable cell"));
    // A one-point outline: no cell inside it.
    let e = map_error(&vector_map(dir.path(), "[5,5],[5,5],[5,5],[5,5]", "0.5"));
    assert!(
        e.contains("no walkable cell") || e.contains("width is 0"),
        "{e}"
    );
}

/// Defect 9: a huge image is refused from its header, before it is decoded.
#[test]
fn huge_floor_images_are_refused_before_decoding() {
    let dir = tempfile::tempdir().unwrap();
    // 20000 × 20000 pixels of one colour compress to a few kB but decode to 1.6 GB.
    let img = image::GrayImage::from_pixel(20000, 20000, image::Luma([255]));
    img.save(dir.path().join("big.png")).unwrap();
    let spec = write(
        dir.path(),
        "map.toml",
        "image = \"big.png\"\nwidth_m = 200\n",
    );
    let t = std::time::Instant::now();
    let e = map_error(&spec);
    assert!(e.contains("20000 × 20000 pixels"), "{e}");
    assert!(t.elapsed().as_secs_f64() < 2.0, "{:?}", t.elapsed());
}

fn read_error(path: &Path) -> String {
    match std::panic::catch_unwind(|| pdr::io::read(path, None)) {
        Ok(Ok(_)) => panic!("{} was read", path.display()),
        Ok(Err(e)) => e.to_string(),
        Err(_) => panic!("{} panicked", path.display()),
    }
}

/// Defect 3: physically impossible values are errors at their line, checked after the
/// unit conversion (1e308 g is finite, 1e308 × 9.81 m/s² is not).
#[test]
fn impossible_values_are_errors_at_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let head = "t,ax,ay,az,gx,gy,gz,mx,my,mz\n";
    let row = |t: f64, gx: &str| format!("{t},0,0,9.81,{gx},0,0,20,0,-40\n");
    for (bad, kind) in [
        ("1e308", "gyroscope"),
        ("1e160", "gyroscope"),
        ("150", "gyroscope"),
    ] {
        let text = format!(
            "{head}{}{}{}",
            row(0.0, "0"),
            row(0.01, "0"),
            row(0.02, bad)
        );
        let p = write(dir.path(), "walk.csv", &text);
        let e = read_error(&p);
        assert!(
            e.contains("walk.csv:4:") && e.contains(kind) && e.contains("at most 100 rad/s"),
            "{e}"
        );
    }
    let p = write(
        dir.path(),
        "g.csv",
        "t,ax[g],ay[g],az[g]\n0,0,0,1\n0.01,0,0,1e308\n",
    );
    let e = read_error(&p);
    assert!(
        e.contains("g.csv:3:") && e.contains("accelerometer value inf"),
        "{e}"
    );
    let p = write(
        dir.path(),
        "t.csv",
        "t,ax,ay,az\n0,0,0,9.8\n1e300,0,0,9.8\n",
    );
    assert!(read_error(&p).contains("t.csv:3: accelerometer time stamp"));
    // A hard but real motion (a phone dropped: 30 g, 30 rad/s) is read.
    let p = write(
        dir.path(),
        "ok.csv",
        &format!("{head}0,0,0,294,30,0,0,20,0,-40\n0.01,0,0,9.81,0,0,0,20,0,-40\n"),
    );
    assert!(pdr::io::read(&p, None).is_ok());
}

/// Defect 4: an empty ILC field is an error at its line, not a column shift.
#[test]
fn an_empty_ilc_field_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let good = "1574581114351\tTYPE_ACCELEROMETER\t-1.4\t1.0\t9.1\t2\n";
    let p = write(
        dir.path(),
        "t.txt",
        &format!("{good}1574581114371\tTYPE_ACCELEROMETER\t-14.2\t22.6\t\t3\n"),
    );
    let e = read_error(&p);
    assert!(
        e.contains("t.txt:2:") && e.contains("field 5 is empty"),
        "{e}"
    );
    // A trailing tab is not a field.
    let p = write(
        dir.path(),
        "u.txt",
        &format!("{good}1574581114371\tTYPE_ACCELEROMETER\t-1.4\t1.0\t9.1\t2\t\n"),
    );
    assert_eq!(
        pdr::io::read(&p, None)
            .unwrap()
            .stream(pdr::SensorKind::Accelerometer)
            .unwrap()
            .len(),
        2
    );
}

/// Defect 5: phyphox and SensorLog rows that are cut short or half empty are errors at
/// their line; a header with no rows says "no samples".
#[test]
fn short_and_half_empty_rows_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let head =
        "\"Time (s)\",\"Gyroscope x (rad/s)\",\"Gyroscope y (rad/s)\",\"Gyroscope z (rad/s)\"\n";
    let p = write(
        dir.path(),
        "Gyroscope.csv",
        &format!("{head}0,1,2,3\n0.01,1,2\n"),
    );
    let e = read_error(&p);
    assert!(
        e.contains("Gyroscope.csv:3:") && e.contains("3 fields"),
        "{e}"
    );
    let p = write(
        dir.path(),
        "Gyroscope.csv",
        &format!("{head}0,1,2,3\n0.01,1,,3\n"),
    );
    let e = read_error(&p);
    assert!(
        e.contains("Gyroscope.csv:3:") && e.contains("half-empty gyroscope"),
        "{e}"
    );
    let p = write(dir.path(), "Gyroscope.csv", head);
    assert!(read_error(&p).contains("no samples"));
    let head = "loggingTime(txt),loggingSample(N),accelerometerTimestamp_sinceReboot(s),accelerometerAccelerationX(G),accelerometerAccelerationY(G),accelerometerAccelerationZ(G)\n";
    let row = "2024-01-01 10:00:00.000,0,100.00,0.0,0.0,-1.0\n";
    let p = write(
        dir.path(),
        "sl.csv",
        &format!("{head}{row}2024-01-01 10:00:00.010,1,100.01,0.0,\n"),
    );
    let e = read_error(&p);
    assert!(e.contains("sl.csv:3:") && e.contains("fields"), "{e}");
    let p = write(
        dir.path(),
        "sl.csv",
        &format!("{head}{row}2024-01-01 10:00:00.010,1,100.01,0.0,,-1.0\n"),
    );
    let e = read_error(&p);
    assert!(
        e.contains("sl.csv:3:") && e.contains("half-empty accelerometer"),
        "{e}"
    );
    let p = write(
        dir.path(),
        "sl.csv",
        &format!("{head}{row}2024-01-01 10:00:00.010,1,100.01,0.0,0.0,-1.0\n"),
    );
    assert_eq!(
        pdr::io::read(&p, None)
            .unwrap()
            .stream(pdr::SensorKind::Accelerometer)
            .unwrap()
            .len(),
        2
    );
}

/// Defect 8: a message quotes at most ~80 characters of the input, however long it is.
#[test]
fn messages_do_not_echo_unbounded_input() {
    let dir = tempfile::tempdir().unwrap();
    let long = "q".repeat(10_000_000);
    let p = write(
        dir.path(),
        "wide.csv",
        &format!("t,ax,ay,az,{long}\n0,0,0,9.8,1\n"),
    );
    let rec = pdr::io::read(&p, Some(pdr::Format::Csv)).unwrap();
    assert!(
        rec.notes.iter().all(|n| n.len() < 1000),
        "{:?}",
        rec.notes.iter().map(|n| n.len()).collect::<Vec<_>>()
    );
    let p = write(
        dir.path(),
        "wide2.csv",
        &format!("t,ax,ay,{long}\n0,0,0,9.8\n"),
    );
    let e = pdr::io::read(&p, Some(pdr::Format::Csv))
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.len() < 1000, "{} bytes", e.len());
    // CR-only line endings: the file reads as one line.
    let text = "t,ax,ay,az\r0,0,0,9.8\r".repeat(100_000);
    let p = write(dir.path(), "cr.csv", &format!("x{text}"));
    let e = pdr::io::read(&p, Some(pdr::Format::Csv))
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.len() < 1000 && !e.contains('\r'), "{} bytes", e.len());
    // The CLI prints no more.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pdr"))
        .args(["info", "--format", "csv", p.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        !out.status.success() && out.stderr.len() < 1500,
        "{} bytes",
        out.stderr.len()
    );
}

fn gz(data: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    std::io::Write::write_all(&mut e, data).unwrap();
    e.finish().unwrap()
}

fn logger_csv(v: [f64; 3]) -> String {
    let mut s = String::from("time,seconds_elapsed,z,y,x\n");
    for i in 0..5u64 {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            1_698_501_144_401_773_000u64 + i * 10_000_000,
            i as f64 * 0.01,
            v[2],
            v[1],
            v[0]
        ));
    }
    s
}

/// Defect 7: one rule for every folder format: a member is `X.csv` or `X.csv.gz`, and
/// gzip content is read under either name.
#[test]
fn folder_members_may_be_gzipped() {
    let dir = tempfile::tempdir().unwrap();
    let sl = dir.path().join("logger");
    std::fs::create_dir(&sl).unwrap();
    std::fs::write(
        sl.join("Accelerometer.csv.gz"),
        gz(logger_csv([0.1, 0.0, 0.0]).as_bytes()),
    )
    .unwrap();
    std::fs::write(
        sl.join("Gravity.csv"),
        gz(logger_csv([0.0, 0.0, 9.80665]).as_bytes()),
    )
    .unwrap();
    std::fs::write(
        sl.join("Gyroscope.csv.gz"),
        gz(logger_csv([0.01, 0.02, 0.03]).as_bytes()),
    )
    .unwrap();
    let rec = pdr::io::read(&sl, None).unwrap();
    assert_eq!(rec.format, pdr::Format::Sensorlogger);
    assert_eq!(rec.stream(pdr::SensorKind::Gyroscope).unwrap().len(), 5);
    // pdr's own folder with phone.csv.gz.
    let f = dir.path().join("walk");
    std::fs::create_dir(&f).unwrap();
    std::fs::write(
        f.join("phone.csv.gz"),
        gz(b"t,ax,ay,az\n0,0,0,9.8\n0.01,0,0,9.8\n"),
    )
    .unwrap();
    std::fs::write(f.join("truth_steps.csv.gz"), gz(b"t\n0.005\n")).unwrap();
    let rec = pdr::io::read(&f, None).unwrap();
    assert_eq!(rec.format, pdr::Format::Folder);
    assert_eq!(rec.truth.steps.as_deref(), Some(&[0.005][..]));
}

/// Defect 6: a member that exists but cannot be read is an error naming it.
#[test]
fn broken_folder_members_are_errors_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let acc = "\"Time (s)\",\"Acceleration x (m/s^2)\",\"Acceleration y (m/s^2)\",\"Acceleration z (m/s^2)\"\n0,0,0,9.8\n0.01,0,0,9.8\n";
    std::fs::write(dir.path().join("Accelerometer.csv"), acc).unwrap();
    let gyro = gz(b"\"Time (s)\",\"Gyroscope x (rad/s)\",\"Gyroscope y (rad/s)\",\"Gyroscope z (rad/s)\"\n0,0,0,0\n0.01,0,0,0\n");
    std::fs::write(dir.path().join("Gyroscope.csv"), &gyro[..gyro.len() - 12]).unwrap();
    let e = pdr::io::read(dir.path(), Some(pdr::Format::Phyphox))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("Gyroscope.csv") && e.contains("truncated"),
        "{e}"
    );
    std::fs::remove_file(dir.path().join("Gyroscope.csv")).unwrap();
    std::fs::write(dir.path().join("Magnetometer.csv"), "").unwrap();
    let e = pdr::io::read(dir.path(), Some(pdr::Format::Phyphox))
        .unwrap_err()
        .to_string();
    assert!(e.contains("Magnetometer.csv") && e.contains("empty"), "{e}");
    std::fs::remove_file(dir.path().join("Magnetometer.csv")).unwrap();
    assert!(pdr::io::read(dir.path(), Some(pdr::Format::Phyphox)).is_ok());
    // Sensor Logger: a header-only file is said, not dropped without a word.
    let sl = dir.path().join("logger");
    std::fs::create_dir(&sl).unwrap();
    std::fs::write(sl.join("Accelerometer.csv"), logger_csv([0.1, 0.0, 0.0])).unwrap();
    std::fs::write(sl.join("Gravity.csv"), logger_csv([0.0, 0.0, 9.80665])).unwrap();
    std::fs::write(sl.join("Gyroscope.csv"), "time,seconds_elapsed,z,y,x\n").unwrap();
    let rec = pdr::io::read(&sl, None).unwrap();
    assert!(
        rec.notes
            .iter()
            .any(|n| n.contains("gyroscope file has a header but no samples")),
        "{:?}",
        rec.notes
    );
    std::fs::write(sl.join("Magnetometer.csv"), "").unwrap();
    let e = pdr::io::read(&sl, Some(pdr::Format::Sensorlogger))
        .unwrap_err()
        .to_string();
    assert!(e.contains("Magnetometer.csv") && e.contains("empty"), "{e}");
}

/// Defect 11: `pdr attitude --rate` far above any sensor is an error, and a rate on Unix
/// time stamps advances (it used to hang: t += 1/hz stopped moving at 1.6e9 s).
#[test]
fn output_rates_are_bounded_and_advance_on_unix_time() {
    let rec = pdr::io::read(
        Path::new("tests/fixtures/ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz"),
        None,
    )
    .unwrap();
    let inputs = pdr::attitude::inputs(&rec, &[]).unwrap();
    let track = pdr::attitude::estimate(&inputs, &Default::default()).unwrap();
    assert!(track.t[0] > 1e9, "Unix time stamps");
    let corr = pdr::attitude::north_correction(0.0);
    for hz in [1e7, 0.0, -5.0, f64::INFINITY, f64::NAN] {
        assert!(track.csv(&corr, false, Some(hz)).is_err(), "{hz}");
    }
    let t = std::time::Instant::now();
    let text = track.csv(&corr, false, Some(10_000.0)).unwrap();
    let span = track.t.last().unwrap() - track.t[0];
    let rows = text.lines().count() - 1;
    assert!(
        (rows as f64 - span * 10_000.0).abs() < 3.0,
        "{rows} rows over {span} s"
    );
    assert!(t.elapsed().as_secs_f64() < 20.0);
}

/// Defect 10: a gzip bomb (a few hundred kB that inflate to 300 MB) is refused with a
/// message that says so, not read whole (or reported as "truncated or corrupt").
#[test]
fn gzip_bombs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    std::io::Write::write_all(&mut e, b"t,ax,ay,az\n").unwrap();
    let zeros = vec![b'0'; 1 << 20];
    for _ in 0..300 {
        std::io::Write::write_all(&mut e, &zeros).unwrap();
    }
    let bomb = e.finish().unwrap();
    assert!(bomb.len() < 2 << 20, "{} bytes", bomb.len());
    let p = dir.path().join("bomb.csv.gz");
    std::fs::write(&p, &bomb).unwrap();
    let err = pdr::io::read(&p, Some(pdr::Format::Csv))
        .unwrap_err()
        .to_string();
    assert!(err.contains("inflates to more than 256 MB"), "{err}");
}

/// Defect 12: `-`, `/dev/stdin` and named pipes are read once, whole (they used to hang,
/// read as empty, or be "no such file").
#[test]
fn standard_input_and_named_pipes_are_read() {
    let text = "t,ax,ay,az\n0,0,0,9.8\n0.01,0,0,9.8\n0.02,0,0,9.8\n";
    for arg in ["-", "/dev/stdin"] {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_pdr"))
            .args(["info", arg, "--json"])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::io::Write::write_all(&mut child.stdin.take().unwrap(), text.as_bytes()).unwrap();
        let out = child.wait_with_output().unwrap();
        let s = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success() && s.contains("accelerometer"),
            "{arg}: {s}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    if std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let f = fifo.clone();
        let writer = std::thread::spawn(move || std::fs::write(f, text).unwrap());
        let rec = pdr::io::read(&fifo, None).unwrap();
        writer.join().unwrap();
        assert_eq!(rec.stream(pdr::SensorKind::Accelerometer).unwrap().len(), 3);
    }
}

/// Defect 13: a `;` CSV takes decimal commas (the rule in docs/formats.md); a BOM is ignored.
#[test]
fn semicolon_csv_with_decimal_commas_and_a_bom() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "eu.csv",
        "\u{feff}t;ax;ay;az\n0;0,5;0;9,81\n0,01;0,25;0;9,8\n",
    );
    let rec = pdr::io::read(&p, None).unwrap();
    let a = rec.stream(pdr::SensorKind::Accelerometer).unwrap();
    assert_eq!(
        (a.t.clone(), a.row(1).to_vec()),
        (vec![0.0, 0.01], vec![0.25, 0.0, 9.8])
    );
    assert!(rec.notes.iter().any(|n| n.contains("decimal separator")));
}

/// `--start anywhere --no-map` is an error, not a silent start at 0,0.
#[test]
fn a_start_anywhere_without_a_map_is_an_error() {
    let rec = pdr::io::read(
        Path::new("tests/fixtures/ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz"),
        None,
    )
    .unwrap();
    let job = pdr::pipeline::TrackJob {
        start: pdr::filter::StartSpec::Anywhere,
        ..Default::default()
    };
    let e = pdr::pipeline::track(&rec, &job, None)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("needs a map"), "{e}");
}

/// Large-but-valid work tells how far it is: the particle filter reports every step.
#[test]
fn a_long_filter_run_reports_its_progress() {
    use std::sync::{Arc, Mutex};
    let p =
        Path::new("tests/fixtures/ilc/site1/B1/path_data_files/5dda38729191710006b57350.txt.gz");
    let rec = pdr::io::read(p, None).unwrap();
    let map = pdr::pipeline::map_for(&rec, Path::new("auto")).unwrap();
    let seen: Arc<Mutex<Vec<(usize, usize)>>> = Arc::default();
    let s = seen.clone();
    let mut job = pdr::pipeline::TrackJob {
        start: pdr::filter::StartSpec::FirstWaypoint,
        progress: pdr::pipeline::Progress(Some(Arc::new(move |k, n| {
            s.lock().unwrap().push((k, n))
        }))),
        ..Default::default()
    };
    job.options.settings.filter.particles = 300;
    let run = pdr::pipeline::track(&rec, &job, Some(Arc::new(map))).unwrap();
    let seen = seen.lock().unwrap();
    let n = run.sh.steps.len();
    assert!(seen.len() >= n / 2, "{} reports for {n} steps", seen.len());
    assert!(seen.iter().all(|&(k, total)| total == n && k <= n));
    assert!(seen.windows(2).all(|w| w[0].0 < w[1].0), "in order");
    assert_eq!(seen.last().unwrap().0, n);
}
