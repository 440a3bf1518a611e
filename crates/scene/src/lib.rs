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
//! contact: {normal: hertz, tangential: history, no_attraction: false, cohesion: none,
//!           rolling: none}
//!                                  # normal: hertz | hooke (needs characteristic_velocity: <m/s>)
//!                                  # tangential: history | none; tangential_damping:
//!                                  # true | false (LIGGGHTS' option); cohesion: none | sjkr (§4);
//!                                  # rolling: none | cdt | epsd (§5; epsd takes
//!                                  # rolling_damping: η_r, default 0.3); all keys optional
//! neighbor: {skin: 0.0008}         # [m], optional; default 0.4 r_max
//! threads: 2                       # optional; RunOptions::threads (CLI --threads) overrides;
//!                                  # default all cores
//! materials:                       # name: {youngs_modulus [Pa], poisson_ratio (-1, 0.5), density [kg/m³]}
//!   glass: {youngs_modulus: 48.0e9, poisson_ratio: 0.2, density: 2800}
//!   steel: {youngs_modulus: 208.0e9, poisson_ratio: 0.3, density: 7850}
//! pairs:                           # every particle–particle and particle–wall pair in use;
//!                                  # restitution in (0, 1], friction ≥ 0
//!   - {materials: [glass, glass], restitution: 0.9, friction: 0.3}
//!   - {materials: [glass, steel], restitution: 0.8, friction: 0.4,
//!      rolling_friction: 0.1, cohesion_energy_density: 1.0e5}  # μ_r ≥ 0, k_c ≥ 0 [J/m³],
//!                                                              # optional, default 0
//! walls:                           # exactly one of plane / cylinder / mesh; rigid default false
//!   - {name: floor, plane: {point: [0, 0, 0], normal: [0, 0, 1]}, material: steel, rigid: false, velocity: [0, 0, 0]}
//!   - {name: drum, cylinder: {axis_point: [0, 0, 0], axis: [0, 0, 1], radius: 0.1, angular_velocity: 0}, material: steel}
//!   - name: bottom                 # an STL file (ASCII or binary) relative to the scene,
//!     mesh: {file: ../meshes/box_bottom.stl, scale: 1.0, translate: [0, 0, 0]}  # scaled, then
//!     material: steel              # translated; motion optional (static), exactly one of
//!     motion: {rotation: {point: [0, 0, 0], axis: [0, 1, 0], angular_velocity: 2.0}}
//!                                  # or {translation: {velocity: [0, 0, -0.1]}}
//!     surface_velocity: [0.5, 0, 0]  # [m/s], a conveyor belt; optional
//! particles:                       # a list of sources, each exactly one of lattice / list /
//!                                  # csv / pack / stream
//!   - lattice: {material: glass, radius: 0.002, origin: [0.003, 0.003, 0.003], spacing: 0.0045,
//!               counts: [10, 10, 10], velocity: [0, 0, 0], jitter: 0.0002, seed: 7}
//!   - list: [{position: [0, 0, 0.1], velocity: [0, 0, -1], radius: 0.01, material: glass}]
//!   - csv: {file: bed.csv.gz, material: glass}  # relative to the scene file; x,y,z,radius[,vx,vy,vz]
//!   - pack:                        # filled at load time, clear of particles and walls
//!       region: {box: {min: [0, 0, 0], max: [0.1, 0.1, 0.1]}}
//!               # or {cylinder: {base_center: [0, 0, 0], axis: [0, 0, 1], radius: 0.05, height: 0.1}}
//!       count: 500                 # or volume_fraction: 0.3 (exactly one)
//!       distribution: {radius: 0.002, material: glass}
//!       velocity: [0, 0, 0]        # optional; seed default 0; max_attempts default 1000
//!       seed: 1
//!   - stream:                      # inserted after each step, from t = start to end
//!       face: {rectangle: {center: [0, 0, 0.3], u: [0.05, 0, 0], v: [0, 0.05, 0], normal: [0, 0, 1]}}
//!             # or {disk: {center, normal, radius}} or {mesh_triangle: {file, index, scale, translate}}
//!       extrusion: 0.01            # [m] along the unit normal, ≥ the largest diameter
//!       rate: {particles_per_second: 1000}  # or {kilograms_per_second: 0.5}
//!       velocity: [0, 0, -1]       # optional
//!       distribution:              # {radius, material} (one size), or exactly one of
//!         discrete: {classes: [{radius: 0.002, material: glass, fraction: 0.5},
//!                              {radius: 0.003, material: glass, fraction: 0.5}], by: mass}
//!         # uniform: {min, max, material}; normal: {mean, std, min, max, material};
//!         # lognormal: {median, sigma, min, max, material} (truncated to [min, max])
//!       seed: 2                    # default 0; start default 0, end default the duration;
//!       start: 0.0                 # max_attempts (per particle and step) default 100
//!       end: 0.1
//! output: {every: 0.01, vtk: true} # simulated seconds between frames and CSV rows; vtk default true
//! ```
//! Insertion (physics-free, seeded): a pack or stream places whole spheres in its region
//! clear of other particles and of all walls, meshes included (a position that touches one is
//! retried). Particles a stream could not place are retried on the next steps; what
//! is missing at the end is the shortfall: a warning, and `inserted`/`shortfall` per source in
//! `summary.json` (a pack's shortfall is a warning at load). The largest radius any source
//! can give sets the DEM's `max_radius`. Each mesh wall writes its windowed, impulse-based
//! pressure per triangle (ΔJ_n / (area × Δt) since the previous output) to
//! `pressure_<name>.csv` and `wall_<name>_NNNNNN.vtu` ([`run()`]).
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
//! `step: auto` takes the smallest of the bounds each contact sub-model requires
//! ([`time_step`], docs/stability.md §7): step_factor · T_R (T_R the smallest Rayleigh time
//! over the smallest particle of each material, streamed ones included); the contact time at
//! the largest expected impact speed / 50; the sticking tangential spring with the rotation
//! coupled in and the EPSD rolling spring at half their stable step under the contact
//! velocities in force; the SJKR neck traverse time / 50. The impact speed of a pair is
//! √(v_rel² + 2|g|H), H the extent of particles, walls (mesh vertices included) and stream
//! regions along gravity. A given step is kept, with a warning for each bound it exceeds;
//! above the stability limit of the stiffest contact mode it is an error naming that bound.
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
//! // the ±10 m/s impact's contact time / 50 controls, not 0.15 T_R
//! let bound = scene.time_step.bounds.controlling().unwrap();
//! assert_eq!((bound.name, scene.time_step.step), ("Hertz impact", bound.value_s));
//! assert!(scene.time_step.step < 0.15 * scene.time_step.rayleigh_time);
//! ```
#![forbid(unsafe_code)]

pub mod error;
pub mod overrides;
pub mod plate;
pub mod plate_run;
pub mod run;
pub mod scene;
pub mod schema;
pub mod time_step;

pub use error::SceneError;
pub use overrides::{load_with_overrides, Override};
pub use plate::PlateScene;
pub use plate_run::{run_plate, PlateProgress, PlateSummary};
pub use run::{run, Progress, RunError, RunOptions, Summary};
pub use scene::{Scene, SceneFile, TimeStep};

/// The types a driver needs.
pub mod prelude {
    pub use crate::error::SceneError;
    pub use crate::overrides::{load_with_overrides, Override};
    pub use crate::plate::{Analysis, PlateScene};
    pub use crate::plate_run::{run_plate, PlateProgress, PlateSummary};
    pub use crate::run::{run, Progress, RunError, RunOptions, Summary};
    pub use crate::scene::{OutputSchedule, PairRow, Scene, SceneFile, TimeStep};
}
