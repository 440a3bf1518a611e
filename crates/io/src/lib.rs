//! tephra-io: the data files of tephra, written atomically and read with precise errors.
//!
//! It knows no physics and no other tephra crate: every function takes plain slices.
//! [`vtk`] writes ParaView files (`.vtp`, `.vtu`, `.pvd`) and [`vtk_read`] reads them back, [`csv`] time series, tables and
//! particle beds, [`stl`] triangle meshes, [`json`] summaries. Whole files go through
//! [`atomic::write_atomic`], so no partially written one is ever visible; the series that
//! grow with a run ([`csv::CsvSeries`], [`vtk::PvdSeries`]) are appended in place, in whole
//! rows and entries, at a cost per output that does not grow with the run. When to write
//! (the output schedule) is the caller's choice. [`checkpoint`] holds a run's complete state
//! for a resume. [`memory`] sets the process's allocator
//! policy for large arrays.
//!
//! ```
//! use tephra_io::prelude::*;
//! let dir = std::env::temp_dir().join(format!("tephra-io-doc-lib-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
//! let pressure = [2.5e3];
//! write_unstructured_vtu(
//!     &dir.join("wall.vtu"),
//!     &points,
//!     &Cells::Triangle(&[[0, 1, 2]]),
//!     &[],
//!     &[NamedField::scalar("pressure", &pressure)],
//! )?;
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), IoError>(())
//! ```

pub mod atomic;
pub mod checkpoint;
pub mod csv;
mod error;
pub mod json;
pub mod memory;
mod num;
pub mod stl;
#[cfg(test)]
mod test_util;
pub mod vtk;
pub mod vtk_read;

pub use error::{IoError, Result};

/// The commonly used items, for `use tephra_io::prelude::*`.
pub mod prelude {
    pub use crate::atomic::write_atomic;
    pub use crate::csv::{read_particle_csv, write_csv, CsvSeries, ParticleTable};
    pub use crate::json::write_json_atomic;
    pub use crate::stl::{read_stl, write_stl_ascii, TriangleMesh};
    pub use crate::vtk::{
        write_points_vtp, write_unstructured_vtu, Cells, Field, NamedField, PvdSeries,
    };
    pub use crate::vtk_read::{read_pvd, read_vtp_point_vectors, PvdEntry};
    pub use crate::{IoError, Result};
}
