//! Plane walls.
use nalgebra::Vector3;

/// An infinite plane; particles live on the side its normal points to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneWall {
    /// A point on the plane [m].
    pub point: Vector3<f64>,
    /// Unit normal pointing into the particle domain.
    pub normal: Vector3<f64>,
    /// Translational velocity of the wall [m/s] (the plane itself stays in place; the velocity
    /// enters damping and friction, like a conveyor surface).
    pub velocity: Vector3<f64>,
}

impl PlaneWall {
    /// The normal part of `velocity` [m/s] if it exceeds 1e-12 of the velocity's magnitude:
    /// the plane stays in place, so its velocity must be a surface velocity in the plane.
    pub fn normal_velocity(&self) -> Option<f64> {
        let v_n = self.velocity.dot(&self.normal) / self.normal.norm();
        (v_n.abs() > 1e-12 * self.velocity.norm()).then_some(v_n)
    }
}
