//! The composed contact law: geometry in, force out, sub-models run in LAMMPS' fixed order
//! (normal with damping and the optional no-attraction clamp, cohesion, tangential with its
//! Coulomb limit, rolling).
use super::{
    CohesionModel, ContactEnergy, ContactHistory, NormalModel, PairCoefficients, RollingInput,
    RollingModel, TangentialModel,
};
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// The contact kinematics handed to the sub-models.
#[derive(Debug, Clone, Copy, Default)]
pub struct Kinematics {
    /// Overlap δ [m] (negative: gap).
    pub overlap: f64,
    /// Unit normal from j (or the wall) toward i.
    pub normal: V3,
    /// Relative velocity of i with respect to j (or the wall) at the contact point [m/s].
    pub relative_velocity: V3,
    /// Relative spin ω_i − ω_j [rad/s].
    pub relative_spin: V3,
    /// Radius of i [m].
    pub r_i: f64,
    /// Radius of j [m]; `None` for a wall.
    pub r_j: Option<f64>,
    /// Effective radius R* [m].
    pub r_eff: f64,
    /// Effective mass m* [kg].
    pub m_eff: f64,
    /// Effective rolling inertia [kg m²] (only read by an active rolling model).
    pub rolling_inertia: f64,
}

/// What one contact applies to particle i (j receives the opposite force and rolling torque).
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactForce {
    /// Normal force along n, repulsive positive, cohesion included [N].
    pub normal: f64,
    /// Part of `normal` that is not elastic: damping, and what a no-attraction clamp
    /// removes [N].
    pub damping: f64,
    /// Cohesive attraction subtracted from `normal` [N].
    pub cohesion: f64,
    /// Tangential force [N].
    pub tangential: V3,
    /// Rolling-resistance torque on i [N m].
    pub rolling_torque: V3,
    /// Energies of this evaluation (zero when the law books none, [`TangentialModel::LEDGER`]).
    pub energy: ContactEnergy,
}

/// What the energy ledger sums, per particle, of one contact force on particle i (see
/// `integrator::LedgerForces`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct LedgerParts {
    /// Damping part of the normal force [N].
    pub damping: f64,
    /// Cohesive attraction [N]; `None` without a cohesion model.
    pub cohesion: Option<f64>,
    /// Tangential force [N]; `None` without a tangential model.
    pub tangential: Option<V3>,
}

impl LedgerParts {
    /// The parts on the partner j, whose contact normal is the opposite one.
    #[inline(always)]
    pub fn on_partner(self) -> LedgerParts {
        LedgerParts {
            tangential: self.tangential.map(|t| -t),
            ..self
        }
    }
}

/// The branch-free start of a contact's evaluation (see [`ContactLaw::trial`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct Trial {
    /// Approach rate u = −v_rel · n [m/s].
    pub approach_rate: f64,
    /// Tangential relative velocity [m/s] (zero without a tangential model).
    pub tangential_velocity: V3,
    /// The trial tangential spring [m] (see [`TangentialModel::trial`]).
    pub spring: V3,
}

/// The per-contact history of the composed law.
pub type LawHistory<T, R> = (
    <T as TangentialModel>::History,
    <R as RollingModel>::History,
);

/// A contact law composed of its four sub-models.
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactLaw<N, T, C, R> {
    /// Normal sub-model (elastic and damping).
    pub normal: N,
    /// Tangential sub-model.
    pub tangential: T,
    /// Cohesion sub-model.
    pub cohesion: C,
    /// Rolling sub-model.
    pub rolling: R,
}

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> ContactLaw<N, T, C, R> {
    /// The parts of the contact force `f` that the energy ledger sums; a sub-model the law
    /// does not have gives none.
    #[inline(always)]
    pub(crate) fn ledger_parts(&self, f: &ContactForce) -> LedgerParts {
        LedgerParts {
            damping: f.damping,
            cohesion: C::ACTIVE.then_some(f.cohesion),
            tangential: T::ACTIVE.then_some(f.tangential),
        }
    }

    /// The normal model's roots for the contact `k` (see [`NormalModel::roots`]).
    #[inline(always)]
    pub fn roots(&self, c: &PairCoefficients, k: &Kinematics) -> N::Roots {
        self.normal.roots(c.youngs_eff, k.overlap, k.r_eff, k.m_eff)
    }

    /// The part of the evaluation of contact `k` that needs no branch: its approach rate, its
    /// tangential velocity and the trial spring of its `history` over `dt_history` [s].
    #[inline(always)]
    pub fn trial(&self, k: &Kinematics, history: &LawHistory<T, R>, dt_history: f64) -> Trial {
        let vn = k.relative_velocity.dot(&k.normal);
        if !T::ACTIVE {
            return Trial {
                approach_rate: -vn,
                ..Default::default()
            };
        }
        let v_t = k.relative_velocity - k.normal * vn;
        Trial {
            approach_rate: -vn,
            tangential_velocity: v_t,
            spring: self.tangential.trial(&history.0, v_t, k.normal, dt_history),
        }
    }

    /// Evaluates one contact with its `roots` over a step `dt` [s]; histories advance by
    /// `dt_history` (zero for the initial evaluation, which does not advance them and books
    /// the dissipation of the first half step, Δt/2). `None`: open during the whole step.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn resolve(
        &self,
        c: &PairCoefficients,
        k: &Kinematics,
        roots: &N::Roots,
        history: &mut LawHistory<T, R>,
        dt: f64,
        dt_history: f64,
    ) -> Option<ContactForce> {
        let trial = self.trial(k, history, dt_history);
        self.resolve_trial(c, k, roots, &trial, history, dt, dt_history)
    }

    /// [`ContactLaw::resolve`] with the contact's [`Trial`] already evaluated.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn resolve_trial(
        &self,
        c: &PairCoefficients,
        k: &Kinematics,
        roots: &N::Roots,
        trial: &Trial,
        history: &mut LawHistory<T, R>,
        dt: f64,
        dt_history: f64,
    ) -> Option<ContactForce> {
        let u = trial.approach_rate;
        let Some(r) = self
            .normal
            .response(c, roots, k.overlap, u, k.r_eff, k.m_eff, dt)
        else {
            let released = self.forget(history);
            return (released != 0.0).then(|| ContactForce {
                energy: ContactEnergy {
                    friction: released,
                    ..Default::default()
                },
                ..Default::default()
            });
        };
        let mut out = ContactForce {
            normal: r.force,
            damping: r.force - r.elastic_force,
            ..Default::default()
        };
        out.energy.elastic = r.elastic_energy;
        // the initial force acts over the first half kick only: its power for Δt/2
        let first = if dt_history > 0.0 { 0.0 } else { 0.5 * dt };
        out.energy.damping = out.damping * u * (dt_history + first);
        if k.overlap <= 0.0 {
            out.energy.friction = self.forget(history);
        } else {
            if C::ACTIVE {
                let f_c = self.cohesion.force(c, k.overlap, k.r_i, k.r_j);
                out.normal -= f_c;
                out.cohesion = f_c;
                // the attraction's work on the approach leaves the cohesion potential
                out.energy.cohesion = -f_c * u * (dt_history + first);
            }
            if T::ACTIVE {
                let t = self.tangential.response(
                    &mut history.0,
                    trial.spring,
                    trial.tangential_velocity,
                    r.tangential_stiffness,
                    r.tangential_damping,
                    c.friction * r.force.abs(),
                    dt_history,
                );
                out.tangential = t.force;
                out.energy.elastic += t.elastic_energy;
                out.energy.friction =
                    t.dissipated - first * t.force.dot(&trial.tangential_velocity);
            }
            if R::ACTIVE {
                let spin = k.relative_spin - k.normal * k.relative_spin.dot(&k.normal);
                let input = RollingInput {
                    spin,
                    normal: k.normal,
                    normal_force: r.force.abs(),
                    normal_stiffness: r.normal_stiffness,
                    r_eff: k.r_eff,
                    inertia: k.rolling_inertia,
                    mu: c.rolling_friction,
                    damping_ratio: c.rolling_damping,
                };
                let roll = self.rolling.torque(&mut history.1, &input, dt_history);
                out.rolling_torque = roll.torque;
                out.energy.elastic += roll.elastic_energy;
                out.energy.friction += roll.dissipated - first * roll.torque.dot(&spin);
            }
        }
        if !T::LEDGER {
            // without the spring's stored energy the friction term would be meaningless;
            // nothing is booked (and the arithmetic is dropped by the compiler)
            out.energy = ContactEnergy::default();
        }
        Some(out)
    }

    /// Forgets the history of a contact that has opened and returns the spring energy it held
    /// at the end of the previous step, which the ledger books as dissipated: the springs are
    /// discarded, not unloaded.
    #[inline]
    fn forget(&self, history: &mut LawHistory<T, R>) -> f64 {
        if !(T::ACTIVE || R::ACTIVE) || history.is_empty() {
            return 0.0;
        }
        let released = if T::LEDGER {
            self.tangential.stored_energy(&history.0) + self.rolling.stored_energy(&history.1)
        } else {
            0.0
        };
        *history = Default::default();
        released
    }
}
