//! The diagnosis of an unstable step: the particle, its contact, and the stiffest contact
//! mode against the stable step (see [`crate::blowup`]).
use super::{EngineImpl, V3};
use crate::blowup::{describe, Loaded, Modes, Partner, Share};
use crate::contact::{
    CohesionModel, ContactVelocity, NormalModel, PairCoefficients, RollingModel, TangentialModel,
};
use crate::diagnostics::hertz_time;
use crate::error::DemError;
use crate::simulation::Deepest;
use crate::time_step::hertz_impact_speed;

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> EngineImpl<N, T, C, R> {
    /// Books the deepest contact `d` of an evaluation and stops the run if it is deeper than
    /// [`crate::simulation::Limits::max_overlap`].
    pub(super) fn check_overlap(&mut self, d: Option<Deepest>) -> Result<(), DemError> {
        let Some(d) = d else {
            return Ok(());
        };
        self.last_deepest = Some(d);
        self.deepest_fraction = self.deepest_fraction.max(d.fraction);
        if d.fraction <= self.limits.max_overlap {
            return Ok(());
        }
        let (i, p) = (d.i, &self.particles);
        // (Y* [Pa], R* [m], m* [kg], normal approach speed [m/s]) of the contact
        let (r_min, coefficients, partner) = match d.j {
            Some(j) => {
                let n = (p.position[i] - p.position[j]).normalize();
                let coefficients = (
                    self.pairs.get(p.material[i].0, p.material[j].0).youngs_eff,
                    p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]),
                    p.mass(i) * p.mass(j) / (p.mass(i) + p.mass(j)),
                    (p.velocity[j] - p.velocity[i]).dot(&n),
                );
                let r_min = p.radius[i].min(p.radius[j]);
                (r_min, Some(coefficients), format!("particle {}", p.id[j]))
            }
            None => {
                let wall = self.deepest_wall(i);
                let coefficients = wall
                    .as_ref()
                    .map(|(_, y, n)| (*y, p.radius[i], p.mass(i), p.velocity[i].dot(n)));
                let name = wall.map_or("a wall".into(), |(name, ..)| format!("wall `{name}`"));
                (p.radius[i], coefficients, name)
            }
        };
        // the Hertz contact of the impact that reaches this overlap: its speed at first touch
        // from the approach speed and the elastic energy stored,
        // ½ m* v² = ½ m* v_n² + (8/15) Y* √R* δ^{5/2}
        let contact_time = coefficients.map_or(String::new(), |(y, r_eff, m_eff, v_n)| {
            let stored = hertz_impact_speed(m_eff, r_eff, y, d.overlap.max(0.0));
            let v = (v_n * v_n + stored * stored).sqrt();
            let t_c = hertz_time(m_eff, r_eff, y, v);
            format!(
                "; the Hertz contact time of that impact (at {v:.4e} m/s) is t_c = {t_c:.4e} s, \
                 {:.1} steps of {:e} s",
                t_c / self.dt,
                self.dt
            )
        });
        let reason = format!(
            "its contact with {partner} {} {:.4e} m; with the step's reach {:.4e} m that \
             is {:.4} of the smaller radius {r_min:.4e} m, beyond limits.max_overlap = {}{contact_time}",
            if d.overlap > 0.0 { "overlaps" } else { "is open by" },
            d.overlap.abs(),
            self.reach,
            d.fraction,
            self.limits.max_overlap
        );
        Err(self.unstable(i, d.j, d.overlap, &reason))
    }

    /// The plane, cylinder or mesh wall that particle `i` overlaps the most: its scene name,
    /// the effective Young's modulus Y* [Pa] of the contact and its normal (into the wall).
    fn deepest_wall(&self, i: usize) -> Option<(String, f64, V3)> {
        let (x, r, reach) = (
            &self.particles.position[i],
            self.particles.radius[i],
            self.reach,
        );
        let material = self.particles.material[i].0 as usize;
        let planes = self.walls.walls.iter().enumerate().map(|(w, wall)| {
            let y = self.wall_coeffs[w][material].youngs_eff;
            let (distance, normal) = wall.shape.distance(x);
            (r - distance, &wall.name, y, -normal)
        });
        let (mut candidates, mut contacts) = (Vec::new(), Vec::new());
        let meshes: Vec<_> = self
            .walls
            .meshes
            .iter()
            .enumerate()
            .filter_map(|(w, wall)| {
                wall.mesh
                    .sphere_contacts(x, r, reach, &mut candidates, &mut contacts);
                let deepest = contacts
                    .iter()
                    .max_by(|a, b| a.overlap.total_cmp(&b.overlap))?;
                let y = self.mesh_coeffs[w][material].youngs_eff;
                Some((deepest.overlap, &wall.name, y, -deepest.normal))
            })
            .collect();
        planes
            .chain(meshes)
            .filter(|c| c.0 + reach > 0.0)
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, name, y, n)| (name.clone(), y, n))
    }

    pub(super) fn unstable(
        &self,
        i: usize,
        j: Option<usize>,
        overlap: f64,
        reason: &str,
    ) -> DemError {
        let contact = match j {
            Some(j) => format!(
                "with particle {} at overlap {overlap:e} m",
                self.particles.id[j]
            ),
            None if overlap > 0.0 => format!("with a wall at overlap {overlap:e} m"),
            None => match self.deepest_pair(i) {
                Some((j, d)) => format!(
                    "deepest with particle {} at overlap {d:e} m",
                    self.particles.id[j]
                ),
                None => "none".into(),
            },
        };
        let loaded = self.most_loaded();
        let rayleigh = format!("Rayleigh time {:e} s", self.critical_dt);
        let bound = match &loaded {
            None => format!("no contacts bound the step; {rayleigh}"),
            Some(l) => {
                let p = &self.particles;
                let partner = match &l.partner {
                    Partner::Particle(j) => format!("particle {}", p.id[*j]),
                    Partner::Wall(name) => format!("wall `{name}`"),
                };
                let mode = if l.tangential_mode {
                    "tangential–rotational"
                } else {
                    "normal"
                };
                let of = format!(
                    "particle {} ({} contacts, the stiffest with {partner} at overlap {:e} m): \
                     its {mode} mode, ω = {:e} rad/s at damping ratio {:.3}, is stable for \
                     ω Δt < {:.3} ({}, physics.md §6b)",
                    p.id[l.particle],
                    l.contacts,
                    l.overlap,
                    l.omega,
                    l.zeta,
                    l.limit,
                    describe(self.velocity())
                );
                if self.dt > l.stable_dt {
                    format!(
                        "the step {:e} s exceeds the stable step {:e} s of {of}; {rayleigh}",
                        self.dt, l.stable_dt
                    )
                } else {
                    format!(
                        "no contact bound is crossed: the smallest stable step, {:e} s, is that \
                         of {of}; {rayleigh}",
                        l.stable_dt
                    )
                }
            }
        };
        DemError::Unstable {
            step: self.step,
            particle: self.particles.id[i],
            contact,
            reason: reason.into(),
            critical_dt: loaded.map_or(self.critical_dt, |l| l.stable_dt),
            bound,
        }
    }

    /// The particle whose contacts, at the current overlaps, bound the step the most (see
    /// [`crate::blowup`]), for a diagnosis: one pass over the pairs and walls.
    fn most_loaded(&self) -> Option<Loaded> {
        let (p, l) = (&self.particles, &self.list);
        let n = p.len();
        let mut modes = vec![Modes::default(); n];
        // one contact's share, from the law's own stiffnesses and dampings at overlap δ
        let share = |c: &PairCoefficients, overlap: f64, r_eff: f64, m_eff: f64, weight: f64| {
            let normal = &self.law.normal;
            let at = |d: f64, u: f64| {
                let roots = normal.roots(c.youngs_eff, d, r_eff, m_eff);
                normal.response(c, &roots, d, u, r_eff, m_eff, 0.0)
            };
            let (still, approaching) = (at(overlap, 0.0)?, at(overlap, 1.0)?);
            // the tangent dF_e/dδ (Hertz: 3/2 of the secant k_n), by a central difference
            const H: f64 = 1e-6;
            let (above, below) = (at(overlap * (1.0 + H), 0.0)?, at(overlap * (1.0 - H), 0.0)?);
            let tangent = (above.elastic_force - below.elastic_force) / (2.0 * H * overlap);
            let tangential = if T::ACTIVE {
                (still.tangential_stiffness, still.tangential_damping)
            } else {
                (0.0, 0.0)
            };
            Some(Share {
                normal: (tangent, approaching.force - still.force),
                tangential,
                weight,
                overlap,
            })
        };
        for a in 0..l.row_start.len().saturating_sub(1) {
            for k in l.row_start[a] as usize..l.row_start[a + 1] as usize {
                let b = l.partner[k] as usize;
                let overlap = p.radius[a] + p.radius[b] - (p.position[a] - p.position[b]).norm();
                // open, or not finite
                if overlap.is_nan() || overlap <= 0.0 {
                    continue;
                }
                let c = self.pairs.get(p.material[a].0, p.material[b].0);
                let (ma, mb) = (p.mass(a), p.mass(b));
                let r_eff = p.radius[a] * p.radius[b] / (p.radius[a] + p.radius[b]);
                let m_eff = ma * mb / (ma + mb);
                let cross = 1.0 / (ma * mb).sqrt();
                for (i, j, m) in [(a, b, ma), (b, a, mb)] {
                    if let Some(s) = share(c, overlap, r_eff, m_eff, 1.0 / m + cross) {
                        modes[i].add(s, Partner::Particle(j));
                    }
                }
            }
        }
        let mut scratch = (Vec::new(), Vec::new());
        for i in 0..n {
            let (x, r, m) = (&p.position[i], p.radius[i], p.mass(i));
            let material = p.material[i].0 as usize;
            for (w, wall) in self.walls.walls.iter().enumerate() {
                let overlap = r - wall.shape.distance(x).0;
                let c = &self.wall_coeffs[w][material];
                if let Some(s) = share(c, overlap, r, m, 1.0 / m).filter(|_| overlap > 0.0) {
                    modes[i].add(s, Partner::Wall(wall.name.clone()));
                }
            }
            for (w, wall) in self.walls.meshes.iter().enumerate() {
                let (candidates, contacts) = &mut scratch;
                wall.mesh.sphere_contacts(x, r, 0.0, candidates, contacts);
                let c = &self.mesh_coeffs[w][material];
                for contact in contacts.iter().filter(|c| c.overlap > 0.0) {
                    if let Some(s) = share(c, contact.overlap, r, m, 1.0 / m) {
                        modes[i].add(s, Partner::Wall(wall.name.clone()));
                    }
                }
            }
        }
        modes
            .iter()
            .enumerate()
            .filter_map(|(i, m)| m.bound(i, self.velocity()))
            .min_by(|a, b| a.stable_dt.total_cmp(&b.stable_dt))
    }

    /// The contact velocities in force, whose bound a diagnosis quotes.
    fn velocity(&self) -> ContactVelocity {
        if self.predict {
            ContactVelocity::Predicted
        } else {
            ContactVelocity::Lagged
        }
    }

    /// The listed partner of particle `i` with the largest overlap [m] (for diagnoses).
    fn deepest_pair(&self, i: usize) -> Option<(usize, f64)> {
        let (l, p) = (&self.list, &self.particles);
        let overlap =
            |a: usize, b: usize| p.radius[a] + p.radius[b] - (p.position[a] - p.position[b]).norm();
        (0..l.row_start.len().saturating_sub(1))
            .flat_map(|a| {
                (l.row_start[a] as usize..l.row_start[a + 1] as usize)
                    .map(move |k| (a, l.partner[k] as usize))
            })
            .filter_map(|(a, b)| match (a == i, b == i) {
                (true, _) => Some((b, overlap(a, b))),
                (_, true) => Some((a, overlap(a, b))),
                _ => None,
            })
            .max_by(|x, y| x.1.total_cmp(&y.1))
    }
}
