//! The particle update of the velocity-Verlet integrator (see [`crate::simulation`]), on one
//! range of particles: the correction of a step fused with the drift of the next, so that the
//! pipeline can update each slab of particles as soon as its forces are complete, while its
//! data are still in cache.
use crate::materials::MaterialId;
use crate::particles::Particles;
use nalgebra::Vector3;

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
    /// Inverse masses [1/kg].
    pub inverse_mass: &'a [f64],
    /// Materials.
    pub material: &'a [MaterialId],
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
            inverse_mass: &self.inverse_mass[..n],
            material: &self.material[..n],
        }
    }

    /// The particles `range` of a view of all particles (offset 0).
    pub fn range(&self, range: std::ops::Range<usize>) -> Self {
        debug_assert_eq!(self.offset, 0);
        ParticleView {
            offset: range.start,
            position: &self.position[range.clone()],
            velocity: &self.velocity[range.clone()],
            angular_velocity: &self.angular_velocity[range.clone()],
            radius: &self.radius[range.clone()],
            inverse_mass: &self.inverse_mass[range.clone()],
            material: &self.material[range],
        }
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
    predictor_force: &'a mut [[f32; 3]],
    predictor_torque: &'a mut [[f32; 3]],
    radius: &'a [f64],
    inverse_mass: &'a [f64],
    material: &'a [MaterialId],
    build_position: &'a [[f32; 3]],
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
    /// particle count).
    pub fn split(
        p: &'a mut Particles,
        build_position: &'a [[f32; 3]],
        cuts: &[usize],
    ) -> Vec<ParticleRange<'a>> {
        let mut position = split_mut(&mut p.position[..], cuts).into_iter();
        let mut velocity = split_mut(&mut p.velocity[..], cuts).into_iter();
        let mut angular_velocity = split_mut(&mut p.angular_velocity[..], cuts).into_iter();
        let mut force = split_mut(&mut p.force[..], cuts).into_iter();
        let mut torque = split_mut(&mut p.torque[..], cuts).into_iter();
        let mut predictor_force = split_mut(&mut p.predictor_force[..], cuts).into_iter();
        let mut predictor_torque = split_mut(&mut p.predictor_torque[..], cuts).into_iter();
        let mut radius = split(&p.radius, cuts);
        let mut inverse_mass = split(&p.inverse_mass, cuts);
        let mut material = split(&p.material, cuts);
        let mut build = split(build_position, cuts);
        cuts.windows(2)
            .map(|w| ParticleRange {
                offset: w[0],
                position: position.next().unwrap_or_default(),
                velocity: velocity.next().unwrap_or_default(),
                angular_velocity: angular_velocity.next().unwrap_or_default(),
                force: force.next().unwrap_or_default(),
                torque: torque.next().unwrap_or_default(),
                predictor_force: predictor_force.next().unwrap_or_default(),
                predictor_torque: predictor_torque.next().unwrap_or_default(),
                radius: radius.next().unwrap_or_default(),
                inverse_mass: inverse_mass.next().unwrap_or_default(),
                material: material.next().unwrap_or_default(),
                build_position: build.next().unwrap_or_default(),
            })
            .collect()
    }

    /// All particles of `p` as one range.
    pub fn all(p: &'a mut Particles, build_position: &'a [[f32; 3]]) -> ParticleRange<'a> {
        let n = p.len();
        let mut one = Self::split(p, build_position, &[0, n]);
        one.pop().expect("two cuts make one range")
    }

    /// Read access to this range, and its accumulators.
    pub fn view_and_accumulators(&mut self) -> (ParticleView<'_>, &mut [V3], &mut [V3]) {
        (
            ParticleView {
                offset: self.offset,
                position: self.position,
                velocity: self.velocity,
                angular_velocity: self.angular_velocity,
                radius: self.radius,
                inverse_mass: self.inverse_mass,
                material: self.material,
            },
            self.force,
            self.torque,
        )
    }

    /// Applies `update` to every particle of the range. Returns the first particle (global
    /// index) whose corrected state is not finite, the largest squared predicted speed
    /// [m²/s²] and the largest displacement from the (single-precision) build positions [m].
    pub fn integrate(&mut self, u: &Update) -> (Option<usize>, f64, f64) {
        let (dt, h, g) = (u.dt, 0.5 * u.dt, u.gravity);
        let mut bad = None;
        let (mut v2_max, mut d2_max) = (0.0f64, 0.0f64);
        // plain comparisons: `f64::max` also orders NaN, which costs a blend per call in this
        // loop (a NaN state is caught by `bad`)
        let larger = |a: f64, b: f64| if b > a { b } else { a };
        for k in 0..self.position.len() {
            let im = self.inverse_mass[k];
            let r = self.radius[k];
            // one division gives the mass m = 1/im and 1/r²: the angular factor
            // 1/I = 2.5 im / r² for a solid sphere
            let inv = 1.0 / (im * r * r);
            let mass = inv * r * r;
            let angular = 2.5 * im * (inv * im);
            // work on copies and store once: updating through the references and reading back
            // stalls on store forwarding
            let (mut v, mut w) = (self.velocity[k], self.angular_velocity[k]);
            let (mut f, mut t) = (self.force[k], self.torque[k]);
            if u.correct {
                // v holds v½ + Δt/2 a₃₂ (a₃₂ from the predictor force, the very value added):
                // v ← v½ + Δt/2 a_new
                f += g * mass;
                let (pf, pt) = (
                    widen(&self.predictor_force[k]),
                    widen(&self.predictor_torque[k]),
                );
                v += h * im * (f - pf);
                w += h * angular * (t - pt);
                // a NaN or infinity in any component makes the sum non-finite
                if bad.is_none() && !(v.sum() + w.sum()).is_finite() {
                    bad = Some(self.offset + k);
                }
            }
            if u.drift {
                // the half step in full precision (it alone moves the particle, so that
                // momentum is exact), the prediction with the rounded force
                let (pf, pt) = (narrow(&f), narrow(&t));
                let v_half = v + h * im * f;
                let x = self.position[k] + dt * v_half;
                v = v_half + h * im * widen(&pf);
                w += h * angular * (t + widen(&pt));
                self.predictor_force[k] = pf;
                self.predictor_torque[k] = pt;
                (f, t) = (V3::zeros(), V3::zeros());
                self.position[k] = x;
                v2_max = larger(v2_max, v.norm_squared());
                let x0 = &self.build_position[k];
                let d = x - widen(x0);
                d2_max = larger(d2_max, d.norm_squared());
            }
            self.velocity[k] = v;
            self.angular_velocity[k] = w;
            self.force[k] = f;
            self.torque[k] = t;
        }
        (bad, v2_max, d2_max.sqrt())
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

/// Combines the results of [`ParticleRange::integrate`] on two ranges, the earlier first:
/// its non-finite particle, the larger squared speed and displacement.
pub(crate) fn merge_ranges(
    a: (Option<usize>, f64, f64),
    b: (Option<usize>, f64, f64),
) -> (Option<usize>, f64, f64) {
    (a.0.or(b.0), a.1.max(b.1), a.2.max(b.2))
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
}
