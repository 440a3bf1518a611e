//! The particle update of the velocity-Verlet integrator (see [`crate::simulation`]), on one
//! range of particles: the correction of a step fused with the drift of the next, so that the
//! pipeline can update each slab of particles as soon as its forces are complete, while its
//! data are still in cache.
use crate::checkpoint::{CheckpointError, StateReader, StateWriter};
use crate::contact::{ContactEnergy, LedgerParts};
use crate::materials::MaterialId;
use crate::particles::{particle_mass, Particles};
use nalgebra::Vector3;

mod lease;
pub(crate) use lease::SlabLeases;

type V3 = Vector3<f64>;

/// Read access to the particles `offset..offset + len` (indexed by `index − offset`).
#[derive(Clone, Copy)]
pub(crate) struct ParticleView<'a> {
    /// Index of the first particle.
    pub offset: usize,
    /// Positions [m].
    pub position: &'a [V3],
    /// Velocities [m/s].
    pub velocity: &'a [V3],
    /// Angular velocities [rad/s].
    pub angular_velocity: &'a [V3],
    /// Radii [m].
    pub radius: &'a [f64],
    /// Materials.
    pub material: &'a [MaterialId],
    /// Mass coefficient (4/3)πρ of each material [kg/m³] (not cut to the range).
    pub mass_coefficient: &'a [f64],
}

impl<'a> ParticleView<'a> {
    /// The same view with every array cut to the length of `position`, so that after one
    /// bounds check on an index the compiler knows it valid for all of them.
    #[inline(always)]
    pub fn cut(&self) -> Self {
        let n = self.position.len();
        ParticleView {
            offset: self.offset,
            position: self.position,
            velocity: &self.velocity[..n],
            angular_velocity: &self.angular_velocity[..n],
            radius: &self.radius[..n],
            material: &self.material[..n],
            mass_coefficient: self.mass_coefficient,
        }
    }

    /// Mass [kg] of particle `k` of the view.
    #[inline(always)]
    pub fn mass(&self, k: usize) -> f64 {
        particle_mass(self.mass_coefficient, self.material[k], self.radius[k])
    }
}

/// The non-conservative parts of the contact forces on one particle in one evaluation, by
/// ledger category, in single precision (kept only with the energy ledger).
///
/// A contact books the work of its force with the velocities it was evaluated at, the
/// prediction v½ + Δt/2 a₃₂. Over its two half kicks a force F does the work Δt F · v_{n+1}
/// exactly, with the corrected velocity v_{n+1} = prediction + Δv; the correction books the
/// rest, Δt F · Δv, from these per-particle sums, so that the dissipated energies are the
/// work the integrator applies at any time step. The torques need no sum of their own: every
/// contact torque is the tangential force's or the rolling torque, both booked as friction.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LedgerForces {
    /// Normal damping force (with what a no-attraction clamp removes) [N].
    damping: [f32; 3],
    /// Cohesive force [N].
    cohesion: [f32; 3],
    /// Tangential force [N].
    friction: [f32; 3],
}

impl LedgerForces {
    /// Appends the forces of `all` to a checkpoint section.
    pub(crate) fn save_all(all: &[LedgerForces], w: &mut StateWriter) {
        for part in [
            |l: &LedgerForces| l.damping,
            |l: &LedgerForces| l.cohesion,
            |l: &LedgerForces| l.friction,
        ] {
            w.f32x3s(&all.iter().map(part).collect::<Vec<_>>());
        }
    }

    /// Reads forces written by [`LedgerForces::save_all`], which must be `n`.
    pub(crate) fn restore_all(
        r: &mut StateReader,
        n: usize,
    ) -> Result<Vec<LedgerForces>, CheckpointError> {
        let (damping, cohesion, friction) = (r.f32x3s()?, r.f32x3s()?, r.f32x3s()?);
        if [damping.len(), cohesion.len(), friction.len()]
            .iter()
            .any(|&l| l != n && l != 0)
            || damping.len() != cohesion.len()
            || damping.len() != friction.len()
        {
            return Err(r.error("the ledger forces differ in length from the particles"));
        }
        Ok((0..damping.len())
            .map(|k| LedgerForces {
                damping: damping[k],
                cohesion: cohesion[k],
                friction: friction[k],
            })
            .collect())
    }

    /// Adds one contact's `parts` on this particle, whose contact normal (toward the particle)
    /// is `normal`.
    #[inline(always)]
    pub fn add(&mut self, normal: &V3, parts: &LedgerParts) {
        for k in 0..3 {
            self.damping[k] += (parts.damping * normal[k]) as f32;
        }
        if let Some(c) = parts.cohesion {
            for k in 0..3 {
                self.cohesion[k] -= (c * normal[k]) as f32;
            }
        }
        if let Some(force) = parts.tangential {
            for k in 0..3 {
                self.friction[k] += force[k] as f32;
            }
        }
    }

    /// Energies [J] of the work these forces and the contact torque `torque` [N m] do
    /// through the velocity change `dv` [m/s] and spin change `dw` [rad/s] over a step `dt`
    /// [s], signed as the ledger books them (dissipated, and the change of the cohesion
    /// potential).
    #[inline(always)]
    pub(crate) fn correction(&self, torque: &V3, dv: &V3, dw: &V3, dt: f64) -> ContactEnergy {
        ContactEnergy {
            elastic: 0.0,
            damping: -dt * widen(&self.damping).dot(dv),
            friction: -dt * (widen(&self.friction).dot(dv) + torque.dot(dw)),
            cohesion: -dt * widen(&self.cohesion).dot(dv),
        }
    }
}

/// The accumulators of an evaluation on a range of particles: force [N], torque [N m] and,
/// with the energy ledger, the [`LedgerForces`] (empty without).
pub(crate) struct Accumulators<'a> {
    /// Force on each particle [N].
    pub force: &'a mut [V3],
    /// Torque on each particle [N m].
    pub torque: &'a mut [V3],
    /// Ledger forces of each particle (empty without the ledger).
    pub ledger: &'a mut [LedgerForces],
}

/// What [`ParticleRange::integrate`] found on a range.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct RangeOutcome {
    /// First particle (global index) whose corrected state is not finite.
    pub unstable: Option<usize>,
    /// Largest squared predicted speed [m²/s²].
    pub speed2: f64,
    /// Largest displacement from the (single-precision) reference positions of the neighbour
    /// list [m].
    pub displacement: f64,
    /// The ledger's share of the correction (see [`LedgerForces`]) [J].
    pub work: ContactEnergy,
}

impl RangeOutcome {
    /// Combines the outcomes of two ranges, this one the earlier: its non-finite particle,
    /// the larger speed and displacement, the summed work.
    pub fn merge(mut self, later: RangeOutcome) -> RangeOutcome {
        self.unstable = self.unstable.or(later.unstable);
        self.speed2 = self.speed2.max(later.speed2);
        self.displacement = self.displacement.max(later.displacement);
        self.work += later.work;
        self
    }
}

/// Mutable access to the particles `offset..offset + len`; their forces and torques are
/// the accumulators of the evaluation.
pub(crate) struct ParticleRange<'a> {
    offset: usize,
    position: &'a mut [V3],
    velocity: &'a mut [V3],
    angular_velocity: &'a mut [V3],
    force: &'a mut [V3],
    torque: &'a mut [V3],
    ledger: &'a mut [LedgerForces],
    predictor_force: &'a mut [[f32; 3]],
    predictor_torque: &'a mut [[f32; 3]],
    radius: &'a [f64],
    material: &'a [MaterialId],
    mass_coefficient: &'a [f64],
    reference_position: &'a [[f32; 3]],
}

/// Splits `s` (covering `cuts[0]..cuts[last]`) at the interior cuts.
pub(crate) fn split_mut<'a, X>(mut s: &'a mut [X], cuts: &[usize]) -> Vec<&'a mut [X]> {
    let mut out = Vec::with_capacity(cuts.len().saturating_sub(1));
    for w in cuts.windows(2) {
        let (a, b) = s.split_at_mut(w[1] - w[0]);
        out.push(a);
        s = b;
    }
    out
}

/// [`split_mut`], or empty pieces if `s` is empty (an array that is not kept).
fn split_optional<'a, X>(s: &'a mut [X], cuts: &[usize]) -> Vec<&'a mut [X]> {
    if s.is_empty() {
        cuts.windows(2).map(|_| Default::default()).collect()
    } else {
        split_mut(s, cuts)
    }
}

/// Splits `s` (covering `cuts[0]..cuts[last]`) at the interior cuts.
fn split<'a, X>(s: &'a [X], cuts: &[usize]) -> std::vec::IntoIter<&'a [X]> {
    let base = cuts[0];
    cuts.windows(2)
        .map(|w| &s[w[0] - base..w[1] - base])
        .collect::<Vec<_>>()
        .into_iter()
}

impl<'a> ParticleRange<'a> {
    /// The ranges `cuts[k]..cuts[k + 1]` of all particle arrays (`cuts[0] = 0`, last cut =
    /// particle count) and of the `ledger` forces (empty: not kept).
    pub fn split(
        p: &'a mut Particles,
        reference_position: &'a [[f32; 3]],
        ledger: &'a mut [LedgerForces],
        cuts: &[usize],
    ) -> Vec<ParticleRange<'a>> {
        let mut position = split_mut(&mut p.position[..], cuts).into_iter();
        let mut velocity = split_mut(&mut p.velocity[..], cuts).into_iter();
        let mut angular_velocity = split_mut(&mut p.angular_velocity[..], cuts).into_iter();
        let mut force = split_mut(&mut p.force[..], cuts).into_iter();
        let mut torque = split_mut(&mut p.torque[..], cuts).into_iter();
        let mut ledger = split_optional(ledger, cuts).into_iter();
        let mut predictor_force = split_mut(&mut p.predictor_force[..], cuts).into_iter();
        let mut predictor_torque = split_mut(&mut p.predictor_torque[..], cuts).into_iter();
        let mut radius = split(&p.radius, cuts);
        let mut material = split(&p.material, cuts);
        let mut reference = split(reference_position, cuts);
        cuts.windows(2)
            .map(|w| ParticleRange {
                offset: w[0],
                position: position.next().unwrap_or_default(),
                velocity: velocity.next().unwrap_or_default(),
                angular_velocity: angular_velocity.next().unwrap_or_default(),
                force: force.next().unwrap_or_default(),
                torque: torque.next().unwrap_or_default(),
                ledger: ledger.next().unwrap_or_default(),
                predictor_force: predictor_force.next().unwrap_or_default(),
                predictor_torque: predictor_torque.next().unwrap_or_default(),
                radius: radius.next().unwrap_or_default(),
                material: material.next().unwrap_or_default(),
                mass_coefficient: &p.mass_coefficient,
                reference_position: reference.next().unwrap_or_default(),
            })
            .collect()
    }

    /// All particles of `p` (and the `ledger` forces) as one range.
    pub fn all(
        p: &'a mut Particles,
        reference_position: &'a [[f32; 3]],
        ledger: &'a mut [LedgerForces],
    ) -> ParticleRange<'a> {
        let n = p.len();
        let mut one = Self::split(p, reference_position, ledger, &[0, n]);
        one.pop().expect("two cuts make one range")
    }

    /// Read access to this range, and its accumulators.
    pub fn view_and_accumulators(&mut self) -> (ParticleView<'_>, Accumulators<'_>) {
        (
            ParticleView {
                offset: self.offset,
                position: self.position,
                velocity: self.velocity,
                angular_velocity: self.angular_velocity,
                radius: self.radius,
                material: self.material,
                mass_coefficient: self.mass_coefficient,
            },
            Accumulators {
                force: self.force,
                torque: self.torque,
                ledger: self.ledger,
            },
        )
    }

    /// Applies `update` to every particle of the range, books the ledger's share of the
    /// correction and empties the ledger forces.
    pub fn integrate(&mut self, u: &Update) -> RangeOutcome {
        // the fused step gets loops of its own, with the choices as constants, so that the
        // per-particle body has no branch on them
        match (u.correct, u.drift, !self.ledger.is_empty()) {
            (true, true, false) => self.integrate_with(u, true, true, false),
            (true, true, true) => self.integrate_with(u, true, true, true),
            (c, d, ledger) => self.integrate_with(u, c, d, ledger),
        }
    }

    /// The loop of [`ParticleRange::integrate`] (inlined, so that literal choices are
    /// constants in it).
    #[inline(always)]
    fn integrate_with(
        &mut self,
        u: &Update,
        correct: bool,
        drift: bool,
        ledger: bool,
    ) -> RangeOutcome {
        let (dt, h, g) = (u.dt, 0.5 * u.dt, u.gravity);
        let mut bad = None;
        let mut work = ContactEnergy::default();
        let (mut v2_max, mut d2_max) = (0.0f64, 0.0f64);
        // plain comparisons: `f64::max` also orders NaN, which costs a blend per call in this
        // loop (a NaN state is caught by `bad`)
        let larger = |a: f64, b: f64| if b > a { b } else { a };
        for k in 0..self.position.len() {
            let r = self.radius[k];
            let mass = particle_mass(self.mass_coefficient, self.material[k], r);
            // one division gives 1/m and the angular factor 1/I = 2.5/(m r²) of a solid sphere
            let inv = 1.0 / (mass * r * r);
            let im = inv * r * r;
            let angular = 2.5 * inv;
            // work on copies and store once: updating through the references and reading back
            // stalls on store forwarding
            let (mut v, mut w) = (self.velocity[k], self.angular_velocity[k]);
            let (mut f, mut t) = (self.force[k], self.torque[k]);
            if correct {
                // v holds v½ + Δt/2 a₃₂ (a₃₂ from the predictor force, the very value added):
                // v ← v½ + Δt/2 a_new
                f += g * mass;
                let (pf, pt) = (
                    widen(&self.predictor_force[k]),
                    widen(&self.predictor_torque[k]),
                );
                let (dv, dw) = (h * im * (f - pf), h * angular * (t - pt));
                v += dv;
                w += dw;
                if ledger {
                    work += self.ledger[k].correction(&t, &dv, &dw, dt);
                }
                // a NaN or infinity in any component makes the sum non-finite
                if bad.is_none() && !(v.sum() + w.sum()).is_finite() {
                    bad = Some(self.offset + k);
                }
            }
            if drift {
                // the half step in full precision (it alone moves the particle, so that
                // momentum is exact), the prediction with the rounded force (none for
                // lagged contact velocities: the forces then see v½ and ω½)
                let (pf, pt) = if u.predict {
                    (narrow(&f), narrow(&t))
                } else {
                    ([0.0; 3], [0.0; 3])
                };
                let v_half = v + h * im * f;
                let x = self.position[k] + dt * v_half;
                v = v_half + h * im * widen(&pf);
                w += h * angular * (t + widen(&pt));
                self.predictor_force[k] = pf;
                self.predictor_torque[k] = pt;
                (f, t) = (V3::zeros(), V3::zeros());
                self.position[k] = x;
                v2_max = larger(v2_max, v.norm_squared());
                let x0 = &self.reference_position[k];
                let d = x - widen(x0);
                d2_max = larger(d2_max, d.norm_squared());
            }
            if ledger {
                self.ledger[k] = LedgerForces::default();
            }
            self.velocity[k] = v;
            self.angular_velocity[k] = w;
            self.force[k] = f;
            self.torque[k] = t;
        }
        RangeOutcome {
            unstable: bad,
            speed2: v2_max,
            displacement: d2_max.sqrt(),
            work,
        }
    }
}

/// A single-precision vector in double precision (exact).
#[inline(always)]
fn widen(x: &[f32; 3]) -> V3 {
    V3::new(x[0] as f64, x[1] as f64, x[2] as f64)
}

/// A vector rounded to single precision.
#[inline(always)]
fn narrow(x: &V3) -> [f32; 3] {
    [x.x as f32, x.y as f32, x.z as f32]
}

/// What [`ParticleRange::integrate`] does.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Update {
    /// Step Δt [s].
    pub dt: f64,
    /// Gravitational acceleration [m/s²].
    pub gravity: V3,
    /// Correct: v ← v + Δt/2 (a_new − a₃₂), with a₃₂ the acceleration the prediction added;
    /// ω likewise; F ← accumulated + gravity.
    pub correct: bool,
    /// Then drift and predict the next step: v½ = v + Δt/2 a, x ← x + Δt v½, v ← v½ + Δt/2 a₃₂
    /// (a rounded to single precision); F, τ ← 0 (the accumulators of the next evaluation).
    pub drift: bool,
    /// Whether the drift predicts (v½ + Δt/2 a₃₂) or leaves v½, with a₃₂ = 0 (lagged contact
    /// velocities, [`crate::contact::ContactVelocity::Lagged`]).
    pub predict: bool,
}
