//! The one run loop of every time-stepped scene (the DEM, a plate on its own, both coupled):
//! advances a [`Stepped`] system to its step count on one output schedule and hands each
//! frame to the run's outputs, which observe the system ([`Observe`]).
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
}

/// No output.
impl<S> Observe<S> for () {
    fn observe(&mut self, _: &S) -> Result<(), IoError> {
        Ok(())
    }

    fn sync(&mut self) -> Result<(), IoError> {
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
}

/// Advances `system` to `schedule.total` steps. Each output observes it at t = 0, at the
/// first step at or after every multiple of `schedule.every`, and at the last step;
/// `progress` gets the fraction done after each frame and every 0.5 % of the steps. The
/// steps between two such events run in one [`Stepped::advance`] (the one before a frame
/// runs alone, so that the frame falls on its first step). A failing step stops the loop
/// with `Ok(Some(failure))`, the outputs synced up to the last good state; an output error
/// returns at once.
pub(crate) fn drive<S: Stepped>(
    system: &mut S,
    schedule: Schedule,
    outputs: &mut [&mut dyn Observe<S>],
    progress: &mut dyn FnMut(f64, &S),
) -> Result<Option<S::Failure>, IoError> {
    let frame = |system: &S, outputs: &mut [&mut dyn Observe<S>]| {
        outputs.iter_mut().try_for_each(|o| o.observe(system))
    };
    frame(system, outputs)?;
    progress(0.0, system);
    let Schedule { total, step, every } = schedule;
    let mut next_output = every;
    let report_every = (total / 200).max(1);
    let mut failure = None;
    while system.steps() < total {
        let event = system.steps_to_event();
        let steps = system.steps();
        let to_time = |t: f64| ((t - system.time()) / step).floor().max(0.0) as u64;
        let chunk = (total - steps)
            .min(report_every - steps % report_every)
            .min(to_time(next_output).saturating_sub(1))
            .min(event)
            .max(1);
        if let Err(e) = system.advance(chunk) {
            failure = Some(e);
            break;
        }
        let last = system.steps() == total;
        let is_frame = last || system.time() >= next_output - 1e-6 * step;
        if is_frame {
            while next_output <= system.time() + 1e-6 * step {
                next_output += every;
            }
            frame(system, outputs)?;
        }
        if is_frame || system.steps() % report_every == 0 {
            progress(system.steps() as f64 / total as f64, system);
        }
    }
    outputs.iter_mut().try_for_each(|o| o.sync())?;
    Ok(failure)
}
