//! Landmarks: mapped places an event can be matched with (doors, stairs, lifts), from a CSV
//! `x,y,type` or a GeoJSON FeatureCollection of `Point` features with a `type` property,
//! both in the map's metres (x east, y north).

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::io::table::Table;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Landmark {
    pub x: f64,
    pub y: f64,
    /// Lower case (`door`, `stairs`, `lift`, ...).
    pub kind: String,
}

/// Reads landmarks by extension: `.geojson`/`.json` as GeoJSON, anything else as CSV.
pub fn load(path: &Path) -> Result<Vec<Landmark>> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if ext == "geojson" || ext == "json" {
        return load_geojson(path);
    }
    let t = Table::read(path)?;
    let expected = "x,y,type";
    let (cx, cy, ck) = (
        t.need("x", expected)?,
        t.need("y", expected)?,
        t.need("type", expected)?,
    );
    t.rows
        .iter()
        .map(|(n, f)| {
            let kind = f[ck].to_lowercase();
            if kind.is_empty() {
                return Err(Error::parse(path, *n, "the landmark type is empty"));
            }
            Ok(Landmark {
                x: t.f64(*n, f, cx, "x")?,
                y: t.f64(*n, f, cy, "y")?,
                kind,
            })
        })
        .collect()
}

fn load_geojson(path: &Path) -> Result<Vec<Landmark>> {
    let text = crate::io::text::read_text(path)?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| Error::parse(path, e.line(), e.to_string()))?;
    let features = v["features"]
        .as_array()
        .ok_or_else(|| Error::invalid(path, "expected a GeoJSON FeatureCollection"))?;
    let mut out = Vec::new();
    for (i, f) in features.iter().enumerate() {
        if f["geometry"]["type"] != "Point" {
            continue;
        }
        let c = &f["geometry"]["coordinates"];
        let (Some(x), Some(y)) = (c[0].as_f64(), c[1].as_f64()) else {
            return Err(Error::invalid(
                path,
                format!("feature {i}: a Point needs two numeric coordinates"),
            ));
        };
        let kind = f["properties"]["type"]
            .as_str()
            .ok_or_else(|| {
                Error::invalid(
                    path,
                    format!("feature {i}: the point has no properties.type (door, stairs, ...)"),
                )
            })?
            .to_lowercase();
        out.push(Landmark { x, y, kind });
    }
    Ok(out)
}

/// The positions of the landmarks of one type.
pub fn of_kind(landmarks: &[Landmark], kind: &str) -> Vec<[f64; 2]> {
    landmarks
        .iter()
        .filter(|l| l.kind == kind)
        .map(|l| [l.x, l.y])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_and_geojson() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("doors.csv");
        std::fs::write(&p, "x,y,type\n1.5,2,Door\n4,5,lift\n").unwrap();
        let l = load(&p).unwrap();
        assert_eq!(l.len(), 2);
        assert_eq!(of_kind(&l, "door"), vec![[1.5, 2.0]]);
        let g = dir.path().join("doors.geojson");
        std::fs::write(
            &g,
            r#"{"type":"FeatureCollection","features":[
              {"type":"Feature","geometry":{"type":"Point","coordinates":[3,4]},"properties":{"type":"door"}},
              {"type":"Feature","geometry":{"type":"Polygon","coordinates":[]},"properties":{}}]}"#,
        )
        .unwrap();
        assert_eq!(of_kind(&load(&g).unwrap(), "door"), vec![[3.0, 4.0]]);
        std::fs::write(&p, "x,y,type\n1,two,door\n").unwrap();
        let e = load(&p).unwrap_err().to_string();
        assert!(e.contains("doors.csv:2") && e.contains("'two'"), "{e}");
    }
}
