//! Materials, per-pair properties and the mixing rules of physics.md §1.
use crate::error::DemError;

/// Index of a material in the [`MaterialTable`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct MaterialId(pub u16);

/// An isotropic elastic material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus Y [Pa].
    pub youngs_modulus: f64,
    /// Poisson ratio ν [-], in (-1, 0.5).
    pub poisson_ratio: f64,
    /// Density ρ [kg/m³].
    pub density: f64,
}

impl Material {
    /// A material with Young's modulus [Pa], Poisson ratio [-] and density [kg/m³], checked.
    pub fn new(youngs_modulus: f64, poisson_ratio: f64, density: f64) -> Result<Self, DemError> {
        let m = Material {
            youngs_modulus,
            poisson_ratio,
            density,
        };
        m.validate(0)?;
        Ok(m)
    }

    fn validate(&self, index: usize) -> Result<(), DemError> {
        let bad = |reason: &str| DemError::InvalidMaterial {
            material: index,
            reason: reason.into(),
        };
        if !(self.youngs_modulus.is_finite() && self.youngs_modulus > 0.0) {
            return Err(bad("Young's modulus must be positive and finite"));
        }
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(bad("Poisson ratio must lie in (-1, 0.5)"));
        }
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(bad("density must be positive and finite"));
        }
        Ok(())
    }

    /// Shear modulus G = Y / (2(1 + ν)) [Pa].
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// This material's share of 1/Y*: (1 − ν²)/Y [1/Pa] (physics.md §1).
    pub fn normal_compliance(&self) -> f64 {
        (1.0 - self.poisson_ratio * self.poisson_ratio) / self.youngs_modulus
    }

    /// This material's share of 1/G*: 2(2 − ν)(1 + ν)/Y [1/Pa] (physics.md §1).
    pub fn shear_compliance(&self) -> f64 {
        2.0 * (2.0 - self.poisson_ratio) * (1.0 + self.poisson_ratio) / self.youngs_modulus
    }
}

/// Effective Young's modulus Y* [Pa] of two bodies given their compliances (physics.md §1).
/// A rigid body contributes zero compliance.
pub fn effective_youngs_modulus(compliance_i: f64, compliance_j: f64) -> f64 {
    1.0 / (compliance_i + compliance_j)
}

/// Effective shear modulus G* [Pa] from the two shear compliances (physics.md §1).
pub fn effective_shear_modulus(shear_compliance_i: f64, shear_compliance_j: f64) -> f64 {
    1.0 / (shear_compliance_i + shear_compliance_j)
}

/// Effective radius R* [m]: 1/R* = 1/R_i + 1/R_j.
#[inline]
pub fn effective_radius(r_i: f64, r_j: f64) -> f64 {
    r_i * r_j / (r_i + r_j)
}

/// Effective mass m* [kg]: 1/m* = 1/m_i + 1/m_j.
#[inline]
pub fn effective_mass(m_i: f64, m_j: f64) -> f64 {
    m_i * m_j / (m_i + m_j)
}

/// β = ln e / √(ln² e + π²) of physics.md §2, in (−1, 0]; β = 0 for e = 1.
pub fn restitution_beta(restitution: f64) -> f64 {
    let l = restitution.ln();
    l / (l * l + std::f64::consts::PI * std::f64::consts::PI).sqrt()
}

/// Properties of a pair of materials (LIGGGHTS `peratomtypepair`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairProperties {
    /// Coefficient of restitution e [-], 0 < e ≤ 1.
    pub restitution: f64,
    /// Coulomb friction coefficient μ [-], ≥ 0.
    pub friction: f64,
    /// Rolling friction coefficient μ_r [-], ≥ 0 (used by a rolling model only).
    pub rolling_friction: f64,
    /// SJKR cohesion energy density k_c [J/m³], ≥ 0 (used by SJKR only).
    pub cohesion_energy_density: f64,
}

impl PairProperties {
    /// Restitution and friction, no rolling friction, no cohesion.
    pub fn new(restitution: f64, friction: f64) -> Self {
        PairProperties {
            restitution,
            friction,
            rolling_friction: 0.0,
            cohesion_energy_density: 0.0,
        }
    }
}

/// Materials and the symmetric table of their pair properties.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialTable {
    materials: Vec<Material>,
    pairs: Vec<Option<PairProperties>>,
}

impl MaterialTable {
    /// A table of the given materials with no pair properties set yet.
    pub fn new(materials: Vec<Material>) -> Self {
        let n = materials.len();
        MaterialTable {
            materials,
            pairs: vec![None; n * n],
        }
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// Whether the table holds no material.
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// The material of an id.
    pub fn material(&self, id: MaterialId) -> &Material {
        &self.materials[id.0 as usize]
    }

    /// Sets the properties of the pair (a, b) and (b, a), checked.
    pub fn set_pair(
        &mut self,
        a: MaterialId,
        b: MaterialId,
        p: PairProperties,
    ) -> Result<(), DemError> {
        let (ia, ib) = (a.0 as usize, b.0 as usize);
        let bad = |reason: &str| DemError::InvalidPair {
            a: ia,
            b: ib,
            reason: reason.into(),
        };
        if ia >= self.len() || ib >= self.len() {
            return Err(bad("unknown material"));
        }
        if !(p.restitution > 0.0 && p.restitution <= 1.0) {
            return Err(bad("restitution must lie in (0, 1]"));
        }
        if !(p.friction.is_finite() && p.friction >= 0.0) {
            return Err(bad("friction must be non-negative"));
        }
        if !(p.rolling_friction.is_finite() && p.rolling_friction >= 0.0) {
            return Err(bad("rolling friction must be non-negative"));
        }
        if !(p.cohesion_energy_density.is_finite() && p.cohesion_energy_density >= 0.0) {
            return Err(bad("cohesion energy density must be non-negative"));
        }
        let n = self.len();
        self.pairs[ia * n + ib] = Some(p);
        self.pairs[ib * n + ia] = Some(p);
        Ok(())
    }

    /// The properties of the pair (a, b), if set.
    pub fn pair(&self, a: MaterialId, b: MaterialId) -> Option<PairProperties> {
        self.pairs[a.0 as usize * self.len() + b.0 as usize]
    }

    /// Checks every material and that every pair that can meet has its properties: each pair
    /// of `particle` materials and each particle material against each `wall` material (walls
    /// never meet walls).
    pub fn validate(&self, particle: &[MaterialId], wall: &[MaterialId]) -> Result<(), DemError> {
        for (i, m) in self.materials.iter().enumerate() {
            m.validate(i)?;
        }
        for &a in particle {
            for &b in particle.iter().chain(wall) {
                if self.pair(a, b).is_none() {
                    return Err(DemError::InvalidPair {
                        a: a.0 as usize,
                        b: b.0 as usize,
                        reason: "restitution and friction are not given for this pair".into(),
                    });
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// physics.md §1 and the restitution README: Y* = E/(2(1−ν²)) for equal materials.
    #[test]
    fn mixing_rules_for_equal_materials() {
        let m = Material::new(1e7, 0.3, 2500.0).unwrap();
        let y = effective_youngs_modulus(m.normal_compliance(), m.normal_compliance());
        let g = effective_shear_modulus(m.shear_compliance(), m.shear_compliance());
        assert!((y - 5.4945e6).abs() / 5.4945e6 < 1e-4);
        assert!((g - 1.1312e6).abs() / 1.1312e6 < 1e-4);
    }

    #[test]
    fn beta_limits() {
        assert_eq!(restitution_beta(1.0), 0.0);
        assert!(restitution_beta(1e-12) > -1.0);
    }
}
