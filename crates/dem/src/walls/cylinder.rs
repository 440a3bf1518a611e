//! Cylinder walls (particles inside).
use nalgebra::Vector3;

/// A cylinder of given radius around an axis; particles live inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderWall {
    /// A point on the axis [m].
    pub axis_point: Vector3<f64>,
    /// Unit axis direction.
    pub axis: Vector3<f64>,
    /// Radius [m].
    pub radius: f64,
    /// Angular velocity about the axis [rad/s] (the surface moves, the shape stays).
    pub angular_velocity: f64,
}
