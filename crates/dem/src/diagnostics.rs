//! Time-step bounds (physics.md §6) and the energy ledger.
use crate::materials::Material;

/// Rayleigh time T_R = π R √(ρ/G) / (0.1631 ν + 0.8766) [s] of a sphere of radius R [m].
pub fn rayleigh_time(radius: f64, material: &Material) -> f64 {
    std::f64::consts::PI * radius * (material.density / material.shear_modulus()).sqrt()
        / (0.1631 * material.poisson_ratio + 0.8766)
}

/// Hertz contact time T_H = 2.87 (m*² / (R* Y*² v))^{1/5} [s] at relative speed v [m/s].
pub fn hertz_time(m_eff: f64, r_eff: f64, youngs_eff: f64, speed: f64) -> f64 {
    2.87 * (m_eff * m_eff / (r_eff * youngs_eff * youngs_eff * speed)).powf(0.2)
}

/// Largest stable step Δt [s] of velocity Verlet with the damping force taken from the
/// half-step velocity (`ContactVelocity::Lagged`, as LIGGGHTS' `nve/sphere`) for one mode of
/// stiffness `stiffness` [N/m], mass `mass` [kg] and viscous damping `damping` [kg/s]:
/// Δt = (2/ω)(√(1 + ζ²) − ζ), ω = √(k/m), ζ = c / (2√(k m)) (physics.md §6b;
/// docs/stability.md, where the bisection of tephra's own step agrees to 3e-4).
///
/// For the stiffest mode of a particle take the sum of its contacts' tangent stiffnesses and
/// damping coefficients and its mass (equal contacts: exact; else a close estimate); for the
/// tangential mode of a sticking contact, k_t and γ_t with the modal mass m I / (I + m l²),
/// (2/7) m for a sphere on a wall. With `ContactVelocity::Predicted` the bound is smaller
/// (0.64 × at e = 0.1 for a normal contact, 0.60 × for the tangential mode; an undamped
/// tangential spring grows at any step): docs/stability.md, tables (a)–(c).
pub fn lagged_critical_step(stiffness: f64, mass: f64, damping: f64) -> f64 {
    let omega = (stiffness / mass).sqrt();
    let zeta = damping / (2.0 * (stiffness * mass).sqrt());
    // √(1 + ζ²) − ζ without the cancellation at large ζ
    2.0 / (omega * ((1.0 + zeta * zeta).sqrt() + zeta))
}

/// The energy balance of a run [J]: kinetic + potential + stored elastic + dissipated − work
/// done by moving walls. The dissipated energies are the work the integrator applies (each
/// contact's booking is completed by the correction of the velocities it saw), so that
/// `total()` stays constant up to the integrator's own O(Δt²) energy error (physics.md §7).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyLedger {
    /// Translational kinetic energy Σ ½ m v² [J].
    pub kinetic_translational: f64,
    /// Rotational kinetic energy Σ ½ I ω² [J].
    pub kinetic_rotational: f64,
    /// Gravitational potential energy −Σ m g·x [J].
    pub potential: f64,
    /// Elastic energy stored in the contacts (normal and tangential springs) [J].
    pub elastic: f64,
    /// Energy dissipated by normal damping since the start [J].
    pub dissipated_damping: f64,
    /// Energy dissipated by the tangential model (damping and Coulomb slip) since the start [J].
    pub dissipated_friction: f64,
    /// Cohesion (SJKR) potential energy accumulated since the start [J].
    pub cohesion_potential: f64,
    /// Work done on the particles by moving walls since the start [J].
    pub wall_work: f64,
}

impl EnergyLedger {
    /// Kinetic + potential + elastic + dissipated + cohesion − wall work [J]: conserved.
    pub fn total(&self) -> f64 {
        self.kinetic_translational
            + self.kinetic_rotational
            + self.potential
            + self.elastic
            + self.dissipated_damping
            + self.dissipated_friction
            + self.cohesion_potential
            - self.wall_work
    }

    /// Column names for a CSV time series (after `time`).
    pub const COLUMNS: [&'static str; 9] = [
        "kinetic_translational",
        "kinetic_rotational",
        "potential",
        "elastic",
        "dissipated_damping",
        "dissipated_friction",
        "cohesion_potential",
        "wall_work",
        "total",
    ];

    /// The values in the order of [`EnergyLedger::COLUMNS`].
    pub fn values(&self) -> [f64; 9] {
        [
            self.kinetic_translational,
            self.kinetic_rotational,
            self.potential,
            self.elastic,
            self.dissipated_damping,
            self.dissipated_friction,
            self.cohesion_potential,
            self.wall_work,
            self.total(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The benchmark bed's README: Rayleigh time 1.731e-4 s for R = 2 mm, E = 1e7, ν = 0.3,
    /// ρ = 2500.
    #[test]
    fn rayleigh_time_of_the_bench_bed() {
        let m = Material::new(1e7, 0.3, 2500.0).unwrap();
        let t = rayleigh_time(0.002, &m);
        assert!((t - 1.731e-4).abs() / 1.731e-4 < 1e-3, "{t}");
    }
}
