//! The material of a wall, shared by every wall kind.
use crate::materials::MaterialId;

/// The material of a wall and whether it is rigid (no compliance term in Y*, G*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallMaterial {
    /// Material for the pair properties (restitution, friction) and, unless rigid, the moduli.
    pub material: MaterialId,
    /// Rigid: the wall adds no compliance to Y* and G* (physics.md §7, Chung & Ooi test 2).
    pub rigid: bool,
}
