//! tephra-scene: the YAML scene schema, its validation, the time-step check (physics.md §6)
//! and the run loop that writes a particle series, energy and wall CSVs and `summary.json`;
//! a scene with a `plate:` and no particles runs the plate alone ([`run_plate`]).
//!
//! Unknown keys and out-of-range values are errors naming the file, line, column and field
//! ([`SceneError`]); cross-references (material names, missing pairs) are checked after
//! parsing and located in the source text.
//!
//! # Schema
//! ```yaml
//! time: {step: auto, step_factor: 0.15, duration: 0.2}  # or step: 1.0e-6 [s]; step_factor
//!                                                       # (auto only, default 0.15) × T_R
//! gravity: [0, 0, -9.81]                                # [m/s²], default
//! contact: {normal: hertz, tangential: history, no_attraction: false}
//!                                  # normal: hertz | hooke (needs characteristic_velocity: <m/s>)
//!                                  # tangential: history | none; all keys optional
//! neighbor: {skin: 0.0008}         # [m], optional; default 0.4 r_max
//! threads: 2                       # optional; RunOptions::threads (CLI --threads) overrides;
//!                                  # default all cores
//! materials:                       # name: {youngs_modulus [Pa], poisson_ratio (-1, 0.5), density [kg/m³]}
//!   glass: {youngs_modulus: 48.0e9, poisson_ratio: 0.2, density: 2800}
//!   steel: {youngs_modulus: 208.0e9, poisson_ratio: 0.3, density: 7850}
//! pairs:                           # every particle–particle and particle–wall pair in use;
//!                                  # restitution in (0, 1], friction ≥ 0
//!   - {materials: [glass, glass], restitution: 0.9, friction: 0.3}
//!   - {materials: [glass, steel], restitution: 0.8, friction: 0.4}
//! walls:                           # exactly one of plane / cylinder; rigid default false
//!   - {name: floor, plane: {point: [0, 0, 0], normal: [0, 0, 1]}, material: steel, rigid: false, velocity: [0, 0, 0]}
//!   - {name: drum, cylinder: {axis_point: [0, 0, 0], axis: [0, 0, 1], radius: 0.1, angular_velocity: 0}, material: steel}
//! particles:                       # a list of sources, each exactly one of lattice / list / csv
//!   - lattice: {material: glass, radius: 0.002, origin: [0.003, 0.003, 0.003], spacing: 0.0045,
//!               counts: [10, 10, 10], velocity: [0, 0, 0], jitter: 0.0002, seed: 7}
//!   - list: [{position: [0, 0, 0.1], velocity: [0, 0, -1], radius: 0.01, material: glass}]
//!   - csv: {file: bed.csv.gz, material: glass}  # relative to the scene file; x,y,z,radius[,vx,vy,vz]
//! output: {every: 0.01, vtk: true} # simulated seconds between frames and CSV rows; vtk default true
//! ```
//! Plane normals and cylinder axes are normalised (a zero vector is an error). Lattice
//! jitter displaces each centre by a uniform amount in [−jitter, jitter] per axis from a
//! PCG64 generator seeded with `seed` (default 0): the same seed gives the same particles.
//! Wall–wall material pairs never meet and need no entry. A CSV source's spheres all take
//! the source's `material` (a `material` column in the file is ignored).
//!
//! # A plate on its own
//! A scene with `plate:` and without `particles` (then `time`, `gravity`, `materials`, `pairs`
//! and `walls` are errors; `threads` and `output` apply) loads as [`SceneFile::Plate`]:
//! ```yaml
//! plate:
//!   material: {youngs_modulus: 69.0e9, poisson_ratio: 0.334, density: 2700}
//!   mesh: {box: {size: [0.4, 0.4, 0.01], divisions: [16, 16, 2], element: tet10}}
//!                       # or {file: plate.msh}: Gmsh 2.2/4.1, relative to the scene file
//!   fixed: [{set: x_min, components: [x, y, z]}, {set: x_max}]  # components default all
//!   loads: [{pressure: {set: z_max, value: 1.0e4}},             # [Pa] on the set's boundary
//!           {nodal: {set: corner, force: [0, 0, -10]}}]         # [N] on each node of the set
//!   sets: {corner: {box: {min: [0, 0, 0], max: [0.05, 0.05, 0.01]}}}  # extra node sets
//!   analysis: {static: {}}  # or {newmark: {step: 1.0e-5, duration: 0.01, alpha: 0, beta: 0}}
//!                           #    {explicit: {step: auto, safety: 0.9, duration: 0.01}}
//!                           #    {modal: {count: 6}}
//!   probes: {centre: [0.2, 0.2, 0.005]}                         # [m], inside the mesh
//! output: {every: 1.0e-3, vtk: true}  # optional: without it, frames at t = 0 and the end
//! ```
//! Node sets: `x_min` … `z_max` (bounding-box faces), a `.msh` file's physical groups and
//! `sets:`. Dynamic analyses start at rest with the load applied suddenly; `alpha`, `beta`
//! are Rayleigh damping C = αM + βK (default 0). An explicit `step: auto` is `safety`
//! (default 0.9) × the critical step of central difference; a given step above it is an error
//! that prints it.
//!
//! # Time step (physics.md §6)
//! T_R is the smallest Rayleigh time over the smallest particle of each material; T_H the
//! smallest Hertz time over the particle pairs and particle–wall pairs in use at
//! v_max = 2 max|v₀| + √(2|g|H), H the extent of particles and walls along gravity (no T_H if
//! v_max = 0). `step: auto` gives Δt = step_factor · T_R. Δt > 0.2 T_R or Δt > 0.1 T_H is a
//! warning; Δt > T_R or Δt > 0.3 T_H is an error that prints both times.
//!
//! ```
//! use tephra_scene::prelude::*;
//! let yaml = "
//! time: {step: auto, duration: 1.0e-4}
//! gravity: [0, 0, 0]
//! materials:
//!   glass: {youngs_modulus: 48.0e9, poisson_ratio: 0.2, density: 2800}
//! pairs:
//!   - {materials: [glass, glass], restitution: 1.0, friction: 0.0}
//! particles:
//!   - list: [{position: [-0.0101, 0, 0], velocity: [10, 0, 0], radius: 0.01, material: glass},
//!            {position: [0.0101, 0, 0], velocity: [-10, 0, 0], radius: 0.01, material: glass}]
//! output: {every: 1.0e-5}
//! ";
//! let scene = Scene::parse(yaml, "two.yaml".as_ref()).unwrap();
//! assert_eq!(scene.particles.len(), 2);
//! assert!((scene.time_step.step - 0.15 * scene.time_step.rayleigh_time).abs() < 1e-20);
//! ```
#![forbid(unsafe_code)]

pub mod error;
pub mod plate;
pub mod plate_run;
pub mod run;
pub mod scene;
pub mod schema;

pub use error::SceneError;
pub use plate::PlateScene;
pub use plate_run::{run_plate, PlateProgress, PlateSummary};
pub use run::{run, Progress, RunError, RunOptions, Summary};
pub use scene::{Scene, SceneFile, TimeStep};

/// The types a driver needs.
pub mod prelude {
    pub use crate::error::SceneError;
    pub use crate::plate::{Analysis, PlateScene};
    pub use crate::plate_run::{run_plate, PlateProgress, PlateSummary};
    pub use crate::run::{run, Progress, RunError, RunOptions, Summary};
    pub use crate::scene::{OutputSchedule, PairRow, Scene, SceneFile, TimeStep};
}
