//! The contact law, composed of sub-models in LAMMPS' fixed order: normal (elastic plus
//! damping, resolved within the step, optionally clamped to no attraction), then tangential
//! (Coulomb-limited). Each family is a trait; "off" models are zero-sized.
//!
//! # Time integration of the contact
//! By default ([`ContactVelocity::Lagged`]) the forces at step n+1 are evaluated with the
//! half-step velocity, as LIGGGHTS does, which keeps velocity Verlet's stability region. With
//! [`ContactVelocity::Predicted`] they see the velocity predicted at t_{n+1}
//! (`v_half + Δt/2 · a_n`): the damping force is then second-order accurate instead of
//! lagging by half a step, but the stable step is smaller (`docs/stability.md`). A contact that
//! starts or ends within the kick interval [t − Δt/2, t + Δt/2] receives the average of its
//! force over the part of the interval in which it is closed, integrated in closed form along
//! the linear overlap trajectory δ(s) = δ + u s. Together these return the input restitution
//! within 1 % at Δt = t_c/50 with the predicted velocities (physics.md §8;
//! `tests/restitution_table.rs`).
pub mod calibration;
pub mod cohesion;
pub mod law;
pub mod normal;
pub mod rolling;
pub mod tangential;

pub use cohesion::{CohesionModel, NoCohesion, Sjkr};
pub(crate) use law::LedgerParts;
pub use law::{ContactForce, ContactLaw, Kinematics, LawHistory, Trial};
pub use normal::{Hertz, Hooke, NormalModel, NormalResponse};
pub use rolling::{NoRolling, Rolling, RollingInput, RollingModel, RollingResponse};
pub use tangential::{Frictionless, MindlinHistory, TangentialModel, TangentialResponse};

/// Whether the contacts book their energies for the ledger ([`Ledger`]) or not
/// ([`NoLedger`]): a run that writes no energy series skips that arithmetic and the
/// tangential spring's energy slot (8 bytes per listed pair).
pub trait Bookkeeping:
    Copy + Default + Send + Sync + std::fmt::Debug + PartialEq + 'static
{
    /// Whether energies are booked.
    const ACTIVE: bool;
    /// History of the Mindlin spring: ξ + Δt/2 v_t (or ξ) [m] and, when booked, the energy it
    /// stores [J].
    type Spring: ContactHistory + AsRef<[f64]> + AsMut<[f64]>;
}

/// Contacts book their energies (the default).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Ledger;

impl Bookkeeping for Ledger {
    const ACTIVE: bool = true;
    type Spring = [f64; 4];
}

/// Contacts book no energies.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NoLedger;

impl Bookkeeping for NoLedger {
    const ACTIVE: bool = false;
    type Spring = [f64; 3];
}

use crate::error::DemError;
use crate::materials::{restitution_beta, MaterialTable, PairProperties};
use tephra_io::checkpoint::{CheckpointError, StateReader, StateWriter};

/// The normal sub-model chosen by a scene.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum NormalChoice {
    /// Hertz with δ^{1/4} damping (LIGGGHTS `hertz`), physics.md §2.
    #[default]
    Hertz,
    /// Linear spring–dashpot (LIGGGHTS `hooke`), physics.md §3, stiffness derived from a
    /// characteristic impact speed [m/s].
    Hooke {
        /// Characteristic impact speed v_c [m/s].
        characteristic_velocity: f64,
    },
}

/// The tangential sub-model chosen by a scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TangentialChoice {
    /// No tangential force.
    None,
    /// Mindlin spring with history and Coulomb limit (LIGGGHTS `tangential history`).
    #[default]
    History,
}

/// The cohesion sub-model chosen by a scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CohesionChoice {
    /// No cohesion.
    #[default]
    None,
    /// SJKR with the pair's cohesion energy density (physics.md §4).
    Sjkr,
}

/// The rolling-resistance sub-model chosen by a scene.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RollingChoice {
    /// No rolling resistance.
    #[default]
    None,
    /// Constant directional torque (physics.md §5).
    ConstantTorque,
    /// Elastic–plastic spring–dashpot (physics.md §5) with viscous damping ratio η_r [-].
    ElasticPlastic {
        /// Viscous damping ratio η_r [-] (Ai et al. use 0.3).
        damping_ratio: f64,
    },
}

/// Which velocities the contact forces at t + Δt are evaluated with (`docs/stability.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ContactVelocity {
    /// The half-step velocities v½, ω½, as LIGGGHTS' `nve/sphere` does, and the tangential
    /// spring by the rectangle rule ξ += Δt v_t½ (it then moves exactly with the contact
    /// point): the stability region of plain velocity Verlet, ω Δt < 2 (√(1 + ζ²) − ζ) for a
    /// damped contact. The damping lags half a step, so the realized restitution falls short
    /// of the input one at coarse steps (−4.5 % at e = 0.1, Δt = t_c/50: physics.md §8).
    #[default]
    Lagged,
    /// The velocities predicted at t + Δt, v½ + Δt/2 a_n, and the trapezoidal tangential
    /// spring: the restitution is the input one (within 1 % at t_c/50), but the region is
    /// smaller, by up to a half for strongly damped contacts (ω Δt < 0.732 against 1.141 at
    /// e = 0.1), and the undamped tangential spring grows slowly at any step.
    Predicted,
}

/// The full contact-law choice of a scene.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactChoice {
    /// Normal sub-model.
    pub normal: NormalChoice,
    /// Tangential sub-model.
    pub tangential: TangentialChoice,
    /// Cohesion sub-model.
    pub cohesion: CohesionChoice,
    /// Rolling-resistance sub-model.
    pub rolling: RollingChoice,
    /// Clamp the normal force to F_n ≥ 0 (no attraction, LIGGGHTS `limitForce on`); the
    /// damping is then recalibrated so that the input restitution is still returned.
    pub no_attraction: bool,
    /// No viscous damping of the tangential spring (LIGGGHTS `tangential_damping off`):
    /// friction then dissipates by Coulomb slip only. The explicit tangential damping limits
    /// the step in dense beds, where it acts on the collective rotation of the spheres.
    pub no_tangential_damping: bool,
    /// Book no contact energies (elastic, dissipated, cohesion, wall work): for runs that
    /// write no energy series, which then run faster and hold 8 bytes less per listed pair.
    /// Kinetic and potential energy are still reported.
    pub no_energy_ledger: bool,
    /// The velocities the contact forces are evaluated with (default: lagged, the robust one).
    pub velocity: ContactVelocity,
}

/// Per material-pair coefficients, precomputed once.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairCoefficients {
    /// Effective Young's modulus Y* [Pa].
    pub youngs_eff: f64,
    /// Effective shear modulus G* [Pa].
    pub shear_eff: f64,
    /// Normal damping ratio ζ_n = −β (recalibrated when the force is clamped) [-].
    pub damping_ratio_normal: f64,
    /// Tangential damping ratio ζ_t = −β(e) [-].
    pub damping_ratio_tangential: f64,
    /// √(4 G*/Y*) [-]: the ratio √(S_t/S_n) of the Hertz–Mindlin stiffnesses.
    pub shear_ratio_root: f64,
    /// Coulomb friction coefficient μ [-].
    pub friction: f64,
    /// Rolling friction coefficient μ_r [-].
    pub rolling_friction: f64,
    /// EPSD rolling damping ratio η_r [-].
    pub rolling_damping: f64,
    /// SJKR cohesion energy density k_c [J/m³].
    pub cohesion_energy_density: f64,
}

impl PairCoefficients {
    /// Coefficients for moduli compliances `(normal_i + normal_j)`, `(shear_i + shear_j)` [1/Pa]
    /// and the pair's properties, under the given contact choice.
    pub fn new(
        normal_compliance: f64,
        shear_compliance: f64,
        p: &PairProperties,
        choice: &ContactChoice,
    ) -> Self {
        let zeta = -restitution_beta(p.restitution);
        let zeta_n = if choice.no_attraction {
            calibration::clamped_damping_ratio(p.restitution, choice.normal.ode_law())
        } else {
            zeta
        };
        PairCoefficients {
            youngs_eff: 1.0 / normal_compliance,
            shear_eff: 1.0 / shear_compliance,
            shear_ratio_root: (4.0 * normal_compliance / shear_compliance).sqrt(),
            damping_ratio_normal: zeta_n,
            damping_ratio_tangential: if choice.no_tangential_damping {
                0.0
            } else {
                zeta
            },
            friction: p.friction,
            rolling_friction: p.rolling_friction,
            rolling_damping: match choice.rolling {
                RollingChoice::ElasticPlastic { damping_ratio } => damping_ratio,
                _ => 0.0,
            },
            cohesion_energy_density: p.cohesion_energy_density,
        }
    }
}

impl NormalChoice {
    /// The dimensionless contact law of this model (for calibration).
    pub fn ode_law(&self) -> calibration::OdeLaw {
        match self {
            NormalChoice::Hertz => calibration::OdeLaw::Hertz,
            NormalChoice::Hooke { .. } => calibration::OdeLaw::Hooke,
        }
    }
}

/// Square table of [`PairCoefficients`] for all particle material pairs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PairTable {
    n: usize,
    table: Vec<PairCoefficients>,
}

impl PairTable {
    /// Builds the table for every pair of materials that has its properties set; pairs
    /// without properties are rejected if they are `used`.
    pub fn build(materials: &MaterialTable, choice: &ContactChoice) -> Result<Self, DemError> {
        let n = materials.len();
        let mut table = vec![PairCoefficients::default(); n * n];
        for a in 0..n {
            for b in 0..n {
                let (ia, ib) = (
                    crate::materials::MaterialId(a as u16),
                    crate::materials::MaterialId(b as u16),
                );
                if let Some(p) = materials.pair(ia, ib) {
                    let (ma, mb) = (materials.material(ia), materials.material(ib));
                    table[a * n + b] = PairCoefficients::new(
                        ma.normal_compliance() + mb.normal_compliance(),
                        ma.shear_compliance() + mb.shear_compliance(),
                        &p,
                        choice,
                    );
                }
            }
        }
        Ok(PairTable { n, table })
    }

    /// Coefficients of the material pair (a, b).
    #[inline]
    pub fn get(&self, a: u16, b: u16) -> &PairCoefficients {
        &self.table[a as usize * self.n + b as usize]
    }
}

/// Per-contact state whose default value means "no contact".
pub trait ContactHistory: Copy + Default + Send + Sync + PartialEq + std::fmt::Debug {
    /// Whether this is bitwise the default state (cheaper than `==` on floats, which must
    /// treat NaN and −0 specially; the pair kernel asks it for every listed pair).
    fn is_empty(&self) -> bool;
    /// Appends the state's bits to a checkpoint section.
    fn save(&self, w: &mut StateWriter);
    /// Reads back a state written by [`ContactHistory::save`].
    fn restore(r: &mut StateReader) -> Result<Self, CheckpointError>;
}

impl ContactHistory for () {
    #[inline(always)]
    fn is_empty(&self) -> bool {
        true
    }

    fn save(&self, _: &mut StateWriter) {}

    fn restore(_: &mut StateReader) -> Result<Self, CheckpointError> {
        Ok(())
    }
}

impl<const K: usize> ContactHistory for [f64; K]
where
    [f64; K]: Default,
{
    #[inline(always)]
    fn is_empty(&self) -> bool {
        self.iter().fold(0, |bits, x| bits | x.to_bits()) == 0
    }

    fn save(&self, w: &mut StateWriter) {
        self.iter().for_each(|&x| w.f64(x));
    }

    fn restore(r: &mut StateReader) -> Result<Self, CheckpointError> {
        let mut out = [0.0; K];
        for x in &mut out {
            *x = r.f64()?;
        }
        Ok(out)
    }
}

impl<A: ContactHistory, B: ContactHistory> ContactHistory for (A, B) {
    #[inline(always)]
    fn is_empty(&self) -> bool {
        self.0.is_empty() & self.1.is_empty()
    }

    fn save(&self, w: &mut StateWriter) {
        self.0.save(w);
        self.1.save(w);
    }

    fn restore(r: &mut StateReader) -> Result<Self, CheckpointError> {
        Ok((A::restore(r)?, B::restore(r)?))
    }
}

/// What one contact evaluation produced, for the energy ledger.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactEnergy {
    /// Elastic energy stored in the contact (normal plus tangential spring) [J].
    pub elastic: f64,
    /// Energy dissipated by normal damping during this step [J].
    pub damping: f64,
    /// Energy dissipated by the tangential and rolling sub-models (damping, slip) [J].
    pub friction: f64,
    /// Change of the cohesion potential during this step [J].
    pub cohesion: f64,
}

impl std::ops::AddAssign for ContactEnergy {
    fn add_assign(&mut self, o: Self) {
        self.elastic += o.elastic;
        self.damping += o.damping;
        self.friction += o.friction;
        self.cohesion += o.cohesion;
    }
}
