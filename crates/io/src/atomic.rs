//! Atomic file replacement: readers see either the old file or the complete new one.
//!
//! ```
//! let path = std::env::temp_dir().join(format!("tephra-io-doc-atomic-{}.txt", std::process::id()));
//! tephra_io::atomic::write_atomic(&path, b"hello\n")?;
//! assert_eq!(std::fs::read(&path).unwrap(), b"hello\n");
//! # std::fs::remove_file(&path).unwrap();
//! # Ok::<(), tephra_io::IoError>(())
//! ```

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::{IoError, Result};

/// Writes `bytes` to `path` atomically: to a temporary file in the same directory, fsynced,
/// then renamed over `path` (and the directory fsynced on Unix).
///
/// A crash or error at any point leaves either the previous file or the new one, never a
/// partial file; on error the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_paused(path, bytes, || ())
}

/// [`write_atomic`] with `pause` run between the temporary file's fsync and the rename (a
/// kill test's window for a process killed in the middle of a write).
pub fn write_atomic_paused(path: &Path, bytes: &[u8], pause: impl FnOnce()) -> Result<()> {
    let tmp = temp_path(path)?;
    let written = write_synced(&tmp, bytes).and_then(|()| {
        pause();
        fs::rename(&tmp, path)
    });
    if let Err(source) = written {
        // Best effort: the temporary file may not even exist.
        let _ = fs::remove_file(&tmp);
        return Err(IoError::os(path, source));
    }
    sync_parent_dir(path).map_err(|source| IoError::os(path, source))
}

/// A fresh temporary name `.<file name>.<pid>.<counter>.tmp` beside `path`.
fn temp_path(path: &Path) -> Result<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .ok_or_else(|| IoError::invalid(path, "the path does not end in a file name"))?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.{n}.tmp", std::process::id()));
    Ok(path.with_file_name(tmp_name))
}

/// Creates `tmp` (which must not exist), writes `bytes` and fsyncs it.
fn write_synced(tmp: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut file = OpenOptions::new().write(true).create_new(true).open(tmp)?;
    file.write_all(bytes)?;
    file.sync_all()
}

/// Fsyncs the directory holding `path`, so that the rename itself is durable.
#[cfg(unix)]
fn sync_parent_dir(path: &Path) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    File::open(dir)?.sync_all()
}

/// Directory fsync is not available on this platform; the rename is still atomic.
#[cfg(not(unix))]
fn sync_parent_dir(_path: &Path) -> std::io::Result<()> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::TempDir;

    #[test]
    fn replaces_existing_file_and_leaves_no_temporary() {
        let dir = TempDir::new("atomic");
        let path = dir.path().join("out.txt");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second, longer").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second, longer");
        let names: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.txt")]);
    }

    #[test]
    fn missing_directory_is_an_error_naming_the_file() {
        let dir = TempDir::new("atomic-missing");
        let path = dir.path().join("no/such/dir/out.txt");
        let err = write_atomic(&path, b"x").unwrap_err();
        assert!(matches!(err, IoError::Os { .. }));
        assert!(err.to_string().contains("out.txt"), "{err}");
    }
}
