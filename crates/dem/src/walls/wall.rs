//! A plane or cylinder wall with its material and impulse ledger.
use super::{WallMaterial, WallShape};
use crate::error::DemError;
use nalgebra::Vector3;

/// A wall: its shape, material and impulse ledger.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// Name (for output).
    pub name: String,
    /// Geometry.
    pub shape: WallShape,
    /// Material.
    pub material: WallMaterial,
    /// Impulse the particles transferred to the wall since the start [N s]: the time integral
    /// of the force on the wall, with the same trapezoidal weights as the particles' velocity
    /// update, so that it equals the particles' momentum change exactly.
    pub impulse: Vector3<f64>,
    /// Normal part of [`Wall::impulse`], positive pushing into the wall [N s].
    pub normal_impulse: f64,
    /// Force on the wall at the last evaluation [N].
    pub force: Vector3<f64>,
    /// Normal force on the wall at the last evaluation, positive pushing into it [N].
    pub normal_force: f64,
}

impl Wall {
    /// A wall with an empty ledger.
    pub fn new(name: impl Into<String>, shape: WallShape, material: WallMaterial) -> Self {
        Wall {
            name: name.into(),
            shape,
            material,
            impulse: Vector3::zeros(),
            normal_impulse: 0.0,
            force: Vector3::zeros(),
            normal_force: 0.0,
        }
    }

    /// An error naming the wall if it is a plane whose velocity has a normal part (see
    /// [`PlaneWall::normal_velocity`]).
    pub fn check(&self) -> Result<(), DemError> {
        match self.shape {
            WallShape::Plane(p) => match p.normal_velocity() {
                Some(v_n) => Err(DemError::InvalidParameter(format!(
                    "plane wall `{}`: its velocity has the normal part {v_n:e} m/s, but a plane \
                     cannot move; give a surface velocity in the plane",
                    self.name
                ))),
                None => Ok(()),
            },
            WallShape::Cylinder(_) => Ok(()),
        }
    }
}
