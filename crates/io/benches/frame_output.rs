//! Cost of one output frame of a run's series against the frame number (issue 23, item 8):
//! the rows of `energy.csv` (10 columns) and `walls.csv` (41: five walls × 8) and one entry
//! of `particles.pvd`, as `examples/settle_box.yaml` writes them, each CSV flushed at every
//! frame (the worst case: the run itself leaves the cadence to the series). The VTK frame
//! itself, whose cost depends on the particle count only, is not included.
//!
//! For each frame number n the series are first filled to n − 1 frames, then `FRAMES`
//! frames are timed one by one; the median and the mean per frame are printed.
//!
//! Measured 2026-12-19 on the shared 2-vCPU machine (ext4, load about 13), test profile:
//! before (main 3e3acb3: every flush and push rewrote and fsynced the whole file) 60 ms per
//! frame at frame 10 and 96 ms at frame 10 000 (walls.csv 9.0 MB); after, 13 us and 11 us.
//!
//! `cargo bench -p tephra-io --bench frame_output -- [n ...]` (default: 10 10000); a
//! directory under the system temp dir holds the files and is removed at the end.
use std::path::Path;
use std::time::Instant;
use tephra_io::prelude::*;

/// Frames timed at each frame number.
const FRAMES: usize = 21;

/// A deterministic value of about 17 significant digits, as simulation output has.
fn value(k: usize, c: usize) -> f64 {
    let x = ((k * 41 + c) as u64)
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (x >> 11) as f64 / (1u64 << 53) as f64 * 1e-3
}

/// The column names as `&str`.
fn names(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// The series of one run, in `dir`.
struct Outputs {
    energy: CsvSeries,
    walls: CsvSeries,
    pvd: PvdSeries,
}

impl Outputs {
    fn new(dir: &Path) -> Self {
        let energy: Vec<String> = (0..10).map(|c| format!("e{c}")).collect();
        let walls: Vec<String> = (0..41).map(|c| format!("w{c}")).collect();
        Outputs {
            energy: CsvSeries::new(dir.join("energy.csv"), &names(&energy)).unwrap(),
            walls: CsvSeries::new(dir.join("walls.csv"), &names(&walls)).unwrap(),
            pvd: PvdSeries::new(dir.join("particles.pvd")).unwrap(),
        }
    }

    /// Pushes frame `k` (time k × 1e-4 s) to every series; with `flush`, writes the rows.
    fn frame(&mut self, k: usize, flush: bool) {
        let t = k as f64 * 1e-4;
        let mut row: Vec<f64> = (0..10).map(|c| value(k, c)).collect();
        row[0] = t;
        self.energy.push(&row).unwrap();
        let mut row: Vec<f64> = (0..41).map(|c| value(k, c)).collect();
        row[0] = t;
        self.walls.push(&row).unwrap();
        self.pvd.push(t, &format!("particles_{k:06}.vtp")).unwrap();
        if flush {
            self.energy.flush().unwrap();
            self.walls.flush().unwrap();
        }
    }
}

fn main() {
    let frames: Vec<usize> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .map(|a| a.parse().expect("frame numbers"))
        .collect();
    let frames = if frames.is_empty() {
        vec![10, 10_000]
    } else {
        frames
    };
    let root = std::env::temp_dir().join(format!("tephra-io-bench-{}", std::process::id()));
    for n in frames {
        let dir = root.join(format!("n{n}"));
        std::fs::create_dir_all(&dir).unwrap();
        let mut out = Outputs::new(&dir);
        let fill = Instant::now();
        for k in 0..n - 1 {
            out.frame(k, false);
        }
        out.energy.flush().unwrap();
        out.walls.flush().unwrap();
        let fill = fill.elapsed().as_secs_f64();
        let mut seconds: Vec<f64> = (n - 1..n - 1 + FRAMES)
            .map(|k| {
                let start = Instant::now();
                out.frame(k, true);
                start.elapsed().as_secs_f64()
            })
            .collect();
        let mean = seconds.iter().sum::<f64>() / FRAMES as f64;
        seconds.sort_by(f64::total_cmp);
        let walls_bytes = std::fs::metadata(dir.join("walls.csv")).unwrap().len();
        println!(
            "frame {n}: median {:.1} us, mean {:.1} us per frame (energy + walls rows, pvd entry; walls.csv {walls_bytes} B; fill of {} frames {fill:.2} s)",
            seconds[FRAMES / 2] * 1e6,
            mean * 1e6,
            n - 1
        );
    }
    std::fs::remove_dir_all(&root).unwrap();
}
