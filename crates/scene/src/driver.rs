//! The one run loop of every time-stepped scene (the DEM, a plate on its own, both coupled):
//! advances a [`Stepped`] system to its step count on one output schedule and hands each
//! frame to the run's outputs, which observe the system ([`Observe`]), and each checkpoint
//! to the run's writer of checkpoints ([`Control`]).
use std::sync::atomic::{AtomicBool, Ordering};
use tephra_io::checkpoint::{CheckpointError, StateReader, StateWriter};
use tephra_io::prelude::IoError;

/// A system the run loop advances in steps of a fixed Δt.
pub(crate) trait Stepped {
    /// What a step can fail with; the loop stops there and returns it.
    type Failure;
    /// Steps taken.
    fn steps(&self) -> u64;
    /// Simulated time \[s\].
    fn time(&self) -> f64;
    /// Steps that may run in one call before the system needs the loop back, at least 1
    /// (a stream's next particle due); default unlimited.
    fn steps_to_event(&mut self) -> u64 {
        u64::MAX
    }
    /// Advances `n` steps and handles what falls due at their end.
    fn advance(&mut self, n: u64) -> Result<(), Self::Failure>;
}

/// An output of the run loop: written at t = 0, on the schedule and at the end.
pub(crate) trait Observe<S> {
    /// Writes the frame of `system` at its current time.
    fn observe(&mut self, system: &S) -> Result<(), IoError>;
    /// Writes out what is pending and fsyncs (the end of a run, successful or not).
    fn sync(&mut self) -> Result<(), IoError>;
    /// Syncs (so that what it records is durable) and appends the output's state to a
    /// checkpoint section: the lengths of its series, its frame counter and what its next
    /// frame needs.
    fn save_state(&mut self, w: &mut StateWriter) -> Result<(), IoError>;
}

/// No output.
impl<S> Observe<S> for () {
    fn observe(&mut self, _: &S) -> Result<(), IoError> {
        Ok(())
    }

    fn sync(&mut self) -> Result<(), IoError> {
        Ok(())
    }

    fn save_state(&mut self, _: &mut StateWriter) -> Result<(), IoError> {
        Ok(())
    }
}

/// When the loop stops and writes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Schedule {
    /// Steps to take.
    pub(crate) total: u64,
    /// Δt \[s\].
    pub(crate) step: f64,
    /// Simulated seconds between frames.
    pub(crate) every: f64,
    /// Simulated seconds between checkpoints (`None`: only on an interrupt).
    pub(crate) checkpoint_every: Option<f64>,
}

/// The loop's own state, which a checkpoint records: the times of the next frame and of the
/// next checkpoint \[s\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LoopState {
    /// Time of the next frame \[s\].
    pub(crate) next_output: f64,
    /// Time of the next checkpoint \[s\] (infinite without a checkpoint schedule).
    pub(crate) next_checkpoint: f64,
}

impl LoopState {
    /// Appends the state to a checkpoint section.
    pub(crate) fn save(&self, w: &mut StateWriter) {
        w.f64(self.next_output);
        w.f64(self.next_checkpoint);
    }

    /// Reads a state written by [`LoopState::save`].
    pub(crate) fn restore(r: &mut StateReader) -> Result<Self, CheckpointError> {
        Ok(LoopState {
            next_output: r.f64()?,
            next_checkpoint: r.f64()?,
        })
    }
}

/// Writes a checkpoint of the system, its outputs and the loop's state.
pub(crate) type WriteCheckpoint<'a, S> =
    &'a mut dyn FnMut(&S, &mut [&mut dyn Observe<S>], &LoopState) -> Result<(), IoError>;

/// How the loop checkpoints, stops early and resumes.
pub(crate) struct Control<'a, S> {
    /// Set (by a SIGINT handler) to stop after the current chunk of steps with a checkpoint.
    pub(crate) interrupt: Option<&'a AtomicBool>,
    /// The loop state of the checkpoint the system was restored from: the frame at the
    /// resumed time was written before, so the loop goes on without one.
    pub(crate) resume: Option<LoopState>,
    /// Writes a checkpoint.
    pub(crate) write: WriteCheckpoint<'a, S>,
}

/// How the loop ended.
#[derive(Debug)]
pub(crate) enum Stop<F> {
    /// Every step taken.
    Done,
    /// A step failed; the outputs are synced up to the last good state.
    Failed(F),
    /// The interrupt was set: a checkpoint was written after the last step taken.
    Interrupted,
}

/// Advances `system` to `schedule.total` steps. Each output observes it at t = 0 (unless
/// resumed), at the first step at or after every multiple of `schedule.every`, and at the
/// last step; a checkpoint is written after the frame, if any, at the first step at or after
/// every multiple of `schedule.checkpoint_every`, and when the interrupt is found set after a
/// chunk of steps (the loop then stops). `progress` gets the fraction done after each frame
/// and every 0.5 % of the steps. The steps between two such events run in one
/// [`Stepped::advance`] (the one before a frame or checkpoint runs alone, so that the event
/// falls on its first step). A failing step stops the loop with `Stop::Failed`, the outputs
/// synced up to the last good state; an output error returns at once.
pub(crate) fn drive<S: Stepped>(
    system: &mut S,
    schedule: Schedule,
    outputs: &mut [&mut dyn Observe<S>],
    progress: &mut dyn FnMut(f64, &S),
    control: Control<'_, S>,
) -> Result<Stop<S::Failure>, IoError> {
    let frame = |system: &S, outputs: &mut [&mut dyn Observe<S>]| {
        outputs.iter_mut().try_for_each(|o| o.observe(system))
    };
    let Schedule {
        total,
        step,
        every,
        checkpoint_every,
    } = schedule;
    let mut state = match control.resume {
        Some(state) => state,
        None => {
            frame(system, outputs)?;
            LoopState {
                next_output: every,
                next_checkpoint: checkpoint_every.unwrap_or(f64::INFINITY),
            }
        }
    };
    progress(system.steps() as f64 / total.max(1) as f64, system);
    let report_every = (total / 200).max(1);
    let mut stop = Stop::Done;
    let interrupted = || control.interrupt.is_some_and(|i| i.load(Ordering::Relaxed));
    // the first step at or after time `t`, and the next multiple of `every` past it
    let due = |t: f64, time: f64| time >= t - 1e-6 * step;
    let next = |mut t: f64, every: f64, time: f64| {
        while t <= time + 1e-6 * step {
            t += every;
        }
        t
    };
    while system.steps() < total {
        let event = system.steps_to_event();
        let steps = system.steps();
        let to_time = |t: f64| ((t - system.time()) / step).floor().max(0.0) as u64;
        let chunk = (total - steps)
            .min(report_every - steps % report_every)
            .min(to_time(state.next_output).saturating_sub(1))
            .min(to_time(state.next_checkpoint).saturating_sub(1))
            .min(event)
            .max(1);
        if let Err(e) = system.advance(chunk) {
            stop = Stop::Failed(e);
            break;
        }
        let last = system.steps() == total;
        let is_frame = last || due(state.next_output, system.time());
        if is_frame {
            state.next_output = next(state.next_output, every, system.time());
            frame(system, outputs)?;
        }
        let stopping = !last && interrupted();
        if let Some(c) = checkpoint_every.filter(|_| due(state.next_checkpoint, system.time())) {
            state.next_checkpoint = next(state.next_checkpoint, c, system.time());
            (control.write)(system, outputs, &state)?;
        } else if stopping {
            (control.write)(system, outputs, &state)?;
        }
        if is_frame || system.steps() % report_every == 0 {
            progress(system.steps() as f64 / total as f64, system);
        }
        if stopping {
            stop = Stop::Interrupted;
            break;
        }
    }
    outputs.iter_mut().try_for_each(|o| o.sync())?;
    Ok(stop)
}
