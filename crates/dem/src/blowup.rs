//! The diagnosis of a blow-up: the particle whose contacts demand the smallest step, from the
//! sum of its contact stiffnesses, and the bound of the explicit update that the step crosses
//! (physics.md §6b).
//!
//! A particle's contacts add up, per mode, to ω² = Σ k w and 2ζω = Σ γ w, with k and γ each
//! contact's stiffness [N/m] and damping [kg/s] and w = 1/m_i + 1/√(m_i m_j) [1/kg] (1/m_i
//! against a wall): Gershgorin's bound on the highest frequency of the mass-weighted stiffness,
//! exact for one pair (w = 1/m*). The normal mode takes the Hertz tangent stiffness
//! dF_n/dδ = 2 Y* √(R* δ); the tangential mode the spring k_t = 8 G* √(R* δ) of a sticking
//! contact with the rotation coupled in, which for solid spheres (I = 2/5 m R²) multiplies its
//! inverse mass by 1 + m R²/I = 7/2. The rolling spring is not counted.
use crate::contact::ContactVelocity;
use crate::time_step::{stable_omega_dt, ContactMode};

/// The scheme `velocity` in words, for the diagnosis.
pub(crate) fn describe(velocity: ContactVelocity) -> &'static str {
    match velocity {
        ContactVelocity::Lagged => {
            "velocity Verlet with the damping force from the half-step velocity"
        }
        ContactVelocity::Predicted => {
            "velocity Verlet with the damping force from the predicted velocity"
        }
    }
}

/// The partner of a contact: a particle (index) or a wall (scene name).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Partner {
    Particle(usize),
    Wall(String),
}

/// One contact's share of a particle's modes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Share {
    /// Normal tangent stiffness [N/m] and damping [kg/s].
    pub normal: (f64, f64),
    /// Tangential stiffness [N/m] and damping [kg/s] (zero without a tangential spring).
    pub tangential: (f64, f64),
    /// Inverse mass weight w [1/kg].
    pub weight: f64,
    /// Overlap [m].
    pub overlap: f64,
}

/// The contacts of one particle, summed into its normal and tangential–rotational modes.
#[derive(Debug, Clone, Default)]
pub(crate) struct Modes {
    /// Σ k w [1/s²] and Σ γ w [1/s] of the normal and of the tangential mode.
    sums: [(f64, f64); 2],
    contacts: usize,
    /// The contact of the largest k w, its partner and overlap [m].
    stiffest: Option<(f64, Partner, f64)>,
}

impl Modes {
    /// Adds the contact `s` with `partner`.
    pub fn add(&mut self, s: Share, partner: Partner) {
        const ROTATION: f64 = 3.5;
        let (kn, cn) = s.normal;
        let (kt, ct) = (ROTATION * s.tangential.0, ROTATION * s.tangential.1);
        self.sums[0].0 += kn * s.weight;
        self.sums[0].1 += cn * s.weight;
        self.sums[1].0 += kt * s.weight;
        self.sums[1].1 += ct * s.weight;
        self.contacts += 1;
        let k = kn.max(kt) * s.weight;
        if self.stiffest.as_ref().is_none_or(|c| k > c.0) {
            self.stiffest = Some((k, partner, s.overlap));
        }
    }

    /// The stiffer-bounded of the two modes under the contact velocities `velocity` (None
    /// without contacts), each mode's ωΔt bound that of a damped normal spring–dashpot
    /// ([`stable_omega_dt`]).
    pub fn bound(&self, particle: usize, velocity: ContactVelocity) -> Option<Loaded> {
        let (_, partner, overlap) = self.stiffest.clone()?;
        let mode = |m: usize| {
            let (w2, c) = self.sums[m];
            let omega = w2.sqrt();
            let zeta = if omega > 0.0 { c / (2.0 * omega) } else { 0.0 };
            let limit = stable_omega_dt(zeta, ContactMode::Normal, velocity);
            (omega, zeta, limit, limit / omega)
        };
        let (normal, tangential) = (mode(0), mode(1));
        let (tangential_mode, (omega, zeta, limit, stable_dt)) = if tangential.3 < normal.3 {
            (true, tangential)
        } else {
            (false, normal)
        };
        Some(Loaded {
            particle,
            contacts: self.contacts,
            partner,
            overlap,
            tangential_mode,
            omega,
            zeta,
            limit,
            stable_dt,
        })
    }
}

/// The bound of one particle's stiffest mode.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Loaded {
    /// Particle index.
    pub particle: usize,
    /// Its contacts.
    pub contacts: usize,
    /// Partner of its stiffest contact, and that contact's overlap [m].
    pub partner: Partner,
    pub overlap: f64,
    /// Whether the tangential–rotational mode (else the normal one) bounds the step.
    pub tangential_mode: bool,
    /// The mode's ω [rad/s] and damping ratio ζ [-].
    pub omega: f64,
    pub zeta: f64,
    /// Stable ω Δt at that ζ ([`stable_omega_dt`]) [-].
    pub limit: f64,
    /// Largest stable step, `limit / omega` [s].
    pub stable_dt: f64,
}

#[cfg(test)]
mod tests {
    use crate::contact::ContactVelocity;
    use crate::time_step::{stable_omega_dt, ContactMode};

    /// The bound of the predicted-velocity damping against physics.md §6b's table (its
    /// printed three decimals: half a unit of the last, 5e-4), with ζ = −ln e / √(π² + ln² e).
    #[test]
    fn predicted_damping_bound_matches_the_table() {
        let predicted = |z| stable_omega_dt(z, ContactMode::Normal, ContactVelocity::Predicted);
        assert!((predicted(0.0) - 2.0).abs() < 1e-9);
        for (e, bound) in [
            (0.9, 1.870),
            (0.5, 1.316),
            (0.3, 1.028),
            (0.2, 0.883),
            (0.1, 0.732),
            (0.01, 0.558),
        ] {
            let l: f64 = f64::ln(e);
            let zeta = -l / (std::f64::consts::PI.powi(2) + l * l).sqrt();
            let b = predicted(zeta);
            assert!((b - bound).abs() < 5e-4, "e = {e}: {b}");
        }
    }
}
