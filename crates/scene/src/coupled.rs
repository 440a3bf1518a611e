//! A plate under particles: the DEM scene, the plate's model and loaded surface, and the
//! coupling schedule (issue 24; physics.md §11–12).
use crate::plate::{FixedSet, NamedProbe};
use crate::scene::Scene;
use tephra_couple::prelude::Schedule;
use tephra_dem::walls::WallMaterial;
use tephra_fem::prelude::{FemModel, RayleighDamping};

/// The deformable (or, with `coupling: rigid`, fixed) plate of a coupled scene.
#[derive(Debug)]
pub struct CoupledPlate {
    /// The assembled model (its mesh holds every named node set).
    pub model: FemModel,
    /// The fixed sets, in file order.
    pub fixed: Vec<FixedSet>,
    /// Name of the node set the particles touch (`plate.loaded`).
    pub loaded: String,
    /// Its mesh nodes.
    pub loaded_nodes: Vec<usize>,
    /// The DEM material of the loaded surface.
    pub material: WallMaterial,
    /// Rayleigh damping C = αM + βK.
    pub damping: RayleighDamping,
    /// How the plate advances with the particles.
    pub schedule: Schedule,
    /// Probe points, in name order.
    pub probes: Vec<NamedProbe>,
}

/// A validated scene with particles and a plate. `scene.walls` holds the scene's own walls;
/// the run adds the plate's loaded surface as the mesh wall `plate` (the load-time checks,
/// insertion clearance and time-step bounds, already count it).
#[derive(Debug)]
pub struct CoupledScene {
    /// The DEM part.
    pub scene: Scene,
    /// The plate.
    pub plate: CoupledPlate,
}

/// The schedule's name in outputs: `rigid`, `explicit`, `implicit`, `modal`, `quasi_static`.
pub fn schedule_name(schedule: Schedule) -> &'static str {
    match schedule {
        Schedule::Rigid => "rigid",
        Schedule::Explicit { .. } => "explicit",
        Schedule::Implicit { .. } => "implicit",
        Schedule::Modal { .. } => "modal",
        Schedule::QuasiStatic { .. } => "quasi_static",
    }
}
