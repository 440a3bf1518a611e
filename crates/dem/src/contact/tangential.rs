//! Tangential sub-models: none, or the Mindlin spring with history and Coulomb limit of
//! physics.md §2 (LIGGGHTS `tangential history`).
use super::{Bookkeeping, ContactHistory, ContactVelocity, Ledger};
use nalgebra::Vector3;
use std::marker::PhantomData;

/// The tangential response of one contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TangentialResponse {
    /// Tangential force on particle i [N].
    pub force: Vector3<f64>,
    /// Elastic energy in the tangential spring [J].
    pub elastic_energy: f64,
    /// Energy dissipated during this step by tangential damping and Coulomb slip [J].
    pub dissipated: f64,
}

/// A tangential contact law with its per-contact history.
pub trait TangentialModel: Copy + Send + Sync + 'static {
    /// Per-contact state (`()` when stateless); `Default` is "no contact".
    type History: ContactHistory;
    /// Whether the model produces any force (lets the pipeline skip the kinematics).
    const ACTIVE: bool;
    /// Whether the law books contact energies ([`Bookkeeping`]); the tangential model carries
    /// the choice because its history holds the spring energy when it does.
    const LEDGER: bool;

    /// The trial spring [m]: `history` carried into the tangent plane of the unit normal `n`
    /// and advanced by the tangential velocity `v_t` [m/s] over `dt` [s]. Free of branches,
    /// so that the pair kernel evaluates it for a batch of contacts before their laws.
    fn trial(
        &self,
        history: &Self::History,
        v_t: Vector3<f64>,
        n: Vector3<f64>,
        dt: f64,
    ) -> Vector3<f64>;

    /// Updates `history` and returns the force for its `trial` spring [m] (see
    /// [`TangentialModel::trial`]), tangential relative velocity `v_t` [m/s] at the contact
    /// (predicted for the end of the step), stiffness k_t [N/m], damping γ_t [kg/s], Coulomb
    /// limit `limit` = μ |F_n| [N] and step `dt` [s] (zero: evaluate without advancing the
    /// spring).
    #[allow(clippy::too_many_arguments)]
    fn response(
        &self,
        history: &mut Self::History,
        trial: Vector3<f64>,
        v_t: Vector3<f64>,
        k_t: f64,
        gamma_t: f64,
        limit: f64,
        dt: f64,
    ) -> TangentialResponse;

    /// Elastic energy [J] held by `history`.
    fn stored_energy(&self, history: &Self::History) -> f64;
}

/// No tangential force.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Frictionless<B = Ledger>(PhantomData<B>);

impl<B: Bookkeeping> TangentialModel for Frictionless<B> {
    type History = ();
    const ACTIVE: bool = false;
    const LEDGER: bool = B::ACTIVE;

    #[inline(always)]
    fn stored_energy(&self, _: &()) -> f64 {
        0.0
    }

    #[inline(always)]
    fn trial(&self, _: &(), _: Vector3<f64>, _: Vector3<f64>, _: f64) -> Vector3<f64> {
        Vector3::zeros()
    }

    #[inline(always)]
    fn response(
        &self,
        _: &mut (),
        _: Vector3<f64>,
        _: Vector3<f64>,
        _: f64,
        _: f64,
        _: f64,
        _: f64,
    ) -> TangentialResponse {
        TangentialResponse::default()
    }
}

/// Mindlin spring ξ, the integral of the tangential relative velocity over the contact's
/// lifetime, kept in the current tangent plane: F_t = −k_t ξ − γ_t v_t, limited to μ|F_n| by
/// rescaling ξ.
///
/// With the predicted (end-of-step) velocities v_t ([`ContactVelocity::Predicted`]) the
/// spring integrates them with the trapezoidal rule, ξ_{n+1} = ξ_n + Δt/2 (v_n + v_{n+1}),
/// which is second order; a rectangle rule, ξ += v_{n+1} Δt, damps the spring numerically by
/// ζ = ωΔt/4 (`tests/tangential_oscillation.rs`). The history then stores ξ_n + Δt/2 v_n, so
/// that v_n need not be kept. With the half-step velocities ([`ContactVelocity::Lagged`]) it
/// takes ξ_{n+1} = ξ_n + Δt v_t½, the update of the positions themselves, and stores ξ.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MindlinHistory<B = Ledger> {
    /// The rectangle rule on half-step velocities instead of the trapezoidal rule.
    rectangle: bool,
    ledger: PhantomData<B>,
}

impl<B> MindlinHistory<B> {
    /// The spring for forces evaluated with `velocity`: the rectangle rule ξ += Δt v_t½ for
    /// the half-step ones, the trapezoidal rule for the predicted ones.
    pub fn new(velocity: ContactVelocity) -> Self {
        MindlinHistory {
            rectangle: velocity == ContactVelocity::Lagged,
            ledger: PhantomData,
        }
    }

    /// The fraction of Δt v_t the trial spring adds to the stored history [-].
    #[inline(always)]
    fn lead(&self) -> f64 {
        if self.rectangle {
            1.0
        } else {
            0.5
        }
    }
}

impl<B: Bookkeeping> TangentialModel for MindlinHistory<B> {
    /// ξ + Δt/2 v_t [m] (the rectangle rule: ξ) after the last step and, with the ledger, the elastic energy
    /// ½ k_t |ξ|² [J] it held (so that the ledger knows it exactly, however the overlap
    /// changed since).
    type History = B::Spring;
    const ACTIVE: bool = true;
    const LEDGER: bool = B::ACTIVE;

    #[inline(always)]
    fn stored_energy(&self, h: &B::Spring) -> f64 {
        if B::ACTIVE {
            h.as_ref()[3]
        } else {
            0.0
        }
    }

    #[inline(always)]
    fn trial(
        &self,
        history: &B::Spring,
        v_t: Vector3<f64>,
        n: Vector3<f64>,
        dt: f64,
    ) -> Vector3<f64> {
        // the projection onto the new tangent plane (and, in `response`, the change of k_t
        // with the overlap) release or add spring energy without work, which the ledger books
        // with the friction
        let h = history.as_ref();
        let mut ahead = Vector3::new(h[0], h[1], h[2]);
        ahead -= n * ahead.dot(&n);
        ahead + self.lead() * dt * v_t
    }

    #[inline(always)]
    fn response(
        &self,
        history: &mut B::Spring,
        trial: Vector3<f64>,
        v_t: Vector3<f64>,
        k_t: f64,
        gamma_t: f64,
        limit: f64,
        dt: f64,
    ) -> TangentialResponse {
        let rest = (1.0 - self.lead()) * dt;
        // energy stored at the end of the previous step
        let stored_before = self.stored_energy(history);
        let h = history.as_mut();
        let mut xi = trial;
        let mut force = -k_t * xi - gamma_t * v_t;
        let magnitude2 = force.norm_squared();
        if magnitude2 > limit * limit {
            force *= limit / magnitude2.sqrt();
            xi = if k_t > 0.0 {
                -(force + gamma_t * v_t) / k_t
            } else {
                Vector3::zeros()
            };
        }
        let elastic_energy = 0.5 * k_t * xi.norm_squared();
        // work taken from the relative motion (the force's power at the end of the step,
        // where the integrator applies it, over the step) minus what the spring stored:
        // damping, slip, the projection and Mindlin's stiffness change
        let dissipated = -force.dot(&v_t) * dt - (elastic_energy - stored_before);
        let ahead = xi + rest * v_t;
        h[..3].copy_from_slice(ahead.as_slice());
        if B::ACTIVE {
            h[3] = elastic_energy;
        }
        TangentialResponse {
            force,
            elastic_energy,
            dissipated,
        }
    }
}
