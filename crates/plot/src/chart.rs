//! Line charts written as PNG with plotters' bitmap backend, and the label font.
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;

use crate::PlotError;

/// Width and height of every PNG \[px\].
pub const SIZE: (u32, u32) = (1024, 640);

/// One labelled curve: (x, y) points, drawn in order; non-finite points are left out.
#[derive(Debug, Clone)]
pub(crate) struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A curve from parallel x and y columns.
    pub fn new(label: impl Into<String>, x: &[f64], y: &[f64]) -> Self {
        Series {
            label: label.into(),
            points: x.iter().copied().zip(y.iter().copied()).collect(),
        }
    }
}

/// The axes and title of a chart.
pub(crate) struct Axes<'a> {
    pub title: &'a str,
    pub x: &'a str,
    pub y: &'a str,
}

/// Where the label font is looked for when `TEPHRA_PLOT_FONT` is unset.
const FONT_PATHS: [&str; 5] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/Library/Fonts/Arial Unicode.ttf",
];

/// Registers the label font once per process: `TEPHRA_PLOT_FONT`, else the first of
/// [`FONT_PATHS`] that exists.
fn register_font() -> Result<(), PlotError> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    let candidates: Vec<String> = match std::env::var("TEPHRA_PLOT_FONT") {
        Ok(p) => vec![p],
        Err(_) => FONT_PATHS.iter().map(|p| p.to_string()).collect(),
    };
    let result = FONT.get_or_init(|| {
        let Some(bytes) = candidates.iter().find_map(|p| std::fs::read(p).ok()) else {
            return Err(String::new());
        };
        // Read once per process and kept for its lifetime, as the font table requires.
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| "not a readable TrueType font".to_string())
    });
    match result {
        Ok(()) => Ok(()),
        Err(reason) if reason.is_empty() => Err(PlotError::NoFont {
            searched: candidates,
        }),
        Err(reason) => Err(PlotError::file(&candidates[0], reason.clone())),
    }
}

/// The smallest and largest finite value of `values`, widened if they coincide.
fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return None;
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-12)
    };
    Some((lo - pad, hi + pad))
}

/// Draws `series` as lines (and, with `markers`, a dot at each point) into the PNG at
/// `path`; an empty chart (no finite point) is an error.
pub(crate) fn line_chart(
    path: &Path,
    axes: &Axes,
    series: &[Series],
    markers: bool,
) -> Result<PathBuf, PlotError> {
    register_font()?;
    let finite = |s: &Series| -> Vec<(f64, f64)> {
        s.points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect()
    };
    let all: Vec<(f64, f64)> = series.iter().flat_map(finite).collect();
    let (Some(xr), Some(yr)) = (
        range(all.iter().map(|p| p.0)),
        range(all.iter().map(|p| p.1)),
    ) else {
        return Err(PlotError::file(
            path,
            format!("{}: no finite value to plot", axes.title),
        ));
    };
    let draw = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_path_buf(),
        reason: e.to_string(),
    };
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| draw(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(axes.title, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(96)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|e| draw(&e))?;
    chart
        .configure_mesh()
        .x_desc(axes.x)
        .y_desc(axes.y)
        .x_label_formatter(&|v| format!("{v:.3e}"))
        .y_label_formatter(&|v| format!("{v:.3e}"))
        .draw()
        .map_err(|e| draw(&e))?;
    for (i, s) in series.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let points = finite(s);
        chart
            .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))
            .map_err(|e| draw(&e))?
            .label(s.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        if markers {
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(|e| draw(&e))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .draw()
        .map_err(|e| draw(&e))?;
    root.present().map_err(|e| draw(&e))?;
    Ok(path.to_path_buf())
}
