//! Walls: planes, cylinders and triangle meshes, each with a material and an impulse ledger.
//!
//! Layers, each using only those before it: the geometry ([`PlaneWall`], [`CylinderWall`],
//! [`mesh::TriangleMesh`] and [`MeshMotion`]) and the shared [`WallMaterial`]; the wall kinds
//! ([`Wall`] over a [`WallShape`], [`MeshWall`] over a mesh), which add the ledgers; and the
//! [`WallSet`] of a scene.
mod cylinder;
mod material;
pub mod mesh;
pub mod mesh_wall;
mod motion;
mod plane;
mod shape;
mod wall;

use crate::checkpoint::{restore_v3, save_v3, CheckpointError, StateReader, StateWriter};
pub use cylinder::CylinderWall;
pub use material::WallMaterial;
pub use mesh_wall::{ContactLoad, MeshWall, WallImpulse};
pub use motion::MeshMotion;
pub use plane::PlaneWall;
pub use shape::WallShape;
pub use wall::Wall;

/// The walls of a scene.
#[derive(Debug, Clone, Default)]
pub struct WallSet {
    /// Plane and cylinder walls, in scene order.
    pub walls: Vec<Wall>,
    /// Triangle-mesh walls, in scene order.
    pub meshes: Vec<MeshWall>,
}

impl WallSet {
    /// Adds a wall and returns its index.
    pub fn push(&mut self, wall: Wall) -> usize {
        self.walls.push(wall);
        self.walls.len() - 1
    }

    /// Appends what the run changes to a checkpoint section: every wall's ledger, every mesh
    /// wall's ledger, contact log and vertex state.
    pub fn save(&self, w: &mut StateWriter) {
        w.len(self.walls.len());
        for wall in &self.walls {
            save_v3(w, &wall.impulse);
            w.f64(wall.normal_impulse);
            save_v3(w, &wall.force);
            w.f64(wall.normal_force);
        }
        w.len(self.meshes.len());
        self.meshes.iter().for_each(|m| m.save(w));
    }

    /// Restores the state written by [`WallSet::save`] into the walls the scene built.
    pub fn restore(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        r.len_eq(48, self.walls.len(), "walls")?;
        for wall in &mut self.walls {
            wall.impulse = restore_v3(r)?;
            wall.normal_impulse = r.f64()?;
            wall.force = restore_v3(r)?;
            wall.normal_force = r.f64()?;
        }
        r.len_eq(1, self.meshes.len(), "mesh walls")?;
        self.meshes.iter_mut().try_for_each(|m| m.restore(r))
    }
}
