//! tephra-scene: the YAML scene schema, its validation, the time-step check (physics.md §6)
//! and the run loop that writes a particle series, energy and wall CSVs and `summary.json`;
//! a scene with a `plate:` and no particles runs the plate alone ([`run_plate`]).
//!
//! Unknown keys and out-of-range values are errors naming the file, line, column and field
//! ([`SceneError`]); cross-references (material names, missing pairs) are checked after
//! parsing and located in the source text.
//!
//! # Schema
//! The scene format, every key with its unit, default, allowed range and the physics.md
//! section it refers to, with a working example per section, is written down once, in
//! `docs/scene.md` (its examples are checked by `crates/cli/tests/scene_doc.rs`). The DTOs of
//! [`schema`] are the source of truth; a scene with `particles` loads as [`Scene`], one with
//! `plate:` and no particles as [`SceneFile::Plate`] ([`run_plate`]), one with both
//! `particles` and `plate:` as [`SceneFile::Coupled`] ([`run_coupled`]).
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

mod build;
pub mod checkpointing;
pub mod coupled;
pub mod coupled_run;
mod dem_run;
mod driver;
pub mod error;
pub mod forecast;
mod overlap;
pub mod overrides;
mod paths;
pub mod plate;
pub mod plate_run;
pub mod run;
pub mod scene;
pub mod schema;
pub mod time_step;
mod yaml_check;

pub use checkpointing::{read_resume, Resume, ResumeError, RunControl};
pub use coupled::{CoupledPlate, CoupledScene};
pub use coupled_run::{run_coupled, run_coupled_with, PlateCouplingSummary};
pub use error::SceneError;
pub use overrides::{load_with_overrides, Override};
pub use plate::PlateScene;
pub use plate_run::{run_plate, PlateProgress, PlateSummary};
pub use run::{run, run_with, Progress, Provenance, RunError, RunOptions, Summary};
pub use scene::{Scene, SceneFile, TimeStep};

/// The types a driver needs.
pub mod prelude {
    pub use crate::checkpointing::{read_resume, Resume, ResumeError, RunControl};
    pub use crate::coupled::{CoupledPlate, CoupledScene};
    pub use crate::coupled_run::{run_coupled, run_coupled_with};
    pub use crate::error::SceneError;
    pub use crate::overrides::{load_with_overrides, Override};
    pub use crate::plate::{Analysis, PlateScene};
    pub use crate::plate_run::{run_plate, PlateProgress, PlateSummary};
    pub use crate::run::{run, run_with, Progress, Provenance, RunError, RunOptions, Summary};
    pub use crate::scene::{OutputSchedule, PairRow, Scene, SceneFile, TimeStep};
}
