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

pub use cylinder::CylinderWall;
pub use material::WallMaterial;
pub use mesh_wall::{ContactLoad, MeshWall};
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
}
