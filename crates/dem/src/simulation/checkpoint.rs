//! The engine's state in a checkpoint: everything a step changes, so that a restored engine
//! continues bitwise as the one that was saved. The neighbour list is saved rather than
//! rebuilt: a rebuild re-sorts the particles and restarts the skin's displacement budget, so
//! a resumed run would sum the contacts in another order and rebuild at other steps.
use super::wall_contacts::{MeshSlot, MAX_MESH_CONTACTS};
use super::{uniform_material, EngineImpl};
use crate::checkpoint::{restore_v3, save_v3, CheckpointError, StateReader, StateWriter};
use crate::contact::{
    CohesionModel, ContactHistory, LawHistory, NormalModel, RollingModel, TangentialModel,
};
use crate::integrator::LedgerForces;
use crate::neighbor::NeighborList;
use crate::particles::Particles;

/// Appends contact histories: their count, then each one's bits.
fn save_histories<H: ContactHistory>(w: &mut StateWriter, h: &[H]) {
    w.len(h.len());
    h.iter().for_each(|h| h.save(w));
}

/// Reads contact histories written by [`save_histories`].
fn restore_histories<H: ContactHistory>(r: &mut StateReader) -> Result<Vec<H>, CheckpointError> {
    let n = r.len(std::mem::size_of::<H>())?;
    (0..n).map(|_| H::restore(r)).collect()
}

/// Reads `u32` indices that must all be below `bound` (`what` names them).
fn restore_indices(
    r: &mut StateReader,
    bound: usize,
    what: &str,
) -> Result<Vec<u32>, CheckpointError> {
    let xs = r.u32s()?;
    if let Some(x) = xs.iter().find(|&&x| x as usize > bound) {
        return Err(r.error(format!("{what}: index {x} beyond {bound}")));
    }
    Ok(xs)
}

impl<H: ContactHistory> NeighborList<H> {
    /// Appends the list, its histories and reference positions to a checkpoint section.
    fn save(&self, w: &mut StateWriter) {
        w.f64(self.skin);
        w.u32s(&self.row_start);
        w.u32s(&self.partner);
        w.u32s(&self.history_start);
        w.f64(self.near_skin);
        w.bool(self.near_only);
        save_histories(w, &self.history);
        w.u32s(&self.slab_start);
        w.f32x3s(&self.reference_position);
        w.f64(self.reference_rounding);
        w.f64(self.displacement_before);
        w.u64(self.builds);
    }

    /// Reads a list written by [`NeighborList::save`] over `n` particles.
    fn restore(r: &mut StateReader, n: usize) -> Result<Self, CheckpointError> {
        let skin = r.f64()?;
        let row_start = restore_indices(r, u32::MAX as usize, "row_start")?;
        let partner = restore_indices(r, n, "partner")?;
        let history_start = restore_indices(r, u32::MAX as usize, "history_start")?;
        let (near_skin, near_only) = (r.f64()?, r.bool()?);
        let history = restore_histories(r)?;
        let slab_start = restore_indices(r, n, "slab_start")?;
        let reference_position = r.f32x3s()?;
        let consistent = row_start.last().map_or(0, |&e| e as usize) == partner.len()
            && history_start.last().map_or(0, |&e| e as usize) == history.len()
            && row_start.len() == history_start.len()
            && row_start.len() <= n + 1;
        if !consistent {
            return Err(r.error("the neighbour list's rows do not match its pairs"));
        }
        Ok(NeighborList {
            skin,
            row_start,
            partner,
            history_start,
            near_skin,
            near_only,
            history,
            slab_start,
            reference_position,
            reference_rounding: r.f64()?,
            displacement_before: r.f64()?,
            builds: r.u64()?,
        })
    }
}

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> EngineImpl<N, T, C, R> {
    /// Appends everything a step changes to a checkpoint section.
    pub(super) fn save_state(&self, w: &mut StateWriter) {
        self.particles.save(w);
        self.walls.save(w);
        self.list.save(w);
        w.len(self.wall_candidates.len());
        for c in &self.wall_candidates {
            w.u32s(&c.particle);
            save_histories(w, &c.history);
        }
        w.len(self.mesh_candidates.len());
        for c in &self.mesh_candidates {
            w.u32s(&c.particle);
            w.len(c.slots.len());
            for slot in c.slots.iter().flatten() {
                save_v3(w, &slot.normal);
                slot.history.save(w);
            }
        }
        LedgerForces::save_all(&self.ledger_forces, w);
        self.colour_cost.iter().for_each(|c| w.f64s(c));
        for x in [
            self.wall_travel,
            self.time,
            self.elastic,
            self.dissipated_damping,
            self.dissipated_friction,
            self.cohesion_potential,
            self.wall_work,
            self.wall_power,
            self.mesh_power,
            self.dashpot_power,
            self.mesh_dashpot_power,
            self.reach,
            self.wall_speed,
            self.critical_dt,
        ] {
            w.f64(x);
        }
        w.u64(self.step);
    }

    /// Restores the state written by [`EngineImpl::save_state`] into this engine, built from
    /// the same scene.
    pub(super) fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        let particles = Particles::restore(r, self.materials.len())?;
        let n = particles.len();
        self.walls.restore(r)?;
        let list = NeighborList::restore(r, n)?;
        r.len_eq(1, self.wall_candidates.len(), "wall candidates")?;
        for c in &mut self.wall_candidates {
            c.particle = restore_indices(r, n, "wall candidates")?;
            c.history = restore_histories(r)?;
            if c.history.len() != c.particle.len() {
                return Err(r.error("a wall's candidates and histories differ in length"));
            }
        }
        r.len_eq(1, self.mesh_candidates.len(), "mesh candidates")?;
        for (c, scratch) in self.mesh_candidates.iter_mut().zip(&mut self.mesh_scratch) {
            c.particle = restore_indices(r, n, "mesh candidates")?;
            r.len_eq(1, c.particle.len(), "mesh contact slots")?;
            c.slots = (0..c.particle.len())
                .map(|_| {
                    let mut slots = [MeshSlot::<LawHistory<T, R>>::default(); MAX_MESH_CONTACTS];
                    for slot in &mut slots {
                        slot.normal = restore_v3(r)?;
                        slot.history = ContactHistory::restore(r)?;
                    }
                    Ok(slots)
                })
                .collect::<Result<_, CheckpointError>>()?;
            scratch.clear();
            scratch.resize(c.particle.len(), [None; MAX_MESH_CONTACTS]);
        }
        self.ledger_forces = LedgerForces::restore_all(r, n)?;
        for c in &mut self.colour_cost {
            *c = r.f64s()?;
        }
        for x in [
            &mut self.wall_travel,
            &mut self.time,
            &mut self.elastic,
            &mut self.dissipated_damping,
            &mut self.dissipated_friction,
            &mut self.cohesion_potential,
            &mut self.wall_work,
            &mut self.wall_power,
            &mut self.mesh_power,
            &mut self.dashpot_power,
            &mut self.mesh_dashpot_power,
            &mut self.reach,
            &mut self.wall_speed,
            &mut self.critical_dt,
        ] {
            *x = r.f64()?;
        }
        self.step = r.u64()?;
        self.uniform_material = uniform_material(&particles);
        self.particles = particles;
        self.list = list;
        Ok(())
    }
}
