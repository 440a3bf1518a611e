//! Normal sub-models: Hertz (physics.md §2) and Hooke (physics.md §3).
//!
//! Both return the force averaged over the kick interval [t − Δt/2, t + Δt/2] when the
//! contact opens or closes inside it (see the [module docs](super)); otherwise the point value.
use super::PairCoefficients;

/// √(5/6), the factor of LIGGGHTS' damping coefficient.
const SQRT_5_6: f64 = 0.912_870_929_175_276_8;

/// The normal response of one contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NormalResponse {
    /// Normal force magnitude applied, repulsive positive [N].
    pub force: f64,
    /// Elastic part of the force at the current overlap (zero if open) [N].
    pub elastic_force: f64,
    /// Elastic energy stored at the current overlap [J].
    pub elastic_energy: f64,
    /// Normal stiffness k_n of physics.md §2 [N/m]: the secant F_e/δ (zero if open).
    pub normal_stiffness: f64,
    /// Tangential spring stiffness k_t [N/m] (zero if open).
    pub tangential_stiffness: f64,
    /// Tangential damping coefficient γ_t [kg/s] (zero if open).
    pub tangential_damping: f64,
}

/// A normal contact law.
///
/// Its square roots and powers are split off into [`NormalModel::roots`], which depends on
/// the geometry alone: the pair kernel evaluates them for a whole batch of contacts back to
/// back, where they overlap in the pipeline instead of stalling one contact each.
pub trait NormalModel: Copy + Send + Sync + 'static {
    /// The law's roots at one overlap (model-specific).
    type Roots: Copy + Default + Send + Sync;

    /// Roots for effective Young's modulus Y* [Pa] at overlap δ [m] (negative: gap),
    /// effective radius R* [m] and mass m* [kg]; free of branches, so that a batch of them
    /// vectorises.
    fn roots(&self, youngs_eff: f64, overlap: f64, r_eff: f64, m_eff: f64) -> Self::Roots;

    /// Normal damping coefficient γ_n [kg/s] of `roots`.
    fn damping(&self, c: &PairCoefficients, roots: &Self::Roots) -> f64;

    /// Tangent normal stiffness dF_e/dδ [N/m] of the elastic force at `roots`' overlap.
    fn tangent_stiffness(&self, c: &PairCoefficients, roots: &Self::Roots) -> f64;

    /// `roots` with their damping (normal and tangential) scaled by `factor`, mass and
    /// stiffness unchanged.
    fn with_damping_scaled(&self, roots: Self::Roots, factor: f64) -> Self::Roots;

    /// Response at overlap δ [m] (negative: gap) with its `roots`, approach rate u = dδ/dt
    /// [m/s], effective radius R* [m] and mass m* [kg], over a step Δt [s]. Returns `None` if
    /// the contact is open during the whole kick interval.
    #[allow(clippy::too_many_arguments)]
    fn response(
        &self,
        c: &PairCoefficients,
        roots: &Self::Roots,
        overlap: f64,
        approach_rate: f64,
        r_eff: f64,
        m_eff: f64,
        dt: f64,
    ) -> Option<NormalResponse>;
}

/// Where the contact is during the kick interval.
enum Window {
    /// Closed throughout: use point values.
    Closed,
    /// Closed for part of it; `hi` is the largest overlap reached in it [m].
    Partial { hi: f64 },
}

#[inline(always)]
fn window(overlap: f64, approach_rate: f64, dt: f64) -> Option<Window> {
    let half = 0.5 * dt * approach_rate.abs();
    if overlap + half <= 0.0 {
        None
    } else if overlap - half >= 0.0 {
        Some(Window::Closed)
    } else {
        Some(Window::Partial { hi: overlap + half })
    }
}

#[inline(always)]
fn clamp(force: f64, no_attraction: bool) -> f64 {
    if no_attraction {
        force.max(0.0)
    } else {
        force
    }
}

/// Hertz elastic law with LIGGGHTS' δ^{1/4} damping: F = (4/3) Y* √R* δ^{3/2} + γ_n u,
/// γ_n = 2 √(5/6) ζ √(S_n m*), S_n = 2 Y* √(R* δ); k_t = 8 G* √(R* δ).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Hertz {
    /// Clamp F_n ≥ 0.
    pub no_attraction: bool,
}

/// The roots of the Hertz law at one overlap δ (zero if open).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HertzRoots {
    /// q = √(R* δ) [m].
    pub q: f64,
    /// √(S_n m*) = √(2 Y* m* q) [kg/s].
    pub root_sn_m: f64,
}

impl NormalModel for Hertz {
    type Roots = HertzRoots;

    /// With q = √(R* δ): F_e = (4/3) Y* q δ, k_t = 8 G* q, √(S_n m*) = √(2 Y* m* q) and
    /// √(S_t m*) = √(S_n m*) √(4 G*/Y*), so two roots serve the whole law.
    #[inline(always)]
    fn roots(&self, youngs_eff: f64, overlap: f64, r_eff: f64, m_eff: f64) -> HertzRoots {
        let q = (r_eff * overlap.max(0.0)).sqrt();
        HertzRoots {
            q,
            root_sn_m: (2.0 * youngs_eff * m_eff * q).sqrt(),
        }
    }

    #[inline(always)]
    fn damping(&self, c: &PairCoefficients, roots: &HertzRoots) -> f64 {
        2.0 * SQRT_5_6 * c.damping_ratio_normal * roots.root_sn_m
    }

    /// S_n = 2 Y* √(R* δ).
    #[inline(always)]
    fn tangent_stiffness(&self, c: &PairCoefficients, roots: &HertzRoots) -> f64 {
        2.0 * c.youngs_eff * roots.q
    }

    #[inline(always)]
    fn with_damping_scaled(&self, roots: HertzRoots, factor: f64) -> HertzRoots {
        HertzRoots {
            root_sn_m: factor * roots.root_sn_m,
            ..roots
        }
    }

    #[inline(always)]
    fn response(
        &self,
        c: &PairCoefficients,
        roots: &HertzRoots,
        overlap: f64,
        u: f64,
        r_eff: f64,
        m_eff: f64,
        dt: f64,
    ) -> Option<NormalResponse> {
        let w = window(overlap, u, dt)?;
        let mut r = NormalResponse::default();
        // √(S_n m*) at the current overlap (zero if open)
        let HertzRoots { q, root_sn_m } = *roots;
        if overlap > 0.0 {
            r.elastic_force = 4.0 / 3.0 * c.youngs_eff * q * overlap;
            r.elastic_energy = 0.4 * r.elastic_force * overlap;
            r.normal_stiffness = 4.0 / 3.0 * c.youngs_eff * q;
            r.tangential_stiffness = 8.0 * c.shear_eff * q;
            r.tangential_damping =
                2.0 * SQRT_5_6 * c.damping_ratio_tangential * root_sn_m * c.shear_ratio_root;
        }
        let force = match w {
            Window::Closed => {
                r.elastic_force + 2.0 * SQRT_5_6 * c.damping_ratio_normal * root_sn_m * u
            }
            Window::Partial { hi } => {
                // mean of K δ^{3/2} + D δ^{1/4} u over the closed part of the window
                let sqrt_r = r_eff.sqrt();
                let sqrt_ym = (2.0 * c.youngs_eff * m_eff).sqrt();
                let stiff = 4.0 / 3.0 * c.youngs_eff * sqrt_r;
                let damp = 2.0 * SQRT_5_6 * c.damping_ratio_normal * sqrt_ym * sqrt_r.sqrt();
                let sqrt_hi = hi.sqrt();
                stiff * hi * hi * sqrt_hi / (2.5 * u.abs() * dt)
                    + damp * u.signum() * hi * sqrt_hi.sqrt() / (1.25 * dt)
            }
        };
        r.force = clamp(force, self.no_attraction);
        Some(r)
    }
}

/// Linear spring–dashpot: k_n = (16/15) √R* Y* (15 m* v_c² / (16 √R* Y*))^{1/5},
/// γ_n = 2 ζ √(m* k_n) (equal to LIGGGHTS' √(4 m* k_n / (1 + (π/ln e)²))), k_t = k_n,
/// γ_t = γ_n (LIGGGHTS' `hooke` defaults).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Hooke {
    /// Characteristic impact speed v_c [m/s].
    pub characteristic_velocity: f64,
    /// Clamp F_n ≥ 0.
    pub no_attraction: bool,
}

impl Hooke {
    /// Normal stiffness k_n [N/m] for effective Y* [Pa], R* [m], m* [kg].
    #[inline(always)]
    pub fn stiffness(&self, youngs_eff: f64, r_eff: f64, m_eff: f64) -> f64 {
        let sy = r_eff.sqrt() * youngs_eff;
        let vc = self.characteristic_velocity;
        16.0 / 15.0 * sy * (15.0 * m_eff * vc * vc / (16.0 * sy)).powf(0.2)
    }
}

/// The stiffness of the Hooke law and its root (independent of the overlap).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HookeRoots {
    /// k_n [N/m].
    pub stiffness: f64,
    /// √(m* k_n) [kg/s].
    pub root_mk: f64,
}

impl NormalModel for Hooke {
    type Roots = HookeRoots;

    #[inline(always)]
    fn roots(&self, youngs_eff: f64, _: f64, r_eff: f64, m_eff: f64) -> HookeRoots {
        let stiffness = self.stiffness(youngs_eff, r_eff, m_eff);
        HookeRoots {
            stiffness,
            root_mk: (m_eff * stiffness).sqrt(),
        }
    }

    #[inline(always)]
    fn damping(&self, c: &PairCoefficients, roots: &HookeRoots) -> f64 {
        2.0 * c.damping_ratio_normal * roots.root_mk
    }

    #[inline(always)]
    fn tangent_stiffness(&self, _: &PairCoefficients, roots: &HookeRoots) -> f64 {
        roots.stiffness
    }

    #[inline(always)]
    fn with_damping_scaled(&self, roots: HookeRoots, factor: f64) -> HookeRoots {
        HookeRoots {
            root_mk: factor * roots.root_mk,
            ..roots
        }
    }

    #[inline(always)]
    fn response(
        &self,
        c: &PairCoefficients,
        roots: &HookeRoots,
        overlap: f64,
        u: f64,
        _: f64,
        _: f64,
        dt: f64,
    ) -> Option<NormalResponse> {
        let w = window(overlap, u, dt)?;
        let k = roots.stiffness;
        let gamma = 2.0 * c.damping_ratio_normal * roots.root_mk;
        let mut r = NormalResponse::default();
        if overlap > 0.0 {
            r.elastic_force = k * overlap;
            r.elastic_energy = 0.5 * k * overlap * overlap;
            r.normal_stiffness = k;
            r.tangential_stiffness = k;
            r.tangential_damping = 2.0 * c.damping_ratio_tangential * roots.root_mk;
        }
        let force = match w {
            Window::Closed => r.elastic_force + gamma * u,
            Window::Partial { hi } => {
                k * hi * hi / (2.0 * u.abs() * dt) + gamma * u.signum() * hi / dt
            }
        };
        r.force = clamp(force, self.no_attraction);
        Some(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coeffs() -> PairCoefficients {
        PairCoefficients {
            youngs_eff: 3.7333e10,
            shear_eff: 1.0e10,
            damping_ratio_normal: 0.0,
            damping_ratio_tangential: 0.0,
            shear_ratio_root: 1.0,
            ..Default::default()
        }
    }

    /// physics.md §2: the elastic Hertz force is (4/3) Y* √R* δ^{3/2}.
    #[test]
    fn hertz_point_force_matches_formula() {
        let c = coeffs();
        let d = 1e-6;
        let h = Hertz::default();
        let roots = h.roots(c.youngs_eff, d, 1.25e-3, 1e-4);
        let r = h.response(&c, &roots, d, 0.0, 1.25e-3, 1e-4, 1e-9).unwrap();
        let expected = 4.0 / 3.0 * c.youngs_eff * (1.25e-3f64).sqrt() * d.powf(1.5);
        assert!((r.force - expected).abs() / expected < 1e-14);
        assert!((r.tangential_stiffness - 8.0 * c.shear_eff * (1.25e-3 * d).sqrt()).abs() < 1e-3);
    }

    /// The averaged force over a window that the contact just enters is the exact mean of
    /// the elastic law along the linear trajectory.
    #[test]
    fn partial_window_is_exact_mean() {
        let c = coeffs();
        let (u, dt) = (1.0, 1e-7);
        let overlap = 0.2 * u * dt; // closed from s = -0.2 dt to +0.5 dt
        let h = Hertz::default();
        let roots = h.roots(c.youngs_eff, overlap, 1e-3, 1e-4);
        let r = h.response(&c, &roots, overlap, u, 1e-3, 1e-4, dt).unwrap();
        let stiff = 4.0 / 3.0 * c.youngs_eff * (1e-3f64).sqrt();
        // numeric mean by the midpoint rule over the closed part
        let n = 200_000;
        let (a, b) = (-0.2 * dt, 0.5 * dt);
        let mut sum = 0.0;
        for k in 0..n {
            let s = a + (k as f64 + 0.5) * (b - a) / n as f64;
            sum += stiff * (overlap + u * s).powf(1.5);
        }
        let mean = sum * (b - a) / n as f64 / dt;
        assert!((r.force - mean).abs() / mean < 1e-8);
    }
}
