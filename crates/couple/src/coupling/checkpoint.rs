//! A coupling's state in a checkpoint: the DEM's, the plate's (integrator, modal
//! coordinates or static displacement), the interval's impulses and counters, the wall's
//! trajectory and the support ledger.
use super::{Coupling, PlateContact, Structure};
use tephra_dem::checkpoint::{
    restore_f64s_of, restore_v3, restore_v3s_of, save_v3, save_v3s, CheckpointError, StateReader,
    StateWriter,
};
use tephra_fem::solver::TimeIntegrator;

impl Coupling {
    /// Appends the complete state of the coupled step to a checkpoint section: the DEM's
    /// ([`tephra_dem::simulation::Simulation::save_state`]), the plate's, the sub-step
    /// counter, the pending and booked impulses, the wall's last two surface states, the
    /// support ledger, the contact dashpots' dissipation and the interval's plate contacts.
    pub fn save_state(&self, w: &mut StateWriter) {
        self.sim.save_state(w);
        w.u32(self.in_interval);
        for v in [
            &self.force,
            &self.interval_impulse,
            &self.nodal_impulse,
            &self.previous,
            &self.current,
        ] {
            save_v3s(w, v);
        }
        for v in [
            &self.impulse_to_structure,
            &self.support_reaction,
            &self.support_impulse,
        ] {
            save_v3(w, v);
        }
        w.f64(self.contact_damping);
        w.len(self.plate_contacts.len());
        for c in &self.plate_contacts {
            w.u32(c.triangle);
            c.barycentric.iter().for_each(|&b| w.f64(b));
            w.u32(c.particle);
            w.u32(c.particle_id);
            save_v3(w, &c.normal);
            for x in [c.gamma, c.duration, c.stiffness, c.theta, c.weight] {
                w.f64(x);
            }
        }
        match &self.structure {
            Structure::Rigid => {}
            Structure::Explicit(cd) => cd.save_state(w),
            Structure::Implicit(nm) => nm.save_state(w),
            Structure::Modal(plate) => {
                w.f64s(&plate.q);
                w.f64s(&plate.qd);
                w.f64(plate.dissipated);
            }
            Structure::QuasiStatic(_, u) => w.f64s(u),
        }
    }

    /// Restores the state written by [`Coupling::save_state`] into this coupling, built
    /// from the same scene: it then continues bitwise.
    pub fn restore_state(&mut self, r: &mut StateReader) -> Result<(), CheckpointError> {
        self.sim.restore_state(r)?;
        self.in_interval = r.u32()?;
        if self.in_interval >= self.every {
            return Err(r.error(format!(
                "step {} of a coupling interval of {}",
                self.in_interval, self.every
            )));
        }
        let nv = self.force.len();
        self.force = restore_v3s_of(r, nv, "nodal forces")?;
        self.interval_impulse = restore_v3s_of(r, nv, "interval impulse")?;
        self.nodal_impulse = restore_v3s_of(r, nv, "nodal impulse")?;
        self.previous = restore_v3s_of(r, nv, "previous surface state")?;
        self.current = restore_v3s_of(r, nv, "current surface state")?;
        for v in [
            &mut self.impulse_to_structure,
            &mut self.support_reaction,
            &mut self.support_impulse,
        ] {
            *v = restore_v3(r)?;
        }
        self.contact_damping = r.f64()?;
        let count = r.len(100)?;
        let triangles = self.surface.triangles().len();
        self.plate_contacts = Vec::with_capacity(count);
        for _ in 0..count {
            let triangle = r.u32()?;
            if triangle as usize >= triangles {
                return Err(r.error(format!("a contact on triangle {triangle} of {triangles}")));
            }
            self.plate_contacts.push(PlateContact {
                triangle,
                barycentric: [r.f64()?, r.f64()?, r.f64()?],
                particle: r.u32()?,
                particle_id: r.u32()?,
                normal: restore_v3(r)?,
                gamma: r.f64()?,
                duration: r.f64()?,
                stiffness: r.f64()?,
                theta: r.f64()?,
                weight: r.f64()?,
            });
        }
        match &mut self.structure {
            Structure::Rigid => Ok(()),
            Structure::Explicit(cd) => cd.restore_state(r),
            Structure::Implicit(nm) => nm.restore_state(r),
            Structure::Modal(plate) => {
                plate.q = restore_f64s_of(r, plate.q.len(), "modal coordinates")?;
                plate.qd = restore_f64s_of(r, plate.qd.len(), "modal velocities")?;
                plate.dissipated = r.f64()?;
                Ok(())
            }
            Structure::QuasiStatic(_, u) => {
                *u = restore_f64s_of(r, u.len(), "static displacement")?;
                Ok(())
            }
        }
    }
}
