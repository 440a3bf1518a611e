//! Errors of the coupled run.
use tephra_dem::error::DemError;
use tephra_fem::error::FemError;

/// Why a coupled run could not be built or advanced.
#[derive(Debug, thiserror::Error)]
pub enum CoupleError {
    /// The particle side failed.
    #[error("DEM: {0}")]
    Dem(#[from] DemError),
    /// The structure side failed.
    #[error("FEM: {0}")]
    Fem(#[from] FemError),
    /// The plate's state diverged: a loaded node's displacement is not finite or exceeds the
    /// plate's size.
    #[error("the plate diverged at DEM step {step}: node {node} is displaced by ({:.4e}, {:.4e}, {:.4e}) m, beyond the plate's size {bound:.4e} m (or not finite); the plate's explicit critical step is {critical_step:.4e} s, its step {plate_step:.4e} s", .displacement[0], .displacement[1], .displacement[2])]
    Diverged {
        /// DEM step at which it was found.
        step: u64,
        /// The FEM node.
        node: usize,
        /// Its displacement [m].
        displacement: [f64; 3],
        /// The bound it exceeds, the largest extent of the loaded surface [m].
        bound: f64,
        /// The explicit (central difference) critical step of the plate [s].
        critical_step: f64,
        /// The step the plate takes [s].
        plate_step: f64,
    },
    /// The loaded surface names no boundary face, or a schedule parameter is out of range.
    #[error("invalid coupling input: {0}")]
    InvalidInput(String),
}
