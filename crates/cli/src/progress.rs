//! The progress line of a run: a bar, the simulated time, the recent steps per second, the
//! particle count and an ETA from the steps remaining at the recent rate (which follows a
//! stream's growing cost); a static or modal plate solve shows its phase instead.
use indicatif::{ProgressBar, ProgressStyle};
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Wall-clock span of the step-rate samples behind the ETA \[s\].
const RATE_WINDOW: Duration = Duration::from_secs(10);

/// The progress line of one run (hidden if quiet).
pub struct RunProgress {
    bar: ProgressBar,
    /// Steps of the whole run.
    total_steps: u64,
    /// (when, steps done) over the last [`RATE_WINDOW`].
    samples: VecDeque<(Instant, u64)>,
}

impl RunProgress {
    /// The line of a run of `total_steps` steps, hidden if `quiet`.
    pub fn new(quiet: bool, total_steps: u64) -> Self {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new(1000)
        };
        let template = "{bar:30} {percent:>3}% {msg}";
        bar.set_style(ProgressStyle::with_template(template).expect("a valid progress template"));
        RunProgress {
            bar,
            total_steps,
            samples: VecDeque::new(),
        }
    }

    /// Steps per wall-clock second over the recent samples, after recording `steps` now.
    fn recent_rate(&mut self, steps: u64) -> Option<f64> {
        let now = Instant::now();
        self.samples.push_back((now, steps));
        while self.samples.len() > 2 && now - self.samples[0].0 > RATE_WINDOW {
            self.samples.pop_front();
        }
        let (t0, s0) = *self.samples.front()?;
        let seconds = (now - t0).as_secs_f64();
        (seconds > 0.0 && steps > s0).then(|| (steps - s0) as f64 / seconds)
    }

    /// Shows `fraction` done at simulated time `time` \[s\] after `steps` steps, with
    /// `particles` particles (`None` for a plate on its own).
    pub fn update(&mut self, fraction: f64, time: f64, steps: u64, particles: Option<usize>) {
        let rate = self.recent_rate(steps);
        self.bar.set_position((fraction * 1000.0).round() as u64);
        let mut msg = format!("t = {time:.4e} s");
        if let Some(r) = rate {
            msg += &format!(", {r:.3e} steps/s");
        }
        if let Some(n) = particles {
            msg += &format!(", {n} particles");
        }
        if let Some(r) = rate {
            let left = self.total_steps.saturating_sub(steps) as f64 / r;
            msg += &format!(", ETA {}", clock(left));
        }
        self.bar.set_message(msg);
    }

    /// Shows the phase a solve has begun (`factorising`, `solving`, `writing`), ticking the
    /// elapsed time while it lasts.
    pub fn phase(&self, name: &str) {
        let style = ProgressStyle::with_template("{spinner} {msg} [{elapsed}]")
            .expect("a valid progress template");
        self.bar.set_style(style);
        self.bar.set_message(name.to_string());
        self.bar.enable_steady_tick(Duration::from_millis(200));
    }

    /// Clears the line.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// `seconds` as `1h 02m`, `3m 05s` or `42s`.
fn clock(seconds: f64) -> String {
    let s = seconds.round() as u64;
    match s {
        s if s >= 3600 => format!("{}h {:02}m", s / 3600, s % 3600 / 60),
        s if s >= 60 => format!("{}m {:02}s", s / 60, s % 60),
        s => format!("{s}s"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clock_reads_hours_minutes_seconds() {
        assert_eq!(clock(42.4), "42s");
        assert_eq!(clock(185.0), "3m 05s");
        assert_eq!(clock(3720.0), "1h 02m");
    }

    #[test]
    fn the_eta_is_the_steps_left_at_the_recent_rate() {
        let mut p = RunProgress::new(true, 1000);
        p.samples
            .push_back((Instant::now() - Duration::from_secs(2), 0));
        // 200 steps in the last 2 s: 100 steps/s, 800 steps left: 8 s
        let rate = p.recent_rate(200).unwrap();
        assert!((rate - 100.0).abs() < 1.0, "{rate}");
        // samples older than the window give way: 20 s ago 0 steps, 1 s ago 200, now 300
        let mut p = RunProgress::new(true, 1000);
        let now = Instant::now();
        p.samples.push_back((now - Duration::from_secs(20), 0));
        p.samples.push_back((now - Duration::from_secs(1), 200));
        let rate = p.recent_rate(300).unwrap();
        assert!(
            (rate - 100.0).abs() < 2.0,
            "the recent 100 steps/s, not 15: {rate}"
        );
    }
}
