//! [`PlotError`]: what kept a plot from being drawn, naming the file (and line) concerned.
use std::path::PathBuf;

/// Why `tephra plot` could not draw a directory's plots.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A file is missing, unreadable or not what its name promises.
    #[error("{}: {reason}", .path.display())]
    File {
        /// The file or directory concerned.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A line of a CSV file is malformed.
    #[error("{}:{line}: {reason}", .path.display())]
    Line {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong with the line.
        reason: String,
    },
    /// A VTK frame or collection could not be read.
    #[error(transparent)]
    Io(#[from] tephra_io::IoError),
    /// The drawing library failed to render or encode a PNG.
    #[error("{}: cannot draw: {reason}", .path.display())]
    Draw {
        /// The PNG that was being written.
        path: PathBuf,
        /// The library's message.
        reason: String,
    },
    /// No TrueType font was found for the labels.
    #[error("no TrueType font for the plot labels: set TEPHRA_PLOT_FONT to a .ttf file (looked for {})", .searched.join(", "))]
    NoFont {
        /// The paths tried.
        searched: Vec<String>,
    },
}

impl PlotError {
    /// A [`PlotError::File`] for `path`.
    pub(crate) fn file(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        PlotError::File {
            path: path.into(),
            reason: reason.into(),
        }
    }
}
