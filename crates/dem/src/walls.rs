//! Rigid-body walls: planes and cylinders, each with a material, and their impulse ledger.
use crate::error::DemError;
use crate::materials::MaterialId;
use nalgebra::Vector3;

/// The material of a wall and whether it is rigid (no compliance term in Y*, G*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallMaterial {
    /// Material for the pair properties (restitution, friction) and, unless rigid, the moduli.
    pub material: MaterialId,
    /// Rigid: the wall adds no compliance to Y* and G* (physics.md §7, Chung & Ooi test 2).
    pub rigid: bool,
}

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

/// The walls of a scene.
#[derive(Debug, Clone, Default)]
pub struct WallSet {
    /// Plane and cylinder walls, in scene order.
    pub walls: Vec<Wall>,
    /// Triangle-mesh walls, in scene order.
    pub meshes: Vec<crate::mesh_wall::MeshWall>,
}

impl WallSet {
    /// Adds a wall and returns its index.
    pub fn push(&mut self, wall: Wall) -> usize {
        self.walls.push(wall);
        self.walls.len() - 1
    }
}
