//! A coupling's state in a checkpoint: the DEM's, the plate's (integrator, modal
//! coordinates or static displacement), the interval's impulses and counters, the wall's
//! trajectory and the support ledger.
use super::{Coupling, Structure, V3};
use tephra_dem::checkpoint::{CheckpointError, StateReader, StateWriter};
use tephra_fem::solver::TimeIntegrator;

/// Appends 3-vectors \[any unit\].
fn save_v3s(w: &mut StateWriter, xs: &[V3]) {
    let flat: Vec<[f64; 3]> = xs.iter().map(|&x| x.into()).collect();
    w.vec3s(&flat);
}

/// Reads 3-vectors written by [`save_v3s`] into `xs`, whose length they must have.
fn restore_v3s(r: &mut StateReader, xs: &mut [V3], what: &str) -> Result<(), CheckpointError> {
    let saved = r.vec3s()?;
    if saved.len() != xs.len() {
        return Err(r.error(format!(
            "{what}: {} entries, the plate has {}",
            saved.len(),
            xs.len()
        )));
    }
    xs.iter_mut().zip(saved).for_each(|(x, s)| *x = V3::from(s));
    Ok(())
}

/// Reads `f64` values into `xs`, whose length they must have.
fn restore_f64s(r: &mut StateReader, xs: &mut [f64], what: &str) -> Result<(), CheckpointError> {
    let saved = r.f64s()?;
    if saved.len() != xs.len() {
        return Err(r.error(format!(
            "{what}: {} entries, the plate has {}",
            saved.len(),
            xs.len()
        )));
    }
    xs.copy_from_slice(&saved);
    Ok(())
}

impl Coupling {
    /// Appends the complete state of the coupled step to a checkpoint section: the DEM's
    /// ([`tephra_dem::simulation::Simulation::save_state`]), the plate's, the sub-step
    /// counter, the pending and booked impulses, the wall's last two surface states and the
    /// support ledger.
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
            self.impulse_to_structure,
            self.support_reaction,
            self.support_impulse,
        ] {
            save_v3s(w, &[v]);
        }
        w.f64s(&self.last_load);
        match &self.structure {
            Structure::Rigid => {}
            Structure::Explicit(cd) => cd.save_state(w),
            Structure::Implicit(nm) => nm.save_state(w),
            Structure::Modal(plate) => {
                w.f64s(&plate.q);
                w.f64s(&plate.qd);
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
        restore_v3s(r, &mut self.force, "nodal forces")?;
        restore_v3s(r, &mut self.interval_impulse, "interval impulse")?;
        restore_v3s(r, &mut self.nodal_impulse, "nodal impulse")?;
        restore_v3s(r, &mut self.previous, "previous surface state")?;
        restore_v3s(r, &mut self.current, "current surface state")?;
        for v in [
            &mut self.impulse_to_structure,
            &mut self.support_reaction,
            &mut self.support_impulse,
        ] {
            restore_v3s(r, std::slice::from_mut(v), "plate ledger")?;
        }
        restore_f64s(r, &mut self.last_load, "last load")?;
        match &mut self.structure {
            Structure::Rigid => Ok(()),
            Structure::Explicit(cd) => cd.restore_state(r),
            Structure::Implicit(nm) => nm.restore_state(r),
            Structure::Modal(plate) => {
                restore_f64s(r, &mut plate.q, "modal coordinates")?;
                restore_f64s(r, &mut plate.qd, "modal velocities")
            }
            Structure::QuasiStatic(_, u) => restore_f64s(r, u, "static displacement"),
        }
    }
}
