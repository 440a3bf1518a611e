//! The particle store: spheres in structure-of-arrays.
use crate::checkpoint::{
    restore_f64s_of, restore_v3s_of, save_v3s, CheckpointError, StateReader, StateWriter,
};
use crate::materials::{MaterialId, MaterialTable};
use nalgebra::Vector3;

/// Spheres in structure-of-arrays. Index order changes when the neighbour search sorts the
/// particles spatially; `id` is the stable identity used for output.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Stable particle id.
    pub id: Vec<u32>,
    /// Centre position x [m].
    pub position: Vec<Vector3<f64>>,
    /// Velocity v [m/s] (during the force evaluation: the velocity predicted at the new time).
    pub velocity: Vec<Vector3<f64>>,
    /// Angular velocity ω [rad/s].
    pub angular_velocity: Vec<Vector3<f64>>,
    /// Total force of the last evaluation, gravity included [N] (during an evaluation: the
    /// contact force accumulated so far).
    pub force: Vec<Vector3<f64>>,
    /// Total torque of the last evaluation [N m] (during an evaluation: accumulated so far).
    pub torque: Vec<Vector3<f64>>,
    /// The force of the last evaluation in single precision [N]: during an evaluation
    /// `velocity` is the half-step velocity plus Δt/2 × this / m, the velocity predicted at
    /// the new time (rounding it costs that prediction, not the half step, any precision).
    pub predictor_force: Vec<[f32; 3]>,
    /// The torque of the last evaluation in single precision [N m] (see `predictor_force`).
    pub predictor_torque: Vec<[f32; 3]>,
    /// Radius R [m].
    pub radius: Vec<f64>,
    /// Material of the particle.
    pub material: Vec<MaterialId>,
    /// Mass per cubed radius, (4/3)πρ, of each material of the table the particles were
    /// pushed with [kg/m³]: the masses follow from the radii (see [`particle_mass`]).
    pub mass_coefficient: Vec<f64>,
}

/// Mass coefficient c = (4/3)πρ [kg/m³] of a material of density `density` ρ [kg/m³]: a sphere
/// of radius R has the mass c R³ ([`sphere_mass`]).
pub fn mass_coefficient(density: f64) -> f64 {
    density * 4.0 / 3.0 * std::f64::consts::PI
}

/// Mass m = c R³ [kg] of a sphere of radius `radius` R [m] and mass coefficient
/// `coefficient` c = (4/3)πρ [kg/m³]; the one expression for every particle mass.
#[inline(always)]
pub fn sphere_mass(coefficient: f64, radius: f64) -> f64 {
    coefficient * (radius * radius * radius)
}

/// Mass [kg] of a sphere of `material` and radius `radius` [m], from the mass coefficients
/// (4/3)πρ by material [kg/m³].
#[inline(always)]
pub fn particle_mass(mass_coefficient: &[f64], material: MaterialId, radius: f64) -> f64 {
    sphere_mass(mass_coefficient[material.0 as usize], radius)
}

impl Particles {
    /// An empty store with room for `n` particles in every array (so that filling it leaves
    /// no spare capacity to release).
    pub fn with_capacity(n: usize) -> Self {
        Particles {
            id: Vec::with_capacity(n),
            position: Vec::with_capacity(n),
            velocity: Vec::with_capacity(n),
            angular_velocity: Vec::with_capacity(n),
            force: Vec::with_capacity(n),
            torque: Vec::with_capacity(n),
            predictor_force: Vec::with_capacity(n),
            predictor_torque: Vec::with_capacity(n),
            radius: Vec::with_capacity(n),
            material: Vec::with_capacity(n),
            mass_coefficient: Vec::new(),
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Adds a sphere at `position` [m] with `velocity` [m/s], `radius` [m] and material, with
    /// mass from the material's density; returns its id.
    pub fn push(
        &mut self,
        position: Vector3<f64>,
        velocity: Vector3<f64>,
        radius: f64,
        material: MaterialId,
        materials: &MaterialTable,
    ) -> u32 {
        if self.mass_coefficient.len() != materials.len() {
            self.set_mass_coefficients(materials);
        }
        let id = self.id.len() as u32;
        self.id.push(id);
        self.position.push(position);
        self.velocity.push(velocity);
        self.angular_velocity.push(Vector3::zeros());
        self.force.push(Vector3::zeros());
        self.torque.push(Vector3::zeros());
        self.predictor_force.push([0.0; 3]);
        self.predictor_torque.push([0.0; 3]);
        self.radius.push(radius);
        self.material.push(material);
        id
    }

    /// Takes the mass coefficients (4/3)πρ from the densities of `materials`.
    pub fn set_mass_coefficients(&mut self, materials: &MaterialTable) {
        self.mass_coefficient = (0..materials.len())
            .map(|m| mass_coefficient(materials.material(MaterialId(m as u16)).density))
            .collect();
    }

    /// Mass m [kg] of particle `i`.
    #[inline]
    pub fn mass(&self, i: usize) -> f64 {
        particle_mass(&self.mass_coefficient, self.material[i], self.radius[i])
    }

    /// Moment of inertia of a solid sphere, (2/5) m R² [kg m²], of particle `i`.
    #[inline]
    pub fn inertia(&self, i: usize) -> f64 {
        0.4 * self.mass(i) * self.radius[i] * self.radius[i]
    }

    /// Reorders every array so that new index k holds old index `order[k]`.
    pub fn permute(&mut self, order: &[u32]) {
        // in place, cycle by cycle, so that a rebuild allocates no copy of the particle data
        let mut done = vec![false; order.len()];
        for start in 0..order.len() {
            if done[start] {
                continue;
            }
            // new[k] = old[order[k]]: walk k → order[k] until the cycle closes
            let mut k = start;
            loop {
                done[k] = true;
                let next = order[k] as usize;
                if next == start {
                    break;
                }
                self.swap(k, next);
                k = next;
            }
        }
    }

    /// Swaps particles `a` and `b` in every array.
    fn swap(&mut self, a: usize, b: usize) {
        self.id.swap(a, b);
        self.position.swap(a, b);
        self.velocity.swap(a, b);
        self.angular_velocity.swap(a, b);
        self.force.swap(a, b);
        self.torque.swap(a, b);
        self.predictor_force.swap(a, b);
        self.predictor_torque.swap(a, b);
        self.radius.swap(a, b);
        self.material.swap(a, b);
    }

    /// Keeps the first `n` particles of every array.
    pub fn truncate(&mut self, n: usize) {
        self.id.truncate(n);
        self.position.truncate(n);
        self.velocity.truncate(n);
        self.angular_velocity.truncate(n);
        self.force.truncate(n);
        self.torque.truncate(n);
        self.predictor_force.truncate(n);
        self.predictor_torque.truncate(n);
        self.radius.truncate(n);
        self.material.truncate(n);
    }

    /// Releases spare capacity of every array.
    pub fn shrink_to_fit(&mut self) {
        self.id.shrink_to_fit();
        self.position.shrink_to_fit();
        self.velocity.shrink_to_fit();
        self.angular_velocity.shrink_to_fit();
        self.force.shrink_to_fit();
        self.torque.shrink_to_fit();
        self.predictor_force.shrink_to_fit();
        self.predictor_torque.shrink_to_fit();
        self.radius.shrink_to_fit();
        self.material.shrink_to_fit();
    }

    /// Index of each id: `index_of_id()[id] = current index`.
    pub fn index_of_id(&self) -> Vec<u32> {
        let mut inv = vec![0u32; self.len()];
        for (k, &id) in self.id.iter().enumerate() {
            inv[id as usize] = k as u32;
        }
        inv
    }

    /// Appends every array, in index order, to a checkpoint section.
    pub fn save(&self, w: &mut StateWriter) {
        w.u32s(&self.id);
        for v in [
            &self.position,
            &self.velocity,
            &self.angular_velocity,
            &self.force,
            &self.torque,
        ] {
            save_v3s(w, v);
        }
        w.f32x3s(&self.predictor_force);
        w.f32x3s(&self.predictor_torque);
        w.f64s(&self.radius);
        let material: Vec<u32> = self.material.iter().map(|m| u32::from(m.0)).collect();
        w.u32s(&material);
        w.f64s(&self.mass_coefficient);
    }

    /// Reads the particles written by [`Particles::save`]; an error if the arrays differ in
    /// length or a material is not among the `materials` table's.
    pub fn restore(r: &mut StateReader, materials: usize) -> Result<Self, CheckpointError> {
        let id = r.u32s()?;
        let n = id.len();
        let mut v3 = |what| restore_v3s_of(r, n, what);
        let (position, velocity, angular_velocity, force, torque) = (
            v3("position")?,
            v3("velocity")?,
            v3("angular_velocity")?,
            v3("force")?,
            v3("torque")?,
        );
        let (predictor_force, predictor_torque) = (r.f32x3s()?, r.f32x3s()?);
        let radius = restore_f64s_of(r, n, "radius")?;
        let material = r.u32s()?;
        let mass_coefficient = restore_f64s_of(r, materials, "mass_coefficient")?;
        if predictor_force.len() != n || predictor_torque.len() != n || material.len() != n {
            return Err(r.error("the particle arrays differ in length"));
        }
        if let Some(m) = material.iter().find(|&&m| m as usize >= materials) {
            return Err(r.error(format!("material {m}, the scene has {materials}")));
        }
        Ok(Particles {
            id,
            position,
            velocity,
            angular_velocity,
            force,
            torque,
            predictor_force,
            predictor_torque,
            radius,
            material: material.iter().map(|&m| MaterialId(m as u16)).collect(),
            mass_coefficient,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::Material;

    /// The in-place permutation gives new index k the particle at old index `order[k]`, for
    /// a permutation with a fixed point, a 2-cycle and a 3-cycle.
    #[test]
    fn permute_moves_every_array() {
        let mat = MaterialTable::new(vec![Material::new(1e7, 0.3, 2500.0).unwrap()]);
        let mut p = Particles::default();
        for k in 0..6 {
            let x = Vector3::new(k as f64, 0.0, 0.0);
            p.push(x, -x, 1.0 + k as f64, MaterialId(0), &mat);
        }
        let order = [0u32, 2, 1, 4, 5, 3];
        p.permute(&order);
        for (k, &o) in order.iter().enumerate() {
            assert_eq!(p.id[k], o);
            assert_eq!(p.position[k].x, o as f64);
            assert_eq!(p.velocity[k].x, -(o as f64));
            assert_eq!(p.radius[k], 1.0 + o as f64);
        }
    }
}
