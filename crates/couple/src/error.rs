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
    /// The loaded surface names no boundary face, or a schedule parameter is out of range.
    #[error("invalid coupling input: {0}")]
    InvalidInput(String),
}
