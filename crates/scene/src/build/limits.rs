//! The `limits:` and `domain:` sections: what stops a run besides a non-finite state
//! (issue 25 item 6, docs/scene.md).
use super::{v3, Builder};
use crate::error::SceneError;
use crate::schema::{LimitsDto, SceneDto};
use tephra_dem::prelude::*;
use tephra_dem::simulation::Limits;

impl Builder<'_> {
    /// The limits of `dto`: `limits.max_overlap` in (0, 1) (default
    /// [`tephra_dem::simulation::OVERLAP_LIMIT`]), a `domain` whose `min` lies below its
    /// `max` on every axis and holds every initial particle.
    pub(crate) fn limits(
        &self,
        dto: &SceneDto,
        particles: &Particles,
    ) -> Result<Limits, SceneError> {
        let defaults = Limits::default();
        let LimitsDto {
            max_overlap,
            fail_on_leaving,
        } = dto.limits.clone().unwrap_or_default();
        let max_overlap = max_overlap.map_or(defaults.max_overlap, |m| m.0);
        if max_overlap >= 1.0 {
            return Err(self.error(
                "limits",
                0,
                "max_overlap",
                "limits.max_overlap".into(),
                format!("must lie below 1 (a fraction of the smaller radius), got {max_overlap}"),
            ));
        }
        let domain = match &dto.domain {
            None => None,
            Some(d) => {
                let (lo, hi) = (v3(&d.min), v3(&d.max));
                if let Some(a) = (0..3).find(|&a| lo[a] >= hi[a]) {
                    return Err(self.error(
                        "domain",
                        0,
                        "max",
                        "domain.max".into(),
                        format!(
                            "must exceed domain.min on every axis: axis {} has min {} and max {}",
                            ["x", "y", "z"][a],
                            lo[a],
                            hi[a]
                        ),
                    ));
                }
                let outside = |x: &Vector3<f64>| (0..3).any(|a| x[a] < lo[a] || x[a] > hi[a]);
                if let Some(k) = particles.position.iter().position(outside) {
                    let x = particles.position[k];
                    return Err(self.error(
                        "domain",
                        0,
                        "min",
                        "domain".into(),
                        format!(
                            "initial particle {k} at [{}, {}, {}] m lies outside the domain",
                            x.x, x.y, x.z
                        ),
                    ));
                }
                Some((lo, hi))
            }
        };
        Ok(Limits {
            max_overlap,
            domain,
            fail_on_leaving: fail_on_leaving.unwrap_or(defaults.fail_on_leaving),
        })
    }
}
