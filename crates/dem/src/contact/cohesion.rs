//! Cohesion sub-models: none, or SJKR (LIGGGHTS `cohesion sjkr`, physics.md §4): an
//! attractive normal force F_c = k_c A during contact, k_c the pair's cohesion energy density
//! [J/m³] and A the area of the contact circle.
use super::PairCoefficients;
use std::f64::consts::PI;

/// A cohesion law.
pub trait CohesionModel: Copy + Send + Sync + 'static {
    /// Whether the model produces any force.
    const ACTIVE: bool;
    /// Attractive force magnitude [N] of a closed contact of overlap δ > 0 [m] between spheres
    /// of radii `r_i` and `r_j` [m] (`r_j = None`: a wall).
    fn force(&self, c: &PairCoefficients, overlap: f64, r_i: f64, r_j: Option<f64>) -> f64;
}

/// No cohesion.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NoCohesion;

impl CohesionModel for NoCohesion {
    const ACTIVE: bool = false;
    #[inline]
    fn force(&self, _: &PairCoefficients, _: f64, _: f64, _: Option<f64>) -> f64 {
        0.0
    }
}

/// Simplified JKR cohesion.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sjkr;

/// Area [m²] of the contact circle of physics.md §4: two spheres at centre distance
/// d = R_i + R_j − δ, or a sphere on a wall.
#[inline]
pub fn contact_area(overlap: f64, r_i: f64, r_j: Option<f64>) -> f64 {
    match r_j {
        Some(r_j) => {
            let d = r_i + r_j - overlap;
            PI / 4.0 * (r_i + r_j - d) * (d + r_i - r_j) * (d - r_i + r_j) * (d + r_i + r_j)
                / (d * d)
        }
        None => PI * (2.0 * r_i * overlap - overlap * overlap),
    }
}

impl CohesionModel for Sjkr {
    const ACTIVE: bool = true;
    #[inline]
    fn force(&self, c: &PairCoefficients, overlap: f64, r_i: f64, r_j: Option<f64>) -> f64 {
        c.cohesion_energy_density * contact_area(overlap, r_i, r_j)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Equal spheres: A = π/4 (4Rδ − δ²), the lens formula of physics.md §4 simplified.
    #[test]
    fn equal_spheres_area() {
        let (r, d) = (0.01, 1e-4);
        let a = contact_area(d, r, Some(r));
        let expected = PI / 4.0 * (4.0 * r * d - d * d);
        assert!((a - expected).abs() / expected < 1e-12);
    }
}
