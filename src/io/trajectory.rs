//! Trajectory files: CSV (`t,x,y,heading[,std_x,std_y][,floor][,lat,lon]`), TUM and GeoJSON.
//!
//! Headings in files are degrees clockwise from the map's north; inside pdr radians.

use std::path::Path;

use crate::error::{Error, Result};

/// Trajectory file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    /// `t,x,y,heading[,std_x,std_y][,floor][,lat,lon]` with a header (`floor` when the walk
    /// has a floor track: a barometer or a known start floor; `lat,lon` in WGS84 degrees
    /// when the frame has a geographic reference: an ILC floor, a lon/lat plan, an IPIN
    /// logfile's POSI frame).
    Csv,
    /// TUM (evo and most SLAM tools): `t x y z qx qy qz qw`, z = 0, the quaternion a
    /// rotation about the map's up axis from x (east) to the walking direction.
    Tum,
    /// GeoJSON: a LineString in WGS84 lon/lat (needs a map with a geographic reference,
    /// e.g. an ILC floor), the step times in `properties.t_s`.
    Geojson,
}

impl std::str::FromStr for OutputFormat {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "csv" => Ok(OutputFormat::Csv),
            "tum" => Ok(OutputFormat::Tum),
            "geojson" | "json" => Ok(OutputFormat::Geojson),
            _ => Err(Error::Settings(format!(
                "unknown trajectory format '{s}': csv, tum or geojson"
            ))),
        }
    }
}

impl OutputFormat {
    /// `explicit`, else by the output's extension: `.csv`, `.tum`, `.geojson`; standard
    /// output (`-` or none) is CSV. Any other extension is refused, so that a typo never
    /// writes CSV into `out.xyz`.
    pub fn resolve(explicit: Option<OutputFormat>, out: Option<&Path>) -> Result<Self> {
        if let Some(f) = explicit {
            return Ok(f);
        }
        let Some(p) = out.filter(|p| p.as_os_str() != "-") else {
            return Ok(OutputFormat::Csv);
        };
        let ext = p
            .extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "csv" => Ok(OutputFormat::Csv),
            "tum" => Ok(OutputFormat::Tum),
            "geojson" => Ok(OutputFormat::Geojson),
            _ => Err(Error::invalid(
                p,
                "a trajectory file is .csv, .tum or .geojson (or name the format explicitly)",
            )),
        }
    }
}

/// A CSV or TUM trajectory written a pose at a time (what [`trajectory_text`] writes, for
/// a walk whose poses are not all kept): the header comes with the first pose (the spread
/// columns when it has one) or at the end.
pub struct TrajectoryWriter {
    format: OutputFormat,
    geo: Option<crate::pose::GeoRef>,
    with_floor: bool,
    started: bool,
}

impl TrajectoryWriter {
    /// `with_floor`: a `floor` column (every pose of a walk with a floor track has one).
    /// GeoJSON is refused: it is written whole ([`trajectory_text`]).
    pub fn new(
        format: OutputFormat,
        geo: Option<&crate::pose::GeoRef>,
        with_floor: bool,
    ) -> Result<TrajectoryWriter> {
        if format == OutputFormat::Geojson {
            return Err(Error::Settings(
                "GeoJSON is written whole, not a pose at a time".into(),
            ));
        }
        Ok(TrajectoryWriter {
            format,
            geo: geo.copied(),
            with_floor,
            started: false,
        })
    }

    fn header(&mut self, with_std: bool, text: &mut String) {
        self.started = true;
        match self.format {
            OutputFormat::Csv => {
                text.push_str(if with_std {
                    "t,x,y,heading,std_x,std_y"
                } else {
                    "t,x,y,heading"
                });
                text.push_str(if self.with_floor { ",floor" } else { "" });
                text.push_str(if self.geo.is_some() {
                    ",lat,lon\n"
                } else {
                    "\n"
                });
            }
            _ => text.push_str("# t x y z qx qy qz qw (pdr; map metres, x east, y north)\n"),
        }
    }

    /// One pose's row (after the header, for the first).
    pub fn push(&mut self, r: &crate::pose::Pose, text: &mut String) {
        if !self.started {
            self.header(r.std.is_some(), text);
        }
        if self.format == OutputFormat::Tum {
            // Yaw from the x axis, counter-clockwise; the azimuth is from north, clockwise.
            let yaw = std::f64::consts::FRAC_PI_2 - r.heading;
            let (s, c) = (yaw / 2.0).sin_cos();
            text.push_str(&format!(
                "{:.6} {:.4} {:.4} 0 0 0 {:.9} {:.9}\n",
                r.t, r.x, r.y, s, c
            ));
            return;
        }
        text.push_str(&format!(
            "{:.3},{:.3},{:.3},{:.2}",
            r.t,
            r.x,
            r.y,
            r.heading.to_degrees()
        ));
        if let Some([sx, sy]) = r.std {
            text.push_str(&format!(",{sx:.3},{sy:.3}"));
        }
        if self.with_floor {
            text.push(',');
            if let Some(f) = r.floor {
                text.push_str(&f.to_string());
            }
        }
        if let Some(g) = &self.geo {
            // 1e-7 degrees: 1 cm.
            let [lon, lat] = g.lonlat(r.x, r.y);
            text.push_str(&format!(",{lat:.7},{lon:.7}"));
        }
        text.push('\n');
    }

    /// The header of a walk without poses.
    pub fn finish(&mut self, text: &mut String) {
        if !self.started {
            self.header(false, text);
        }
    }
}

/// The trajectory as text in `format`; GeoJSON needs `geo`, CSV adds `lat,lon` with it.
pub fn trajectory_text(
    rows: &[crate::pose::Pose],
    format: OutputFormat,
    geo: Option<&crate::pose::GeoRef>,
) -> Result<String> {
    let mut text = String::new();
    match format {
        OutputFormat::Geojson => {
            let geo = geo.ok_or_else(|| {
                Error::Settings(
                    "GeoJSON output needs a map with a geographic reference (an ILC floor folder with geojson_map.json, or a lon/lat GeoJSON plan); write .csv or .tum instead".into(),
                )
            })?;
            let coords: Vec<[f64; 2]> = rows.iter().map(|r| geo.lonlat(r.x, r.y)).collect();
            let v = serde_json::json!({
                "type": "FeatureCollection",
                "features": [{
                    "type": "Feature",
                    "geometry": {"type": "LineString", "coordinates": coords},
                    "properties": {
                        "name": "pdr trajectory",
                        "t_s": rows.iter().map(|r| r.t).collect::<Vec<_>>(),
                        "floor": rows.iter().map(|r| r.floor).collect::<Vec<_>>(),
                    },
                }],
            });
            text = serde_json::to_string(&v).expect("json") + "\n";
        }
        OutputFormat::Csv | OutputFormat::Tum => {
            let with_floor = rows.iter().any(|r| r.floor.is_some());
            let mut w = TrajectoryWriter::new(format, geo, with_floor)?;
            for r in rows {
                w.push(r, &mut text);
            }
            w.finish(&mut text);
        }
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_from_the_extension_and_refusals() {
        let r = |p: &str| OutputFormat::resolve(None, Some(Path::new(p)));
        assert_eq!(r("a.csv").unwrap(), OutputFormat::Csv);
        assert_eq!(r("a.TUM").unwrap(), OutputFormat::Tum);
        assert_eq!(r("a.geojson").unwrap(), OutputFormat::Geojson);
        assert_eq!(r("-").unwrap(), OutputFormat::Csv);
        assert!(r("out.xyz").unwrap_err().to_string().contains("out.xyz"));
        assert!(r("traj").is_err());
        let f = OutputFormat::resolve(Some(OutputFormat::Tum), Some(Path::new("x.txt")));
        assert_eq!(f.unwrap(), OutputFormat::Tum);
        let rows = [crate::pose::Pose::new(
            1.0,
            2.0,
            3.0,
            std::f64::consts::FRAC_PI_2,
        )];
        let csv = trajectory_text(&rows, OutputFormat::Csv, None).unwrap();
        assert_eq!(csv, "t,x,y,heading\n1.000,2.000,3.000,90.00\n");
    }
}
