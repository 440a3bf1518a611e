//! The pair-colour regions of an evaluation: the tasks of the even and odd slabs, the plane
//! and cylinder wall contacts of the odd slabs' tasks and the slab updates, scheduled by
//! [`map_balanced`].
use super::wall_contacts::{split_candidates, wall_range, RangeCandidates, WallPartial};
use super::{Deepest, EngineImpl};
use crate::contact::{
    CohesionModel, ContactEnergy, ContactLaw, LawHistory, NormalModel, PairTable, RollingModel,
    TangentialModel,
};
use crate::integrator::{split_mut, ParticleRange, RangeOutcome, SlabLeases, Update};
use crate::neighbor::NeighborList;
use crate::pair_kernel::PairContext;
use crate::schedule::map_balanced;

/// The pair-history slice of every slab.
type SlabHistories<'a, H> = Vec<&'a mut [H]>;

/// Which pair colours a region of [`EngineImpl::pair_colours`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Colours {
    First,
    Second,
    Both,
}

/// A task of a pair-colour region: a pair task, with its index in its colour and the
/// histories of its slab, and for the second colour the wall candidates of its particles; or
/// the update of one slab once its forces are complete.
enum PairTask<'a, H> {
    First(usize, &'a mut [H]),
    Second(usize, &'a mut [H], Vec<RangeCandidates<'a, H>>),
    Update(usize),
}

/// What a task gave: a pair task its pairs' energies [J] and deepest contact, and for the
/// second colour its wall contacts; an update task the outcome of its update.
enum TaskOutput {
    First((ContactEnergy, Option<Deepest>)),
    Second((ContactEnergy, Option<Deepest>), WallPartial),
    Update(RangeOutcome),
}

/// What the pair colours of an evaluation gave: the energies [J] and deepest contact of each
/// colour, the wall contacts of every second-colour task and the outcome of their update.
#[derive(Default)]
pub(super) struct ColourResults {
    pub(super) first: (ContactEnergy, Option<Deepest>),
    pub(super) second: (ContactEnergy, Option<Deepest>),
    pub(super) walls: Vec<WallPartial>,
    pub(super) outcome: RangeOutcome,
}

impl<N: NormalModel, T: TangentialModel, C: CohesionModel, R: RollingModel> EngineImpl<N, T, C, R> {
    /// The pair kernel of this evaluation, the slab starts, the pair-history slice of every
    /// slab and the reference positions of the list.
    #[allow(clippy::type_complexity)]
    fn pair_context<'a>(
        law: &'a ContactLaw<N, T, C, R>,
        pairs: &'a PairTable,
        list: &'a mut NeighborList<LawHistory<T, R>>,
        uniform_material: Option<u16>,
        (dt, dt_history, reach): (f64, f64, f64),
    ) -> (
        PairContext<'a, N, T, C, R>,
        Vec<usize>,
        SlabHistories<'a, LawHistory<T, R>>,
        &'a [[f32; 3]],
    ) {
        let NeighborList {
            slab_start,
            row_start,
            partner,
            history_start,
            history,
            reference_position,
            ..
        } = list;
        let slab: Vec<usize> = slab_start.iter().map(|&s| s as usize).collect();
        let hist_cuts: Vec<usize> = slab.iter().map(|&s| history_start[s] as usize).collect();
        let kernel = PairContext {
            law,
            pairs,
            row_start,
            history_start,
            partner,
            dt,
            dt_history,
            reach,
            uniform_material,
        };
        (
            kernel,
            slab,
            split_mut(history, &hist_cuts),
            reference_position,
        )
    }

    /// The pair tasks of the `colours` of this evaluation. A first-colour task (even slab k)
    /// writes the particles of slabs k and k + 1. A second-colour task (odd slab k; slab 0
    /// has a task without pairs) writes slabs k and k + 1, then evaluates the plane and
    /// cylinder wall contacts of the particles whose pair forces it completed. With an
    /// `update`, a task per slab then integrates it. With both colours in one region, a
    /// second-colour task starts as soon as the two first-colour tasks that share its slabs
    /// are done.
    pub(super) fn pair_colours(
        &mut self,
        dt_history: f64,
        update: Option<Update>,
        colours: Colours,
    ) -> ColourResults {
        let dt = self.dt;
        let reach = self.reach;
        #[cfg(test)]
        let injected_panic = self
            .injected_panic
            .filter(|&(step, _)| step == self.step)
            .map(|(_, task)| task);
        let EngineImpl {
            law,
            pairs,
            particles: p,
            list,
            uniform_material,
            walls,
            wall_coeffs,
            wall_candidates,
            colour_cost,
            ledger_forces,
            ..
        } = self;
        let (kernel, slab, hist_slabs, reference_position) =
            Self::pair_context(law, pairs, list, *uniform_material, (dt, dt_history, reach));
        let ns = slab.len() - 1;
        let first_slabs = |a: usize| 2 * a..(2 * a + 2).min(ns);
        let second_slabs = |m: usize| match m {
            0 => 0..1,
            _ => 2 * m - 1..(2 * m + 1).min(ns),
        };
        let second_rows = |m: usize| match m {
            0 => 0..0,
            _ => slab[2 * m - 1]..slab[2 * m],
        };
        let (n_first, n_second) = (ns.div_ceil(2), 1 + ns / 2);
        let cuts: Vec<usize> = (0..n_second)
            .map(|m| slab[second_slabs(m).start])
            .chain([slab[ns]])
            .collect();
        // only the second colour evaluates walls: a first-colour region (mesh scenes) skips
        // the split, which the second-colour region does again
        let wall_ranges = match colours {
            Colours::First => (0..n_second).map(|_| Vec::new()).collect(),
            _ => split_candidates(wall_candidates, &cuts),
        };
        // first estimate of the work: listed pairs, for the second colour also wall
        // candidates, and for an update particles (each about one pair's cost)
        let candidates: Vec<usize> = wall_ranges
            .iter()
            .map(|w| w.iter().map(|c| c.0.len()).sum())
            .collect();
        let first_estimate = |a: usize| kernel.pairs_of(slab[2 * a]..slab[2 * a + 1]);
        let second_estimate = |m: usize| kernel.pairs_of(second_rows(m)) + candidates[m];
        // the slabs' histories alternate between the colours, slab 0 the first colour's
        let mut first_tasks = Vec::with_capacity(n_first);
        let mut second_hist: Vec<&mut [LawHistory<T, R>]> = vec![&mut []];
        for (k, hist) in hist_slabs.into_iter().enumerate() {
            if k % 2 == 0 {
                first_tasks.push(PairTask::First(k / 2, hist));
            } else {
                second_hist.push(hist);
            }
        }
        let mut second_tasks: Vec<_> = second_hist
            .into_iter()
            .zip(wall_ranges)
            .enumerate()
            .map(|(m, (hist, candidates))| PairTask::Second(m, hist, candidates))
            .collect();
        // index of the first second-colour task among the tasks
        let (mut tasks, mut colour_len, cost, second_from) = match colours {
            Colours::First => (first_tasks, vec![n_first], &mut colour_cost[0], usize::MAX),
            Colours::Second => (second_tasks, vec![n_second], &mut colour_cost[1], 0),
            Colours::Both => {
                first_tasks.append(&mut second_tasks);
                let len = vec![n_first, n_second];
                (first_tasks, len, &mut colour_cost[0], n_first)
            }
        };
        // with an update, a last colour updates each slab once the second-colour task that
        // completes it is done: small tasks that fill the threads' idle time at the region's end
        let update_from = tasks.len();
        if update.is_some() && colours != Colours::First {
            tasks.extend((0..ns).map(PairTask::Update));
            colour_len.push(ns);
        }
        let estimate = |k: usize| match (k.checked_sub(update_from), k.checked_sub(second_from)) {
            (Some(s), _) => (slab[s + 1] - slab[s]) as f64,
            (_, Some(m)) => second_estimate(m) as f64,
            _ => first_estimate(k) as f64,
        };
        // second-colour task m completes slabs 2m − 1 and 2m: it waits for first-colour
        // tasks m − 1 and m, and the updates of its slabs wait for it
        let waits_for = |k: usize| match (k.checked_sub(update_from), k.checked_sub(second_from)) {
            (Some(s), _) => {
                let m = second_from + s.div_ceil(2);
                m..m + 1
            }
            (_, Some(m)) if colours == Colours::Both => m.max(1) - 1..(m + 1).min(n_first),
            _ => 0..0,
        };
        let leases = SlabLeases::new(
            ParticleRange::all(p, reference_position, ledger_forces),
            &slab,
        );
        let walls = &walls.walls;
        let wall_coeffs = &wall_coeffs[..];
        let params = (dt, dt_history, reach);
        let results = map_balanced(
            tasks,
            &colour_len,
            waits_for,
            cost,
            estimate,
            |task| match task {
                PairTask::First(a, hist) => {
                    #[cfg(test)]
                    if injected_panic == Some(a) {
                        panic!("injected panic in pair task {a}");
                    }
                    let mut lease = leases.lease(first_slabs(a));
                    let mut range = lease.range();
                    let (view, acc) = range.view_and_accumulators();
                    let rows = slab[2 * a]..slab[2 * a + 1];
                    TaskOutput::First(kernel.slab(&view, rows, hist, acc))
                }
                PairTask::Second(m, hist, candidates) => {
                    let mut lease = leases.lease(second_slabs(m));
                    let mut range = lease.range();
                    let (view, acc) = range.view_and_accumulators();
                    let pairs = kernel.slab(&view, second_rows(m), hist, acc);
                    let walls = wall_range(law, walls, wall_coeffs, candidates, &mut range, params);
                    TaskOutput::Second(pairs, walls)
                }
                PairTask::Update(s) => {
                    let u = update.as_ref().expect("update tasks come with an update");
                    TaskOutput::Update(leases.lease(s..s + 1).range().integrate(u))
                }
            },
        );
        let mut out = ColourResults::default();
        for r in results {
            match r {
                TaskOutput::First(pairs) => add_result(&mut out.first, pairs),
                TaskOutput::Second(pairs, walls) => {
                    add_result(&mut out.second, pairs);
                    out.walls.push(walls);
                }
                TaskOutput::Update(outcome) => out.outcome = out.outcome.merge(outcome),
            }
        }
        out
    }
}

/// Adds a slab's energies to `sum` and keeps the deeper contact, the earlier on a tie (slabs
/// added in order, so that the contact named is the same at any thread count).
fn add_result(
    sum: &mut (ContactEnergy, Option<Deepest>),
    (e, b): (ContactEnergy, Option<Deepest>),
) {
    sum.0 += e;
    sum.1 = Deepest::deeper(sum.1, b);
}
