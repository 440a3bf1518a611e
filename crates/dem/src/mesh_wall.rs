//! Triangle-mesh walls in a simulation: prescribed motion and the per-triangle impulse ledger.
//!
//! Every contact of a particle with a mesh transfers its force to the triangles that own the
//! contact feature (one for a face, the sharing triangles in equal parts for an edge or a
//! vertex). The ledger integrates those forces with the integrator's own trapezoidal weights,
//! so over any window the normal impulse / (area × window) is the time-averaged pressure
//! and impulse / window the mean force, exactly: the impulses of all walls equal the particles'
//! momentum change minus the gravity impulse.
use crate::mesh::TriangleMesh;
use crate::walls::WallMaterial;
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

/// A triangle-mesh wall with its material, motion and per-triangle impulse ledger.
#[derive(Debug, Clone)]
pub struct MeshWall {
    /// Name (for output).
    pub name: String,
    /// The surface.
    pub mesh: TriangleMesh,
    /// Material.
    pub material: WallMaterial,
    /// Prescribed motion.
    pub motion: MeshMotion,
    /// Impulse the particles transferred to each triangle since the start [N s].
    pub triangle_impulse: Vec<V3>,
    /// Normal part of [`MeshWall::triangle_impulse`], positive pushing into the surface [N s].
    pub triangle_normal_impulse: Vec<f64>,
    /// Force on each triangle at the last evaluation [N].
    pub triangle_force: Vec<V3>,
    /// Normal force on each triangle at the last evaluation, positive pushing into it [N].
    pub triangle_normal_force: Vec<f64>,
}

impl MeshWall {
    /// A mesh wall with an empty ledger; vertex velocities are set from the motion.
    pub fn new(
        name: impl Into<String>,
        mesh: TriangleMesh,
        material: WallMaterial,
        motion: MeshMotion,
    ) -> Self {
        let n = mesh.triangle_count();
        let mut wall = MeshWall {
            name: name.into(),
            mesh,
            material,
            motion,
            triangle_impulse: vec![V3::zeros(); n],
            triangle_normal_impulse: vec![0.0; n],
            triangle_force: vec![V3::zeros(); n],
            triangle_normal_force: vec![0.0; n],
        };
        wall.set_motion_velocities();
        wall
    }

    /// Total force on the wall at the last evaluation [N].
    pub fn force(&self) -> V3 {
        self.triangle_force.iter().sum()
    }

    /// Total normal force on the wall at the last evaluation [N].
    pub fn normal_force(&self) -> f64 {
        self.triangle_normal_force.iter().sum()
    }

    /// Total impulse on the wall since the start [N s].
    pub fn impulse(&self) -> V3 {
        self.triangle_impulse.iter().sum()
    }

    /// Total normal impulse on the wall since the start [N s].
    pub fn normal_impulse(&self) -> f64 {
        self.triangle_normal_impulse.iter().sum()
    }

    /// Time-averaged pressure on each triangle [Pa] over a window that started when the
    /// normal impulses were `start` [N s] and lasted `window` [s].
    pub fn pressure_since(&self, start: &[f64], window: f64) -> Vec<f64> {
        self.triangle_normal_impulse
            .iter()
            .zip(start)
            .zip(self.mesh.areas())
            .map(|((j, j0), a)| (j - j0) / (a * window))
            .collect()
    }

    /// Books the forces of this evaluation into the ledger with the trapezoidal weight Δt/2
    /// of each end of the step (`half_step` [s]; zero at the initial evaluation).
    pub(crate) fn commit_forces(&mut self, force: &mut [V3], normal: &mut [f64], half_step: f64) {
        for t in 0..force.len() {
            self.triangle_impulse[t] += half_step * (self.triangle_force[t] + force[t]);
            self.triangle_normal_impulse[t] +=
                half_step * (self.triangle_normal_force[t] + normal[t]);
        }
        self.triangle_force.copy_from_slice(force);
        self.triangle_normal_force.copy_from_slice(normal);
        force.iter_mut().for_each(|f| *f = V3::zeros());
        normal.iter_mut().for_each(|f| *f = 0.0);
    }

    /// Angular velocity of the prescribed motion [rad/s] (zero unless rotating).
    pub fn angular_velocity(&self) -> V3 {
        match self.motion {
            MeshMotion::Rotation {
                axis,
                angular_velocity,
                ..
            } => axis * angular_velocity,
            _ => V3::zeros(),
        }
    }

    /// Largest surface speed of the prescribed motion plus the surface velocity [m/s].
    pub fn max_surface_speed(&self) -> f64 {
        let motion = match self.motion {
            MeshMotion::Static => 0.0,
            MeshMotion::Translation { velocity } => velocity.norm(),
            MeshMotion::Rotation {
                point,
                axis,
                angular_velocity,
            } => {
                let r = self
                    .mesh
                    .vertices()
                    .iter()
                    .map(|x| ((x - point) - axis * (x - point).dot(&axis)).norm())
                    .fold(0.0, f64::max);
                angular_velocity.abs() * r
            }
        };
        motion + self.mesh.surface_velocity().norm()
    }

    /// Moves the mesh by its prescribed motion over `dt` [s].
    pub fn advance(&mut self, dt: f64) {
        match self.motion {
            MeshMotion::Static => {}
            MeshMotion::Translation { velocity } => self.mesh.translate(&(velocity * dt)),
            MeshMotion::Rotation {
                point,
                axis,
                angular_velocity,
            } => {
                self.mesh
                    .rotate_about_axis(&point, &axis, angular_velocity * dt);
                self.set_motion_velocities();
            }
        }
    }

    fn set_motion_velocities(&mut self) {
        let velocities: Vec<V3> = match self.motion {
            MeshMotion::Static => return,
            MeshMotion::Translation { velocity } => vec![velocity; self.mesh.vertices().len()],
            MeshMotion::Rotation {
                point,
                axis,
                angular_velocity,
            } => {
                let w = axis * angular_velocity;
                self.mesh
                    .vertices()
                    .iter()
                    .map(|x| w.cross(&(x - point)))
                    .collect()
            }
        };
        self.mesh
            .set_vertex_velocities(&velocities)
            .expect("one velocity per vertex");
    }
}
