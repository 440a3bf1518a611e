//! Rolling-resistance sub-models (physics.md §5): none, constant directional torque (LIGGGHTS
//! `rolling_friction cdt`), and the elastic–plastic spring–dashpot of Ai et al. (2011),
//! Powder Technology 206, 269 (LIGGGHTS `epsd2`).
//!
//! Both act on the rolling part of the relative spin, ω_r = (ω_i − ω_j) projected on the
//! tangent plane; twisting is not resisted. The torque on j is minus the torque on i, so total
//! angular momentum is conserved.
use super::ContactHistory;
use nalgebra::Vector3;

/// Inputs of a rolling model for one closed contact.
#[derive(Debug, Clone, Copy)]
pub struct RollingInput {
    /// Rolling relative spin ω_r [rad/s] (tangent-plane part of ω_i − ω_j).
    pub spin: Vector3<f64>,
    /// Unit normal.
    pub normal: Vector3<f64>,
    /// |F_n| [N].
    pub normal_force: f64,
    /// Normal contact stiffness k_n [N/m] (Hertz: the secant (4/3) Y* √(R* δ) of physics.md §2,
    /// as LIGGGHTS' `epsd2` takes it).
    pub normal_stiffness: f64,
    /// Effective radius R* [m].
    pub r_eff: f64,
    /// Effective rolling inertia I_r = 1/(1/(I_i + m_i R_i²) + 1/(I_j + m_j R_j²)) [kg m²].
    pub inertia: f64,
    /// Rolling friction coefficient μ_r [-].
    pub mu: f64,
    /// EPSD viscous damping ratio η_r [-].
    pub damping_ratio: f64,
}

/// The rolling torque on particle i and the energy it dissipated this step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RollingResponse {
    /// Torque on i [N m].
    pub torque: Vector3<f64>,
    /// Elastic energy in the rolling spring [J].
    pub elastic_energy: f64,
    /// Energy dissipated this step [J].
    pub dissipated: f64,
}

/// A rolling-resistance law with its per-contact history.
pub trait RollingModel: Copy + Send + Sync + 'static {
    /// Per-contact state.
    type History: ContactHistory;
    /// Whether the model produces any torque.
    const ACTIVE: bool;
    /// Torque for a closed contact over a step `dt` [s] (zero: no advance).
    fn torque(&self, history: &mut Self::History, input: &RollingInput, dt: f64)
        -> RollingResponse;

    /// Elastic energy [J] held by `history` after the last step.
    fn stored_energy(&self, history: &Self::History) -> f64;
}

/// EPSD rolling stiffness k_r = 2.25 k_n μ_r² R*² [N m/rad].
#[inline]
fn rolling_stiffness(k_n: f64, r_eff: f64, mu: f64) -> f64 {
    2.25 * k_n * mu * mu * r_eff * r_eff
}

/// No rolling resistance.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NoRolling;

impl RollingModel for NoRolling {
    type History = ();
    const ACTIVE: bool = false;
    #[inline]
    fn stored_energy(&self, _: &()) -> f64 {
        0.0
    }
    #[inline]
    fn torque(&self, _: &mut (), _: &RollingInput, _: f64) -> RollingResponse {
        RollingResponse::default()
    }
}

/// Rolling resistance with a runtime choice between the two laws (rare enough that enum
/// dispatch costs nothing measurable; both share the spring history slot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rolling {
    /// τ_r = −μ_r |F_n| R* ω_r/|ω_r|, applied only while ω_r ≠ 0 (LIGGGHTS `cdt`).
    ConstantTorque,
    /// Spring k_r = 2.25 k_n μ_r² R*², limited to μ_r R* |F_n|, with viscous damping
    /// η_r · 2√(I_r k_r) while the spring is below its limit (Ai et al. 2011).
    ElasticPlastic,
}

impl RollingModel for Rolling {
    /// The spring torque [N m] and the elastic energy it held after the last step [J] (kept,
    /// so that the ledger books every change of it, however the overlap and with it k_r
    /// changed since, and the projection onto the new tangent plane).
    type History = [f64; 4];
    const ACTIVE: bool = true;

    #[inline]
    fn stored_energy(&self, history: &[f64; 4]) -> f64 {
        history[3]
    }

    #[inline]
    fn torque(&self, history: &mut [f64; 4], k: &RollingInput, dt: f64) -> RollingResponse {
        let limit = k.mu * k.r_eff * k.normal_force;
        match self {
            Rolling::ConstantTorque => {
                let w = k.spin.norm();
                if w == 0.0 {
                    return RollingResponse::default();
                }
                let torque = -limit * k.spin / w;
                RollingResponse {
                    torque,
                    elastic_energy: 0.0,
                    dissipated: limit * w * dt,
                }
            }
            Rolling::ElasticPlastic => {
                let k_r = rolling_stiffness(k.normal_stiffness, k.r_eff, k.mu);
                let stored_before = history[3];
                let mut spring = Vector3::new(history[0], history[1], history[2]);
                spring -= k.normal * spring.dot(&k.normal);
                spring -= k_r * k.spin * dt;
                let mut damping = -k.damping_ratio * 2.0 * (k.inertia * k_r).sqrt() * k.spin;
                let m = spring.norm();
                if m > limit {
                    spring *= limit / m;
                    damping = Vector3::zeros();
                }
                let torque = spring + damping;
                let elastic_energy = if k_r > 0.0 {
                    0.5 * spring.norm_squared() / k_r
                } else {
                    0.0
                };
                *history = [spring.x, spring.y, spring.z, elastic_energy];
                RollingResponse {
                    torque,
                    elastic_energy,
                    dissipated: -torque.dot(&k.spin) * dt - (elastic_energy - stored_before),
                }
            }
        }
    }
}
