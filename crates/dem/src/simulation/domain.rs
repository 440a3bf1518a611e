//! The domain the particles must stay in: a particle whose centre has left it is removed
//! (with its histories, by a rebuild), or stops the run when the scene asks.
use super::{EngineImpl, Left};
use crate::contact::{CohesionModel, NormalModel, RollingModel, TangentialModel};
use crate::error::DemError;
use rayon::prelude::*;

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> EngineImpl<N, T, C, R> {
    /// Removes the particles outside the domain (at the positions of the step about to be
    /// evaluated), books them in `left` in id order, or, with `fail_on_leaving`, returns the
    /// error naming the one of lowest id. A non-finite position is not outside: the blow-up
    /// diagnosis names it.
    pub(super) fn remove_left(&mut self) -> Result<(), DemError> {
        let Some((lo, hi)) = self.limits.domain else {
            return Ok(());
        };
        let p = &self.particles;
        let outside =
            |i: usize| (0..3).any(|a| p.position[i][a] < lo[a] || p.position[i][a] > hi[a]);
        if !(0..p.len()).into_par_iter().any(outside) {
            return Ok(());
        }
        let mut leaving: Vec<usize> = (0..p.len()).filter(|&i| outside(i)).collect();
        leaving.sort_by_key(|&i| p.id[i]);
        if self.limits.fail_on_leaving {
            let i = leaving[0];
            return Err(DemError::LeftDomain {
                step: self.step,
                particle: p.id[i],
                position: p.position[i].into(),
                velocity: p.velocity[i].into(),
                min: lo.into(),
                max: hi.into(),
            });
        }
        let g = self.gravity;
        self.left.extend(leaving.iter().map(|&i| {
            let m = p.mass(i);
            let kinetic = 0.5 * m * p.velocity[i].norm_squared()
                + 0.5 * p.inertia(i) * p.angular_velocity[i].norm_squared();
            Left {
                id: p.id[i],
                step: self.step,
                position: p.position[i],
                velocity: p.velocity[i],
                energy: kinetic - m * g.dot(&p.position[i]),
            }
        }));
        let mut keep = vec![true; p.len()];
        for &i in &leaving {
            keep[i] = false;
        }
        self.rebuild_keeping(Some(&keep));
        self.uniform_material = super::uniform_material(&self.particles);
        Ok(())
    }
}
