//! Errors of the DEM core.
use thiserror::Error;

/// What can go wrong in building or advancing a DEM simulation.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DemError {
    /// A material parameter is out of its physical range.
    #[error("material {material}: {reason}")]
    InvalidMaterial {
        /// Index of the material.
        material: usize,
        /// Why it is rejected.
        reason: String,
    },
    /// A pair property (restitution, friction) is out of range or missing.
    #[error("pair ({a}, {b}): {reason}")]
    InvalidPair {
        /// First material index.
        a: usize,
        /// Second material index.
        b: usize,
        /// Why it is rejected.
        reason: String,
    },
    /// A parameter of the simulation is invalid.
    #[error("{0}")]
    InvalidParameter(String),
    /// The time step exceeds the stability bound.
    #[error("time step {dt:e} s is beyond stability: Rayleigh time {rayleigh:e} s, Hertz time {hertz:e} s ({reason})")]
    TimeStepTooLarge {
        /// Requested step [s].
        dt: f64,
        /// Rayleigh time of the smallest particle [s].
        rayleigh: f64,
        /// Hertz contact time at the largest expected speed [s].
        hertz: f64,
        /// Which bound is violated.
        reason: String,
    },
    /// The simulation became unstable: a state turned non-finite, a contact overlapped past
    /// half a radius, or a particle moved too far in a step. The diagnosis names the bound of
    /// the explicit update that the step crosses (physics.md §6b).
    #[error("unstable at step {step}: particle {particle} ({reason}); contact {contact}; {bound}")]
    Unstable {
        /// Step at which the blow-up was detected.
        step: u64,
        /// Stable id of the offending particle.
        particle: u32,
        /// Description of the offending contact (partner and overlap), if any.
        contact: String,
        /// What was detected.
        reason: String,
        /// The smallest stable step over the particles [s], from the sum of each one's
        /// contact stiffnesses at the detection (the Rayleigh time of the smallest particle
        /// if no contact is closed).
        critical_dt: f64,
        /// Which bound that is and whether the step crosses it: the particle, its stiffest
        /// contact's partner (a particle or a wall by its scene name), the mode, ω and ζ.
        bound: String,
    },
    /// A particle left the domain of a scene that asks for it to be an error.
    #[error("particle {particle} left the domain [{min:?}, {max:?}] m at step {step}: position {position:?} m, velocity {velocity:?} m/s")]
    LeftDomain {
        /// Step at which it was found outside.
        step: u64,
        /// Stable id of the particle.
        particle: u32,
        /// Its position [m].
        position: [f64; 3],
        /// Its velocity [m/s].
        velocity: [f64; 3],
        /// The domain's lower corner [m].
        min: [f64; 3],
        /// The domain's upper corner [m].
        max: [f64; 3],
    },
    /// A task of the step panicked: a defect of tephra, not of the scene. The other tasks
    /// stopped, the state is that of the step left half done, and the simulation refuses to
    /// go on.
    #[error("internal error at step {step}: a task panicked ({message}); this is a defect of tephra, please report it")]
    Panicked {
        /// Step during which the task panicked.
        step: u64,
        /// The panic's message.
        message: String,
    },
}
