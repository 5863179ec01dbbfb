//! pdr's recording folder (what `pdr simulate` writes): `phone.csv` and optionally
//! `watch.csv` (pdr's CSV, one device each, each on its own clock), and ground truth in
//! `truth_steps.csv` (`t`), `truth_positions.csv` (`t,x,y,heading[,floor]`, read as waypoints; their
//! path is the true walked distance) and
//! `truth_events.csv` (`t,type`), all on the phone's clock.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::Format;
use crate::io::table::Table;
use crate::recording::{Recording, Waypoint};

/// A folder with a `phone.csv`.
pub fn looks_like(dir: &Path) -> bool {
    super::text::find_in(dir, "phone.csv").is_some()
}

pub fn read(dir: &Path) -> Result<Recording> {
    let phone_path = super::text::find_in(dir, "phone.csv")
        .ok_or_else(|| crate::error::Error::invalid(dir, "no phone.csv (or phone.csv.gz) here"))?;
    let phone = super::csv::read(&phone_path)?;
    let mut rec = Recording::new(dir, Format::Folder);
    rec.meta = phone.meta;
    rec.notes = phone.notes;
    for mut d in phone.devices {
        d.name = "phone".into();
        rec.devices.push(d);
    }
    if let Some(watch) = super::text::find_in(dir, "watch.csv") {
        let w = super::csv::read(&watch)?;
        for mut d in w.devices {
            d.name = "watch".into();
            rec.devices.push(d);
        }
        rec.notes
            .extend(w.notes.into_iter().map(|n| format!("watch: {n}")));
    }
    read_truth(dir, &mut rec)?;
    Ok(rec)
}

/// The folder's ground truth (`truth_*.csv`) into `rec`, row by row (a day's walk has a
/// true position per step: only the numbers are kept).
pub fn read_truth(dir: &Path, rec: &mut Recording) -> Result<()> {
    if let Some(steps) = super::text::find_in(dir, "truth_steps.csv") {
        let mut out = Vec::new();
        let mut col = None;
        Table::scan(&steps, &mut |t, n, f| {
            let c = match col {
                Some(c) => c,
                None => *col.insert(t.need("t", "t")?),
            };
            out.push(t.number(n, f[c], "t")?);
            Ok(())
        })?
        .need("t", "t")?;
        rec.truth.steps = Some(out);
    }
    if let Some(pos) = super::text::find_in(dir, "truth_positions.csv") {
        let e = "t,x,y[,heading][,floor]";
        let mut w: Vec<Waypoint> = Vec::new();
        let mut cols = None;
        let table = Table::scan(&pos, &mut |t, n, f| {
            let (ct, cx, cy, cf) = match cols {
                Some(c) => c,
                None => *cols.insert((
                    t.need("t", e)?,
                    t.need("x", e)?,
                    t.need("y", e)?,
                    t.col("floor"),
                )),
            };
            let floor = match cf {
                Some(c) => {
                    let v = t.number(n, f[c], "floor")?;
                    if v.fract() != 0.0 || v.abs() > 1000.0 {
                        return Err(Error::parse(
                            &pos,
                            n,
                            format!("floor {v} is not a whole floor number"),
                        ));
                    }
                    Some(v as i32)
                }
                None => None,
            };
            w.push(Waypoint {
                t: t.number(n, f[ct], "t")?,
                x: t.number(n, f[cx], "x")?,
                y: t.number(n, f[cy], "y")?,
                floor,
            });
            Ok(())
        })?;
        // A header without rows is checked too.
        for c in ["t", "x", "y"] {
            table.need(c, e)?;
        }
        w.sort_by(|a, b| a.t.total_cmp(&b.t));
        // The true positions are every step (the simulator's): their path is the walked
        // distance, so step-length models can be fitted and scored on simulated walks.
        if rec.truth.distance_m.is_none() && w.len() >= 2 {
            rec.truth.distance_m = Some(
                w.windows(2)
                    .map(|p| (p[1].x - p[0].x).hypot(p[1].y - p[0].y))
                    .sum(),
            );
        }
        rec.truth.waypoints = Some(w);
    }
    if let Some(ev) = super::text::find_in(dir, "truth_events.csv") {
        let (events, _) = super::events_log::read_csv(&ev)?;
        rec.truth.events = Some(events);
    }
    Ok(())
}
