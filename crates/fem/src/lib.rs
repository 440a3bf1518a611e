//! tephra-fem: a small linear-elastic tetrahedral (TET4 / TET10) finite-element solver on
//! faer, for the deformable structures of tephra's DEM–FEM coupling.
//!
//! ```
//! use tephra_fem::prelude::*;
//! let mesh = box_mesh(ElementKind::Tet10, [0.4, 0.4, 0.01], [4, 4, 1]).unwrap();
//! let mut bc = Constraints::new();
//! for side in ["x_min", "x_max", "y_min", "y_max"] {
//!     bc.fix(mesh.node_set(side).unwrap(), [true; 3]);
//! }
//! let top = mesh.node_set("z_max").unwrap().to_vec();
//! let model = FemModel::try_new(mesh, ElasticMaterial::try_new(69e9, 0.334, 2700.0).unwrap(), &bc).unwrap();
//! let f = model.pressure_load(&top, 1e4);
//! let u = solve_static(&model, &f).unwrap();
//! let w = model.probe(&u, [0.2, 0.2, 0.005]).unwrap()[2];
//! assert!(w < 0.0);
//! ```

pub mod assembly;
pub mod boundary;
pub mod element;
pub mod error;
pub mod material;
pub mod mesh;
pub mod modal;
pub mod model;
pub mod quadrature;
pub mod solver;
pub mod stress;
pub mod surface;

/// The commonly used types and functions.
pub mod prelude {
    pub use crate::boundary::{add_nodal_force, Constraints, DofMap};
    pub use crate::element::ElementKind;
    pub use crate::error::{FemError, Result};
    pub use crate::material::{von_mises, ElasticMaterial, LameParameters, YoungPoisson};
    pub use crate::mesh::{box_mesh, read_msh, read_msh_file, BoxFace, TetMesh};
    pub use crate::modal::{natural_frequencies, natural_frequencies_with, Modes};
    pub use crate::model::{FemModel, Probe};
    pub use crate::solver::{
        critical_time_step, damped_critical_time_step, solve_static, CentralDifference,
        Factorization, Newmark, RayleighDamping, StaticSolver, TimeIntegrator,
    };
    pub use crate::stress::{recover_stress, StressField};
    pub use crate::surface::BoundarySurface;
}
