//! The geometry of a plane or cylinder wall: distance, normal and surface velocity.
use super::{CylinderWall, PlaneWall};
use nalgebra::Vector3;

/// The geometry of a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallShape {
    /// A plane.
    Plane(PlaneWall),
    /// A cylinder, particles inside.
    Cylinder(CylinderWall),
}

impl WallShape {
    /// Signed distance from the wall surface to the point `x`, positive on the particle side,
    /// and the unit normal from the wall toward `x`.
    #[inline]
    pub fn distance(&self, x: &Vector3<f64>) -> (f64, Vector3<f64>) {
        match self {
            WallShape::Plane(p) => ((x - p.point).dot(&p.normal), p.normal),
            WallShape::Cylinder(c) => {
                let rel = x - c.axis_point;
                let radial = rel - c.axis * rel.dot(&c.axis);
                let rho = radial.norm();
                let n = if rho > 0.0 {
                    -radial / rho
                } else {
                    Vector3::zeros()
                };
                (c.radius - rho, n)
            }
        }
    }

    /// Angular velocity of the wall [rad/s] (zero for a plane).
    #[inline]
    pub fn angular_velocity(&self) -> Vector3<f64> {
        match self {
            WallShape::Plane(_) => Vector3::zeros(),
            WallShape::Cylinder(c) => c.axis * c.angular_velocity,
        }
    }

    /// Velocity of the wall surface at `point` [m/s].
    #[inline]
    pub fn velocity_at(&self, point: &Vector3<f64>) -> Vector3<f64> {
        match self {
            WallShape::Plane(p) => p.velocity,
            WallShape::Cylinder(c) => {
                let rel = point - c.axis_point;
                (c.axis * c.angular_velocity).cross(&rel)
            }
        }
    }
}
