//! Typed errors of the FEM crate.

use thiserror::Error;

/// Errors raised by mesh construction, assembly and the solvers.
#[derive(Debug, Error)]
pub enum FemError {
    /// The (reduced) system matrix is not symmetric positive definite; `pivot` is the
    /// free-DOF index where the Cholesky factorisation broke down (missing supports?).
    #[error("matrix is not positive definite (non-positive pivot at free DOF {pivot}); is the structure sufficiently supported?")]
    NotPositiveDefinite {
        /// Index of the failing pivot in the reduced (free-DOF) numbering.
        pivot: usize,
    },
    /// An element has a non-positive Jacobian determinant (inverted or degenerate).
    #[error("element {element} is inverted or degenerate (Jacobian determinant {jacobian:e} m^3)")]
    InvertedElement {
        /// Element index (0-based, in mesh order).
        element: usize,
        /// Smallest Jacobian determinant found in the element \[m^3\].
        jacobian: f64,
    },
    /// An element of a Gmsh `.msh` file is unusable (inverted or degenerate, a node repeated,
    /// a node the file does not define); `place` is its line (`line 2171`) or, in a binary
    /// file, its byte offset.
    #[error("Gmsh element {tag} ({place} of the .msh): {reason}")]
    MshElement {
        /// The element's tag in the file (not its index).
        tag: i64,
        /// `line N` (ASCII) or `byte N` (binary).
        place: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Malformed or unsupported mesh input.
    #[error("mesh format error: {0}")]
    MeshFormat(String),
    /// A node set referenced by name does not exist.
    #[error("unknown node set `{0}`")]
    UnknownNodeSet(String),
    /// Invalid argument (wrong vector length, out-of-range index, bad material, ...).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// I/O error while reading a mesh.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// Internal error reported by faer (allocation, pattern creation).
    #[error("linear algebra error: {0}")]
    LinearAlgebra(String),
}

/// Result alias of the FEM crate.
pub type Result<T> = std::result::Result<T, FemError>;
