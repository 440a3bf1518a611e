//! The time step each contact sub-model requires (docs/stability.md §7, issue 23 item 2).
//!
//! A scene's contacts are summarised as [`ContactClass`]es (one per pair of materials that
//! can meet, at the smallest particle of each material and the largest expected impact
//! speed); [`step_bounds`] returns one [`StepBound`] per sub-model, each the smallest over the
//! classes, and the stability limit of the integrator in force. `step: auto` takes the
//! smallest bound.
use crate::contact::{
    CohesionChoice, ContactChoice, ContactVelocity, NormalChoice, PairCoefficients, RollingChoice,
    TangentialChoice,
};
use crate::diagnostics::lagged_critical_step;
use nalgebra::Matrix3;
use std::f64::consts::PI;

/// Steps per contact time at the largest impact speed: at Δt = t_c/50 the realized restitution
/// is within 1 % of the input one with `velocity: predicted` (physics.md §8,
/// `tests/restitution_table.rs`), and the contact's force history is resolved to that order.
pub const STEPS_PER_CONTACT: f64 = 50.0;

/// Fraction of the stable ωΔt of the integrator in force taken for the tangential and
/// rolling springs (the stable bound is that of one contact; a particle held by several
/// contacts has a stiffer mode, docs/stability.md table (c)).
pub const SPRING_SAFETY: f64 = 0.5;

/// Steps per cohesive traverse time √(5 m*/(2π k_c R*)), the time a pair separating at the
/// critical speed spends in the attractive overlap range; resolved as a contact is.
pub const STEPS_PER_COHESIVE_TRAVERSE: f64 = STEPS_PER_CONTACT;

/// √(5/6), LIGGGHTS' factor of the Hertz damping coefficients.
const SQRT_5_6: f64 = 0.912_870_929_175_276_8;

/// Ratio of a sticking contact's tangential modal mass to m*: 1/m_t = Σ (1/m + R²/I) =
/// 3.5/m* for solid spheres (a rigid wall: m_t = m/3.5).
const TANGENTIAL_MASS_RATIO: f64 = 3.5;

/// One kind of contact a scene can form: a pair of materials, at the smallest particle of
/// each and the largest relative speed expected for it.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactClass {
    /// The pair as named in the scene (`sand–aluminium (wall bottom)`).
    pub label: String,
    /// The pair's coefficients under the scene's contact choice.
    pub coefficients: PairCoefficients,
    /// Effective radius R* [m].
    pub r_eff: f64,
    /// Effective mass m* [kg].
    pub m_eff: f64,
    /// The smaller radius of the two (a wall: the particle's) [m].
    pub min_radius: f64,
    /// Effective spin inertia 1/(1/I_i + 1/I_j) of the two spheres, I = (2/5) m R² (a wall:
    /// I_i) [kg m²].
    pub spin_inertia: f64,
    /// Effective rolling inertia 1/(1/(I_i + m_i R_i²) + 1/(I_j + m_j R_j²)) the EPSD damping
    /// uses (a wall: I_i + m_i R_i²) [kg m²].
    pub rolling_inertia: f64,
    /// Largest relative speed expected at first touch [m/s].
    pub speed: f64,
}

/// One bound on the step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepBound {
    /// The sub-model (`Rayleigh`, `Hertz impact`, `tangential spring`, …).
    pub name: &'static str,
    /// The largest step it allows [s].
    pub value_s: f64,
    /// How it follows and for which contact.
    pub reason: String,
}

/// Every sub-model bound of a scene and the stability limit of its integrator.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepBounds {
    /// The accuracy bounds; `step: auto` takes the smallest.
    pub bounds: Vec<StepBound>,
    /// The step beyond which the normal mode of the stiffest impact is unstable under the
    /// scheme in force (no safety factor): a given step above it is an error. `None` without
    /// any contact speed (no impact to bound).
    pub stability: Option<StepBound>,
}

impl StepBounds {
    /// The bound that controls `step: auto` (the smallest), if any.
    pub fn controlling(&self) -> Option<&StepBound> {
        self.bounds
            .iter()
            .min_by(|a, b| a.value_s.total_cmp(&b.value_s))
    }

    /// The bounds a given step `dt` [s] exceeds.
    pub fn exceeded(&self, dt: f64) -> impl Iterator<Item = &StepBound> {
        self.bounds.iter().filter(move |b| dt > b.value_s)
    }
}

/// Which mode of a contact a stability bound is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactMode {
    /// The normal spring–dashpot (state x, v, a).
    Normal,
    /// The sticking tangential spring with the rotation coupled in (state H, u, a).
    Tangential,
}

/// Largest stable ωΔt of one damped linear mode of damping ratio ζ under the scheme `velocity`
/// (docs/stability.md §1–2). Lagged: 2(√(1 + ζ²) − ζ), the same map for both modes.
/// Predicted: bisected on the spectral radius of the code's one-step matrix (the port of
/// `docs/stability/amplification.py`, growth counted above 1 + 1e-9 per step); near 0 for a
/// mode that grows at every step (the undamped trapezoidal spring: from ωΔt ≈ 0.01).
pub fn stable_omega_dt(zeta: f64, mode: ContactMode, velocity: ContactVelocity) -> f64 {
    if velocity == ContactVelocity::Lagged {
        return lagged_critical_step(1.0, 1.0, 2.0 * zeta);
    }
    let grows = |z: f64| spectral_radius(&predicted_matrix(z, zeta, mode)) > 1.0 + 1e-9;
    let scan = 800;
    let hi = 4.0;
    let Some(k) = (1..=scan).find(|&k| grows(hi * k as f64 / scan as f64)) else {
        return f64::INFINITY;
    };
    let (mut a, mut b) = (
        hi * (k - 1) as f64 / scan as f64,
        hi * k as f64 / scan as f64,
    );
    for _ in 0..50 {
        let m = 0.5 * (a + b);
        if grows(m) {
            b = m;
        } else {
            a = m;
        }
    }
    a
}

/// The one-step matrix of the predicted scheme at z = ωΔt on a mode of unit frequency and
/// damping ratio ζ: the step of the code applied to the unit vectors of the state.
fn predicted_matrix(z: f64, zeta: f64, mode: ContactMode) -> Matrix3<f64> {
    let h = 0.5 * z;
    let step = |[x, v, a]: [f64; 3]| -> [f64; 3] {
        let vh = v + h * a;
        let vp = vh + h * a;
        match mode {
            ContactMode::Normal => {
                let x1 = x + z * vh;
                let a1 = -x1 - 2.0 * zeta * vp;
                [x1, vh + h * a1, a1]
            }
            ContactMode::Tangential => {
                let xi = x + h * vp;
                let a1 = -xi - 2.0 * zeta * vp;
                [xi + h * vp, vh + h * a1, a1]
            }
        }
    };
    let cols = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].map(step);
    Matrix3::from_fn(|r, c| cols[c][r])
}

fn spectral_radius(m: &Matrix3<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

/// The contact's linearised normal and tangential modes at overlap δ [m]: (stiffness [N/m],
/// modal mass [kg], damping coefficient [kg/s]) each.
fn modes(c: &ContactClass, normal: NormalChoice, overlap: f64) -> [(f64, f64, f64); 2] {
    let p = &c.coefficients;
    let m_t = c.m_eff / TANGENTIAL_MASS_RATIO;
    match normal {
        NormalChoice::Hertz => {
            let q = (c.r_eff * overlap).sqrt();
            let s_n = 2.0 * p.youngs_eff * q;
            let k_t = 8.0 * p.shear_eff * q;
            let g_n = 2.0 * SQRT_5_6 * p.damping_ratio_normal * (s_n * c.m_eff).sqrt();
            let g_t = 2.0 * SQRT_5_6 * p.damping_ratio_tangential * (k_t * c.m_eff).sqrt();
            [(s_n, c.m_eff, g_n), (k_t, m_t, g_t)]
        }
        NormalChoice::Hooke { .. } => {
            let k = hooke_stiffness(c, normal);
            let root = (c.m_eff * k).sqrt();
            [
                (k, c.m_eff, 2.0 * p.damping_ratio_normal * root),
                (k, m_t, 2.0 * p.damping_ratio_tangential * root),
            ]
        }
    }
}

fn hooke_stiffness(c: &ContactClass, normal: NormalChoice) -> f64 {
    let v_c = match normal {
        NormalChoice::Hooke {
            characteristic_velocity,
        } => characteristic_velocity,
        NormalChoice::Hertz => 0.0,
    };
    crate::contact::Hooke {
        characteristic_velocity: v_c,
        no_attraction: false,
    }
    .stiffness(c.coefficients.youngs_eff, c.r_eff, c.m_eff)
}

/// Largest stable step [s] of a mode (k, m, γ) under the scheme, times `safety`.
fn mode_step(
    (k, m, gamma): (f64, f64, f64),
    mode: ContactMode,
    v: ContactVelocity,
    safety: f64,
) -> f64 {
    if k <= 0.0 {
        return f64::INFINITY;
    }
    if v == ContactVelocity::Lagged {
        return safety * lagged_critical_step(k, m, gamma);
    }
    let zeta = gamma / (2.0 * (k * m).sqrt());
    safety * stable_omega_dt(zeta, mode, v) / (k / m).sqrt()
}

/// Maximum overlap δ_max = (15 m* v²/(16 Y* √R*))^{2/5} [m] of an elastic Hertz impact at
/// speed v [m/s] (physics.md §7).
pub fn hertz_max_overlap(m_eff: f64, r_eff: f64, youngs_eff: f64, speed: f64) -> f64 {
    (15.0 * m_eff * speed * speed / (16.0 * youngs_eff * r_eff.sqrt())).powf(0.4)
}

/// Speed v [m/s] of the elastic Hertz impact whose largest overlap is `overlap` [m], the
/// inverse of [`hertz_max_overlap`]: v = √(16 Y* √R* δ^{5/2} / (15 m*)).
pub fn hertz_impact_speed(m_eff: f64, r_eff: f64, youngs_eff: f64, overlap: f64) -> f64 {
    (16.0 * youngs_eff * r_eff.sqrt() * overlap.powf(2.5) / (15.0 * m_eff)).sqrt()
}

/// Overlap [m] at which the SJKR pull 2π k_c R* δ (the contact area π·2R*δ to first order)
/// balances the Hertz force (4/3) Y* √R* δ^{3/2}: δ_eq = (9/4) π² k_c² R* / Y*².
pub fn cohesive_equilibrium_overlap(cohesion_energy_density: f64, r_eff: f64, y: f64) -> f64 {
    2.25 * PI * PI * cohesion_energy_density * cohesion_energy_density * r_eff / (y * y)
}

/// Time [s] a Hertz–SJKR pair separating at the critical speed takes to cross its attractive
/// overlap range: the well between 0 and δ_eq is W = k_c' δ_eq²/10 deep (k_c' = 2π k_c R*),
/// so v_crit = √(2W/m*) and δ_eq / v_crit = √(5 m*/k_c'), independent of Y*.
pub fn cohesive_traverse_time(cohesion_energy_density: f64, r_eff: f64, m_eff: f64) -> f64 {
    (5.0 * m_eff / (2.0 * PI * cohesion_energy_density * r_eff)).sqrt()
}

/// Largest overlap [m] of an impact of the class at its speed (Hertz: the elastic δ_max of
/// physics.md §7; Hooke: v/ω).
pub fn impact_overlap(c: &ContactClass, normal: NormalChoice) -> f64 {
    impact(c, normal).1
}

/// Contact time [s] and largest overlap [m] of a class at its speed.
fn impact(c: &ContactClass, normal: NormalChoice) -> (f64, f64) {
    let p = &c.coefficients;
    match normal {
        NormalChoice::Hertz => (
            crate::diagnostics::hertz_time(c.m_eff, c.r_eff, p.youngs_eff, c.speed),
            hertz_max_overlap(c.m_eff, c.r_eff, p.youngs_eff, c.speed),
        ),
        NormalChoice::Hooke { .. } => {
            let omega = (hooke_stiffness(c, normal) / c.m_eff).sqrt();
            let z = p.damping_ratio_normal.min(0.999_999);
            (PI / (omega * (1.0 - z * z).sqrt()), c.speed / omega)
        }
    }
}

/// The smallest over the classes of `f` (value [s], reason), as a named bound.
fn smallest(
    name: &'static str,
    classes: &[ContactClass],
    f: impl Fn(&ContactClass) -> Option<(f64, String)>,
) -> Option<StepBound> {
    classes
        .iter()
        .filter_map(|c| f(c).map(|(v, r)| (v, format!("{r}, {}", c.label))))
        .filter(|(v, _)| v.is_finite() && *v > 0.0)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(value_s, reason)| StepBound {
            name,
            value_s,
            reason,
        })
}

/// Every sub-model bound of a scene: `step_factor` × the Rayleigh time `rayleigh_time` [s],
/// the contact time at the largest impact / [`STEPS_PER_CONTACT`], the tangential spring
/// with rotation and the EPSD rolling spring at [`SPRING_SAFETY`] × their stable step under
/// `choice.velocity`, at the larger of the impact and cohesive overlaps, and the SJKR traverse
/// time / [`STEPS_PER_COHESIVE_TRAVERSE`]; and the stability limit (docs/stability.md §7).
pub fn step_bounds(
    classes: &[ContactClass],
    choice: &ContactChoice,
    rayleigh_time: f64,
    step_factor: f64,
) -> StepBounds {
    let v = choice.velocity;
    let scheme = match v {
        ContactVelocity::Lagged => "lagged",
        ContactVelocity::Predicted => "predicted",
    };
    let normal = choice.normal;
    let cohesive = choice.cohesion == CohesionChoice::Sjkr;
    let sticking = |c: &ContactClass| {
        choice.tangential == TangentialChoice::History && c.coefficients.friction > 0.0
    };
    // the overlap the springs are evaluated at: the impact's, or cohesion's if deeper
    let overlap = |c: &ContactClass| {
        let k_c = c.coefficients.cohesion_energy_density;
        let held = if cohesive && k_c > 0.0 && normal == NormalChoice::Hertz {
            cohesive_equilibrium_overlap(k_c, c.r_eff, c.coefficients.youngs_eff)
        } else {
            0.0
        };
        impact(c, normal).1.max(held)
    };
    let mut bounds = vec![StepBound {
        name: "Rayleigh",
        value_s: step_factor * rayleigh_time,
        reason: format!("{step_factor} × T_R = {rayleigh_time:.4e} s (smallest particle)"),
    }];
    bounds.extend(smallest("Hertz impact", classes, |c| {
        (c.speed > 0.0).then(|| {
            let t_c = impact(c, normal).0;
            (
                t_c / STEPS_PER_CONTACT,
                format!(
                    "t_c/{STEPS_PER_CONTACT} at {:.3} m/s (t_c = {t_c:.4e} s): restitution within 1 %",
                    c.speed
                ),
            )
        })
    }));
    bounds.extend(smallest("tangential spring", classes, |c| {
        let d = overlap(c);
        (sticking(c) && d > 0.0).then(|| {
            let [_, t] = modes(c, normal, d);
            let dt = mode_step(t, ContactMode::Tangential, v, SPRING_SAFETY);
            let omega = (t.0 / t.1).sqrt();
            (
                dt,
                format!(
                    "{SPRING_SAFETY} × stable ω_tΔt {:.3} ({scheme}) of the sticking spring with rotation, k_t = {:.4e} N/m at δ = {d:.3e} m, ζ_t = {:.3}",
                    dt / SPRING_SAFETY * omega,
                    t.0,
                    t.2 / (2.0 * (t.0 * t.1).sqrt())
                ),
            )
        })
    }));
    if let RollingChoice::ElasticPlastic { damping_ratio } = choice.rolling {
        bounds.extend(smallest("rolling spring", classes, |c| {
            let mu_r = c.coefficients.rolling_friction;
            let d = overlap(c);
            (mu_r > 0.0 && d > 0.0).then(|| {
                // EPSD: k_r = 2.25 k_n μ_r² R*² with the secant k_n (physics.md §5), on the
                // spin inertia alone (a sliding contact does not add m R²)
                let k_n = match normal {
                    NormalChoice::Hertz => 4.0 / 3.0 * c.coefficients.youngs_eff * (c.r_eff * d).sqrt(),
                    NormalChoice::Hooke { .. } => hooke_stiffness(c, normal),
                };
                let k_r = 2.25 * k_n * mu_r * mu_r * c.r_eff * c.r_eff;
                let gamma = damping_ratio * 2.0 * (c.rolling_inertia * k_r).sqrt();
                let mode = (k_r, c.spin_inertia, gamma);
                let dt = mode_step(mode, ContactMode::Normal, v, SPRING_SAFETY);
                (
                    dt,
                    format!(
                        "{SPRING_SAFETY} × stable step ({scheme}) of k_r = {k_r:.4e} N m on I = {:.4e} kg m²",
                        c.spin_inertia
                    ),
                )
            })
        }));
    }
    if cohesive {
        bounds.extend(smallest("cohesion", classes, |c| {
            let k_c = c.coefficients.cohesion_energy_density;
            (k_c > 0.0).then(|| {
                let t = cohesive_traverse_time(k_c, c.r_eff, c.m_eff);
                (
                    t / STEPS_PER_COHESIVE_TRAVERSE,
                    format!(
                        "neck traverse time √(5m*/(2π k_c R*)) = {t:.4e} s / {STEPS_PER_COHESIVE_TRAVERSE}"
                    ),
                )
            })
        }));
    }
    // the normal mode is excited by every impact for its whole duration; the sticking
    // tangential mode only until it slips (its growth is capped by the Coulomb limit, and
    // LIGGGHTS runs the thesis scene beyond it), so it bounds accuracy, not stability
    let stability = smallest("stability", classes, |c| {
        let d = overlap(c);
        (c.speed > 0.0 && d > 0.0).then(|| {
            let [n, _] = modes(c, normal, d);
            let zeta = (n.2 / (2.0 * (n.0 * n.1).sqrt())).abs();
            (
                mode_step(n, ContactMode::Normal, v, 1.0),
                format!(
                    "{scheme} bound of the normal mode at the impact overlap {d:.3e} m, ζ = {zeta:.3}"
                ),
            )
        })
    });
    StepBounds { bounds, stability }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/stability.md table (a), Hooke predicted column, and table (b), predicted ω_tΔt
    /// (amplification.py, 4 digits).
    #[test]
    fn predicted_bounds_match_the_amplification_tables() {
        let zeta = |e: f64| -crate::materials::restitution_beta(e);
        let n = |e| stable_omega_dt(zeta(e), ContactMode::Normal, ContactVelocity::Predicted);
        let t = |e| {
            let z = SQRT_5_6 * TANGENTIAL_MASS_RATIO.sqrt() * zeta(e);
            stable_omega_dt(z, ContactMode::Tangential, ContactVelocity::Predicted)
        };
        for (got, want) in [
            (n(0.01), 0.558),
            (n(0.1), 0.732),
            (n(0.5), 1.316),
            (n(0.9), 1.870),
            (t(0.01), 0.354),
            (t(0.1), 0.495),
            (t(0.5), 1.359),
            (t(0.9), 0.823),
        ] {
            assert!((got - want).abs() < 1.5e-3, "{got} vs {want}");
        }
        let lagged = stable_omega_dt(zeta(0.1), ContactMode::Normal, ContactVelocity::Lagged);
        assert!((lagged - 1.141).abs() < 1e-3, "{lagged}");
        // the undamped trapezoidal spring grows (spectral radius > 1 + 1e-9) from ωΔt ≈ 0.01
        let undamped = stable_omega_dt(0.0, ContactMode::Tangential, ContactVelocity::Predicted);
        assert!(undamped < 0.02, "{undamped}");
    }

    /// The cohesive well: integrating F = k_c' δ − (4/3) Y* √R* δ^{3/2} from 0 to δ_eq gives
    /// k_c' δ_eq²/10, so δ_eq/√(2W/m*) is the traverse time.
    #[test]
    fn cohesive_traverse_time_from_the_well_depth() {
        let (k_c, r, y, m) = (1e5, 2e-3, 3.13e6, 1.6e-4);
        let d_eq = cohesive_equilibrium_overlap(k_c, r, y);
        let kc = 2.0 * PI * k_c * r;
        let stiff = 4.0 / 3.0 * y * r.sqrt();
        assert!((stiff * d_eq.sqrt() - kc).abs() / kc < 1e-12);
        let n = 100_000;
        let w: f64 = (0..n)
            .map(|i| {
                let d = (i as f64 + 0.5) * d_eq / n as f64;
                (kc * d - stiff * d.powf(1.5)) * d_eq / n as f64
            })
            .sum();
        let t = d_eq / (2.0 * w / m).sqrt();
        assert!(
            (t - cohesive_traverse_time(k_c, r, m)).abs() / t < 1e-6,
            "{t}"
        );
    }
}
