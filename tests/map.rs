//! Floor plans of the shared ILC site: scale and frame against the surveyed waypoints.

mod common;
use common::{data, f, fixtures, pdr};
use std::path::Path;

#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn ilc_floors_load_with_the_waypoints_on_walkable_cells() {
    floors_load(&data(), &["B1", "F1", "F2", "F3", "F4"]);
}

#[test]
fn fixture_floors_load_with_the_waypoints_on_walkable_cells() {
    floors_load(&fixtures(), &["B1", "F4"]);
}

fn floors_load(root: &Path, floors: &[&str]) {
    for floor in floors {
        let dir = root.join("ilc/site1").join(floor);
        let traces = dir.join("path_data_files");
        let r = pdr(&[
            "map",
            dir.to_str().unwrap(),
            "--json",
            "--waypoints",
            traces.to_str().unwrap(),
        ]);
        assert_eq!(r.code, 0, "{floor}: {}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        let info: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("floor_info.json")).unwrap())
                .unwrap();
        assert!((f(&v["width_m"]) - f(&info["map_info"]["width"])).abs() < 1e-6);
        assert!((f(&v["height_m"]) - f(&info["map_info"]["height"])).abs() < 1e-6);
        // Measured: B1 98.2 % (surveyors stepped into booths), F1–F4 100 %; with y flipped
        // fewer than half would be.
        let share = f(&v["waypoints_on_free_cells"]) / f(&v["waypoints"]);
        assert!(share > 0.97, "{floor}: {share}");
        let free = f(&v["free_fraction"]);
        assert!((0.1..0.5).contains(&free), "{floor}: free {free}");
    }
}

#[test]
fn map_spec_files_and_their_errors() {
    let dir = tempfile::tempdir().unwrap();
    let img = fixtures().join("ilc/site1/F4/floor_image.png");
    let spec = dir.path().join("f1.toml");
    std::fs::write(
        &spec,
        format!(
            "name = \"F1\"\nimage = \"{}\"\nmeters_per_pixel = 0.3\n",
            img.display()
        ),
    )
    .unwrap();
    let r = pdr(&["map", spec.to_str().unwrap(), "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!((f(&v["cell_x_m"]) - 0.3).abs() < 1e-12);
    std::fs::write(&spec, format!("image = \"{}\"\n", img.display())).unwrap();
    let r = pdr(&["map", spec.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("width_m") && r.stderr.contains("meters_per_pixel"),
        "{}",
        r.stderr
    );
    std::fs::write(&spec, "image = \"x.png\"\nwidth_m = 10\ncolour = 3\n").unwrap();
    let r = pdr(&["map", spec.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("f1.toml:3"), "{}", r.stderr);
    let r = pdr(&["map", dir.path().to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("floor_info.json"), "{}", r.stderr);
    // A vector spec: the GeoJSON plan at 0.5 m cells, shops ignored.
    let gj = fixtures().join("ilc/site1/F4/geojson_map.json");
    std::fs::write(
        &spec,
        format!(
            "geojson = \"{}\"\n[vector]\ncell_m = 0.5\nshops = \"ignore\"\n",
            gj.display()
        ),
    )
    .unwrap();
    let r = pdr(&["map", spec.to_str().unwrap(), "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!((f(&v["cell_x_m"]) - 0.5).abs() < 1e-12);
    // Shops ignored: most of the outline is walkable.
    assert!(f(&v["free_fraction"]) > 0.5, "{v}");
    std::fs::write(&spec, "name = \"nothing\"\n").unwrap();
    let r = pdr(&["map", spec.to_str().unwrap()]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("geojson"), "{}", r.stderr);
}

/// The GeoJSON plans, rasterised at 0.2 m: the same frame as the images (size within a cell
/// of floor_info.json, waypoints on walkable cells), and the filter tracks on them.
#[test]
#[ignore = "needs the data sets: ../shared/data or PDR_DATA"]
fn ilc_vector_plans_match_the_images_and_track() {
    vector_plans(&data(), &["B1", "F1", "F2", "F3", "F4"], "F2");
}

#[test]
fn fixture_vector_plan_matches_the_image_and_tracks() {
    vector_plans(&fixtures(), &["B1", "F4"], "B1");
}

fn vector_plans(root: &Path, floors: &[&str], track_on: &str) {
    for floor in floors {
        let dir = root.join("ilc/site1").join(floor);
        let r = pdr(&[
            "map",
            dir.join("geojson_map.json").to_str().unwrap(),
            "--json",
            "--waypoints",
            dir.join("path_data_files").to_str().unwrap(),
        ]);
        assert_eq!(r.code, 0, "{floor}: {}", r.stderr);
        let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        let info: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("floor_info.json")).unwrap())
                .unwrap();
        assert!((f(&v["width_m"]) - f(&info["map_info"]["width"])).abs() < 0.25);
        assert!((f(&v["height_m"]) - f(&info["map_info"]["height"])).abs() < 0.25);
        // Measured: 97.4–100 % (every shop polygon is an obstacle, booths included).
        let share = f(&v["waypoints_on_free_cells"]) / f(&v["waypoints"]);
        assert!(share > 0.96, "{floor}: {share}");
    }
    let r = pdr(&[
        "eval",
        "track",
        root.join("ilc/site1").join(track_on).to_str().unwrap(),
        "--map",
        "auto:geojson",
        "--json",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let (pf, shs) = (&v["pooled"]["filter"]["all"], &v["pooled"]["shs"]["all"]);
    // Measured (seed 1): filter 2.45 m, SHS 5.00 m.
    assert!(
        f(&pf["mean"]) < 0.75 * f(&shs["mean"]),
        "filter {pf} vs SHS {shs}"
    );
}
