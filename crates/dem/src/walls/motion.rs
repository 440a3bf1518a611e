//! Prescribed rigid motion of a mesh wall.
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Prescribed motion of a mesh wall.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum MeshMotion {
    /// The mesh stays in place (it may still carry a surface velocity, a conveyor belt).
    #[default]
    Static,
    /// Rigid translation at a constant velocity [m/s].
    Translation {
        /// Velocity [m/s].
        velocity: V3,
    },
    /// Rigid rotation about an axis at a constant rate (a rotating drum).
    Rotation {
        /// A point on the axis [m].
        point: V3,
        /// Unit axis direction (right-hand rule).
        axis: V3,
        /// Angular velocity [rad/s].
        angular_velocity: f64,
    },
}

impl MeshMotion {
    /// Angular velocity of the motion [rad/s] (zero unless rotating).
    pub fn angular_velocity(&self) -> V3 {
        match *self {
            MeshMotion::Rotation {
                axis,
                angular_velocity,
                ..
            } => axis * angular_velocity,
            _ => V3::zeros(),
        }
    }

    /// Largest speed [m/s] the motion gives any of the `vertices` [m].
    pub fn max_speed(&self, vertices: &[V3]) -> f64 {
        match *self {
            MeshMotion::Static => 0.0,
            MeshMotion::Translation { velocity } => velocity.norm(),
            MeshMotion::Rotation {
                point,
                axis,
                angular_velocity,
            } => {
                let r = vertices
                    .iter()
                    .map(|x| ((x - point) - axis * (x - point).dot(&axis)).norm())
                    .fold(0.0, f64::max);
                angular_velocity.abs() * r
            }
        }
    }

    /// Velocity [m/s] the motion gives each of the `vertices` [m]; `None` when static (the
    /// vertex velocities are left as set).
    pub(crate) fn vertex_velocities(&self, vertices: &[V3]) -> Option<Vec<V3>> {
        match *self {
            MeshMotion::Static => None,
            MeshMotion::Translation { velocity } => Some(vec![velocity; vertices.len()]),
            MeshMotion::Rotation {
                point,
                axis,
                angular_velocity,
            } => {
                let w = axis * angular_velocity;
                Some(vertices.iter().map(|x| w.cross(&(x - point))).collect())
            }
        }
    }
}
