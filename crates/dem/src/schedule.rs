//! The task scheduler of the DEM step: [`map_balanced`] runs colours of dependent tasks (the
//! pair slabs, their wall contacts and updates) on the thread pool in runs of measured work,
//! with results in task order whatever the thread count.
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// Measured work of a region [s] below which [`map_balanced`] runs it on the calling thread:
/// waking the pool's other threads costs tens of µs on a virtual machine, more than they
/// would save on such a region.
const SERIAL_BELOW: f64 = 50e-6;

/// Spin iterations (one `PAUSE` each, some tens of ns on current x86) a thread waits for the
/// others of a region before it yields its core.
const SPIN_LIMIT: u32 = 100_000;

/// One thread's contiguous run of the items of one colour; the thread takes them from its end
/// (the back if `backward`), others from the far end.
struct Run {
    items: std::ops::Range<usize>,
    backward: bool,
}

impl Run {
    /// The run's `j`-th item from its owner's end (`far`: from the far end).
    fn item(&self, j: usize, far: bool) -> usize {
        if self.backward != far {
            self.items.end - 1 - j
        } else {
            self.items.start + j
        }
    }
}

/// Maps `f` over `items` on the thread pool and returns the results in item order.
///
/// The items come in colours of `colour_len` items each, in order; item k may start only
/// once the items `waits_for(k)` of earlier colours are done (the items of a colour must not
/// wait for each other). Each thread starts on a contiguous run of every colour, cut at equal
/// shares of `cost`, the smoothed measured time of each item in earlier calls [s] (reset to
/// `estimate` when the item count changes). A thread takes the first ready item of its own
/// run of the earliest colour with one left, else one from the far end of another thread's
/// run; so a mispredicted run costs at most about one item of idling, and a thread that has
/// finished the first colour goes on with the second where its items are ready, rather than
/// waiting for the other threads. Runs of measured work, rather than one stolen task per item,
/// keep the threads from idling at the join and from falling asleep before the next region:
/// slabs are few and their costs differ. An item of the last colour runs right after the item
/// that readies it, on the same thread (its data still in cache), until at most one item of
/// the earlier colours per thread is left unclaimed: from then on the last colour's items,
/// small ones, wait to fill the threads' idle time at the region's end. Which thread runs an
/// item never changes a result. An item that panics stops the other threads once their
/// ready items are done (the items waiting for it would never be ready), and the panic is
/// re-raised here.
pub(crate) fn map_balanced<I: Send, O: Send>(
    items: Vec<I>,
    colour_len: &[usize],
    waits_for: impl Fn(usize) -> std::ops::Range<usize>,
    cost: &mut Vec<f64>,
    estimate: impl Fn(usize) -> f64,
    f: impl Fn(I) -> O + Sync,
) -> Vec<O> {
    let n = items.len();
    debug_assert_eq!(colour_len.iter().sum::<usize>(), n);
    let deps = Dependencies::new(colour_len, waits_for);
    let threads = rayon::current_num_threads();
    if threads == 1 {
        return in_order(items, &deps, |_, item| f(item));
    }
    let fresh = cost.len() != n;
    if !fresh && cost.iter().sum::<f64>() < SERIAL_BELOW {
        // timed, so that the region goes parallel again once its work has grown
        return in_order(items, &deps, |k, item| {
            let (out, seconds) = timed(&f, item);
            cost[k] = smoothed(cost[k], seconds, false);
            out
        });
    }
    if fresh {
        *cost = (0..n).map(estimate).collect();
    }
    // runs by colour, then thread: the first colour's runs start at the threads' common
    // boundaries (whose tasks the next colour's items across them wait for), the next
    // colour's at the far ends, where the first colour ended
    let mut runs = Vec::with_capacity(colour_len.len() * threads);
    let mut first = 0;
    for (c, &len) in colour_len.iter().enumerate() {
        let colour = &cost[first..first + len];
        let total: f64 = colour.iter().sum::<f64>().max(f64::MIN_POSITIVE);
        // the run holding each item's midpoint in the cumulative cost (non-decreasing)
        let mut counts = vec![0usize; threads];
        let mut before = 0.0;
        for &c in colour {
            let run = ((before + 0.5 * c) / total * threads as f64) as usize;
            counts[run.min(threads - 1)] += 1;
            before += c;
        }
        let backward_run = if c % 2 == 0 { 0 } else { threads - 1 };
        for (t, count) in counts.into_iter().enumerate() {
            runs.push(Run {
                items: first..first + count,
                backward: t == backward_run,
            });
            first += count;
        }
    }
    let (waiting, last_from) = (&deps.waiting, deps.last_from);
    let claimed: Vec<AtomicBool> = (0..n).map(|_| AtomicBool::new(false)).collect();
    let claimed_count = AtomicUsize::new(0);
    // how many items before the last colour are still unclaimed
    let unclaimed_earlier = AtomicUsize::new(last_from);
    // the first ready item of `run` from one end that this thread wins
    let claim_in = |run: &Run, far: bool| {
        (0..run.items.len()).map(|j| run.item(j, far)).find(|&k| {
            !claimed[k].load(Ordering::Relaxed)
                && waiting[k].load(Ordering::Acquire) == 0
                && !claimed[k].swap(true, Ordering::AcqRel)
        })
    };
    let claim = |t: usize| {
        let k = runs.chunks(threads).find_map(|colour| {
            claim_in(&colour[t], false)
                .or_else(|| (1..threads).find_map(|r| claim_in(&colour[(t + r) % threads], true)))
        })?;
        claimed_count.fetch_add(1, Ordering::AcqRel);
        if k < last_from {
            unclaimed_earlier.fetch_sub(1, Ordering::AcqRel);
        }
        Some(k)
    };
    let slots: Vec<Mutex<Option<I>>> = items.into_iter().map(|i| Mutex::new(Some(i))).collect();
    let (started, finished) = (AtomicUsize::new(0), AtomicUsize::new(0));
    // set by a thread whose item panicked: the items that wait for that item never become
    // ready, so the others stop instead of spinning, and the pool re-raises the panic
    let aborted = AtomicBool::new(false);
    // one list per thread, merged here: a parallel flatten would split the lists into jobs of
    // their own, whose joins cost more than the merge
    let per_thread: Vec<Vec<(usize, O, f64)>> = (0..threads)
        .into_par_iter()
        .map(|t| {
            started.fetch_add(1, Ordering::AcqRel);
            // counts this thread finished however it leaves, by a panic too
            let done = Finished {
                finished: &finished,
                aborted: &aborted,
            };
            let mut out = Vec::new();
            let mut follow_ups = Vec::new();
            loop {
                if let Some(k) = follow_ups.pop().or_else(|| claim(t)) {
                    let item = slots[k].lock().unwrap_or_else(|e| e.into_inner()).take();
                    if let Some(item) = item {
                        let (result, seconds) = timed(&f, item);
                        out.push((k, result, seconds));
                    }
                    // the last colour's items this one readies, while they are not needed to
                    // fill the region's end, follow it on this thread, whose cache holds their
                    // data
                    let follow = unclaimed_earlier.load(Ordering::Acquire) > threads;
                    for later in deps.last_ready_after(k) {
                        if follow && !claimed[later].swap(true, Ordering::AcqRel) {
                            claimed_count.fetch_add(1, Ordering::AcqRel);
                            follow_ups.push(later);
                        }
                    }
                } else if claimed_count.load(Ordering::Acquire) == n
                    || aborted.load(Ordering::Acquire)
                {
                    break;
                } else {
                    // the items left wait for items under way
                    std::hint::spin_loop();
                }
            }
            drop(done);
            // once every run is under way, a thread that is done waits for the others here,
            // spinning: parked in the pool it would sleep and cost a wake-up at the join and
            // at the next region (tens of µs on a virtual machine). A run not yet started is
            // left to the pool, which may have to run it on this thread. Past the spin limit
            // (more threads than cores) the wait yields its core.
            if started.load(Ordering::Acquire) == threads {
                let mut spins = 0u32;
                while finished.load(Ordering::Acquire) < threads {
                    if spins < SPIN_LIMIT {
                        spins += 1;
                        std::hint::spin_loop();
                    } else {
                        std::thread::yield_now();
                    }
                }
            }
            out
        })
        .collect();
    let mut results: Vec<Option<O>> = (0..n).map(|_| None).collect();
    for (k, out, seconds) in per_thread.into_iter().flatten() {
        cost[k] = smoothed(cost[k], seconds, fresh);
        results[k] = Some(out);
    }
    every_item(results)
}

/// Counts a thread of a [`map_balanced`] region finished when dropped, and marks the region
/// aborted if the thread is unwinding from a panic in an item.
struct Finished<'a> {
    finished: &'a AtomicUsize,
    aborted: &'a AtomicBool,
}

impl Drop for Finished<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.aborted.store(true, Ordering::Release);
        }
        self.finished.fetch_add(1, Ordering::AcqRel);
    }
}

/// Which items of a [`map_balanced`] region wait for which.
struct Dependencies {
    /// Items each item still waits for.
    waiting: Vec<AtomicUsize>,
    /// Item k unblocks the items `unblocks[unblocks_start[k]..unblocks_start[k + 1]]`.
    unblocks_start: Vec<usize>,
    unblocks: Vec<usize>,
    /// The first item of the last colour.
    last_from: usize,
}

impl Dependencies {
    /// The dependencies of items in colours of `colour_len` items, item k waiting for the
    /// items `waits_for(k)`.
    fn new(colour_len: &[usize], waits_for: impl Fn(usize) -> std::ops::Range<usize>) -> Self {
        let n: usize = colour_len.iter().sum();
        let waiting = (0..n)
            .map(|k| AtomicUsize::new(waits_for(k).len()))
            .collect();
        let mut unblocks_start = vec![0usize; n + 1];
        for k in 0..n {
            for a in waits_for(k) {
                unblocks_start[a + 1] += 1;
            }
        }
        for k in 0..n {
            unblocks_start[k + 1] += unblocks_start[k];
        }
        let mut unblocks = vec![0usize; unblocks_start[n]];
        let mut next = unblocks_start.clone();
        for k in 0..n {
            for a in waits_for(k) {
                unblocks[next[a]] = k;
                next[a] += 1;
            }
        }
        Dependencies {
            waiting,
            unblocks_start,
            unblocks,
            last_from: n - colour_len.last().copied().unwrap_or(0),
        }
    }

    /// Marks item `k` done and returns the items of the last colour that this makes ready
    /// (the earlier colours' items are taken in run order once ready).
    fn last_ready_after(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        self.unblocks[self.unblocks_start[k]..self.unblocks_start[k + 1]]
            .iter()
            .copied()
            .filter(|&later| {
                // every dependant counts the item done, whatever its colour
                self.waiting[later].fetch_sub(1, Ordering::AcqRel) == 1 && later >= self.last_from
            })
    }
}

/// Maps `g(k, item)` over the `items` on this thread and returns the results in item order.
/// The items run in order, except that each item of the last colour runs as soon as it is
/// ready, right after the item that readied it, whose data are still in cache.
fn in_order<I, O>(items: Vec<I>, deps: &Dependencies, mut g: impl FnMut(usize, I) -> O) -> Vec<O> {
    let mut slots: Vec<Option<I>> = items.into_iter().map(Some).collect();
    let mut out: Vec<Option<O>> = slots.iter().map(|_| None).collect();
    let mut next = Vec::new();
    for k in 0..slots.len() {
        next.push(k);
        while let Some(k) = next.pop() {
            if let Some(item) = slots[k].take() {
                out[k] = Some(g(k, item));
                next.extend(deps.last_ready_after(k));
            }
        }
    }
    every_item(out)
}

/// The results of a region, in item order, every item having run once.
fn every_item<O>(results: Vec<Option<O>>) -> Vec<O> {
    results
        .into_iter()
        .map(|o| o.expect("every item runs once"))
        .collect()
}

/// `f(item)` and the time it took [s].
fn timed<I, O>(f: &impl Fn(I) -> O, item: I) -> (O, f64) {
    let start = std::time::Instant::now();
    let out = f(item);
    (out, start.elapsed().as_secs_f64())
}

/// The measured time of an item [s] smoothed into its earlier `cost` [s] (replaced when
/// `fresh`): smoothing over a few steps rides out a preempted item.
fn smoothed(cost: f64, seconds: f64, fresh: bool) -> f64 {
    const KEEP: f64 = 0.75;
    if fresh {
        seconds
    } else {
        KEEP * cost + (1.0 - KEEP) * seconds
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::map_balanced;
    use std::time::Duration;

    /// Runs `f` on a pool of `threads` threads in a thread of its own and returns its result,
    /// or `None` if it has not returned within `limit` (a hang: the thread is left behind).
    pub(crate) fn within<T: Send + 'static>(
        threads: usize,
        limit: Duration,
        f: impl FnOnce() -> T + Send + 'static,
    ) -> Option<T> {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let _ = tx.send(pool.install(f));
        });
        rx.recv_timeout(limit).ok()
    }

    /// Whatever the thread count, however uneven the items and however wrong the first
    /// estimate (the second one puts almost all work on the first item, so that the first run
    /// holds it alone and its thread then takes the others from the far end of the next run),
    /// the results come back in item order, every item once, every item of the later colours
    /// starts after the items it waits for have finished, and the cost vector holds one
    /// measured time per item [s].
    #[test]
    fn balanced_map_keeps_item_order_and_waits() {
        use std::sync::atomic::{AtomicBool, Ordering};
        let estimates: [fn(usize) -> f64; 2] = [|k| (k * k) as f64, |k| ((32 - k) as f64).powi(8)];
        // the pair colours' pattern: item 9 + m waits for items m − 1 and m of the first nine,
        // and update 17 + s for the second-colour item that completes slab s
        let waits_for = |k: usize| match (k.checked_sub(17), k.checked_sub(9)) {
            (Some(s), _) => 9 + s.div_ceil(2)..10 + s.div_ceil(2),
            (_, Some(m)) => m.max(1) - 1..(m + 1).min(9),
            _ => 0..0,
        };
        for (threads, estimate) in [1, 2, 3]
            .into_iter()
            .flat_map(|t| estimates.map(|e| (t, e)))
        {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut cost = Vec::new();
            for round in 0..3 {
                let items: Vec<usize> = (0..32).collect();
                let done: Vec<AtomicBool> = (0..32).map(|_| AtomicBool::new(false)).collect();
                let out = pool.install(|| {
                    map_balanced(items, &[9, 8, 15], waits_for, &mut cost, estimate, |k| {
                        let ready = waits_for(k).all(|a| done[a].load(Ordering::Acquire));
                        // uneven work: the last items of each colour cost the most
                        let mut x = 0u64;
                        for i in 0..((k % 9) as u64 * 4_000) {
                            x = x.wrapping_mul(31).wrapping_add(i);
                        }
                        done[k].store(true, Ordering::Release);
                        (k, ready, std::hint::black_box(x) | 1)
                    })
                });
                let order: Vec<usize> = out.iter().map(|o| o.0).collect();
                assert_eq!(
                    order,
                    (0..32).collect::<Vec<_>>(),
                    "threads {threads} round {round}"
                );
                assert!(out.iter().all(|o| o.1), "threads {threads} round {round}");
                if threads > 1 {
                    assert_eq!(cost.len(), 32);
                    // measured seconds (far below 1) replace the estimates after one call
                    assert!(cost.iter().all(|&c| (0.0..1.0).contains(&c)), "{cost:?}");
                }
            }
        }
    }

    /// An item that panics while the items of the later colours wait for it: the other
    /// threads stop instead of spinning for ever, and the panic reaches the caller, at every
    /// thread count (before the fix, 2 or more threads never returned). The limit of 20 s is
    /// some thousand times the region's run time.
    #[test]
    fn a_panicking_item_stops_the_region_and_reaches_the_caller() {
        let waits_for = |k: usize| match k.checked_sub(4) {
            Some(m) => m.max(1) - 1..(m + 1).min(4),
            None => 0..0,
        };
        for threads in [1, 2, 3] {
            let outcome = within(threads, Duration::from_secs(20), move || {
                std::panic::catch_unwind(|| {
                    let mut cost = Vec::new();
                    map_balanced(
                        (0..9).collect(),
                        &[4, 5],
                        waits_for,
                        &mut cost,
                        |_| 1.0,
                        |k| {
                            assert_ne!(k, 1, "item {k} fails");
                            k
                        },
                    )
                })
                .map_err(|payload| *payload.downcast::<String>().unwrap())
            });
            let message = outcome.expect("the region hangs").unwrap_err();
            assert_eq!(
                message,
                "assertion `left != right` failed: item 1 fails\n  left: 1\n right: 1"
            );
        }
    }
}
