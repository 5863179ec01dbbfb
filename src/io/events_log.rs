//! Event logs: a CSV `t,type[,device][,confidence]`, one event per row.
//!
//! `t` is on the recording's clock in seconds. A value above 1e11 is taken as Unix
//! milliseconds (an ILC trace's clock) and divided by 1000, and the reader says so;
//! `type` is free text matched against the landmark types of the map (`door`, `stairs`,
//! `lift`, ...), case-insensitive.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::table::Table;
use crate::recording::Event;

/// Reads an event log; returns the events in time order and notes on what was assumed.
pub fn read_csv(path: &Path) -> Result<(Vec<Event>, Vec<String>)> {
    let t = Table::read(path)?;
    let expected = "t,type[,device][,confidence]";
    let (ct, ck) = (t.need("t", expected)?, t.need("type", expected)?);
    let (cd, cc) = (t.col("device"), t.col("confidence"));
    let mut out = Vec::with_capacity(t.rows.len());
    let mut notes = Vec::new();
    let mut ms = false;
    for (n, f) in &t.rows {
        let mut time = t.f64(*n, f, ct, "t")?;
        if time > 1e11 {
            time /= 1000.0;
            ms = true;
        }
        let kind = f[ck].to_lowercase();
        if kind.is_empty() {
            return Err(Error::parse(path, *n, "the event type is empty"));
        }
        let confidence = match cc {
            Some(c) if !f[c].is_empty() => {
                let v = t.f64(*n, f, c, "confidence")?;
                if !(0.0..=1.0).contains(&v) {
                    return Err(Error::parse(
                        path,
                        *n,
                        format!("confidence must be within 0..1, found {v}"),
                    ));
                }
                v
            }
            _ => 1.0,
        };
        out.push(Event {
            t: time,
            kind,
            confidence,
            device: cd.map(|c| f[c].clone()).filter(|d| !d.is_empty()),
        });
    }
    if ms {
        notes.push("event times above 1e11 read as Unix milliseconds".into());
    }
    out.sort_by(|a, b| a.t.total_cmp(&b.t));
    Ok((out, notes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_events_and_reports_bad_lines() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.csv");
        std::fs::write(&p, "# doors\nt,type,device\n12.5,Door,watch\n3.0,stairs,\n").unwrap();
        let (e, notes) = read_csv(&p).unwrap();
        assert_eq!(e.len(), 2);
        assert_eq!(
            (e[0].t, e[0].kind.as_str(), e[0].device.as_deref()),
            (3.0, "stairs", None)
        );
        assert_eq!((e[1].t, e[1].kind.as_str()), (12.5, "door"));
        assert!(notes.is_empty());
        std::fs::write(&p, "t,type\n1574000000123,door\n").unwrap();
        let (e, notes) = read_csv(&p).unwrap();
        assert!((e[0].t - 1574000000.123).abs() < 1e-6 && notes.len() == 1);
        std::fs::write(&p, "t,type\n1.0,door\nsoon,door\n").unwrap();
        let err = read_csv(&p).unwrap_err().to_string();
        assert!(err.contains("e.csv:3") && err.contains("'soon'"), "{err}");
        std::fs::write(&p, "time,what\n1,door\n").unwrap();
        let err = read_csv(&p).unwrap_err().to_string();
        assert!(err.contains("no `t` column"), "{err}");
        std::fs::write(&p, "t,type\n1,door,extra\n").unwrap();
        assert!(read_csv(&p).unwrap_err().to_string().contains("e.csv:2"));
    }
}
