//! The plots of a sweep directory: each headline number of `sweep.csv` against the first
//! swept value, one curve per combination of the other swept values.
use std::path::Path;

use crate::chart::{line_chart, Axes, Series};
use crate::table::SweepTable;
use crate::{PlotError, Report};

/// Writes `sweep_<number>.png` for each headline column with at least one value that is not
/// the same in every run.
pub(crate) fn sweep(dir: &Path, out: &Path, report: &mut Report) -> Result<(), PlotError> {
    let path = dir.join("sweep.csv");
    let table = SweepTable::read(&path)?;
    let Some(axis) = table.axes.first() else {
        return Err(PlotError::file(&path, "no swept column before `directory`"));
    };
    // The first axis's values as numbers, or (for words such as `rigid`) their rank in order
    // of first appearance.
    let mut words: Vec<&str> = Vec::new();
    for (values, _) in &table.runs {
        if values[0].trim().parse::<f64>().is_err() && !words.contains(&values[0].as_str()) {
            words.push(values[0].as_str());
        }
    }
    let x_of = |v: &str| -> f64 {
        v.trim()
            .parse()
            .unwrap_or_else(|_| words.iter().position(|w| *w == v).expect("collected above") as f64)
    };
    let x_label = if words.is_empty() {
        axis.clone()
    } else {
        let ranks: Vec<String> = words
            .iter()
            .enumerate()
            .map(|(i, w)| format!("{i} = {w}"))
            .collect();
        format!("{axis} ({})", ranks.join(", "))
    };
    for (k, number) in table.numbers.iter().enumerate() {
        let mut values = table.runs.iter().filter_map(|(_, numbers)| numbers[k]);
        if let Some(first) = values.next() {
            if table.runs.len() > 1 && values.all(|y| y == first) {
                report
                    .skipped
                    .push(format!("sweep `{number}`: the same in every run"));
                continue;
            }
        }
        let mut series: Vec<Series> = Vec::new();
        for (values, numbers) in &table.runs {
            let Some(y) = numbers[k] else { continue };
            let label = if values.len() > 1 {
                let others: Vec<String> = table.axes[1..]
                    .iter()
                    .zip(&values[1..])
                    .map(|(a, v)| format!("{a}={v}"))
                    .collect();
                others.join(", ")
            } else {
                number.clone()
            };
            match series.iter_mut().find(|s| s.label == label) {
                Some(s) => s.points.push((x_of(&values[0]), y)),
                None => series.push(Series {
                    label,
                    points: vec![(x_of(&values[0]), y)],
                }),
            }
        }
        if series.is_empty() {
            report
                .skipped
                .push(format!("sweep `{number}`: no run has a value"));
            continue;
        }
        for s in &mut series {
            s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        let title = format!("{number} against {axis}");
        let axes = Axes {
            title: &title,
            x: &x_label,
            y: number,
        };
        let name: String = number
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect();
        report.written.push(line_chart(
            &out.join(format!("sweep_{name}.png")),
            &axes,
            &series,
            true,
        )?);
    }
    Ok(())
}
