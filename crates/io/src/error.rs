//! The error type of `tephra-io`.

use std::path::{Path, PathBuf};

/// Result type of every fallible `tephra-io` function.
pub type Result<T, E = IoError> = std::result::Result<T, E>;

/// An I/O failure; every variant names the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The operating system failed to open, read, write, sync or rename the file.
    #[error("{}: {source}", .path.display())]
    Os {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The caller handed data that cannot be written as asked (e.g. a field whose length
    /// differs from the number of points, or a cell index out of range).
    #[error("{}: cannot write: {reason}", .path.display())]
    InvalidData {
        /// The file that was to be written.
        path: PathBuf,
        /// What is wrong with the data.
        reason: String,
    },
    /// The file could not be parsed as its format requires.
    #[error("{}: cannot read: {reason}", .path.display())]
    Format {
        /// The file that was read.
        path: PathBuf,
        /// What is wrong with its content.
        reason: String,
    },
    /// A CSV header lacks a required column.
    #[error("{}: line {line}: missing column `{column}`{hint}", .path.display())]
    CsvMissingColumn {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line number of the header.
        line: usize,
        /// The missing column.
        column: &'static str,
        /// Extra explanation (empty, or starting with `" ("`).
        hint: &'static str,
    },
    /// A CSV line is malformed as a whole (wrong number of fields, duplicate column...).
    #[error("{}: line {line}: {reason}", .path.display())]
    CsvLine {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong with the line.
        reason: String,
    },
    /// A CSV field holds an unparsable or invalid value.
    #[error("{}: line {line}, column `{column}`: {reason}", .path.display())]
    CsvField {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// The column name from the header.
        column: String,
        /// What is wrong with the value.
        reason: String,
    },
    /// An STL triangle has (numerically) zero area.
    #[error("{}: triangle {triangle} is degenerate (zero area)", .path.display())]
    DegenerateTriangle {
        /// The STL file.
        path: PathBuf,
        /// 0-based index of the triangle in file order.
        triangle: usize,
    },
}

impl IoError {
    /// Wraps an OS error with the file it concerns.
    pub(crate) fn os(path: &Path, source: std::io::Error) -> Self {
        IoError::Os {
            path: path.to_path_buf(),
            source,
        }
    }

    /// An [`IoError::InvalidData`] for `path`.
    pub(crate) fn invalid(path: &Path, reason: impl Into<String>) -> Self {
        IoError::InvalidData {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    /// An [`IoError::Format`] for `path`.
    pub(crate) fn format(path: &Path, reason: impl Into<String>) -> Self {
        IoError::Format {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }
}
