//! Vector floor plans: GeoJSON polygons (ILC's `geojson_map.json`) rasterised into the
//! occupancy grid, so the particle filter runs the same exact cell test on both kinds.
//!
//! The floor outline (the one `MultiPolygon`, or the feature with `properties.type ==
//! "floor"`) is walkable; every other polygon (shop, room, stair, lift) is an obstacle or
//! ignored (`shops`). Coordinates in WGS84 lon/lat are converted to the map's metres with
//! the floor outline's bounding box (x = (lon − lon_min)·π/180·R·cos φ, y = (lat −
//! lat_min)·π/180·R, φ the box's middle latitude, R = 6378137 m; ILC's convention, within
//! 5 mm of floor_info.json's size on every site1 floor); with `crs = "metres"` they are used
//! as they are.

use std::path::Path;

use geojson::{GeoJson, Geometry, GeometryValue};
use serde::{Deserialize, Serialize};

use super::grid::{Cell, Grid};
use crate::error::{Error, Result};

/// How a vector plan becomes a grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VectorRules {
    /// Cell size of the rasterised grid, m.
    pub cell_m: f64,
    /// `obstacle`: every polygon but the floor blocks; `ignore`: only the outline counts.
    pub shops: ShopRule,
    /// `lonlat` (WGS84 degrees, ILC) or `metres` (already in the map frame).
    pub crs: Crs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShopRule {
    Obstacle,
    Ignore,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Crs {
    Lonlat,
    Metres,
}

impl Default for VectorRules {
    fn default() -> Self {
        VectorRules {
            cell_m: 0.2,
            shops: ShopRule::Obstacle,
            crs: Crs::Lonlat,
        }
    }
}

/// Polygons as rings of (x, y); the first ring of each is its outline, the rest holes.
type Polygon = Vec<Vec<[f64; 2]>>;

pub use crate::pose::GeoRef;

/// The geographic reference of a lon/lat GeoJSON plan (from its floor outline's bounding
/// box), without rasterising it.
pub fn georef(path: &Path) -> Result<Option<GeoRef>> {
    let (floor, _) = read_polygons(path)?;
    Ok(bbox_georef(&floor))
}

fn bbox_georef(floor: &[Polygon]) -> Option<GeoRef> {
    let (lo, hi) = bbox(floor);
    (lo[0] >= -180.0 && hi[0] <= 180.0 && lo[1] >= -90.0 && hi[1] <= 90.0).then(|| GeoRef {
        lon0: lo[0],
        lat0: lo[1],
        phi_deg: (lo[1] + hi[1]) / 2.0,
    })
}

fn bbox(floor: &[Polygon]) -> ([f64; 2], [f64; 2]) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in floor.iter().flatten().flatten() {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// The floor outline's polygons and the others'.
fn read_polygons(path: &Path) -> Result<(Vec<Polygon>, Vec<Polygon>)> {
    let text = crate::io::text::read_text(path)?;
    let gj: GeoJson = text
        .parse()
        .map_err(|e| Error::invalid(path, format!("not GeoJSON: {e}")))?;
    let GeoJson::FeatureCollection(fc) = gj else {
        return Err(Error::invalid(path, "expected a GeoJSON FeatureCollection"));
    };
    let mut floor: Vec<Polygon> = Vec::new();
    let mut shops: Vec<Polygon> = Vec::new();
    for f in &fc.features {
        let Some(g) = &f.geometry else { continue };
        let is_floor = matches!(g.value, GeometryValue::MultiPolygon { .. })
            || f.property("type").and_then(|v| v.as_str()) == Some("floor");
        let polys = polygons(g);
        if is_floor {
            floor.extend(polys);
        } else {
            shops.extend(polys);
        }
    }
    if floor.is_empty() {
        return Err(Error::invalid(
            path,
            "no floor outline: expected one MultiPolygon (or a feature with properties.type = \"floor\")",
        ));
    }
    Ok((floor, shops))
}

/// Reads a GeoJSON plan and rasterises it; with lon/lat coordinates also its geographic
/// reference.
pub fn load_geojson(path: &Path, rules: &VectorRules) -> Result<(Grid, Option<GeoRef>)> {
    let (floor, shops) = read_polygons(path)?;
    let (lo, hi) = bbox(&floor);
    let geo = match rules.crs {
        Crs::Lonlat => bbox_georef(&floor),
        Crs::Metres => None,
    };
    let to_m: Box<dyn Fn([f64; 2]) -> [f64; 2]> = match rules.crs {
        Crs::Lonlat => {
            if lo[0] < -180.0 || hi[0] > 180.0 || lo[1] < -90.0 || hi[1] > 90.0 {
                return Err(Error::invalid(
                    path,
                    "coordinates are not lon/lat degrees: set crs = \"metres\" in the map spec",
                ));
            }
            const R: f64 = 6_378_137.0;
            let phi = ((lo[1] + hi[1]) / 2.0).to_radians();
            let (lon0, lat0) = (lo[0], lo[1]);
            Box::new(move |p: [f64; 2]| {
                [
                    (p[0] - lon0).to_radians() * R * phi.cos(),
                    (p[1] - lat0).to_radians() * R,
                ]
            }) as Box<dyn Fn([f64; 2]) -> [f64; 2]>
        }
        Crs::Metres => {
            let o = lo;
            Box::new(move |p: [f64; 2]| [p[0] - o[0], p[1] - o[1]])
        }
    };
    let convert = |polys: Vec<Polygon>| -> Vec<Polygon> {
        polys
            .into_iter()
            .map(|rings| {
                rings
                    .into_iter()
                    .map(|r| r.into_iter().map(&to_m).collect())
                    .collect()
            })
            .collect()
    };
    let (floor, shops) = (convert(floor), convert(shops));
    let size = to_m(hi);
    let cell = rules.cell_m;
    let (cols, rows) = super::grid::cells_for(path, size[0], size[1], cell)?;
    let mut inside = vec![false; cols * rows];
    for p in &floor {
        fill(p, cell, cols, rows, &mut inside, true);
    }
    let mut grid = Grid::new(cols, rows, cell);
    for (i, &free) in inside.iter().enumerate() {
        if !free {
            grid.set(i % cols, i / cols, Cell::Outside);
        }
    }
    if rules.shops == ShopRule::Obstacle {
        let mut blocked = vec![false; cols * rows];
        for p in &shops {
            fill(p, cell, cols, rows, &mut blocked, true);
        }
        for (i, &b) in blocked.iter().enumerate() {
            if b && inside[i] {
                grid.set(i % cols, i / cols, Cell::Obstacle);
            }
        }
    }
    Ok((grid, geo))
}

fn polygons(g: &Geometry) -> Vec<Polygon> {
    let ring = |r: &Vec<geojson::Position>| -> Vec<[f64; 2]> {
        r.iter()
            .filter(|p| p.len() >= 2)
            .map(|p| [p[0], p[1]])
            .collect()
    };
    match &g.value {
        GeometryValue::Polygon { coordinates } => vec![coordinates.iter().map(ring).collect()],
        GeometryValue::MultiPolygon { coordinates } => coordinates
            .iter()
            .map(|p| p.iter().map(ring).collect())
            .collect(),
        _ => Vec::new(),
    }
}

/// Marks the cells whose centres lie inside the polygon (even-odd over all its rings, so
/// holes stay out), one scanline per row.
fn fill(p: &Polygon, cell: f64, cols: usize, rows: usize, out: &mut [bool], value: bool) {
    let (mut ylo, mut yhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for q in p.iter().flatten() {
        ylo = ylo.min(q[1]);
        yhi = yhi.max(q[1]);
    }
    if !ylo.is_finite() {
        return;
    }
    let r0 = ((ylo / cell - 0.5).ceil().max(0.0)) as usize;
    let r1 = ((yhi / cell - 0.5).floor().min(rows as f64 - 1.0)).max(-1.0) as i64;
    let mut xs = Vec::new();
    for r in r0 as i64..=r1 {
        let y = (r as f64 + 0.5) * cell;
        xs.clear();
        for ring in p {
            let n = ring.len();
            for i in 0..n {
                let (a, b) = (ring[i], ring[(i + 1) % n]);
                if (a[1] <= y) != (b[1] <= y) {
                    xs.push(a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]));
                }
            }
        }
        xs.sort_by(f64::total_cmp);
        for pair in xs.chunks_exact(2) {
            let c0 = ((pair[0] / cell - 0.5).ceil().max(0.0)) as usize;
            let c1 = (pair[1] / cell - 0.5).floor();
            if c1 < 0.0 {
                continue;
            }
            let c1 = (c1 as usize).min(cols - 1);
            let row = r as usize * cols;
            for c in c0..=c1 {
                out[row + c] = value;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_floor_with_a_shop_and_a_hole() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("plan.geojson");
        // A 10 × 10 m floor; a 2 × 2 m shop at (4..6, 4..6) with a 1 m hole it leaves free.
        std::fs::write(
            &p,
            r#"{"type":"FeatureCollection","features":[
              {"type":"Feature","properties":{"type":"floor"},"geometry":{"type":"MultiPolygon",
               "coordinates":[[[[0,0],[10,0],[10,10],[0,10],[0,0]]]]}},
              {"type":"Feature","properties":{"name":"shop"},"geometry":{"type":"Polygon",
               "coordinates":[[[4,4],[6,4],[6,6],[4,6],[4,4]],[[4.5,4.5],[5.5,4.5],[5.5,5.5],[4.5,5.5],[4.5,4.5]]]}}]}"#,
        )
        .unwrap();
        let rules = VectorRules {
            cell_m: 0.1,
            crs: Crs::Metres,
            ..Default::default()
        };
        let (g, geo) = load_geojson(&p, &rules).unwrap();
        assert!(geo.is_none(), "metres have no geographic reference");
        assert_eq!((g.cols, g.rows), (100, 100));
        assert!(g.is_free(1.0, 1.0));
        assert!(!g.is_free(4.2, 4.2), "the shop");
        assert!(g.is_free(5.0, 5.0), "the hole in the shop");
        assert!(g.blocked(3.0, 5.0, 7.0, 5.2));
        assert!(!g.blocked(3.0, 3.0, 7.0, 3.0));
        let ignore = VectorRules {
            shops: ShopRule::Ignore,
            ..rules.clone()
        };
        assert!(load_geojson(&p, &ignore).unwrap().0.is_free(4.2, 4.2));
        // Degrees are refused as metres the other way round: a metre plan read as lon/lat
        // is fine numerically here, so check a plan far outside ±180.
        std::fs::write(
            &p,
            r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},
              "geometry":{"type":"MultiPolygon","coordinates":[[[[0,0],[500,0],[500,500],[0,0]]]]}}]}"#,
        )
        .unwrap();
        let e = load_geojson(&p, &VectorRules::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("crs"), "{e}");
        // Broken JSON, and a collection without a floor outline: named, no panic.
        std::fs::write(&p, "{\"type\": \"FeatureCollection\", \"features\": [").unwrap();
        let e = load_geojson(&p, &VectorRules::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("plan.geojson") && e.contains("not GeoJSON"),
            "{e}"
        );
        std::fs::write(
            &p,
            r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},
              "geometry":{"type":"Polygon","coordinates":[[[0,0],[1,0],[1,1],[0,0]]]}}]}"#,
        )
        .unwrap();
        let e = load_geojson(&p, &VectorRules::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("no floor outline"), "{e}");
    }
}
