//! [`SceneError`]: what is wrong with a scene, where (file, line, column, field path) and why.
use std::fmt;
use std::path::{Path, PathBuf};

/// An error in a scene file: its file, the line and column (1-based, when known), the field
/// path (`materials.glass.poisson_ratio`) and the reason.
///
/// Displays as `scene.yaml:12:5: materials.glass.poisson_ratio: must lie in (-1, 0.5), got 0.7`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct SceneError {
    /// The scene file.
    pub file: PathBuf,
    /// 1-based line, if known.
    pub line: Option<usize>,
    /// 1-based column, if known.
    pub column: Option<usize>,
    /// Dotted field path (`pairs[1].materials`), empty for the whole file.
    pub field: String,
    /// Why the value is rejected.
    pub reason: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        if !self.field.is_empty() {
            write!(f, ": {}", self.field)?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl SceneError {
    /// An error at a known position of `file`.
    pub fn at(
        file: &Path,
        position: Option<(usize, usize)>,
        field: impl Into<String>,
        reason: impl Into<String>,
    ) -> Self {
        SceneError {
            file: file.to_path_buf(),
            line: position.map(|p| p.0),
            column: position.map(|p| p.1),
            field: field.into(),
            reason: reason.into(),
        }
    }
}
