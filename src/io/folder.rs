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
        let mut w: Vec<Waypoint> = Vec::new();
        scan_positions(&pos, &mut |p| {
            w.push(p);
            Ok(())
        })?;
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

/// `truth_positions.csv` (`t,x,y[,heading][,floor]`) row by row, each as a waypoint.
fn scan_positions(pos: &Path, each: &mut dyn FnMut(Waypoint) -> Result<()>) -> Result<()> {
    let e = "t,x,y[,heading][,floor]";
    let mut cols = None;
    let table = Table::scan(pos, &mut |t, n, f| {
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
                        pos,
                        n,
                        format!("floor {v} is not a whole floor number"),
                    ));
                }
                Some(v as i32)
            }
            None => None,
        };
        each(Waypoint {
            t: t.number(n, f[ct], "t")?,
            x: t.number(n, f[cx], "x")?,
            y: t.number(n, f[cy], "y")?,
            floor,
        })
    })?;
    // A header without rows is checked too.
    for c in ["t", "x", "y"] {
        table.need(c, e)?;
    }
    Ok(())
}

/// How much ground truth a folder holds, read without keeping it (as [`read_truth`] would
/// give it): what `pdr steps` and `pdr info` report.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TruthCounts {
    /// True steps (`truth_steps.csv`).
    pub steps: Option<usize>,
    /// True positions (`truth_positions.csv`, read as waypoints).
    pub waypoints: Option<usize>,
    /// Their path's length, m.
    pub distance_m: Option<f64>,
    /// True events (`truth_events.csv`).
    pub events: Option<usize>,
}

/// [`TruthCounts`] of a recording folder.
pub fn truth_counts(dir: &Path) -> Result<TruthCounts> {
    let steps = match super::text::find_in(dir, "truth_steps.csv") {
        Some(p) => {
            let (mut col, mut n) = (None, 0);
            Table::scan(&p, &mut |t, line, f| {
                let c = match col {
                    Some(c) => c,
                    None => *col.insert(t.need("t", "t")?),
                };
                t.number(line, f[c], "t")?;
                n += 1;
                Ok(())
            })?
            .need("t", "t")?;
            Some(n)
        }
        None => None,
    };
    let (mut waypoints, mut distance_m) = (None, None);
    if let Some(mut w) = WaypointStream::open(dir)? {
        waypoints = Some(w.count);
        if w.count >= 2 {
            let (mut d, mut prev) = (0.0, None::<Waypoint>);
            while let Some(p) = w.next_waypoint()? {
                if let Some(a) = prev {
                    d += (p.x - a.x).hypot(p.y - a.y);
                }
                prev = Some(p);
            }
            distance_m = Some(d);
        }
    }
    let events = match super::text::find_in(dir, "truth_events.csv") {
        Some(ev) => Some(super::events_log::read_csv(&ev)?.0.len()),
        None => None,
    };
    Ok(TruthCounts {
        steps,
        waypoints,
        distance_m,
        events,
    })
}

/// A recording folder's true positions as waypoints read as they are needed, not kept:
/// the first and how many are known at once (a first pass over the file, which also finds
/// any error in it), the rest come in time order from [`WaypointStream::next_waypoint`] (a reader
/// thread). A file out of time order is read whole and sorted (as [`read_truth`] does).
pub struct WaypointStream {
    pub first: Option<Waypoint>,
    pub count: usize,
    source: WaypointSource,
}

enum WaypointSource {
    /// Chunks of waypoints from the reader thread, and the chunk being handed out.
    Thread(
        std::sync::mpsc::Receiver<Result<Vec<Waypoint>>>,
        std::vec::IntoIter<Waypoint>,
    ),
    Sorted(std::vec::IntoIter<Waypoint>),
}

/// Waypoints per message from the reader thread (one message each would cost a wake-up).
const CHUNK: usize = 512;

impl WaypointStream {
    /// The folder's `truth_positions.csv`; `None` without one.
    pub fn open(dir: &Path) -> Result<Option<WaypointStream>> {
        let Some(pos) = super::text::find_in(dir, "truth_positions.csv") else {
            return Ok(None);
        };
        let (mut first, mut last, mut count, mut sorted) = (None, f64::NEG_INFINITY, 0, true);
        scan_positions(&pos, &mut |w| {
            first.get_or_insert(w);
            sorted &= w.t >= last;
            last = w.t;
            count += 1;
            Ok(())
        })?;
        let source = if sorted {
            let (tx, rx) = std::sync::mpsc::sync_channel(4);
            std::thread::spawn(move || {
                let mut chunk = Vec::with_capacity(CHUNK);
                let r = scan_positions(&pos, &mut |w| {
                    chunk.push(w);
                    if chunk.len() == CHUNK {
                        let full = std::mem::replace(&mut chunk, Vec::with_capacity(CHUNK));
                        // The receiver gone (the run stopped): stop reading.
                        tx.send(Ok(full))
                            .map_err(|_| Error::Settings("stopped".into()))?;
                    }
                    Ok(())
                });
                let _ = tx.send(r.map(|()| chunk));
            });
            WaypointSource::Thread(rx, Vec::new().into_iter())
        } else {
            let mut w = Vec::with_capacity(count);
            scan_positions(&pos, &mut |p| {
                w.push(p);
                Ok(())
            })?;
            w.sort_by(|a, b| a.t.total_cmp(&b.t));
            first = w.first().copied();
            WaypointSource::Sorted(w.into_iter())
        };
        Ok(Some(WaypointStream {
            first,
            count,
            source,
        }))
    }

    /// The next waypoint in time order (the first included).
    pub fn next_waypoint(&mut self) -> Result<Option<Waypoint>> {
        match &mut self.source {
            WaypointSource::Thread(rx, chunk) => loop {
                if let Some(w) = chunk.next() {
                    return Ok(Some(w));
                }
                match rx.recv() {
                    Ok(next) => *chunk = next?.into_iter(),
                    Err(_) => return Ok(None),
                }
            },
            WaypointSource::Sorted(it) => Ok(it.next()),
        }
    }
}
