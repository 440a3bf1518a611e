//! What stops a run besides a non-finite state: the deepest overlap, and the domain the
//! particles must stay in (issue 25 item 6), with what a removed particle took with it.
use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Default of [`Limits::max_overlap`], and the bound on the overlaps of the initial state
/// that [`crate::simulation::Simulation::build`] checks: a contact that overlaps, or can overlap within the
/// step, by more than this fraction of the smaller radius is a blow-up. Hertz' law is a
/// small-strain result (physics.md §2); docs/stability.md §10 gives what the examples reach.
pub const OVERLAP_LIMIT: f64 = 0.5;

/// What stops a run besides a non-finite state ([`crate::simulation::Simulation::set_limits`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest overlap plus the step's reach, as a fraction of the smaller radius (a
    /// particle's against a wall) [-]; default [`OVERLAP_LIMIT`].
    pub max_overlap: f64,
    /// The box (min, max corners [m]) the particle centres must stay in; a particle that
    /// leaves it is removed ([`crate::simulation::Simulation::left_domain`]). `None`: no bound.
    pub domain: Option<(V3, V3)>,
    /// Whether a particle leaving the domain is an error ([`crate::error::DemError::LeftDomain`]) rather
    /// than removed.
    pub fail_on_leaving: bool,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_overlap: OVERLAP_LIMIT,
            domain: None,
            fail_on_leaving: false,
        }
    }
}

/// A particle removed on leaving the domain, as it was at its removal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Left {
    /// Stable id.
    pub id: u32,
    /// Step at which it was removed.
    pub step: u64,
    /// Position [m] (after the drift of the step) and velocity [m/s] (at the half step).
    pub position: V3,
    /// Velocity [m/s].
    pub velocity: V3,
    /// Its kinetic (translational and rotational) plus gravitational potential energy [J],
    /// which leaves the ledger with it.
    pub energy: f64,
}

/// The deepest contact of an evaluation: particle `i`, partner `j` (`None`: a wall), overlap
/// [m], and (overlap + reach) / smaller radius [-], the fraction [`Limits::max_overlap`]
/// bounds.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Deepest {
    pub i: usize,
    pub j: Option<usize>,
    pub overlap: f64,
    pub fraction: f64,
}

impl Deepest {
    /// The contact of `i` and `j` at `overlap` [m], `reach` [m] and smaller radius `r_min` [m].
    #[inline(always)]
    pub fn new(i: usize, j: Option<usize>, overlap: f64, reach: f64, r_min: f64) -> Self {
        Deepest {
            i,
            j,
            overlap,
            fraction: (overlap + reach) / r_min,
        }
    }

    /// Whether a contact at `depth` (overlap + reach) [m] and smaller radius `r_min` [m] is
    /// deeper than `than` (any contact is deeper than none).
    #[inline(always)]
    pub fn deeper_than(than: Option<Deepest>, depth: f64, r_min: f64) -> bool {
        depth > than.map_or(0.0, |d| d.fraction) * r_min
    }

    /// The deeper of `a` and `b`, `a` on a tie (merged in a fixed order, the contact named is
    /// the same at any thread count).
    pub fn deeper(a: Option<Deepest>, b: Option<Deepest>) -> Option<Deepest> {
        match (a, b) {
            (Some(x), Some(y)) if y.fraction > x.fraction => Some(y),
            (x, y) => x.or(y),
        }
    }
}
