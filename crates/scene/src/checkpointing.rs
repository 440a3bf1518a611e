//! Checkpoints of a particle run and its resume: what a run writes (`checkpoint.bin`, and
//! `run_scene.yaml`, the exact text it ran), how it is read back and matched to the scene,
//! and the output series cut back to the lengths a checkpoint recorded.
//!
//! A checkpoint's sections: `run` (the scene file relative paths resolve against, the run
//! loop's next frame and checkpoint times), `system` (the DEM or the coupling, the streams,
//! the run's counters) and `output.K` (each output in turn: the byte length and rows of every
//! CSV series, the closing-tag offset and entries of every `.pvd`, the frame counter and
//! what the next frame needs).
use crate::driver::{LoopState, Observe};
use crate::error::SceneError;
use crate::scene::SceneFile;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use tephra_io::checkpoint::{scene_hash, Checkpoint, CheckpointError, StateReader, StateWriter};
use tephra_io::prelude::{CsvSeries, IoError, PvdSeries};

/// The checkpoint file in a run's output directory.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// The scene text a run ran (overrides applied), in its output directory, for `tephra resume`.
pub const SCENE_COPY: &str = "run_scene.yaml";

/// Test hook: seconds a checkpoint write sleeps between the temporary file's fsync and its
/// rename, so that a test can kill the process in the middle of a write. Unset (or not a
/// number): no pause.
pub const PAUSE_VARIABLE: &str = "TEPHRA_TEST_CHECKPOINT_PAUSE";

/// How a run checkpoints, stops and resumes, beyond the scene and its options.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunControl<'a> {
    /// Set (by a SIGINT handler) to stop the run after its current chunk of steps (at most
    /// 0.5 % of the run, and never past a frame), writing a checkpoint and a summary with
    /// `"status": "interrupted"`.
    pub interrupt: Option<&'a AtomicBool>,
    /// The checkpoint to continue from ([`read_resume`]): the run restores its state, cuts
    /// its outputs back to what the checkpoint recorded and goes on.
    pub resume: Option<&'a Checkpoint>,
}

/// A run directory ready to resume: its scene and its last checkpoint.
#[derive(Debug)]
pub struct Resume {
    /// The scene, parsed from the directory's [`SCENE_COPY`] with relative paths resolving
    /// against the scene file the run was started with.
    pub scene: SceneFile,
    /// The checkpoint.
    pub checkpoint: Checkpoint,
}

/// What reading a run directory for a resume can fail with.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    /// The checkpoint is missing, damaged or of another format or tephra version, or does
    /// not belong to the scene copy.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The scene copy does not parse.
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// Reads `dir`'s checkpoint and scene copy for `tephra resume`: the checkpoint must be of
/// this format and tephra version, and the scene copy the text it was written for (by hash).
pub fn read_resume(dir: &Path) -> Result<Resume, ResumeError> {
    let path = dir.join(CHECKPOINT_FILE);
    let checkpoint = Checkpoint::read(&path)?;
    let mismatch = |reason: String| CheckpointError::Invalid {
        path: path.clone(),
        reason,
    };
    let version = env!("CARGO_PKG_VERSION");
    if checkpoint.tephra_version != version {
        return Err(mismatch(format!(
            "written by tephra {}, this is tephra {version}",
            checkpoint.tephra_version
        ))
        .into());
    }
    let copy = dir.join(SCENE_COPY);
    let text = std::fs::read_to_string(&copy).map_err(|e| {
        CheckpointError::Io(IoError::Os {
            path: copy.clone(),
            source: e,
        })
    })?;
    if scene_hash(&text) != checkpoint.scene_hash {
        return Err(mismatch(format!(
            "it belongs to another scene: {} changed since the checkpoint was written",
            copy.display()
        ))
        .into());
    }
    let mut r = checkpoint.section("run")?;
    let file = PathBuf::from(r.str()?);
    let scene = SceneFile::parse(&text, &file)?;
    Ok(Resume { scene, checkpoint })
}

/// The loop state recorded in `checkpoint`'s `run` section.
pub(crate) fn loop_state(checkpoint: &Checkpoint) -> Result<LoopState, CheckpointError> {
    let mut r = checkpoint.section("run")?;
    r.str()?;
    let state = LoopState::restore(&mut r)?;
    r.finish()?;
    Ok(state)
}

/// Writes the run's scene text to `dir`'s [`SCENE_COPY`] (a fresh run; a resumed one has it).
pub(crate) fn write_scene_copy(dir: &Path, source: &str) -> Result<(), IoError> {
    tephra_io::atomic::write_atomic(&dir.join(SCENE_COPY), source.as_bytes())
}

/// Writes `dir`'s checkpoint of the scene `source` (file `file`): the `run` section of the
/// loop `state`, the `system` section that `save_system` appends and one `output.K` section
/// per output (each synced first, so that the lengths it records are durable).
pub(crate) fn write_checkpoint<S>(
    dir: &Path,
    (file, source): (&Path, &str),
    state: &LoopState,
    save_system: impl FnOnce(&mut StateWriter),
    outputs: &mut [&mut dyn Observe<S>],
) -> Result<(), IoError> {
    let mut cp = Checkpoint::new(env!("CARGO_PKG_VERSION"), scene_hash(source));
    let mut w = StateWriter::default();
    let file = std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf());
    w.str(&file.to_string_lossy());
    state.save(&mut w);
    cp.add("run", w);
    let mut w = StateWriter::default();
    save_system(&mut w);
    cp.add("system", w);
    for (k, o) in outputs.iter_mut().enumerate() {
        let mut w = StateWriter::default();
        o.save_state(&mut w)?;
        cp.add(&format!("output.{k}"), w);
    }
    let pause = std::env::var(PAUSE_VARIABLE)
        .ok()
        .and_then(|s| s.parse::<f64>().ok());
    cp.write(&dir.join(CHECKPOINT_FILE), || {
        if let Some(seconds) = pause {
            std::thread::sleep(std::time::Duration::from_secs_f64(seconds));
        }
    })
}

/// An error of a checkpoint that does not fit the outputs of its scene, as an output error.
pub(crate) fn unfit(e: CheckpointError) -> IoError {
    match e {
        CheckpointError::Io(e) => e,
        CheckpointError::Invalid { path, reason } => IoError::Format { path, reason },
    }
}

/// The CSV series at `path` with `header`: new, or resumed at the length `resume` records.
pub(crate) fn open_series(
    path: PathBuf,
    header: &[&str],
    resume: Option<&mut StateReader>,
) -> Result<CsvSeries, IoError> {
    match resume {
        None => CsvSeries::new(path, header),
        Some(r) => {
            let written = r.u64().map_err(unfit)?;
            let rows = r.u64().map_err(unfit)? as usize;
            CsvSeries::resume(path, header, written, rows)
        }
    }
}

/// Appends the length of `series` for [`open_series`].
pub(crate) fn save_series(w: &mut StateWriter, series: &CsvSeries) {
    w.u64(series.written());
    w.len(series.rows());
}

/// The `.pvd` at `path`: new, or resumed at the closing-tag offset `resume` records.
pub(crate) fn open_collection(
    path: PathBuf,
    resume: Option<&mut StateReader>,
) -> Result<PvdSeries, IoError> {
    match resume {
        None => PvdSeries::new(path),
        Some(r) => {
            let (tail, len) = (r.u64().map_err(unfit)?, r.u64().map_err(unfit)? as usize);
            let last = if r.bool().map_err(unfit)? {
                Some(r.f64().map_err(unfit)?)
            } else {
                None
            };
            PvdSeries::resume(path, tail, len, last)
        }
    }
}

/// Removes the frames `name(k)` for k from `first` on that a run killed after its last
/// checkpoint left behind.
pub(crate) fn remove_frames_from(dir: &Path, first: usize, name: impl Fn(usize) -> String) {
    let mut k = first;
    // best effort: a frame that cannot be removed is overwritten when the run reaches it
    while std::fs::remove_file(dir.join(name(k))).is_ok() {
        k += 1;
    }
}

/// Appends the state of `pvd` for [`open_collection`].
pub(crate) fn save_collection(w: &mut StateWriter, pvd: &PvdSeries) {
    w.u64(pvd.tail());
    w.len(pvd.len());
    w.bool(pvd.last_time().is_some());
    if let Some(t) = pvd.last_time() {
        w.f64(t);
    }
}
