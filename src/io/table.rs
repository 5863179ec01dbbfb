//! Small comma-separated tables with a header (event logs, landmark lists): columns found
//! by name, `#` comments and blank lines skipped, every error at its file and line.

use std::path::{Path, PathBuf};

use super::text::{lines, load, parse_f64};
use crate::error::{Error, Result};

pub struct Table {
    pub path: PathBuf,
    /// Column names, trimmed and lower-cased.
    pub header: Vec<String>,
    /// (line number, fields) per data row.
    pub rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    /// Reads `path` (plain or gzip).
    pub fn read(path: &Path) -> Result<Table> {
        let data = load(path)?;
        Self::parse(path, &data)
    }

    /// Parses text already in memory; `path` names it in messages.
    pub fn parse(path: &Path, data: &[u8]) -> Result<Table> {
        let mut header: Option<Vec<String>> = None;
        let mut rows = Vec::new();
        for (n, line) in lines(data) {
            let text = std::str::from_utf8(line)
                .map_err(|_| Error::parse(path, n, "not UTF-8 text"))?
                .trim();
            if text.is_empty() || text.starts_with('#') {
                continue;
            }
            let fields: Vec<String> = text.split(',').map(|f| f.trim().to_string()).collect();
            match &header {
                None => header = Some(fields.iter().map(|f| f.to_lowercase()).collect()),
                Some(h) if fields.len() != h.len() => {
                    return Err(Error::parse(
                        path,
                        n,
                        format!(
                            "{} fields, but the header has {} ({})",
                            fields.len(),
                            h.len(),
                            h.join(",")
                        ),
                    ));
                }
                Some(_) => rows.push((n, fields)),
            }
        }
        let header = header.ok_or_else(|| Error::invalid(path, "empty: no header line"))?;
        Ok(Table {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    /// The index of a column, if present.
    pub fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The index of a column that must be there.
    pub fn need(&self, name: &str, expected: &str) -> Result<usize> {
        self.col(name).ok_or_else(|| {
            Error::parse(
                &self.path,
                1,
                format!(
                    "no `{name}` column: the header should be {expected}, found {}",
                    self.header.join(",")
                ),
            )
        })
    }

    /// A field as a finite number.
    pub fn f64(&self, line: usize, fields: &[String], col: usize, what: &str) -> Result<f64> {
        parse_f64(&self.path, line, fields[col].as_bytes(), what)
    }
}
