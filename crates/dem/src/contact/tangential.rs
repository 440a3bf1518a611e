//! Tangential sub-models: none, or the Mindlin spring with history and Coulomb limit of
//! physics.md §2 (LIGGGHTS `tangential history`).
use super::ContactHistory;
use nalgebra::Vector3;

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

    /// Updates `history` and returns the force for tangential relative velocity `v_t` [m/s]
    /// at the contact (end of step, for the damper), mid-step tangential velocity `v_spring`
    /// [m/s] (the displacement rate the spring integrates), unit normal `n`, stiffness k_t
    /// [N/m], damping γ_t [kg/s], Coulomb limit `limit` = μ |F_n| [N] and step `dt` [s] (zero:
    /// evaluate without advancing the spring).
    #[allow(clippy::too_many_arguments)]
    fn response(
        &self,
        history: &mut Self::History,
        v_t: Vector3<f64>,
        v_spring: Vector3<f64>,
        n: Vector3<f64>,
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
pub struct Frictionless;

impl TangentialModel for Frictionless {
    type History = ();
    const ACTIVE: bool = false;

    #[inline(always)]
    fn stored_energy(&self, _: &()) -> f64 {
        0.0
    }

    #[inline(always)]
    fn response(
        &self,
        _: &mut (),
        _: Vector3<f64>,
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
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MindlinHistory;

impl TangentialModel for MindlinHistory {
    /// ξ [m] and the stiffness k_t [N/m] it was stored with (so that the ledger knows the
    /// energy it holds exactly, however the overlap changed since).
    type History = [f64; 4];
    const ACTIVE: bool = true;

    #[inline(always)]
    fn stored_energy(&self, h: &[f64; 4]) -> f64 {
        0.5 * h[3] * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2])
    }

    #[inline(always)]
    fn response(
        &self,
        history: &mut [f64; 4],
        v_t: Vector3<f64>,
        v_spring: Vector3<f64>,
        n: Vector3<f64>,
        k_t: f64,
        gamma_t: f64,
        limit: f64,
        dt: f64,
    ) -> TangentialResponse {
        let mut xi = Vector3::new(history[0], history[1], history[2]);
        // energy stored at the end of the previous step; the projection onto the new tangent
        // plane and the change of k_t with the overlap release or add spring energy without
        // work, which the ledger books with the friction
        let stored_before = self.stored_energy(history);
        xi -= n * xi.dot(&n);
        let spring_before = history[3] * xi;
        let step = v_spring * dt;
        xi += step;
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
        // work the relative motion does on the contact over the step: on the spring, the
        // trapezoid of its (Coulomb-limited) force over the displacement, exact for a linear
        // spring, so that an elastic stick dissipates nothing; on the damper, its power at the
        // end of the step, where its force acts, over the step (the integrator pairs each
        // force with the motion around its own time)
        let work_in = 0.5 * (spring_before + k_t * xi).dot(&step) + gamma_t * v_t.dot(&v_t) * dt;
        // work taken from the relative motion minus what the spring stored: damping, slip,
        // the projection onto the new tangent plane and Mindlin's stiffness change
        let dissipated = work_in - (elastic_energy - stored_before);
        *history = [xi.x, xi.y, xi.z, k_t];
        TangentialResponse {
            force,
            elastic_energy,
            dissipated,
        }
    }
}
