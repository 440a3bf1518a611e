//! Particle insertion (being written).
