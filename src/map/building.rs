//! A building: its floors (index, name, height above the ground floor, each floor's plan as
//! a map spec, ILC floor folder or GeoJSON plan) and the connectors between them (stairs,
//! escalators, lifts: a disc on the plan, the floors it joins). The particle filter changes
//! floor at a connector when the barometer says so ([`crate::filter::MapFilter`]).
//!
//! ```toml
//! name = "office, three floors"
//! storey_m = 3.5              # heights of floors that give none: index × storey_m
//! [[floors]]
//! index = 0
//! name = "ground"
//! map = "ground.toml"         # relative to this file
//! [[floors]]
//! index = 1
//! height_m = 3.5
//! map = "first.toml"
//! [[connectors]]
//! kind = "stairs"             # stairs, escalator or lift
//! floors = [0, 1]
//! x = 35.75
//! y = 10.0
//! radius_m = 3.0
//! ```

use std::path::Path;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::spec::FloorMap;
use crate::error::{Error, Result};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuildingSpec {
    #[serde(default)]
    pub name: Option<String>,
    /// Storey height for floors without `height_m`, m.
    #[serde(default = "default_storey")]
    pub storey_m: f64,
    pub floors: Vec<FloorSpec>,
    #[serde(default)]
    pub connectors: Vec<Connector>,
}

fn default_storey() -> f64 {
    3.5
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FloorSpec {
    /// 0 the ground floor, negative below.
    pub index: i32,
    #[serde(default)]
    pub name: Option<String>,
    /// Height above floor 0, m (default: index × storey_m).
    #[serde(default)]
    pub height_m: Option<f64>,
    /// The floor's plan, relative to the building file.
    pub map: std::path::PathBuf,
}

/// A way between floors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Connector {
    /// `stairs`, `escalator` or `lift`.
    pub kind: String,
    /// The floors it joins (indices).
    pub floors: Vec<i32>,
    /// Its centre on the plans, m, and its radius.
    pub x: f64,
    pub y: f64,
    #[serde(default = "default_radius")]
    pub radius_m: f64,
}

fn default_radius() -> f64 {
    2.0
}

impl Connector {
    /// Whether a climb `via` (`stairs` or `lift`, from the barometer and the steps) could
    /// use it: stairs and escalators for stairs, lifts for lifts.
    pub fn serves(&self, via: Option<&str>) -> bool {
        match via {
            Some("lift") => self.kind == "lift",
            Some("stairs") => self.kind == "stairs" || self.kind == "escalator",
            _ => true,
        }
    }

    /// Whether it joins floors `a` and `b`.
    pub fn joins(&self, a: i32, b: i32) -> bool {
        self.floors.contains(&a) && self.floors.contains(&b)
    }
}

/// One floor, loaded.
#[derive(Clone, Debug)]
pub struct Floor {
    pub index: i32,
    pub name: String,
    pub height_m: f64,
    pub map: Arc<FloorMap>,
}

/// A building, loaded: floors in index order.
#[derive(Clone, Debug)]
pub struct Building {
    pub name: String,
    pub source: std::path::PathBuf,
    pub floors: Vec<Floor>,
    pub connectors: Vec<Connector>,
}

impl Building {
    pub fn floor(&self, index: i32) -> Option<&Floor> {
        self.floors.iter().find(|f| f.index == index)
    }

    /// The floor whose height is nearest to `height_m` above floor `from`'s.
    pub fn floor_at_height(&self, from: i32, dz: f64) -> Option<i32> {
        let h = self.floor(from)?.height_m + dz;
        self.floors
            .iter()
            .min_by(|a, b| (a.height_m - h).abs().total_cmp(&(b.height_m - h).abs()))
            .map(|f| f.index)
    }

    /// Where a climb of `dz` metres from floor `from` ends: the floor nearest in height,
    /// or, when that is `from` itself, `from + floors` (the barometer's storey count).
    pub fn destination(&self, from: i32, dz: f64, floors: i32) -> i32 {
        self.floor_at_height(from, dz)
            .filter(|&f| f != from)
            .unwrap_or(from + floors)
    }

    /// The connectors between floors `a` and `b` that a climb `via` could use.
    pub fn connectors_between(&self, a: i32, b: i32, via: Option<&str>) -> Vec<&Connector> {
        self.connectors
            .iter()
            .filter(|c| c.joins(a, b) && c.serves(via))
            .collect()
    }
}

/// Is this TOML file a building spec (it has `[[floors]]`)?
pub fn is_building(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "toml")
        && std::fs::read_to_string(path)
            .ok()
            .and_then(|t| t.parse::<toml::Table>().ok())
            .is_some_and(|t| t.contains_key("floors"))
}

/// Loads a building spec and every floor's plan.
pub fn load_building(path: &Path) -> Result<Building> {
    let spec: BuildingSpec = crate::config::load_toml(path, "building spec")?;
    if spec.floors.is_empty() {
        return Err(Error::invalid(
            path,
            "a building needs at least one [[floors]]",
        ));
    }
    if !(spec.storey_m.is_finite() && (1.0..=50.0).contains(&spec.storey_m)) {
        return Err(Error::invalid(
            path,
            format!(
                "storey_m must lie between 1 and 50 m; got {}",
                spec.storey_m
            ),
        ));
    }
    let base = path.parent().unwrap_or(Path::new("."));
    let mut floors = Vec::new();
    for f in &spec.floors {
        if floors.iter().any(|g: &Floor| g.index == f.index) {
            return Err(Error::invalid(
                path,
                format!("floor {} is given twice", f.index),
            ));
        }
        let height_m = f.height_m.unwrap_or(f.index as f64 * spec.storey_m);
        if !height_m.is_finite() || height_m.abs() > 1000.0 {
            return Err(Error::invalid(
                path,
                format!("floor {}: height_m {height_m} is not a height", f.index),
            ));
        }
        let map = super::spec::load(&base.join(&f.map))?;
        floors.push(Floor {
            index: f.index,
            name: f
                .name
                .clone()
                .unwrap_or_else(|| format!("floor {}", f.index)),
            height_m,
            map: Arc::new(map),
        });
    }
    floors.sort_by_key(|f| f.index);
    for c in &spec.connectors {
        if !["stairs", "escalator", "lift"].contains(&c.kind.as_str()) {
            return Err(Error::invalid(
                path,
                format!(
                    "connector kind '{}': expected stairs, escalator or lift",
                    c.kind
                ),
            ));
        }
        if let Some(f) = c
            .floors
            .iter()
            .find(|i| !floors.iter().any(|g| g.index == **i))
        {
            return Err(Error::invalid(
                path,
                format!(
                    "a {} joins floor {f}, which the building does not have",
                    c.kind
                ),
            ));
        }
        if c.floors.len() < 2 || !(c.radius_m.is_finite() && c.radius_m > 0.0) {
            return Err(Error::invalid(
                path,
                format!(
                    "a {} needs two floors or more and a positive radius_m",
                    c.kind
                ),
            ));
        }
    }
    Ok(Building {
        name: spec.name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        }),
        source: path.to_path_buf(),
        floors,
        connectors: spec.connectors,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_building_of_stacked_plans_and_its_errors() {
        let dir = tempfile::tempdir().unwrap();
        let plan = crate::sim::floor::bundled();
        super::super::spec::save(&plan, dir.path(), "office").unwrap();
        let write = |text: &str| {
            let p = dir.path().join("b.toml");
            std::fs::write(&p, text).unwrap();
            p
        };
        let good = "storey_m = 4.0\n[[floors]]\nindex = 0\nmap = \"office.toml\"\n\
                    [[floors]]\nindex = 1\nmap = \"office.toml\"\n\
                    [[floors]]\nindex = -1\nheight_m = -3.0\nmap = \"office.toml\"\n\
                    [[connectors]]\nkind = \"lift\"\nfloors = [-1, 0, 1]\nx = 1.5\ny = 10.0\n\
                    [[connectors]]\nkind = \"stairs\"\nfloors = [0, 1]\nx = 35.0\ny = 10.0\nradius_m = 3.0\n";
        let p = write(good);
        assert!(is_building(&p));
        let b = load_building(&p).unwrap();
        assert_eq!(
            b.floors.iter().map(|f| f.index).collect::<Vec<_>>(),
            [-1, 0, 1]
        );
        assert_eq!(b.floor(1).unwrap().height_m, 4.0);
        assert_eq!(b.floor_at_height(0, -2.6), Some(-1));
        assert_eq!(b.floor_at_height(0, 3.1), Some(1));
        assert_eq!(b.connectors_between(0, 1, Some("stairs")).len(), 1);
        assert_eq!(b.connectors_between(-1, 0, Some("stairs")).len(), 0);
        assert_eq!(b.connectors_between(-1, 1, Some("lift")).len(), 1);
        for (bad, says) in [
            (good.replace("\"lift\"", "\"slide\""), "slide"),
            (good.replace("[-1, 0, 1]", "[0, 7]"), "floor 7"),
            (good.replace("index = -1", "index = 1"), "twice"),
            ("name = \"x\"\nfloors = []\n".to_string(), "at least one"),
        ] {
            let e = load_building(&write(&bad)).unwrap_err().to_string();
            assert!(e.contains(says), "{e}");
        }
        assert!(!is_building(&dir.path().join("office.toml")));
    }
}
