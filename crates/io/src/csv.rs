//! CSV: time series written on the caller's schedule, one-shot tables, and particle beds.
//!
//! ```
//! use tephra_io::csv::CsvSeries;
//! let path = std::env::temp_dir().join(format!("tephra-io-doc-csv-{}.csv", std::process::id()));
//! let mut energy = CsvSeries::new(&path, &["time", "kinetic"])?;
//! energy.push(&[0.0, 1.5e-3])?;
//! energy.flush()?;
//! assert_eq!(std::fs::read_to_string(&path).unwrap(), "time,kinetic\n0,0.0015\n");
//! # std::fs::remove_file(&path).unwrap();
//! # Ok::<(), tephra_io::IoError>(())
//! ```

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use flate2::bufread::MultiGzDecoder;

use crate::atomic::write_atomic;
use crate::num::push_f64;
use crate::{IoError, Result};

/// Bytes of formatted rows held in memory before they are written out \[B\].
const BUFFER_BYTES: usize = 64 * 1024;

/// Longest time rows wait in memory once pushed: a [`CsvSeries::push`] writes the pending
/// rows when the previous write is at least this old.
const FLUSH_INTERVAL: Duration = Duration::from_secs(1);

/// A time-series CSV (header plus rows of `f64`) appended row by row, at a cost per row that
/// does not grow with the file.
///
/// Rows are formatted into a buffer and appended to the open file in whole rows, each batch
/// by one `write` call, when 64 KiB are pending, when a [`push`](CsvSeries::push) finds the
/// previous write older than a second, and on [`flush`](CsvSeries::flush) and
/// [`sync`](CsvSeries::sync). A killed process therefore leaves the file valid up to its
/// last complete row, having lost at most the rows of the last second. (One exception, in
/// the kernel: Linux checks for a fatal signal between the pages of a `write`, so a SIGKILL
/// that lands while a batch is being copied can end the file at a page boundary inside a
/// row. The window is the copy time of one batch, microseconds per write.) A write that
/// fails (a full disk) truncates the file back to its last complete row.
///
/// Durability is not bought per row: [`sync`](CsvSeries::sync) (flush and fsync) makes the
/// file durable at the end of a run, and a checkpoint would sync the series and record
/// their lengths, so that a resumed run truncates each file to its recorded length and
/// appends from there. Dropping the series flushes as a best effort (errors are ignored
/// there; call `flush` or `sync` to see them).
#[derive(Debug)]
pub struct CsvSeries {
    path: PathBuf,
    file: File,
    columns: usize,
    /// Formatted rows not yet written.
    pending: String,
    rows: usize,
    /// Bytes in the file: the header and every written row \[B\].
    written: u64,
    last_write: Instant,
}

impl CsvSeries {
    /// Starts a series at `path` with the given column names, writing (and so replacing) a
    /// header-only file atomically.
    pub fn new(path: impl Into<PathBuf>, header: &[&str]) -> Result<Self> {
        let path = path.into();
        let text = header_line(&path, header)?;
        write_atomic(&path, text.as_bytes())?;
        let file = OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| IoError::os(&path, e))?;
        Ok(CsvSeries {
            path,
            file,
            columns: header.len(),
            pending: String::new(),
            rows: 0,
            written: text.len() as u64,
            last_write: Instant::now(),
        })
    }

    /// Continues the series at `path` that a checkpoint recorded (with `header`, after
    /// [`sync`](CsvSeries::sync)) at `written` bytes and `rows` rows: cuts the file back to
    /// `written` bytes, dropping the rows written after the checkpoint, and appends from
    /// there. An error if the file is shorter or starts with another header.
    pub fn resume(
        path: impl Into<PathBuf>,
        header: &[&str],
        written: u64,
        rows: usize,
    ) -> Result<Self> {
        let path = path.into();
        let text = header_line(&path, header)?;
        let mut file = OpenOptions::new()
            .read(true)
            .append(true)
            .open(&path)
            .map_err(|e| IoError::os(&path, e))?;
        let len = file.metadata().map_err(|e| IoError::os(&path, e))?.len();
        if len < written || written < text.len() as u64 {
            return Err(IoError::format(
                &path,
                format!("{len} bytes, the checkpoint recorded {written}"),
            ));
        }
        let mut start = vec![0; text.len()];
        std::io::Read::read_exact(&mut file, &mut start).map_err(|e| IoError::os(&path, e))?;
        if start != text.as_bytes() {
            return Err(IoError::format(
                &path,
                "the header is not the one the run writes",
            ));
        }
        file.set_len(written).map_err(|e| IoError::os(&path, e))?;
        Ok(CsvSeries {
            path,
            file,
            columns: header.len(),
            pending: String::new(),
            rows,
            written,
            last_write: Instant::now(),
        })
    }

    /// Bytes in the file, the header and every row written out \[B\] (rows still pending
    /// are not counted: [`sync`](CsvSeries::sync) first).
    pub fn written(&self) -> u64 {
        self.written
    }

    /// Rows pushed.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Appends one row, which must have one value per column; it reaches the file at the
    /// next write of the buffer (see the type's documentation).
    pub fn push(&mut self, row: &[f64]) -> Result<()> {
        if row.len() != self.columns {
            return Err(IoError::invalid(
                &self.path,
                format!(
                    "row {} has {} values, the header has {} columns",
                    self.rows + 1,
                    row.len(),
                    self.columns
                ),
            ));
        }
        push_row(&mut self.pending, row);
        self.rows += 1;
        if self.pending.len() >= BUFFER_BYTES || self.last_write.elapsed() >= FLUSH_INTERVAL {
            self.flush()?;
        }
        Ok(())
    }

    /// Appends the pending rows to the file in one write (a no-op if there are none).
    pub fn flush(&mut self) -> Result<()> {
        self.last_write = Instant::now();
        if self.pending.is_empty() {
            return Ok(());
        }
        if let Err(source) = self.file.write_all(self.pending.as_bytes()) {
            // Best effort: cut a partly written batch back to the last complete row.
            let _ = self.file.set_len(self.written);
            return Err(IoError::os(&self.path, source));
        }
        self.written += self.pending.len() as u64;
        self.pending.clear();
        Ok(())
    }

    /// Flushes the pending rows and fsyncs the file, so that every row pushed so far is
    /// durable.
    pub fn sync(&mut self) -> Result<()> {
        self.flush()?;
        self.file.sync_all().map_err(|e| IoError::os(&self.path, e))
    }

    /// The CSV path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for CsvSeries {
    fn drop(&mut self) {
        // Best effort, like `BufWriter`: errors cannot be reported from `drop`.
        let _ = self.flush();
    }
}

/// Writes a whole table (header plus rows, each with one value per column) atomically.
pub fn write_csv<R: AsRef<[f64]>>(path: &Path, header: &[&str], rows: &[R]) -> Result<()> {
    let mut text = header_line(path, header)?;
    for (i, row) in rows.iter().enumerate() {
        let row = row.as_ref();
        if row.len() != header.len() {
            return Err(IoError::invalid(
                path,
                format!(
                    "row {} has {} values, the header has {} columns",
                    i + 1,
                    row.len(),
                    header.len()
                ),
            ));
        }
        push_row(&mut text, row);
    }
    write_atomic(path, text.as_bytes())
}

/// The header line for `header`, whose names must be non-empty and free of `,"` and line
/// breaks.
fn header_line(path: &Path, header: &[&str]) -> Result<String> {
    if header.is_empty() {
        return Err(IoError::invalid(path, "the CSV header has no columns"));
    }
    if let Some(bad) = header
        .iter()
        .find(|n| n.is_empty() || n.contains([',', '"', '\n', '\r']))
    {
        return Err(IoError::invalid(
            path,
            format!("column name {bad:?} is empty or contains a comma, quote or line break"),
        ));
    }
    let mut line = header.join(",");
    line.push('\n');
    Ok(line)
}

/// Appends `row` as one comma-separated line.
fn push_row(text: &mut String, row: &[f64]) {
    for (i, &x) in row.iter().enumerate() {
        if i > 0 {
            text.push(',');
        }
        push_f64(text, x);
    }
    text.push('\n');
}

/// Particles read from a CSV file, one entry per data row, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParticleTable {
    /// Centre positions `x, y, z` \[m\].
    pub position: Vec<[f64; 3]>,
    /// Radii \[m\], all positive.
    pub radius: Vec<f64>,
    /// Velocities `vx, vy, vz` \[m/s\], if the file has those columns.
    pub velocity: Option<Vec<[f64; 3]>>,
    /// Material indices (non-negative integers), if the file has a `material` column.
    pub material: Option<Vec<u32>>,
}

impl ParticleTable {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.radius.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.radius.is_empty()
    }
}

/// Reads particles from a CSV file, plain or gzip-compressed (detected by its magic bytes,
/// so `.csv` and `.csv.gz` both work).
///
/// The header names the columns, in any order and case: `x`, `y`, `z` and `radius` (or `r`)
/// are required; `vx`, `vy`, `vz` (all three or none) and `material` are optional; other
/// columns are ignored. Blank lines and lines starting with `#` are skipped. Every value
/// must be finite and every radius positive; errors name the file, line and column.
pub fn read_particle_csv(path: &Path) -> Result<ParticleTable> {
    let file = File::open(path).map_err(|e| IoError::os(path, e))?;
    let mut plain = BufReader::new(file);
    let gzip = plain
        .fill_buf()
        .map_err(|e| IoError::os(path, e))?
        .starts_with(&[0x1f, 0x8b]);
    let reader: Box<dyn BufRead> = if gzip {
        Box::new(BufReader::new(MultiGzDecoder::new(plain)))
    } else {
        Box::new(plain)
    };
    parse_particles(path, reader)
}

/// Column indices of the particle fields in a header.
struct ParticleColumns {
    count: usize,
    position: [usize; 3],
    radius: usize,
    velocity: Option<[usize; 3]>,
    material: Option<usize>,
}

impl ParticleColumns {
    /// Locates the particle columns in `header` (line `line` of `path`).
    fn find(path: &Path, line: usize, header: &str) -> Result<Self> {
        let names: Vec<String> = header
            .split(',')
            .map(|n| n.trim().trim_matches('"').to_ascii_lowercase())
            .collect();
        for (i, n) in names.iter().enumerate() {
            if !n.is_empty() && names[..i].contains(n) {
                return Err(IoError::CsvLine {
                    path: path.to_path_buf(),
                    line,
                    reason: format!("column `{n}` appears twice in the header"),
                });
            }
        }
        let col = |name: &str| names.iter().position(|n| n == name);
        let required = |name: &'static str, hint: &'static str| {
            col(name).ok_or_else(|| IoError::CsvMissingColumn {
                path: path.to_path_buf(),
                line,
                column: name,
                hint,
            })
        };
        let position = [required("x", "")?, required("y", "")?, required("z", "")?];
        let radius = match (col("radius"), col("r")) {
            (Some(_), Some(_)) => {
                return Err(IoError::CsvLine {
                    path: path.to_path_buf(),
                    line,
                    reason: "both `radius` and `r` columns are present".to_string(),
                })
            }
            (Some(i), None) | (None, Some(i)) => i,
            (None, None) => required("radius", " (or `r`)")?,
        };
        let velocity = match (col("vx"), col("vy"), col("vz")) {
            (None, None, None) => None,
            (Some(_), _, _) | (_, Some(_), _) | (_, _, Some(_)) => Some([
                required("vx", " (vx, vy, vz come together)")?,
                required("vy", " (vx, vy, vz come together)")?,
                required("vz", " (vx, vy, vz come together)")?,
            ]),
        };
        Ok(ParticleColumns {
            count: names.len(),
            position,
            radius,
            velocity,
            material: col("material"),
        })
    }
}

/// Parses a particle CSV from `reader`; `path` is for error messages.
fn parse_particles(path: &Path, mut reader: impl BufRead) -> Result<ParticleTable> {
    let mut table = ParticleTable::default();
    let mut columns: Option<(ParticleColumns, Vec<String>)> = None;
    let mut buf = String::new();
    let mut line_no = 0;
    loop {
        buf.clear();
        if reader
            .read_line(&mut buf)
            .map_err(|e| IoError::os(path, e))?
            == 0
        {
            break;
        }
        line_no += 1;
        let line = buf.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some((cols, names)) = &columns else {
            let cols = ParticleColumns::find(path, line_no, line)?;
            if cols.velocity.is_some() {
                table.velocity = Some(Vec::new());
            }
            if cols.material.is_some() {
                table.material = Some(Vec::new());
            }
            let names = line.split(',').map(|n| n.trim().to_string()).collect();
            columns = Some((cols, names));
            continue;
        };
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != cols.count {
            return Err(IoError::CsvLine {
                path: path.to_path_buf(),
                line: line_no,
                reason: format!(
                    "{} fields, but the header has {} columns",
                    fields.len(),
                    cols.count
                ),
            });
        }
        let field_err = |i: usize, reason: String| IoError::CsvField {
            path: path.to_path_buf(),
            line: line_no,
            column: names[i].clone(),
            reason,
        };
        let number = |i: usize| -> Result<f64> {
            let s = fields[i];
            let v: f64 = s
                .parse()
                .map_err(|_| field_err(i, format!("`{s}` is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(field_err(i, format!("`{s}` is not finite")))
            }
        };
        let [ix, iy, iz] = cols.position;
        table.position.push([number(ix)?, number(iy)?, number(iz)?]);
        let r = number(cols.radius)?;
        if r <= 0.0 {
            return Err(field_err(
                cols.radius,
                format!("radius must be positive, got {r}"),
            ));
        }
        table.radius.push(r);
        if let (Some([vx, vy, vz]), Some(v)) = (cols.velocity, table.velocity.as_mut()) {
            v.push([number(vx)?, number(vy)?, number(vz)?]);
        }
        if let (Some(im), Some(m)) = (cols.material, table.material.as_mut()) {
            let s = fields[im];
            m.push(s.parse().map_err(|_| {
                field_err(
                    im,
                    format!("`{s}` is not a material index (non-negative integer)"),
                )
            })?);
        }
    }
    if columns.is_none() {
        return Err(IoError::format(path, "the file is empty: no CSV header"));
    }
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::TempDir;

    /// Writes `text` to `name` in `dir` and parses it as a particle CSV.
    fn read_text(dir: &TempDir, name: &str, text: &str) -> Result<ParticleTable> {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        read_particle_csv(&path)
    }

    #[test]
    fn series_round_trips_values_and_appends_on_flush_and_drop() {
        let dir = TempDir::new("csv-series");
        let path = dir.path().join("energy.csv");
        let mut s = CsvSeries::new(&path, &["time", "kinetic", "potential"]).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "time,kinetic,potential\n"
        );
        let rows = [[0.0, 1.0 / 3.0, -2e-300], [1e-7, f64::MAX, 0.1]];
        s.push(&rows[0]).unwrap();
        s.flush().unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "time,kinetic,potential\n0,0.3333333333333333,-2e-300\n"
        );
        s.push(&rows[1]).unwrap();
        let err = s.push(&[1.0]).unwrap_err();
        assert!(err.to_string().contains("row 3 has 1 values"), "{err}");
        drop(s);
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        for (line, row) in lines[1..].iter().zip(&rows) {
            let back: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
            assert_eq!(back, row);
        }
    }

    #[test]
    fn series_writes_whole_rows_when_the_buffer_fills() {
        let dir = TempDir::new("csv-buffer");
        let path = dir.path().join("walls.csv");
        let mut s = CsvSeries::new(&path, &["time", "fz"]).unwrap();
        // Rows "k,0.1\n" of 6 to 10 bytes: the 64 KiB buffer is written out once it is full,
        // without a flush, and always in whole rows.
        let mut pushed = 0;
        while std::fs::metadata(&path).unwrap().len() < 2 * BUFFER_BYTES as u64 {
            s.push(&[pushed as f64, 0.1]).unwrap();
            pushed += 1;
            assert!(pushed < 100_000, "the buffer was never written out");
        }
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.ends_with('\n'));
        for (k, line) in text.lines().skip(1).enumerate() {
            assert_eq!(line, format!("{k},0.1"));
        }
        s.sync().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.lines().count(), pushed + 1);
    }

    #[test]
    fn write_csv_one_shot_table() {
        let dir = TempDir::new("csv-table");
        let path = dir.path().join("pressure.csv");
        write_csv(
            &path,
            &["triangle", "pressure"],
            &[[0.0, 1.5e5], [1.0, 2.0]],
        )
        .unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "triangle,pressure\n0,150000\n1,2\n"
        );
        let rows: Vec<Vec<f64>> = vec![vec![1.0]];
        assert!(write_csv(&path, &["a", "b"], &rows).is_err());
        assert!(write_csv(&path, &["a,b"], &rows).is_err());
    }

    #[test]
    fn reads_columns_by_name_in_any_order() {
        let dir = TempDir::new("csv-read");
        let t = read_text(
            &dir,
            "p.csv",
            "# bed\nid, Radius ,z,y,x,vz,vy,vx,material\r\n7,0.002,3,2,1,-1,0,0.5,2\r\n\n8,0.001,6,5,4,0,0,0,0\n",
        )
        .unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.position, [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
        assert_eq!(t.radius, [0.002, 0.001]);
        assert_eq!(t.velocity, Some(vec![[0.5, 0.0, -1.0], [0.0; 3]]));
        assert_eq!(t.material, Some(vec![2, 0]));

        let t = read_text(&dir, "r.csv", "x,y,z,r\n0,0,0,1\n").unwrap();
        assert_eq!((t.radius, t.velocity, t.material), (vec![1.0], None, None));
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let dir = TempDir::new("csv-errors");
        let cases = [
            (
                "missing.csv",
                "x,y,radius\n0,0,1\n",
                "missing.csv: line 1: missing column `z`",
            ),
            (
                "noradius.csv",
                "x,y,z\n",
                "line 1: missing column `radius` (or `r`)",
            ),
            ("partialv.csv", "x,y,z,r,vx\n", "missing column `vy`"),
            ("dup.csv", "x,y,z,r,x\n", "line 1: column `x` appears twice"),
            (
                "nan.csv",
                "x,y,z,r\n0,0,0,1\n0,NaN,0,1\n",
                "nan.csv: line 3, column `y`: `NaN` is not finite",
            ),
            (
                "text.csv",
                "x,y,z,r\n0,0,abc,1\n",
                "line 2, column `z`: `abc` is not a number",
            ),
            (
                "neg.csv",
                "x,y,z,radius\n0,0,0,0\n",
                "line 2, column `radius`: radius must be positive, got 0",
            ),
            (
                "count.csv",
                "x,y,z,r\n\n0,0,0\n",
                "line 3: 3 fields, but the header has 4 columns",
            ),
            (
                "mat.csv",
                "x,y,z,r,material\n0,0,0,1,-1\n",
                "column `material`: `-1` is not a material index",
            ),
            (
                "empty.csv",
                "\n# nothing\n",
                "empty.csv: cannot read: the file is empty",
            ),
        ];
        for (name, text, expected) in cases {
            let err = read_text(&dir, name, text).unwrap_err().to_string();
            assert!(err.contains(expected), "{name}: {err}");
        }
        let err = read_particle_csv(&dir.path().join("absent.csv")).unwrap_err();
        assert!(err.to_string().contains("absent.csv"), "{err}");
    }

    #[test]
    fn reads_gzip() {
        let dir = TempDir::new("csv-gz");
        let path = dir.path().join("p.csv.gz");
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        gz.write_all(b"x,y,z,radius\n1,2,3,0.5\n").unwrap();
        std::fs::write(&path, gz.finish().unwrap()).unwrap();
        let t = read_particle_csv(&path).unwrap();
        assert_eq!((t.position, t.radius), (vec![[1.0, 2.0, 3.0]], vec![0.5]));
    }

    #[test]
    fn reads_the_liggghts_benchmark_bed() {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/liggghts/bed/bed_N10k.csv.gz");
        let t = read_particle_csv(&path).unwrap();
        assert_eq!(t.len(), 10_000);
        assert!(t.radius.iter().all(|&r| r == 0.002));
        assert_eq!(
            t.position[0],
            [
                0.0022265790884003554,
                0.001997550848559257,
                0.001994488585308185
            ]
        );
        assert_eq!((t.velocity, t.material), (None, None));
    }
}
