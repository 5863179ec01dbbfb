//! Finding the recordings under the paths a user gives (a batch evaluation's folders).

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Expands `paths`: a recording (file or folder) stays; a folder that is not itself a
/// recording is searched (sorted, recursively, six levels) for recordings. A folder that
/// holds none is an error naming it, so a typo never evaluates to an empty table.
pub fn find_recordings(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() && super::detect::detect(p).is_err() {
            let before = out.len();
            collect(p, &mut out, 0);
            if out.len() == before {
                return Err(Error::invalid(
                    p,
                    "no recordings found in this folder (or the folders below it)",
                ));
            }
        } else {
            out.push(p.clone());
        }
    }
    if out.is_empty() {
        return Err(Error::Settings("no recordings given".into()));
    }
    Ok(out)
}

fn collect(dir: &Path, out: &mut Vec<PathBuf>, depth: usize) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            if let Ok(format) = super::detect::detect(&p) {
                // A folder search takes recordings with sensor data: an Oxford folder with
                // only its step counter (the data set's _Patient folders) is not one. Named
                // on the command line, the reader says what is missing.
                let no_data = format == super::Format::Oxford
                    && super::text::find_in(&p, "accelerometer.csv").is_none();
                if !no_data {
                    out.push(p);
                }
            } else if depth < 6 {
                collect(&p, out, depth + 1);
            }
        } else {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().to_lowercase())
                .unwrap_or_default();
            let known = [".txt", ".txt.gz", ".json", ".json.gz", ".csv", ".csv.gz"];
            if known.iter().any(|k| name.ends_with(k))
                && !name.starts_with("readme")
                && !super::spswhar::is_second_of_pair(&p)
                && super::detect::detect(&p).is_ok()
            {
                out.push(p);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_folder_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("notes.md"), "nothing here").unwrap();
        let e = find_recordings(&[dir.path().to_path_buf()]).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("no recordings found"), "{msg}");
        assert!(msg.starts_with(&dir.path().display().to_string()), "{msg}");
        let csv = dir.path().join("walk.csv");
        std::fs::write(&csv, "t,ax,ay,az\n0,0,0,9.8\n0.01,0,0,9.8\n").unwrap();
        assert_eq!(
            find_recordings(&[dir.path().to_path_buf()]).unwrap(),
            vec![csv]
        );
    }
}
