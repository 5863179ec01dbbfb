//! Small comma-separated tables with a header (event logs, landmark lists): columns found
//! by name, `#` comments and blank lines skipped, every error at its file and line.

use std::path::{Path, PathBuf};

use super::text::{lines, load, open_lines, parse_f64};
use crate::error::{Error, Result};

/// What [`Table::scan`] calls per data row: the table (its header), the line, the fields.
pub type RowFn<'a> = dyn FnMut(&Table, usize, &[&str]) -> Result<()> + 'a;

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
        let mut rows = Vec::new();
        let mut t = Self::scan_text(path, data, &mut |_, n, fields| {
            rows.push((n, fields.iter().map(|f| f.to_string()).collect()));
            Ok(())
        })?;
        t.rows = rows;
        Ok(t)
    }

    /// Reads `path` (plain or gzip) row by row as it streams: `f(table, line, fields)` for
    /// each data row, nothing kept (the returned table has the header and no rows). For
    /// long tables.
    pub fn scan(path: &Path, f: &mut RowFn<'_>) -> Result<Table> {
        let mut lines = open_lines(path)?;
        let mut scan = Scan::default();
        while let Some((n, line)) = lines.next_line()? {
            scan.line(path, n, line, f)?;
        }
        scan.done(path)
    }

    fn scan_text(path: &Path, data: &[u8], f: &mut RowFn<'_>) -> Result<Table> {
        let mut scan = Scan::default();
        for (n, line) in lines(data) {
            scan.line(path, n, line, f)?;
        }
        scan.done(path)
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
        self.number(line, &fields[col], what)
    }

    /// A field's text as a finite number.
    pub fn number(&self, line: usize, field: &str, what: &str) -> Result<f64> {
        parse_f64(&self.path, line, field.as_bytes(), what)
    }
}

/// A table's lines one at a time: the header, then each data row to the caller.
#[derive(Default)]
struct Scan {
    table: Option<Table>,
}

impl Scan {
    fn line(&mut self, path: &Path, n: usize, line: &[u8], f: &mut RowFn<'_>) -> Result<()> {
        let text = std::str::from_utf8(line)
            .map_err(|_| Error::parse(path, n, "not UTF-8 text"))?
            .trim();
        if text.is_empty() || text.starts_with('#') {
            return Ok(());
        }
        let mut fields: Vec<&str> = text.split(',').map(|f| f.trim()).collect();
        match &self.table {
            None => {
                self.table = Some(Table {
                    path: path.to_path_buf(),
                    header: fields.iter().map(|f| f.to_lowercase()).collect(),
                    rows: Vec::new(),
                })
            }
            Some(t) if fields.len() != t.header.len() => {
                return Err(Error::parse(
                    path,
                    n,
                    format!(
                        "{} fields, but the header has {} ({})",
                        fields.len(),
                        t.header.len(),
                        t.header.join(",")
                    ),
                ));
            }
            Some(t) => f(t, n, &fields)?,
        }
        fields.clear();
        Ok(())
    }

    fn done(self, path: &Path) -> Result<Table> {
        self.table
            .ok_or_else(|| Error::invalid(path, "empty: no header line"))
    }
}
