//! The plate as its lowest natural modes, each advanced exactly over a coupling interval.
use super::V3;
use crate::error::CoupleError;
use tephra_fem::modal::natural_frequencies_of;
use tephra_fem::model::FemModel;
use tephra_fem::solver::{DamperKick, RayleighDamping};

/// Modal coordinates of the plate's lowest modes with the lumped mass (the mass the other
/// time integrators carry), each a damped oscillator q̈ + 2ζωq̇ + ω²q = φᵀf.
#[derive(Debug)]
pub(super) struct ModalPlate {
    /// Circular frequencies ω [rad/s].
    pub(super) omega: Vec<f64>,
    /// Damping ratios ζ [-].
    pub(super) zeta: Vec<f64>,
    /// Mass-normalised shapes, full DOF vectors.
    pub(super) shapes: Vec<Vec<f64>>,
    /// Modal displacements q [√kg m] and velocities q̇ [√kg m/s].
    pub(super) q: Vec<f64>,
    pub(super) qd: Vec<f64>,
    /// Momentum of each mode per unit q̇, Γᵢ = Σ_{a ∈ x} m_a φᵢ,a per direction x with the
    /// lumped mass [√kg].
    pub(super) participation: Vec<V3>,
    /// Energy the modal damping dissipated since the start [J].
    pub(super) dissipated: f64,
}

impl ModalPlate {
    /// The `count` lowest modes of `model` with Rayleigh damping `damping`, at rest.
    pub(super) fn try_new(
        model: &FemModel,
        count: usize,
        damping: RayleighDamping,
    ) -> Result<Self, CoupleError> {
        let lumped = model.lumped_mass();
        let mass = model.pattern().diagonal_values(lumped);
        let stiffness = model.factorize(model.stiffness_values())?;
        let modes = natural_frequencies_of(model, &stiffness, &mass, count, 1e-10)?;
        let omega: Vec<f64> = modes
            .frequencies
            .iter()
            .map(|f| 2.0 * std::f64::consts::PI * f)
            .collect();
        let zeta: Vec<f64> = omega
            .iter()
            .map(|w| damping.alpha / (2.0 * w) + 0.5 * damping.beta * w)
            .collect();
        if let Some(z) = zeta.iter().find(|z| !(**z >= 0.0 && **z < 1.0)) {
            return Err(CoupleError::InvalidInput(format!(
                "modal coupling needs underdamped modes, got a damping ratio {z}"
            )));
        }
        let dofs = model.dofs();
        let participation = modes
            .shapes
            .iter()
            .map(|phi| {
                V3::from_fn(|x, _| {
                    (x..phi.len())
                        .step_by(3)
                        .filter(|&d| !dofs.is_constrained(d))
                        .map(|d| lumped[dofs.equation(d)] * phi[d])
                        .sum()
                })
            })
            .collect();
        Ok(Self {
            omega,
            zeta,
            shapes: modes.shapes,
            q: vec![0.0; count],
            qd: vec![0.0; count],
            participation,
            dissipated: 0.0,
        })
    }

    /// Mean over an interval of `tau` [s] that started at modal state (`q0`, `qd0`) of the
    /// plate's momentum balance dP/dt + αP [N] (P = Σ Γᵢ q̇ᵢ, α the mass-proportional
    /// Rayleigh coefficient): exact for the modes' exact motion.
    pub(super) fn mean_momentum_rate(&self, q0: &[f64], qd0: &[f64], tau: f64, alpha: f64) -> V3 {
        (0..self.q.len())
            .map(|i| {
                let rate = (self.qd[i] - qd0[i]) / tau + alpha * (self.q[i] - q0[i]) / tau;
                self.participation[i] * rate
            })
            .sum()
    }

    /// Advances every mode over `tau` [s] under the constant nodal forces `forces` [N] on
    /// mesh `nodes`, exactly; a damped mode's dissipation over the interval is the work of its
    /// constant force, pᵢ Δqᵢ, less the change of its energy ½q̇ᵢ² + ½ωᵢ²qᵢ² (exact for the
    /// exact motion).
    pub(super) fn advance(&mut self, nodes: &[usize], forces: &[[f64; 3]], tau: f64) {
        for (i, phi) in self.shapes.iter().enumerate() {
            let load: f64 = nodes
                .iter()
                .zip(forces)
                .map(|(&n, f)| (0..3).map(|d| phi[3 * n + d] * f[d]).sum::<f64>())
                .sum();
            let (w, z) = (self.omega[i], self.zeta[i]);
            let wd = w * (1.0 - z * z).sqrt();
            let (x0, v0) = (self.q[i] - load / (w * w), self.qd[i]);
            let (e, c, s) = ((-z * w * tau).exp(), (wd * tau).cos(), (wd * tau).sin());
            let (q_start, energy_start) = (self.q[i], self.mode_energy(i));
            self.q[i] = load / (w * w) + e * (x0 * c + (v0 + z * w * x0) / wd * s);
            self.qd[i] = e * (v0 * c - (w * w * x0 + z * w * v0) / wd * s);
            if z > 0.0 {
                self.dissipated +=
                    load * (self.q[i] - q_start) - (self.mode_energy(i) - energy_start);
            }
        }
    }

    /// Kinetic plus strain energy of mode `i`, ½q̇ᵢ² + ½ωᵢ²qᵢ² [J].
    pub(super) fn mode_energy(&self, i: usize) -> f64 {
        0.5 * (self.qd[i] * self.qd[i] + (self.omega[i] * self.q[i]).powi(2))
    }

    /// Σ φᵢ cᵢ at DOF `dof` for modal amplitudes `c`.
    pub(super) fn value(&self, c: &[f64], dof: usize) -> f64 {
        self.shapes.iter().zip(c).map(|(phi, c)| phi[dof] * c).sum()
    }

    /// Lets a damper of coefficient `gamma` [kg/s] act alone for `tau` [s] on the velocity
    /// w = gᵀv of the weighted DOFs `g` (full DOF index, weight), exactly in the modes: with
    /// ψᵢ = gᵀφᵢ (mass-normalised shapes), w = ψ·q̇ → w e^{−γ|ψ|²τ}, q̇ += ψ λ with the
    /// impulse λ = Δw/|ψ|² per unit weight; the modal kinetic energy falls by
    /// ½(w₀² − w₁²)/|ψ|².
    pub(super) fn damp_along(&mut self, g: &[(usize, f64)], gamma: f64, tau: f64) -> DamperKick {
        let psi: Vec<f64> = self
            .shapes
            .iter()
            .map(|phi| g.iter().map(|&(dof, w)| w * phi[dof]).sum())
            .collect();
        let s: f64 = psi.iter().map(|p| p * p).sum();
        if s == 0.0 {
            return DamperKick::default();
        }
        let w0: f64 = psi.iter().zip(&self.qd).map(|(p, v)| p * v).sum();
        let w1 = w0 * (-gamma * s * tau).exp();
        let impulse = (w1 - w0) / s;
        self.qd
            .iter_mut()
            .zip(&psi)
            .for_each(|(v, p)| *v += p * impulse);
        DamperKick {
            impulse,
            dissipated: 0.5 * (w0 * w0 - w1 * w1) / s,
        }
    }
}
