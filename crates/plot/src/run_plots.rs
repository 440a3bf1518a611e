//! The plots of one run's directory: energy ledger, wall forces and pressures, speed
//! histograms and the plate's probes and support reaction.
use std::path::Path;

use tephra_io::vtk_read::{read_pvd, read_vtp_point_vectors};

use crate::chart::{line_chart, Axes, Series};
use crate::table::Table;
use crate::{PlotError, PlotOptions, Report};

/// `energy.csv`: every ledger column against time.
pub(crate) fn energy(dir: &Path, out: &Path, report: &mut Report) -> Result<(), PlotError> {
    let Some(table) = optional_table(&dir.join("energy.csv"), report, "no energy ledger")? else {
        return Ok(());
    };
    let series = every_column_against_time(&table)?;
    let axes = Axes {
        title: "energy ledger",
        x: "time [s]",
        y: "energy [J]",
    };
    report
        .written
        .push(line_chart(&out.join("energy.png"), &axes, &series, false)?);
    Ok(())
}

/// `walls.csv`: per wall its instantaneous normal force next to the windowed one, the
/// normal impulse gained over each output interval divided by its length (ΔJ_n/Δt); per mesh
/// wall with its area in `summary.json`, the same as pressures, the windowed one from
/// `pressure_<name>.csv`.
pub(crate) fn walls(
    dir: &Path,
    out: &Path,
    summary: Option<&serde_json::Value>,
    report: &mut Report,
) -> Result<(), PlotError> {
    let Some(table) = optional_table(&dir.join("walls.csv"), report, "no wall forces")? else {
        return Ok(());
    };
    let time = table.require("time")?;
    let names: Vec<&str> = table
        .header
        .iter()
        .filter_map(|h| h.strip_suffix("_fn"))
        .collect();
    for name in names {
        let force = table.require(&format!("{name}_fn"))?;
        let impulse = table.require(&format!("{name}_jn"))?;
        let windowed: Vec<(f64, f64)> = (1..time.len())
            .map(|i| {
                (
                    time[i],
                    (impulse[i] - impulse[i - 1]) / (time[i] - time[i - 1]),
                )
            })
            .collect();
        let series = [
            Series::new("instantaneous F_n", &time, &force),
            Series {
                label: "windowed ΔJ_n/Δt".into(),
                points: windowed,
            },
        ];
        let title = format!("wall {name}: normal force");
        let axes = Axes {
            title: &title,
            x: "time [s]",
            y: "normal force [N]",
        };
        report.written.push(line_chart(
            &out.join(format!("wall_{name}.png")),
            &axes,
            &series,
            false,
        )?);
        let area = summary.and_then(|s| {
            s.get("mesh_walls")?
                .as_array()?
                .iter()
                .find(|m| m["name"] == name)?
                .get("area")?
                .as_f64()
        });
        let pressure_csv = dir.join(format!("pressure_{name}.csv"));
        if let (Some(area), true) = (area, pressure_csv.exists()) {
            let pressure = Table::read(&pressure_csv)?;
            let per_area = |v: &[f64]| -> Vec<f64> { v.iter().map(|f| f / area).collect() };
            let series = [
                Series::new("instantaneous F_n / A", &time, &per_area(&force)),
                Series::new(
                    "windowed ΔJ_n / (A Δt)",
                    &pressure.require("time")?,
                    &per_area(&pressure.require("mean_normal_force")?),
                ),
            ];
            let title = format!("mesh wall {name}: mean pressure over {area:.4e} m²");
            let axes = Axes {
                title: &title,
                x: "time [s]",
                y: "pressure [Pa]",
            };
            report.written.push(line_chart(
                &out.join(format!("pressure_{name}.png")),
                &axes,
                &series,
                false,
            )?);
        }
    }
    Ok(())
}

/// `particles.pvd`: the distribution of |v| at the frames nearest `options.histogram_times`
/// (default four frames evenly spread over the run), as the fraction of particles per bin.
pub(crate) fn speeds(
    dir: &Path,
    out: &Path,
    options: &PlotOptions,
    report: &mut Report,
) -> Result<(), PlotError> {
    let pvd = dir.join("particles.pvd");
    if !pvd.exists() {
        if dir.join("walls.csv").exists() {
            report
                .skipped
                .push("speed histograms: no particles.pvd (output.vtk is off)".into());
        }
        return Ok(());
    }
    let entries = read_pvd(&pvd)?;
    if entries.is_empty() {
        report.skipped.push(format!(
            "speed histograms: {} lists no frame",
            pvd.display()
        ));
        return Ok(());
    }
    let mut chosen: Vec<usize> = if options.histogram_times.is_empty() {
        let last = entries.len() - 1;
        (0..4).map(|k| k * last / 3).collect()
    } else {
        options
            .histogram_times
            .iter()
            .map(|&t| {
                (0..entries.len())
                    .min_by(|&a, &b| {
                        (entries[a].time - t)
                            .abs()
                            .total_cmp(&(entries[b].time - t).abs())
                    })
                    .expect("entries is not empty")
            })
            .collect()
    };
    chosen.dedup();
    let frames: Vec<(f64, Vec<f64>)> = chosen
        .iter()
        .map(|&i| {
            let v = read_vtp_point_vectors(&entries[i].file, "velocity")?;
            let speeds = v
                .iter()
                .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
                .collect();
            Ok((entries[i].time, speeds))
        })
        .collect::<Result<_, PlotError>>()?;
    let top = frames
        .iter()
        .flat_map(|(_, s)| s.iter().copied())
        .filter(|s| s.is_finite())
        .fold(0.0, f64::max);
    let width = if top > 0.0 {
        top / options.bins as f64
    } else {
        1.0 / options.bins as f64
    };
    let series: Vec<Series> = frames
        .iter()
        .map(|(t, speeds)| {
            let mut counts = vec![0usize; options.bins];
            for s in speeds.iter().filter(|s| s.is_finite()) {
                counts[((s / width) as usize).min(options.bins - 1)] += 1;
            }
            let n = speeds.len().max(1) as f64;
            let points = counts
                .iter()
                .enumerate()
                .flat_map(|(b, &c)| {
                    let f = c as f64 / n;
                    [(b as f64 * width, f), ((b + 1) as f64 * width, f)]
                })
                .collect();
            Series {
                label: format!("t = {t:.4e} s ({} particles)", speeds.len()),
                points,
            }
        })
        .collect();
    let axes = Axes {
        title: "particle speed distribution",
        x: "|v| [m/s]",
        y: "fraction of particles per bin",
    };
    report.written.push(line_chart(
        &out.join("speed_histograms.png"),
        &axes,
        &series,
        false,
    )?);
    Ok(())
}

/// `plate.csv` (a dynamic plate run): each probe's deflection u_z against time;
/// `plate_support.csv`, if the run writes one: each of its columns against time.
pub(crate) fn plate(dir: &Path, out: &Path, report: &mut Report) -> Result<(), PlotError> {
    let csv = dir.join("plate.csv");
    if csv.exists() {
        let table = Table::read(&csv)?;
        let time = table.require("time")?;
        let series: Vec<Series> = table
            .header
            .iter()
            .filter_map(|h| h.strip_suffix("_uz"))
            .map(|probe| {
                Series::new(
                    probe,
                    &time,
                    &table
                        .require(&format!("{probe}_uz"))
                        .expect("a header column"),
                )
            })
            .collect();
        if series.is_empty() {
            return Err(PlotError::file(
                &csv,
                "no probe column `<name>_uz` in the header",
            ));
        }
        let axes = Axes {
            title: "plate: probe deflection",
            x: "time [s]",
            y: "u_z [m]",
        };
        report.written.push(line_chart(
            &out.join("plate_deflection.png"),
            &axes,
            &series,
            false,
        )?);
    }
    let support = dir.join("plate_support.csv");
    if support.exists() {
        let table = Table::read(&support)?;
        let series = every_column_against_time(&table)?;
        let axes = Axes {
            title: "plate: support reaction",
            x: "time [s]",
            y: "reaction [N]",
        };
        report.written.push(line_chart(
            &out.join("plate_support.png"),
            &axes,
            &series,
            false,
        )?);
    } else if csv.exists() {
        report
            .skipped
            .push("plate support reaction: no plate_support.csv in this run".into());
    }
    Ok(())
}

/// Every column of `table` but `time`, against `time`.
fn every_column_against_time(table: &Table) -> Result<Vec<Series>, PlotError> {
    let time = table.require("time")?;
    Ok(table
        .header
        .iter()
        .zip(0..)
        .filter(|(c, _)| *c != "time")
        .map(|(c, i)| {
            let y: Vec<f64> = table.rows.iter().map(|r| r[i]).collect();
            Series::new(c.as_str(), &time, &y)
        })
        .collect())
}

/// The table at `path`, or `None` (noting `why` in the report) if there is no such file.
fn optional_table(path: &Path, report: &mut Report, why: &str) -> Result<Option<Table>, PlotError> {
    if path.exists() {
        Table::read(path).map(Some)
    } else {
        report.skipped.push(format!(
            "{why}: no {}",
            path.file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned())
        ));
        Ok(None)
    }
}
