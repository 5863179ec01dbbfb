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
