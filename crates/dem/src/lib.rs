//! tephra-dem: the discrete-element core of tephra.
//!
//! Spheres in structure-of-arrays ([`particles::Particles`]), a contact law composed of a normal
//! sub-model (Hertz or Hooke, with damping calibrated to the input restitution) and a
//! tangential sub-model (none, or Mindlin with history), plane and cylinder walls, a cell-grid
//! neighbour search with a Verlet skin, and a velocity-Verlet integrator whose contact
//! forces are resolved within the time step (see [`contact`]).
//!
//! ```
//! use tephra_dem::prelude::*;
//! let glass = Material::new(48e9, 0.2, 2800.0).unwrap();
//! let mut materials = MaterialTable::new(vec![glass]);
//! materials.set_pair(MaterialId(0), MaterialId(0), PairProperties::new(1.0, 0.0)).unwrap();
//! let mut particles = Particles::default();
//! particles.push(Vector3::new(-0.0101, 0.0, 0.0), Vector3::new(10.0, 0.0, 0.0), 0.01, MaterialId(0), &materials);
//! particles.push(Vector3::new(0.0101, 0.0, 0.0), Vector3::new(-10.0, 0.0, 0.0), 0.01, MaterialId(0), &materials);
//! let config = SimulationConfig { time_step: 1e-7, gravity: Vector3::zeros(), ..Default::default() };
//! let mut sim = Simulation::build(config, ContactChoice::default(), materials, particles, WallSet::default()).unwrap();
//! sim.run_steps(100).unwrap();
//! ```
#![deny(unsafe_code)]

mod blowup;
pub mod checkpoint;
pub mod contact;
pub mod diagnostics;
pub mod error;
pub mod insertion;
mod integrator;
mod limits;
pub mod materials;
pub mod neighbor;
mod pair_kernel;
pub mod particles;
mod schedule;
pub mod simulation;
pub mod time_step;
pub mod walls;
/// The triangle-mesh geometry, at its path before walls became one module.
pub use walls::mesh;
/// Mesh walls, at their path before walls became one module.
pub use walls::mesh_wall;

/// The types most scenes need.
pub mod prelude {
    pub use crate::contact::{
        CohesionChoice, ContactChoice, ContactVelocity, NormalChoice, RollingChoice,
        TangentialChoice,
    };
    pub use crate::diagnostics::{hertz_time, rayleigh_time, EnergyLedger};
    pub use crate::error::DemError;
    pub use crate::materials::{Material, MaterialId, MaterialTable, PairProperties};
    pub use crate::particles::Particles;
    pub use crate::simulation::{Simulation, SimulationConfig};
    pub use crate::walls::mesh::TriangleMesh;
    pub use crate::walls::{
        ContactLoad, CylinderWall, MeshMotion, MeshWall, PlaneWall, WallMaterial, WallSet,
    };
    pub use nalgebra::Vector3;
}
