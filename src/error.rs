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

impl Error {
    pub fn parse(path: &Path, line: usize, msg: impl Into<String>) -> Self {
        Error::Parse {
            path: path.to_path_buf(),
            line,
            msg: msg.into(),
        }
    }

    pub fn invalid(path: &Path, msg: impl Into<String>) -> Self {
        Error::Invalid {
            path: path.to_path_buf(),
            msg: msg.into(),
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
