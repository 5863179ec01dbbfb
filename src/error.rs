//! One error type for the whole library. Every variant names the file it came from, and
//! parse errors also the line, so a user can go straight to the problem.

use std::path::{Path, PathBuf};

/// Errors from reading recordings and running the pipeline. The command line maps them to
/// exit codes and hints; the library's messages name no command-line flags.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The operating system could not read the file (missing, permissions, ...).
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A line of the file is not what the format says it should be.
    #[error("{}:{line}: {msg}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        msg: String,
    },
    /// The file as a whole is unusable (empty, no samples, unknown format, ...).
    #[error("{}: {msg}", path.display())]
    Invalid { path: PathBuf, msg: String },
    /// A stage needs a sensor stream that the recording does not have.
    #[error("{}: this needs a {sensor} stream, but the recording has only: {available}", path.display())]
    MissingSensor {
        path: PathBuf,
        sensor: String,
        available: String,
    },
    /// The recording lacks the ground truth an evaluation needs. Batch evaluations skip
    /// such recordings (and say so) instead of failing on them.
    #[error("{}: {what}", path.display())]
    NoTruth { path: PathBuf, what: String },
    /// Settings, arguments or a combination of them the library cannot run with (a value
    /// out of bounds, a start inside a wall, a model without the height it needs, ...).
    #[error("{0}")]
    Settings(String),
}

/// The longest run of input a message quotes, and the longest message, in characters.
pub const MAX_QUOTED: usize = 80;
pub const MAX_MESSAGE: usize = 600;

/// `msg` with every run of more than [`MAX_QUOTED`] characters without a space cut to that
/// length with an ellipsis, and the whole cut at [`MAX_MESSAGE`]: a message quotes the
/// input that was wrong, and a hostile input (a 10 MB column name, a file with CR-only line
/// endings that reads as one line) must not come back whole on the terminal.
pub fn bounded(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len().min(MAX_MESSAGE + 4));
    let mut run = 0usize;
    let mut total = 0usize;
    for c in msg.chars() {
        if c.is_whitespace() {
            run = 0;
        } else {
            run += 1;
            if run > MAX_QUOTED {
                if run == MAX_QUOTED + 1 {
                    out.push('…');
                    total += 1;
                }
                continue;
            }
        }
        if total >= MAX_MESSAGE {
            out.push('…');
            break;
        }
        // Control characters (a CR, a NUL) would garble the terminal: shown as a space.
        out.push(if c.is_control() && c != '\n' && c != '\t' {
            ' '
        } else {
            c
        });
        total += 1;
    }
    out
}

impl Error {
    /// `sensor` is missing from `path`, which has the sensors `have` (in order, repeats
    /// next to each other said once).
    pub fn missing_sensor(path: &Path, sensor: &str, have: &[&str]) -> Self {
        let mut have = have.to_vec();
        have.dedup();
        Error::MissingSensor {
            path: path.to_path_buf(),
            sensor: sensor.to_string(),
            available: if have.is_empty() {
                "nothing".into()
            } else {
                have.join(", ")
            },
        }
    }

    pub fn parse(path: &Path, line: usize, msg: impl Into<String>) -> Self {
        Error::Parse {
            path: path.to_path_buf(),
            line,
            msg: bounded(&msg.into()),
        }
    }

    pub fn invalid(path: &Path, msg: impl Into<String>) -> Self {
        Error::Invalid {
            path: path.to_path_buf(),
            msg: bounded(&msg.into()),
        }
    }

    pub fn no_truth(path: &Path, what: impl Into<String>) -> Self {
        Error::NoTruth {
            path: path.to_path_buf(),
            what: what.into(),
        }
    }

    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;
