//! tephra-couple: the DEM–FEM interface of tephra.
//!
//! A finite-element plate's loaded surface is a DEM mesh wall ([`surface::LoadedSurface`]);
//! each contact force goes to the face nodes through the face's shape functions at the contact
//! point, booked as impulse with the DEM integrator's own weights; the plate's surface motion
//! moves the wall back. [`coupling::Coupling`] advances both under a [`coupling::Schedule`]
//! (`Rigid`, `Explicit`, `Implicit { every }`, `Modal { modes, every }`,
//! `QuasiStatic { every }`) and reports the support reactions ([`reaction`]).
//!
//! ```
//! use tephra_couple::prelude::*;
//! use tephra_dem::prelude::*;
//! use tephra_fem::prelude::*;
//! let mesh = box_mesh(ElementKind::Tet10, [0.1, 0.1, 0.005], [2, 2, 1]).unwrap();
//! let mut bc = Constraints::new();
//! bc.fix(mesh.node_set("x_min").unwrap(), [true; 3]);
//! let top = mesh.node_set("z_max").unwrap().to_vec();
//! let aluminium = ElasticMaterial::try_new(69e9, 0.334, 2700.0).unwrap();
//! let model = FemModel::try_new(mesh, aluminium, &bc).unwrap();
//! let surface = LoadedSurface::try_new(&model, &top).unwrap();
//! assert_eq!(surface.triangles().len(), 4 * 8);
//! ```
#![deny(unsafe_code)]

pub mod coupling;
pub mod error;
pub mod reaction;
pub mod surface;

/// The types a coupled run needs.
pub mod prelude {
    pub use crate::coupling::{CoupledEnergy, Coupling, Plate, PlateEnergy, Schedule};
    pub use crate::error::CoupleError;
    pub use crate::surface::LoadedSurface;
}
