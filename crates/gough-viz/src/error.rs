//! The crate's error type.

use std::io;
use std::path::PathBuf;
use thiserror::Error;

/// Errors of the plotters and exporters.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum VizError {
    /// A file could not be created or written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// A file could not be opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// A file does not have the expected content.
    #[error("{}:{line}: {msg}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line of the problem (0: end of file).
        line: usize,
        /// What is wrong.
        msg: String,
    },
    /// An argument is out of range (dimension, size, non-finite number, ...).
    #[error("invalid input: {0}")]
    Input(String),
    /// The plotting library failed.
    #[error("plotting failed: {0}")]
    Plot(String),
}

impl VizError {
    pub(crate) fn write(path: &std::path::Path, source: io::Error) -> Self {
        Self::Write {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn read(path: &std::path::Path, source: io::Error) -> Self {
        Self::Read {
            path: path.to_path_buf(),
            source,
        }
    }
}
