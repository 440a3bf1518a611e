//! A plate on its own (no particles): the `plate:` section converted into an assembled
//! [`FemModel`] with its constraints, loads, probes and analysis (physics.md §11).
use crate::scene::OutputSchedule;
use std::path::PathBuf;
use tephra_fem::prelude::{critical_time_step, ElementKind, FemModel, Probe, RayleighDamping};

/// Default fraction of the critical step for an explicit `step: auto`.
pub const DEFAULT_SAFETY: f64 = 0.9;

/// A fixed node set.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FixedSet {
    /// Node-set name.
    pub set: String,
    /// Fixed components `[x, y, z]`.
    pub components: [bool; 3],
}

/// A named probe point, located in the mesh.
#[derive(Debug, Clone)]
pub struct NamedProbe {
    /// Probe name.
    pub name: String,
    /// The point \[m\].
    pub point: [f64; 3],
    /// Its element and interpolation weights.
    pub probe: Probe,
}

/// The analysis of a plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Analysis {
    /// Linear static `K u = f`.
    Static,
    /// Implicit Newmark (average acceleration), load applied suddenly at t = 0.
    Newmark {
        /// Δt \[s\].
        step: f64,
        /// Simulated duration \[s\].
        duration: f64,
        /// Rayleigh damping.
        damping: RayleighDamping,
    },
    /// Explicit central difference with lumped mass, load applied suddenly at t = 0.
    Explicit {
        /// Δt \[s\].
        step: f64,
        /// Estimated critical step 2/ω_max \[s\].
        critical_step: f64,
        /// Whether Δt came from `step: auto`.
        auto: bool,
        /// Simulated duration \[s\].
        duration: f64,
        /// Rayleigh damping.
        damping: RayleighDamping,
    },
    /// The lowest natural modes.
    Modal {
        /// Number of modes.
        count: usize,
    },
}

impl Analysis {
    /// `static`, `newmark`, `explicit` or `modal`.
    pub fn name(&self) -> &'static str {
        match self {
            Analysis::Static => "static",
            Analysis::Newmark { .. } => "newmark",
            Analysis::Explicit { .. } => "explicit",
            Analysis::Modal { .. } => "modal",
        }
    }

    /// (Δt, duration) of a dynamic analysis.
    pub fn stepping(&self) -> Option<(f64, f64)> {
        match *self {
            Analysis::Newmark { step, duration, .. }
            | Analysis::Explicit { step, duration, .. } => Some((step, duration)),
            Analysis::Static | Analysis::Modal { .. } => None,
        }
    }
}

/// A validated plate scene: the assembled model, its load and the analysis to run.
#[derive(Debug)]
pub struct PlateScene {
    /// The scene file.
    pub file: PathBuf,
    /// The assembled model (its mesh holds every named node set).
    pub model: FemModel,
    /// The fixed sets, in file order.
    pub fixed: Vec<FixedSet>,
    /// The external load, a full DOF vector \[N\].
    pub load: Vec<f64>,
    /// The analysis.
    pub analysis: Analysis,
    /// Probe points, in name order.
    pub probes: Vec<NamedProbe>,
    /// Output schedule; without `output:` every = ∞ (frames at t = 0 and the end) and vtk on.
    pub output: OutputSchedule,
    /// Threads requested by the scene.
    pub threads: Option<usize>,
    /// Wall-clock time of the assembly \[s\].
    pub assembly_seconds: f64,
}

impl PlateScene {
    /// `tet4` or `tet10`.
    pub fn element(&self) -> &'static str {
        match self.model.mesh().kind() {
            ElementKind::Tet4 => "tet4",
            ElementKind::Tet10 => "tet10",
        }
    }

    /// Σ f of the applied load \[N\].
    pub fn applied_load(&self) -> [f64; 3] {
        node_sum(&self.load)
    }

    /// Number of steps of a dynamic analysis (0 otherwise).
    pub fn step_count(&self) -> u64 {
        self.analysis.stepping().map_or(0, |(step, duration)| {
            (duration / step - 1e-9).ceil().max(0.0) as u64
        })
    }

    /// The critical explicit step \[s\] (computed here unless the analysis is explicit).
    pub fn critical_step(&self) -> f64 {
        match self.analysis {
            Analysis::Explicit { critical_step, .. } => critical_step,
            _ => critical_time_step(&self.model),
        }
    }
}

/// Σ over the nodes of a full DOF vector (3 components per node).
pub(crate) fn node_sum(v: &[f64]) -> [f64; 3] {
    v.chunks_exact(3)
        .fold([0.0; 3], |a, f| [a[0] + f[0], a[1] + f[1], a[2] + f[2]])
}
