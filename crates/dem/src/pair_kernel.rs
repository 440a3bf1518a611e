//! The pair-force kernel of one slab of the neighbour list (see [`crate::neighbor`] for the
//! slab colouring that makes it deterministic).
//!
//! A contact's cost is dominated by the latency of its square roots and divisions, which
//! depend on each other (distance, normal, overlap, Hertz roots). The kernel therefore runs in
//! three stages over batches of up to [`BATCH`] listed pairs:
//! 1. gather, without branches, the pairs that are within reach or still hold a history;
//! 2. evaluate their distances, effective radii and masses and the normal model's roots back
//!    to back, where independent roots overlap in the pipeline;
//! 3. resolve the contact law and scatter the forces and torques, in list order.
use crate::contact::{
    CohesionModel, ContactEnergy, ContactHistory, ContactLaw, Kinematics, LawHistory, NormalModel,
    PairCoefficients, PairTable, RollingModel, TangentialModel, Trial,
};
use crate::integrator::{Accumulators, ParticleView};
use crate::materials::MaterialId;
use crate::particles::sphere_mass;
use crate::simulation::Deepest;
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Listed pairs per batch.
pub(crate) const BATCH: usize = 64;

/// The pairs of one batch in structure-of-arrays form.
struct Batch<Roots> {
    len: usize,
    i: [u32; BATCH],
    j: [u32; BATCH],
    /// Index of the pair's history in the slab's history slice.
    slot: [u32; BATCH],
    /// x_i − x_j [m].
    separation: [V3; BATCH],
    /// |x_i − x_j|² [m²].
    dist2: [f64; BATCH],
    /// r_i, r_j [m], the mass coefficients (4/3)πρ of i and j [kg/m³] (not written for a
    /// uniform material; stage 2 forms the masses, over all lanes at once) and the pair's Y*
    /// [Pa].
    r_i: [f64; BATCH],
    r_j: [f64; BATCH],
    mass_coefficient_i: [f64; BATCH],
    mass_coefficient_j: [f64; BATCH],
    youngs_eff: [f64; BATCH],
    /// Stage 2: overlap δ [m], 1/|x_i − x_j| [1/m], R* [m], m* [kg] and the roots.
    overlap: [f64; BATCH],
    inverse_distance: [f64; BATCH],
    r_eff: [f64; BATCH],
    m_eff: [f64; BATCH],
    roots: [Roots; BATCH],
    /// Stage 3a: the branch-free start of the law.
    trial: [Trial; BATCH],
}

/// What one slab writes: its pair histories, the accumulators of its particles and the next
/// slab's, its energies [J] and its deepest contact.
struct SlabOutput<'a, H> {
    history: &'a mut [H],
    acc: Accumulators<'a>,
    energy: ContactEnergy,
    deepest: Option<Deepest>,
}

/// The material data the kernel reads for a pair: with `UNIFORM`, those of the one material
/// of every particle, looked up once per slab; else each particle's.
struct PairMaterials<'a, const UNIFORM: bool> {
    pairs: &'a PairTable,
    /// Mass coefficient (4/3)πρ by material [kg/m³].
    mass_coefficient: &'a [f64],
    material: &'a [MaterialId],
    uniform_pair: &'a PairCoefficients,
    uniform_mass_coefficient: f64,
}

impl<'a, const UNIFORM: bool> PairMaterials<'a, UNIFORM> {
    /// The material data of `pairs` and of the particles `p`, with `uniform` the material of
    /// every particle if `UNIFORM`.
    fn new(pairs: &'a PairTable, p: &ParticleView<'a>, uniform: u16) -> Self {
        PairMaterials {
            pairs,
            mass_coefficient: p.mass_coefficient,
            material: p.material,
            uniform_pair: pairs.get(uniform, uniform),
            uniform_mass_coefficient: p.mass_coefficient[uniform as usize],
        }
    }

    /// Mass coefficient of particle `k` [kg/m³].
    #[inline(always)]
    fn mass_coefficient(&self, k: usize) -> f64 {
        if UNIFORM {
            self.uniform_mass_coefficient
        } else {
            self.mass_coefficient[self.material[k].0 as usize]
        }
    }

    /// Coefficients of the pair (i, j).
    #[inline(always)]
    fn pair(&self, i: usize, j: usize) -> &PairCoefficients {
        if UNIFORM {
            self.uniform_pair
        } else {
            self.pairs.get(self.material[i].0, self.material[j].0)
        }
    }
}

/// Everything a slab needs that is shared by all slabs of a step.
pub(crate) struct PairContext<'a, N, T, C, R> {
    /// The contact law.
    pub law: &'a ContactLaw<N, T, C, R>,
    /// Pair coefficients by material pair.
    pub pairs: &'a PairTable,
    /// Row starts of the half list.
    pub row_start: &'a [u32],
    /// History starts of the rows: row i's first `history_start[i + 1] − history_start[i]`
    /// pairs are scanned (see [`crate::neighbor::NeighborList::history_start`]).
    pub history_start: &'a [u32],
    /// Partners of the half list.
    pub partner: &'a [u32],
    /// Step Δt [s].
    pub dt: f64,
    /// Step by which histories advance [s] (zero: do not advance).
    pub dt_history: f64,
    /// Largest distance a contact can close within half a step [m].
    pub reach: f64,
    /// The material of every particle, if they share one (the kernel then looks up no
    /// material of a pair).
    pub uniform_material: Option<u16>,
}

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel>
    PairContext<'_, N, T, C, R>
{
    /// Number of scanned pairs whose first particle lies in `rows`.
    pub(crate) fn pairs_of(&self, rows: std::ops::Range<usize>) -> usize {
        (self.history_start[rows.end] - self.history_start[rows.start]) as usize
    }

    /// Forces of the pairs whose first particle lies in `rows`, read from `p` (positions
    /// and velocities predicted at the end of the step; it holds the slab and the next), into
    /// the accumulators `acc` (which start at particle `p.offset`); `history` starts at the
    /// first pair of the slab. Returns the slab's contact energies and its deepest contact.
    pub(crate) fn slab(
        &self,
        p: &ParticleView,
        rows: std::ops::Range<usize>,
        history: &mut [LawHistory<T, R>],
        acc: Accumulators<'_>,
    ) -> (ContactEnergy, Option<Deepest>) {
        if rows.is_empty() {
            // no particle, and perhaps no material to look up
            return (ContactEnergy::default(), None);
        }
        match self.uniform_material {
            Some(m) => {
                let materials = PairMaterials::<true>::new(self.pairs, p, m);
                self.slab_with(p, rows, history, acc, &materials)
            }
            None => {
                let materials = PairMaterials::<false>::new(self.pairs, p, 0);
                self.slab_with(p, rows, history, acc, &materials)
            }
        }
    }

    /// [`PairContext::slab`], with the particles' `materials`.
    #[inline(always)]
    fn slab_with<const UNIFORM: bool>(
        &self,
        p: &ParticleView,
        rows: std::ops::Range<usize>,
        history: &mut [LawHistory<T, R>],
        acc: Accumulators<'_>,
        materials: &PairMaterials<'_, UNIFORM>,
    ) -> (ContactEnergy, Option<Deepest>) {
        let p = &p.cut();
        let n = p.position.len();
        let hist_base = self.history_start[rows.start] as usize;
        let off = p.offset;
        let reach = self.reach;
        let mut batch = Batch {
            len: 0,
            i: [0; BATCH],
            j: [0; BATCH],
            slot: [0; BATCH],
            separation: [V3::zeros(); BATCH],
            dist2: [0.0; BATCH],
            r_i: [0.0; BATCH],
            r_j: [0.0; BATCH],
            mass_coefficient_i: [0.0; BATCH],
            mass_coefficient_j: [0.0; BATCH],
            youngs_eff: [0.0; BATCH],
            overlap: [0.0; BATCH],
            inverse_distance: [0.0; BATCH],
            r_eff: [0.0; BATCH],
            m_eff: [0.0; BATCH],
            roots: [N::Roots::default(); BATCH],
            trial: [Trial::default(); BATCH],
        };
        let ledger_len = if T::LEDGER { n } else { 0 };
        let mut out = SlabOutput {
            history,
            acc: Accumulators {
                force: &mut acc.force[..n],
                torque: &mut acc.torque[..n],
                ledger: &mut acc.ledger[..ledger_len],
            },
            energy: ContactEnergy::default(),
            deepest: None,
        };
        for gi in rows {
            let i = gi - off;
            let (xi, ri, ci) = (p.position[i], p.radius[i], materials.mass_coefficient(i));
            let slots = self.history_start[gi] as usize..self.history_start[gi + 1] as usize;
            let first = self.row_start[gi] as usize;
            for (kp, h) in (first..).zip(slots) {
                let j = self.partner[kp] as usize - off;
                let slot = h - hist_base;
                let d = xi - p.position[j];
                let dist2 = d.norm_squared();
                let rj = p.radius[j];
                let cut = ri + rj + reach;
                // within reach, or a history to forget; `|` keeps it free of branches
                let keep = (dist2 < cut * cut) | !out.history[slot].is_empty();
                // the batch is flushed when full: the mask only tells the compiler so
                let l = batch.len & (BATCH - 1);
                batch.i[l] = i as u32;
                batch.j[l] = j as u32;
                batch.slot[l] = slot as u32;
                batch.separation[l] = d;
                batch.dist2[l] = dist2;
                batch.r_i[l] = ri;
                batch.r_j[l] = rj;
                if !UNIFORM {
                    batch.mass_coefficient_i[l] = ci;
                    batch.mass_coefficient_j[l] = materials.mass_coefficient(j);
                }
                batch.youngs_eff[l] = materials.pair(i, j).youngs_eff;
                batch.len += keep as usize;
                if batch.len == BATCH {
                    self.flush(&mut batch, p, &mut out, materials);
                }
            }
        }
        self.flush(&mut batch, p, &mut out, materials);
        (out.energy, out.deepest)
    }

    /// The kinematics of gathered pair `l` after stage 2, from the predicted velocities of `p`.
    #[inline(always)]
    fn kinematics(b: &Batch<N::Roots>, p: &ParticleView, l: usize) -> Kinematics {
        let (i, j) = (b.i[l] as usize, b.j[l] as usize);
        let (ri, rj) = (p.radius[i], p.radius[j]);
        let overlap = b.overlap[l];
        let normal = b.separation[l] * b.inverse_distance[l];
        let (li, lj) = lever_arms(ri, rj, overlap);
        let (wi, wj) = (p.angular_velocity[i], p.angular_velocity[j]);
        Kinematics {
            overlap,
            normal,
            relative_velocity: p.velocity[i] - p.velocity[j] - (li * wi + lj * wj).cross(&normal),
            relative_spin: wi - wj,
            r_i: ri,
            r_j: Some(rj),
            r_eff: b.r_eff[l],
            m_eff: b.m_eff[l],
            rolling_inertia: if R::ACTIVE {
                // I + m R² = (7/5) m R² for a solid sphere
                let ai = 1.4 * ri * ri * p.mass(i);
                let aj = 1.4 * rj * rj * p.mass(j);
                ai * aj / (ai + aj)
            } else {
                0.0
            },
        }
    }

    /// Stages 2 and 3 on the gathered pairs, with the particles' `materials`; empties the
    /// batch.
    #[inline(always)]
    fn flush<const UNIFORM: bool>(
        &self,
        b: &mut Batch<N::Roots>,
        p: &ParticleView,
        sink: &mut SlabOutput<'_, LawHistory<T, R>>,
        materials: &PairMaterials<'_, UNIFORM>,
    ) {
        let n = b.len;
        // all lanes, so that the loop has a fixed length and vectorises (lanes past `n` hold
        // stale but finite data, or zeros)
        for l in 0..BATCH {
            let (ri, rj) = (b.r_i[l], b.r_j[l]);
            let (ci, cj) = if UNIFORM {
                let c = materials.uniform_mass_coefficient;
                (c, c)
            } else {
                (b.mass_coefficient_i[l], b.mass_coefficient_j[l])
            };
            let (mi, mj) = (sphere_mass(ci, ri), sphere_mass(cj, rj));
            let sum_m = mi + mj;
            let sum_r = ri + rj;
            let dist = b.dist2[l].sqrt();
            // one division for 1/|d|, R* = r_i r_j/(r_i + r_j) and m* = m_i m_j/(m_i + m_j):
            // the divider, not the adder, limits this loop
            let inv = 1.0 / (dist * sum_r * sum_m);
            b.overlap[l] = sum_r - dist;
            b.inverse_distance[l] = inv * (sum_r * sum_m);
            b.r_eff[l] = ri * rj * (inv * (dist * sum_m));
            b.m_eff[l] = mi * mj * (inv * (dist * sum_r));
            b.roots[l] =
                self.law
                    .normal
                    .roots(b.youngs_eff[l], b.overlap[l], b.r_eff[l], b.m_eff[l]);
        }
        // stage 3a: the branch-free start of every pair's law (a loop of its own keeps the
        // registers of the law free)
        for l in 0..n {
            let kin = Self::kinematics(b, p, l);
            b.trial[l] = self
                .law
                .trial(&kin, &sink.history[b.slot[l] as usize], self.dt_history);
        }
        // stage 3b: the law and the scatter, in list order
        for l in 0..n {
            let (i, j) = (b.i[l] as usize, b.j[l] as usize);
            // recomputed rather than stored by stage 3a: what the law does not read (the
            // relative velocity, without rolling the spin) is dropped by the compiler
            let kin = Self::kinematics(b, p, l);
            let (ri, rj, overlap, normal) = (kin.r_i, p.radius[j], kin.overlap, kin.normal);
            let (li, lj) = lever_arms(ri, rj, overlap);
            let c = materials.pair(i, j);
            let h = &mut sink.history[b.slot[l] as usize];
            let Some(out) = self.law.resolve_trial(
                c,
                &kin,
                &b.roots[l],
                &b.trial[l],
                h,
                self.dt,
                self.dt_history,
            ) else {
                continue;
            };
            let f = out.normal * normal + out.tangential;
            let acc = &mut sink.acc;
            acc.force[i] += f;
            acc.force[j] -= f;
            if T::ACTIVE {
                let arm = normal.cross(&out.tangential);
                acc.torque[i] -= li * arm;
                acc.torque[j] -= lj * arm;
            }
            if R::ACTIVE {
                acc.torque[i] += out.rolling_torque;
                acc.torque[j] -= out.rolling_torque;
            }
            if T::LEDGER {
                sink.energy += out.energy;
                let parts = self.law.ledger_parts(&out);
                acc.ledger[i].add(&normal, &parts);
                acc.ledger[j].add(&-normal, &parts.on_partner());
            }
            let r_min = ri.min(rj);
            if Deepest::deeper_than(sink.deepest, overlap + self.reach, r_min) {
                sink.deepest = Some(Deepest::new(
                    p.offset + i,
                    Some(p.offset + j),
                    overlap,
                    self.reach,
                    r_min,
                ));
            }
        }
        b.len = 0;
    }
}

/// Lever arms l_i, l_j [m] from the centres of spheres of radii `ri`, `rj` [m] to their contact
/// point at `overlap` [m]: c_i = −l_i n, c_j = l_j n, so that the relative velocity and both
/// torques need one cross product each.
#[inline(always)]
fn lever_arms(ri: f64, rj: f64, overlap: f64) -> (f64, f64) {
    (ri - 0.5 * overlap, rj - 0.5 * overlap)
}
