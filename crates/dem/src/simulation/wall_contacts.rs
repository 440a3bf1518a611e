//! Wall contacts of an evaluation: plane and cylinder walls per particle range (run by the
//! second pair colour), mesh walls between the colours, and the booking of the wall ledgers.
use super::{Deepest, EngineImpl, V3};
use crate::contact::{
    CohesionModel, ContactEnergy, ContactForce, ContactHistory, ContactLaw, Kinematics, LawHistory,
    NormalModel, PairCoefficients, RollingModel, TangentialModel,
};
use crate::integrator::ParticleRange;
use crate::neighbor::WallCandidates;
use crate::walls::mesh::MeshContact;
use crate::walls::Wall;
use rayon::prelude::*;

/// What the wall contacts of one particle range gave: per wall the force on the wall and the
/// normal force [N, N]; energies [J], the power of the moving walls [W], the deepest contact.
#[derive(Debug, Clone, Default)]
pub(super) struct WallPartial {
    per_wall: Vec<(V3, f64)>,
    energy: ContactEnergy,
    power: f64,
    deepest: Option<Deepest>,
}

/// Most contacts one particle can have with one mesh in a step (a sphere in a corner of three
/// faces has three).
pub(super) const MAX_MESH_CONTACTS: usize = 4;

/// History slot of one particle–mesh contact, matched from step to step by its normal.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct MeshSlot<H> {
    pub(super) normal: V3,
    pub(super) history: H,
}

/// The contact slots of one particle against one mesh.
pub(super) type MeshSlots<H> = [MeshSlot<H>; MAX_MESH_CONTACTS];

/// Slots carried across a rebuild, by particle index before the rebuild's sort.
pub(super) type CarriedSlots<H> = Vec<(u32, MeshSlots<H>)>;

/// Candidate particles of one mesh wall and their contact slots.
#[derive(Debug, Clone, Default)]
pub(super) struct MeshCandidates<H> {
    pub(super) particle: Vec<u32>,
    pub(super) slots: Vec<MeshSlots<H>>,
}

/// One mesh contact's result: the contact, the law's result, force and torque on the
/// particle, the power of the moving wall [W], what the wall's structure takes of the
/// contact and the dissipation rate of the law's dashpot through the wall's normal
/// velocity [W] (see `with_structure_dashpot`).
#[derive(Debug, Clone, Copy)]
pub(super) struct MeshContactOut {
    contact: MeshContact,
    law: ContactForce,
    force: V3,
    torque: V3,
    power: f64,
    /// γ_n [kg/s] and tangent normal stiffness [N/m] for the structure behind the wall.
    structure: (f64, f64),
    dashpot_power: f64,
}

/// Two contact normals closer than this cosine (30°) continue the same contact history.
const SAME_CONTACT_COS: f64 = 0.866;

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> EngineImpl<N, T, C, R> {
    /// Books the wall forces of this evaluation, summed over the ranges in order, into the
    /// wall ledgers (impulses and the walls' work with the trapezoidal weights of the
    /// integrator).
    pub(super) fn commit_walls(
        &mut self,
        partials: &[WallPartial],
        dt_history: f64,
    ) -> (ContactEnergy, Option<Deepest>) {
        let h = 0.5 * self.dt;
        let mut energy = ContactEnergy::default();
        let mut deepest = None;
        for (w, wall) in self.walls.walls.iter_mut().enumerate() {
            let (mut wall_force, mut wall_normal) = (V3::zeros(), 0.0);
            for part in partials {
                wall_force += part.per_wall[w].0;
                wall_normal += part.per_wall[w].1;
            }
            if dt_history > 0.0 {
                wall.impulse += h * (wall.force + wall_force);
                wall.normal_impulse += h * (wall.normal_force + wall_normal);
            }
            wall.force = wall_force;
            wall.normal_force = wall_normal;
        }
        let mut power = std::mem::take(&mut self.mesh_power);
        for part in partials {
            energy += part.energy;
            power += part.power;
            deepest = Deepest::deeper(deepest, part.deepest);
        }
        let dashpot_power = std::mem::take(&mut self.mesh_dashpot_power);
        if dt_history > 0.0 {
            self.wall_work += h * (self.wall_power + power);
            self.dissipated_damping += h * (self.dashpot_power + dashpot_power);
        }
        self.wall_power = power;
        self.dashpot_power = dashpot_power;
        (energy, deepest)
    }

    pub(super) fn mesh_forces(&mut self, dt_history: f64) -> (ContactEnergy, Option<Deepest>) {
        let dt = self.dt;
        let reach = self.reach;
        let EngineImpl {
            law,
            mesh_coeffs,
            particles: p,
            walls,
            mesh_candidates,
            mesh_scratch,
            mesh_triangle_forces,
            mesh_power,
            mesh_dashpot_power,
            list,
            ledger_forces,
            ..
        } = self;
        let mut whole = ParticleRange::all(p, &list.reference_position, ledger_forces);
        let (p, acc) = whole.view_and_accumulators();
        let law = &*law;
        let mut energy = ContactEnergy::default();
        let mut deepest = None;
        for (m, wall) in walls.meshes.iter_mut().enumerate() {
            let wall_spin = wall.angular_velocity();
            let structure_dashpot = wall.structure_dashpot();
            let mesh = &wall.mesh;
            let coeffs = &mesh_coeffs[m];
            let cand = &mut mesh_candidates[m];
            cand.particle
                .par_iter()
                .zip(cand.slots.par_iter_mut())
                .zip(mesh_scratch[m].par_iter_mut())
                .with_min_len(64)
                .for_each_init(
                    || (Vec::new(), Vec::new()),
                    |(tri_scratch, contacts), ((&i, slots), out)| {
                        let i = i as usize;
                        let (x, r) = (p.position[i], p.radius[i]);
                        *out = [None; MAX_MESH_CONTACTS];
                        mesh.sphere_contacts(&x, r, reach, tri_scratch, contacts);
                        let old = *slots;
                        let mut taken = [false; MAX_MESH_CONTACTS];
                        *slots = Default::default();
                        let m_i = p.mass(i);
                        let c = &coeffs[p.material[i].0 as usize];
                        for (k, contact) in contacts.iter().take(MAX_MESH_CONTACTS).enumerate() {
                            // continue the history of the previous contact with a close normal
                            let mut history = Default::default();
                            if let Some(s) = (0..MAX_MESH_CONTACTS).find(|&s| {
                                !taken[s]
                                    && !old[s].history.is_empty()
                                    && old[s].normal.dot(&contact.normal) > SAME_CONTACT_COS
                            }) {
                                taken[s] = true;
                                history = old[s].history;
                            }
                            let n = contact.normal;
                            let ci = -(r - 0.5 * contact.overlap) * n;
                            let vw = mesh.velocity_at(contact.triangle, &contact.barycentric);
                            // a structure that integrates the dashpot's wall side takes the
                            // wall's velocity out of the law (docs/coupling.md, "The dashpot
                            // in the plate's step")
                            let vw_seen = if structure_dashpot { V3::zeros() } else { vw };
                            let kin = Kinematics {
                                overlap: contact.overlap,
                                normal: n,
                                relative_velocity: p.velocity[i] + p.angular_velocity[i].cross(&ci)
                                    - vw_seen,
                                relative_spin: p.angular_velocity[i] - wall_spin,
                                r_i: r,
                                r_j: None,
                                r_eff: r,
                                m_eff: m_i,
                                rolling_inertia: 1.4 * m_i * r * r,
                            };
                            let roots = law.roots(c, &kin);
                            if let Some(f) =
                                law.resolve(c, &kin, &roots, &mut history, dt, dt_history)
                            {
                                let force = f.normal * n + f.tangential;
                                // the dashpot of a closed contact that pushes (not one that
                                // the no-attraction clamp released)
                                let pushes = contact.overlap > 0.0 && f.normal + f.cohesion > 0.0;
                                let (dashpot, power, dashpot_power) = if structure_dashpot {
                                    // the wall's normal velocity does the work of the normal
                                    // force, and the law's dashpot dissipates along it too:
                                    // F_d n · (v_p − v_w), of which the law booked F_d n · v_p
                                    let vn = n.dot(&vw);
                                    let (gamma, stiffness) = if pushes {
                                        let normal = &law.normal;
                                        (
                                            normal.damping(c, &roots),
                                            normal.tangent_stiffness(c, &roots),
                                        )
                                    } else {
                                        (0.0, 0.0)
                                    };
                                    ((gamma, stiffness), f.normal * vn, f.damping * vn)
                                } else {
                                    let power = force.dot(&vw) + f.rolling_torque.dot(&wall_spin);
                                    ((0.0, 0.0), power, 0.0)
                                };
                                out[k] = Some(MeshContactOut {
                                    contact: *contact,
                                    law: f,
                                    force,
                                    torque: ci.cross(&f.tangential) + f.rolling_torque,
                                    power,
                                    structure: dashpot,
                                    dashpot_power,
                                });
                            }
                            slots[k] = MeshSlot { normal: n, history };
                        }
                    },
                );
            let (tri_force, tri_normal) = &mut mesh_triangle_forces[m];
            wall.clear_contact_log();
            for (k, outs) in mesh_scratch[m].iter().enumerate() {
                let i = cand.particle[k] as usize;
                for o in outs.iter().flatten() {
                    acc.force[i] += o.force;
                    acc.torque[i] += o.torque;
                    if T::LEDGER {
                        acc.ledger[i].add(&o.contact.normal, &law.ledger_parts(&o.law));
                        energy += o.law.energy;
                        *mesh_power += o.power;
                        *mesh_dashpot_power += o.dashpot_power;
                    }
                    let owners = wall.mesh.owners(&o.contact);
                    let share = 1.0 / owners.len() as f64;
                    for &t in owners {
                        tri_force[t as usize] -= share * o.force;
                        tri_normal[t as usize] += share * o.law.normal;
                    }
                    let (gamma, stiffness) = o.structure;
                    let parts = (o.law.damping, gamma, stiffness);
                    wall.log_contact(&o.contact, -o.force, i as u32, parts);
                    let (d, r) = (o.contact.overlap, p.radius[i]);
                    if Deepest::deeper_than(deepest, d + reach, r) {
                        deepest = Some(Deepest::new(i, None, d, reach, r));
                    }
                }
            }
            let half = if dt_history > 0.0 { 0.5 * dt } else { 0.0 };
            wall.commit_forces(tri_force, tri_normal, half);
        }
        (energy, deepest)
    }
}

/// The candidates of one wall within one particle range, with their histories.
pub(super) type RangeCandidates<'a, H> = (&'a [u32], &'a mut [H]);

/// Splits every wall's candidates (ascending) at the particle `cuts`: per range, per wall.
pub(super) fn split_candidates<'a, H>(
    candidates: &'a mut [WallCandidates<H>],
    cuts: &[usize],
) -> Vec<Vec<RangeCandidates<'a, H>>> {
    let mut per_range: Vec<Vec<RangeCandidates<'a, H>>> = (1..cuts.len())
        .map(|_| Vec::with_capacity(candidates.len()))
        .collect();
    for cand in candidates {
        let at: Vec<usize> = cuts
            .iter()
            .map(|&c| cand.particle.partition_point(|&i| (i as usize) < c))
            .collect();
        let mut particle = &cand.particle[..];
        let mut history = &mut cand.history[..];
        for (m, w) in at.windows(2).enumerate() {
            let (p, p_rest) = particle.split_at(w[1] - w[0]);
            let (h, h_rest) = history.split_at_mut(w[1] - w[0]);
            per_range[m].push((p, h));
            (particle, history) = (p_rest, h_rest);
        }
    }
    per_range
}

/// The contacts of the plane and cylinder walls with their `candidates` in one particle
/// `range`, added to its accumulators; `(dt, dt_history, reach)` as for the pair kernel.
pub(super) fn wall_range<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel>(
    law: &ContactLaw<N, T, C, R>,
    walls: &[Wall],
    wall_coeffs: &[Vec<PairCoefficients>],
    candidates: Vec<RangeCandidates<'_, LawHistory<T, R>>>,
    range: &mut ParticleRange<'_>,
    (dt, dt_history, reach): (f64, f64, f64),
) -> WallPartial {
    let mut part = WallPartial::default();
    let (p, acc) = range.view_and_accumulators();
    for ((wall, coeffs), (particle, history)) in walls.iter().zip(wall_coeffs).zip(candidates) {
        let shape = wall.shape;
        let (mut wall_force, mut wall_normal) = (V3::zeros(), 0.0);
        for (&gi, hist) in particle.iter().zip(history.iter_mut()) {
            let i = gi as usize - p.offset;
            let (x, r) = (p.position[i], p.radius[i]);
            let (dist, n) = shape.distance(&x);
            let overlap = r - dist;
            if overlap + reach <= 0.0 && hist.is_empty() {
                continue;
            }
            let ci = -(r - 0.5 * overlap) * n;
            let vw = shape.velocity_at(&(x + ci));
            let m = p.mass(i);
            let kin = Kinematics {
                overlap,
                normal: n,
                relative_velocity: p.velocity[i] + p.angular_velocity[i].cross(&ci) - vw,
                relative_spin: p.angular_velocity[i] - shape.angular_velocity(),
                r_i: r,
                r_j: None,
                r_eff: r,
                m_eff: m,
                rolling_inertia: 1.4 * m * r * r,
            };
            let c = &coeffs[p.material[i].0 as usize];
            let roots = law.roots(c, &kin);
            let Some(c) = law.resolve(c, &kin, &roots, hist, dt, dt_history) else {
                continue;
            };
            let force = c.normal * n + c.tangential;
            acc.force[i] += force;
            acc.torque[i] += ci.cross(&c.tangential) + c.rolling_torque;
            wall_force -= force;
            wall_normal += c.normal;
            if T::LEDGER {
                acc.ledger[i].add(&n, &law.ledger_parts(&c));
                part.energy += c.energy;
                // power of the moving surface: force and rolling torque
                part.power += force.dot(&vw) + c.rolling_torque.dot(&shape.angular_velocity());
            }
            if Deepest::deeper_than(part.deepest, overlap + reach, r) {
                part.deepest = Some(Deepest::new(gi as usize, None, overlap, reach, r));
            }
        }
        part.per_wall.push((wall_force, wall_normal));
    }
    part
}
