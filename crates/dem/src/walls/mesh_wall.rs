//! Triangle-mesh walls in a simulation: prescribed motion and the per-triangle impulse ledger.
//!
//! Every contact of a particle with a mesh transfers its force to the triangles that own the
//! contact feature (one for a face, the sharing triangles in equal parts for an edge or a
//! vertex). The ledger integrates those forces with the integrator's own trapezoidal weights,
//! so over any window the normal impulse / (area × window) is the time-averaged pressure
//! and impulse / window the mean force, exactly: the impulses of all walls equal the particles'
//! momentum change minus the gravity impulse.
//!
//! A wall built with [`MeshWall::log_contacts`] also keeps, for each evaluation, the point
//! (triangle and barycentric coordinates) and force of every contact ([`ContactLoad`]): what a
//! deformable structure behind the wall needs to spread each force to its own nodes. A wall
//! moved from outside with [`Simulation::drive_mesh_wall`](crate::Simulation::drive_mesh_wall) (the surface of a finite-element plate) tells the
//! neighbour list how far it went. Walls that do neither pay one branch per contact.
use super::mesh::{MeshContact, MeshError, TriangleMesh};
/// The motion of a mesh wall, also at its path before walls became one module.
pub use super::MeshMotion;
use super::WallMaterial;
use crate::checkpoint::{
    restore_f64s_of, restore_v3, restore_v3s_of, save_v3, save_v3s, CheckpointError, StateReader,
    StateWriter,
};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// One particle contact on a mesh wall at the last force evaluation (walls built with
/// [`MeshWall::log_contacts`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactLoad {
    /// Triangle the contact is reported on (one of the owners of its feature; the point is the
    /// same on every owner).
    pub triangle: u32,
    /// Barycentric coordinates of the contact point in `triangle`.
    pub barycentric: [f64; 3],
    /// Force of the particle on the wall [N].
    pub force: V3,
    /// Index of the particle at this evaluation.
    pub particle: u32,
    /// Contact normal, from the wall toward the particle.
    pub normal: V3,
    /// Damping part of the normal force on the particle, repulsive positive [N] (what the
    /// contact law's dashpot gave, [`crate::contact::ContactForce::damping`]).
    pub damping: f64,
    /// Normal dashpot coefficient γ_n of the contact [kg/s] on a wall whose structure
    /// integrates the dashpot's wall side ([`MeshWall::with_structure_dashpot`]); zero
    /// otherwise, and for a contact open at this evaluation.
    pub dashpot: f64,
    /// Tangent normal stiffness dF_e/dδ of the contact [N/m] on such a wall (from which the
    /// structure takes the spring's response to its own motion); zero otherwise, and for a
    /// contact open at this evaluation.
    pub stiffness: f64,
}

/// An impulse the structure behind a mesh wall gives one particle between two steps
/// ([`Simulation::apply_wall_impulses`](crate::Simulation::apply_wall_impulses)): the
/// particle takes `impulse`, the wall's triangle the opposite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallImpulse {
    /// Index of the particle (at the last evaluation).
    pub particle: u32,
    /// Triangle of the wall that books the opposite impulse.
    pub triangle: u32,
    /// Contact normal, from the wall toward the particle (for the normal-impulse ledger).
    pub normal: V3,
    /// Impulse on the particle [N s].
    pub impulse: V3,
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
    /// The contacts of the last evaluation, if logged.
    contact_log: Option<Vec<ContactLoad>>,
    /// Largest vertex displacement by [`Simulation::drive_mesh_wall`](crate::Simulation::drive_mesh_wall) since the neighbour list last took
    /// it [m].
    driven_travel: f64,
    /// Largest vertex speed set by [`Simulation::drive_mesh_wall`](crate::Simulation::drive_mesh_wall) [m/s].
    driven_speed: f64,
    /// Whether the structure behind the wall integrates the wall's side of the normal
    /// dashpots ([`MeshWall::with_structure_dashpot`]).
    structure_dashpot: bool,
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
            contact_log: None,
            driven_travel: 0.0,
            driven_speed: 0.0,
            structure_dashpot: false,
        };
        wall.set_motion_velocities();
        wall
    }

    /// The same wall, logging the point and force of every contact of each evaluation
    /// ([`MeshWall::contact_loads`]).
    #[must_use]
    pub fn log_contacts(mut self) -> Self {
        self.contact_log = Some(Vec::new());
        self
    }

    /// The same wall, its structure integrating the wall's side of every contact's normal
    /// dashpot (a deformable plate; docs/coupling.md, "The dashpot in the plate's step"): the
    /// contact law sees the particle's velocity alone, not the wall's, which would reach it a
    /// step late; the normal force does its work along the wall's normal velocity, and the
    /// law's dashpot dissipates along it too (F_d n · (v_p − v_w)). The log carries each
    /// contact's γ_n, normal and particle, from which the structure damps its own motion and
    /// returns the impulse
    /// ([`Simulation::apply_wall_impulses`](crate::Simulation::apply_wall_impulses)). The
    /// friction does not see the wall's tangential velocity (the plate's surface moves
    /// in-plane by its bending rotation times half its thickness, far slower than grains
    /// slide). The wall also logs its contacts.
    #[must_use]
    pub fn with_structure_dashpot(mut self) -> Self {
        self.structure_dashpot = true;
        self.log_contacts()
    }

    /// Whether the structure behind the wall integrates the wall's side of the normal
    /// dashpots ([`MeshWall::with_structure_dashpot`]).
    pub fn structure_dashpot(&self) -> bool {
        self.structure_dashpot
    }

    /// The contacts of the last evaluation, in a fixed order (empty unless logged): their
    /// forces sum to [`MeshWall::force`].
    pub fn contact_loads(&self) -> &[ContactLoad] {
        self.contact_log.as_deref().unwrap_or(&[])
    }

    /// Books on the triangles the opposite of the particle impulses `impulses`.
    pub(crate) fn book_impulses(&mut self, impulses: &[WallImpulse]) {
        for k in impulses {
            let t = k.triangle as usize;
            self.triangle_impulse[t] -= k.impulse;
            self.triangle_normal_impulse[t] += k.impulse.dot(&k.normal);
        }
    }

    /// The power of the logged contacts on the particles at the wall's present vertex
    /// velocities [W], and the dissipation rate of their dashpots through the wall's normal
    /// velocity (walls with [`MeshWall::with_structure_dashpot`]) [W]: as the evaluation
    /// booked them, so that a driven wall's new velocities can re-price the last evaluation's
    /// forces over the step they move with.
    pub(crate) fn contact_power(&self) -> (f64, f64) {
        self.contact_loads().iter().fold((0.0, 0.0), |(p, d), c| {
            let vw = self.mesh.velocity_at(c.triangle, &c.barycentric);
            if self.structure_dashpot {
                let vn = c.normal.dot(&vw);
                (p - c.force.dot(&c.normal) * vn, d + c.damping * vn)
            } else {
                (p - c.force.dot(&vw), d)
            }
        })
    }

    /// Starts the contact log of an evaluation.
    pub(crate) fn clear_contact_log(&mut self) {
        if let Some(log) = &mut self.contact_log {
            log.clear();
        }
    }

    /// Logs a contact of `particle`, the force of the particle on the wall [N], the damping
    /// part of the normal force on the particle [N] and the contact's dashpot coefficient
    /// [kg/s], if the wall logs.
    #[inline]
    pub(crate) fn log_contact(
        &mut self,
        contact: &MeshContact,
        force: V3,
        particle: u32,
        (damping, dashpot, stiffness): (f64, f64, f64),
    ) {
        if let Some(log) = &mut self.contact_log {
            log.push(ContactLoad {
                triangle: contact.triangle,
                barycentric: contact.barycentric,
                force,
                particle,
                normal: contact.normal,
                damping,
                dashpot,
                stiffness,
            });
        }
    }

    /// Moves the vertices to `positions` [m] with `velocities` [m/s] (a surface driven from
    /// outside, such as a finite-element plate; the motion must be [`MeshMotion::Static`]) and
    /// books the largest vertex displacement for the neighbour list. On error the wall is
    /// unchanged.
    pub(crate) fn drive(&mut self, positions: &[V3], velocities: &[V3]) -> Result<(), MeshError> {
        let moved = self
            .mesh
            .vertices()
            .iter()
            .zip(positions)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        if velocities.len() != positions.len() {
            return Err(MeshError::LengthMismatch {
                expected: positions.len(),
                got: velocities.len(),
            });
        }
        self.mesh.set_vertex_positions(positions)?;
        self.mesh.set_vertex_velocities(velocities)?;
        self.driven_travel += moved;
        self.driven_speed = velocities.iter().map(|v| v.norm()).fold(0.0, f64::max);
        Ok(())
    }

    /// Largest vertex speed set by the last [`Simulation::drive_mesh_wall`](crate::Simulation::drive_mesh_wall) [m/s] (0 for other walls).
    pub fn driven_speed(&self) -> f64 {
        self.driven_speed
    }

    /// Distance [m] the surface may have moved in the step of `dt` [s] just taken: the bound of
    /// its prescribed motion plus the vertex displacement by [`Simulation::drive_mesh_wall`](crate::Simulation::drive_mesh_wall) since the last
    /// call.
    pub(crate) fn take_travel(&mut self, dt: f64) -> f64 {
        self.max_surface_speed() * dt + std::mem::take(&mut self.driven_travel)
    }

    /// Appends the ledger, the contact log and the vertex state to a checkpoint section.
    pub(crate) fn save(&self, w: &mut StateWriter) {
        save_v3s(w, &self.triangle_impulse);
        w.f64s(&self.triangle_normal_impulse);
        save_v3s(w, &self.triangle_force);
        w.f64s(&self.triangle_normal_force);
        w.bool(self.contact_log.is_some());
        let log = self.contact_loads();
        w.len(log.len());
        for c in log {
            w.u32(c.triangle);
            c.barycentric.iter().for_each(|&b| w.f64(b));
            save_v3(w, &c.force);
            w.u32(c.particle);
            save_v3(w, &c.normal);
            w.f64(c.damping);
            w.f64(c.dashpot);
            w.f64(c.stiffness);
        }
        w.f64(self.driven_travel);
        w.f64(self.driven_speed);
        self.mesh.save_state(w);
    }

    /// Restores the state written by [`MeshWall::save`].
    pub(crate) fn restore(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        let n = self.mesh.triangle_count();
        self.triangle_impulse = restore_v3s_of(r, n, "triangle_impulse")?;
        self.triangle_normal_impulse = restore_f64s_of(r, n, "triangle_normal_impulse")?;
        self.triangle_force = restore_v3s_of(r, n, "triangle_force")?;
        self.triangle_normal_force = restore_f64s_of(r, n, "triangle_normal_force")?;
        if r.bool()? != self.contact_log.is_some() {
            return Err(r.error(format!("mesh wall {}: the contact log differs", self.name)));
        }
        let count = r.len(96)?;
        let mut log = Vec::with_capacity(count);
        for _ in 0..count {
            let triangle = r.u32()?;
            if triangle as usize >= n {
                return Err(r.error(format!("a contact on triangle {triangle} of {n}")));
            }
            let barycentric = [r.f64()?, r.f64()?, r.f64()?];
            let force = restore_v3(r)?;
            let particle = r.u32()?;
            let normal = restore_v3(r)?;
            let damping = r.f64()?;
            let dashpot = r.f64()?;
            let stiffness = r.f64()?;
            log.push(ContactLoad {
                triangle,
                barycentric,
                force,
                particle,
                normal,
                damping,
                dashpot,
                stiffness,
            });
        }
        if let Some(l) = &mut self.contact_log {
            *l = log;
        }
        self.driven_travel = r.f64()?;
        self.driven_speed = r.f64()?;
        self.mesh.restore_state(r)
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
        self.motion.angular_velocity()
    }

    /// Largest surface speed of the prescribed motion plus the surface velocity [m/s] (a driven
    /// wall's own speed is [`MeshWall::driven_speed`]).
    pub fn max_surface_speed(&self) -> f64 {
        self.motion.max_speed(self.mesh.vertices()) + self.mesh.surface_velocity().norm()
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
        if let Some(velocities) = self.motion.vertex_velocities(self.mesh.vertices()) {
            self.mesh
                .set_vertex_velocities(&velocities)
                .expect("one velocity per vertex");
        }
    }
}
