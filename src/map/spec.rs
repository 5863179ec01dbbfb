//! The map spec: a TOML file naming the floor-plan image, its size in metres and the colour
//! rules (or a GeoJSON vector plan and how to rasterise it), or an ILC floor folder
//! (`floor_image.png` + `floor_info.json`) or a GeoJSON file given directly.
//!
//! ```toml
//! name = "mall B1"
//! image = "floor_image.png"     # relative to this file
//! width_m = 320.08              # or meters_per_pixel = 0.4
//! height_m = 231.77             # optional with width_m: the image's aspect gives it
//! landmarks = "doors.csv"      # optional: x,y,type (or GeoJSON points), metres
//! [rules]                       # optional, ILC rule B by default
//! fill_r_max = 215
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::grid::{ColourRules, Grid};
use super::landmarks::Landmark;
use crate::error::{Error, Result};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    #[serde(default)]
    pub name: Option<String>,
    /// The floor-plan image (PNG), relative to the spec file; or give `geojson`.
    #[serde(default)]
    pub image: Option<PathBuf>,
    /// A vector plan (GeoJSON polygons), relative to the spec file, rasterised by `[vector]`.
    #[serde(default)]
    pub geojson: Option<PathBuf>,
    #[serde(default)]
    pub vector: super::vector::VectorRules,
    #[serde(default)]
    pub width_m: Option<f64>,
    #[serde(default)]
    pub height_m: Option<f64>,
    #[serde(default)]
    pub meters_per_pixel: Option<f64>,
    #[serde(default)]
    pub rules: ColourRules,
    /// Doors, stairs, lifts: a CSV `x,y,type` or GeoJSON points, relative to this file.
    #[serde(default)]
    pub landmarks: Option<PathBuf>,
}

/// A loaded floor.
#[derive(Clone, Debug)]
pub struct FloorMap {
    pub name: String,
    pub source: PathBuf,
    pub grid: Grid,
    pub landmarks: Vec<Landmark>,
    /// Where the map frame lies on Earth, when the plan says (ILC floors, lon/lat GeoJSON).
    pub geo: Option<super::vector::GeoRef>,
}

impl FloorMap {
    /// A blank map (every cell free, 1 m cells) spanning `points` plus `margin_m`: the
    /// metric canvas a trajectory without a floor plan is drawn on.
    pub fn blank(points: &[[f64; 2]], margin_m: f64) -> FloorMap {
        let (mut x0, mut y0, mut x1, mut y1) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for p in points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        let (x0, y0) = ((x0 - margin_m).floor(), (y0 - margin_m).floor());
        // Bounded: a runaway path does not allocate a huge canvas.
        let cols = ((x1 + margin_m - x0).ceil().max(1.0) as usize).min(20_000);
        let rows = ((y1 + margin_m - y0).ceil().max(1.0) as usize).min(20_000);
        let mut grid = Grid::new(cols, rows, 1.0);
        grid.origin = [x0, y0];
        FloorMap {
            name: "a blank metric grid".into(),
            source: PathBuf::new(),
            grid,
            landmarks: Vec::new(),
            geo: None,
        }
    }
}

/// Loads a map spec (TOML) or an ILC floor folder. A map without a walkable cell is an
/// error (nothing could be tracked on it).
pub fn load(path: &Path) -> Result<FloorMap> {
    let map = load_any(path)?;
    if map.grid.free_fraction() == 0.0 {
        return Err(Error::invalid(
            path,
            "the map has no walkable cell: check its outline (or the image's colours and the colour rules)",
        ));
    }
    Ok(map)
}

fn load_any(path: &Path) -> Result<FloorMap> {
    if path.is_dir() {
        return load_ilc_floor(path);
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    let name_of = |p: &Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    if ext == "json" || ext == "geojson" {
        // A GeoJSON plan given directly: ILC conventions (lon/lat, shops are obstacles).
        let (grid, geo) = super::vector::load_geojson(path, &Default::default())?;
        return Ok(FloorMap {
            name: name_of(path),
            source: path.to_path_buf(),
            grid,
            landmarks: Vec::new(),
            geo,
        });
    }
    let spec: MapSpec = crate::config::load_toml(path, "map spec")?;
    let base = path.parent().unwrap_or(Path::new("."));
    let landmarks = match &spec.landmarks {
        Some(l) => super::landmarks::load(&base.join(l))?,
        None => Vec::new(),
    };
    let image = match (&spec.image, &spec.geojson) {
        (Some(i), None) => base.join(i),
        (None, Some(g)) => {
            let (grid, geo) = super::vector::load_geojson(&base.join(g), &spec.vector)?;
            return Ok(FloorMap {
                name: spec.name.clone().unwrap_or_else(|| name_of(path)),
                source: path.to_path_buf(),
                grid,
                landmarks,
                geo,
            });
        }
        (None, None) => {
            return Err(Error::invalid(
                path,
                "the map spec needs image = \"plan.png\" (with its scale) or geojson = \"plan.json\"",
            ));
        }
        (Some(_), Some(_)) => {
            return Err(Error::invalid(
                path,
                "give either image or geojson in a map spec, not both",
            ));
        }
    };
    let (w_px, h_px) = image::image_dimensions(&image)
        .map_err(|e| Error::invalid(&image, format!("cannot read the floor image: {e}")))?;
    let (width, height) = match (spec.width_m, spec.height_m, spec.meters_per_pixel) {
        (Some(w), Some(h), None) => (w, h),
        (Some(w), None, None) => (w, w * h_px as f64 / w_px as f64),
        (None, Some(h), None) => (h * w_px as f64 / h_px as f64, h),
        (None, None, Some(m)) => (m * w_px as f64, m * h_px as f64),
        (None, None, None) => {
            return Err(Error::invalid(
                path,
                "the map has no scale: add width_m (and height_m) or meters_per_pixel",
            ));
        }
        _ => {
            return Err(Error::invalid(
                path,
                "give either width_m/height_m or meters_per_pixel, not both",
            ));
        }
    };
    let grid = Grid::from_image(&image, width, height, &spec.rules)?;
    Ok(FloorMap {
        landmarks,
        geo: None,
        name: spec.name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        }),
        source: path.to_path_buf(),
        grid,
    })
}

/// An ILC floor folder: `floor_image.png` spanning `floor_info.json`'s width × height metres,
/// origin at the image's bottom-left corner, y up (verified against the waypoints).
pub fn load_ilc_floor(dir: &Path) -> Result<FloorMap> {
    let info_path = dir.join("floor_info.json");
    let image = dir.join("floor_image.png");
    if !info_path.is_file() || !image.is_file() {
        return Err(Error::invalid(
            dir,
            "not a map: a map folder needs floor_image.png and floor_info.json (ILC), or give a map spec .toml",
        ));
    }
    let text = crate::io::text::read_text(&info_path)?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Error::parse(&info_path, e.line(), e.to_string()))?;
    let get = |k: &str| v["map_info"][k].as_f64();
    let (Some(w), Some(h)) = (get("width"), get("height")) else {
        return Err(Error::invalid(
            &info_path,
            "needs map_info.width and map_info.height in metres",
        ));
    };
    let grid = Grid::from_image(&image, w, h, &ColourRules::default())?;
    let name = dir
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    // ILC floors have no landmark file; one named landmarks.csv beside the plan is used.
    let lm = dir.join("landmarks.csv");
    let landmarks = if lm.is_file() {
        super::landmarks::load(&lm)?
    } else {
        Vec::new()
    };
    // The floor's place on Earth, from its vector plan's outline (ILC ships both).
    let gj = dir.join("geojson_map.json");
    let geo = if gj.is_file() {
        super::vector::georef(&gj)?
    } else {
        None
    };
    Ok(FloorMap {
        name,
        source: dir.to_path_buf(),
        grid,
        landmarks,
        geo,
    })
}

/// Writes a map as `<stem>.png` (free cells opaque white, obstacles the ILC shop fill,
/// outside transparent), `<stem>_landmarks.csv` and the spec `<stem>.toml` in `dir`, so that
/// `--map dir/<stem>.toml` reads it back cell for cell.
pub fn save(map: &FloorMap, dir: &Path, stem: &str) -> Result<PathBuf> {
    let g = &map.grid;
    // Read back by the ILC rule B defaults: white walkable, shop fill obstacle, transparent
    // outside.
    let img = g.to_rgba([[255, 255, 255, 255], [195, 235, 245, 255], [0, 0, 0, 0]]);
    let png = dir.join(format!("{stem}.png"));
    img.save(&png)
        .map_err(|e| Error::invalid(&png, format!("cannot write the image: {e}")))?;
    let mut lm = String::from("x,y,type\n");
    for l in &map.landmarks {
        lm.push_str(&format!("{:.3},{:.3},{}\n", l.x, l.y, l.kind));
    }
    let lm_path = dir.join(format!("{stem}_landmarks.csv"));
    std::fs::write(&lm_path, lm).map_err(|e| Error::io(&lm_path, e))?;
    let (w, h) = g.size_m();
    let spec = format!(
        "name = {:?}\nimage = \"{stem}.png\"\nwidth_m = {w}\nheight_m = {h}\nlandmarks = \"{stem}_landmarks.csv\"\n",
        map.name
    );
    let path = dir.join(format!("{stem}.toml"));
    std::fs::write(&path, spec).map_err(|e| Error::io(&path, e))?;
    Ok(path)
}
