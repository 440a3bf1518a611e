//! tephra-plot: PNG plots of a run or sweep directory, drawn with plotters' bitmap backend
//! (no Python, no system plotting library; labels use a TrueType font read at run time).
//!
//! [`plot_dir`] writes into `DIR/plots/`:
//! - `energy.png`: every column of `energy.csv` (the energy ledger) against time;
//! - `wall_<name>.png`: each wall's instantaneous normal force from `walls.csv` next to the
//!   windowed one, ΔJ_n/Δt over each output interval; `pressure_<name>.png` for a mesh wall:
//!   the same divided by its area (from `summary.json`), the windowed one from
//!   `pressure_<name>.csv`;
//! - `speed_histograms.png`: the distribution of particle speeds |v| at chosen times, read
//!   from the `particles.pvd` frames;
//! - `plate_deflection.png` and `plate_support.png`: a plate's probe deflections u_z
//!   (`plate.csv`) and support reaction (`plate_support.csv`), when the run writes them;
//! - `sweep_<number>.png` for a sweep directory (`sweep.csv`): each headline number against
//!   the swept value.
//!
//! A missing or malformed file is a [`PlotError`] naming the file and, for a CSV, its line.
#![forbid(unsafe_code)]

mod chart;
mod error;
mod run_plots;
mod sweep_plots;
pub mod table;

use std::path::{Path, PathBuf};

pub use chart::SIZE;
pub use error::PlotError;

/// What to plot.
#[derive(Debug, Clone)]
pub struct PlotOptions {
    /// Times \[s\] of the speed histograms (the nearest frame each); empty: four frames
    /// evenly spread over the run.
    pub histogram_times: Vec<f64>,
    /// Bins of each speed histogram, from 0 to the largest speed (≥ 1).
    pub bins: usize,
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            histogram_times: Vec::new(),
            bins: 30,
        }
    }
}

/// The PNGs written and the plots left out, with why.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// The PNG files written.
    pub written: Vec<PathBuf>,
    /// One line per plot left out (`no plate_support.csv in this run`).
    pub skipped: Vec<String>,
}

/// Plots the run or sweep in `dir` into `dir/plots/` (created if needed).
///
/// A directory with none of `sweep.csv`, `walls.csv`, `energy.csv`, `plate.csv` is an error.
pub fn plot_dir(dir: &Path, options: &PlotOptions) -> Result<Report, PlotError> {
    if !dir.is_dir() {
        return Err(PlotError::file(dir, "not a directory"));
    }
    if options.bins == 0 {
        return Err(PlotError::file(dir, "histogram bins must be at least 1"));
    }
    let out = dir.join("plots");
    std::fs::create_dir_all(&out)
        .map_err(|e| PlotError::file(&out, format!("cannot create: {e}")))?;
    let mut report = Report::default();
    if dir.join("sweep.csv").exists() {
        sweep_plots::sweep(dir, &out, &mut report)?;
        return Ok(report);
    }
    let particles = dir.join("walls.csv").exists() || dir.join("energy.csv").exists();
    if !particles && !dir.join("plate.csv").exists() && !dir.join("plate_support.csv").exists() {
        return Err(PlotError::file(
            dir,
            "no tephra output to plot (none of sweep.csv, walls.csv, energy.csv, plate.csv)",
        ));
    }
    if particles {
        let summary = read_summary(&dir.join("summary.json"))?;
        run_plots::energy(dir, &out, &mut report)?;
        run_plots::walls(dir, &out, summary.as_ref(), &mut report)?;
        run_plots::speeds(dir, &out, options, &mut report)?;
    }
    run_plots::plate(dir, &out, &mut report)?;
    Ok(report)
}

/// `summary.json`, if there is one; invalid JSON is an error at its line.
fn read_summary(path: &Path) -> Result<Option<serde_json::Value>, PlotError> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(None);
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| PlotError::Line {
            path: path.to_path_buf(),
            line: e.line(),
            reason: format!("not valid JSON: {e}"),
        })
}
