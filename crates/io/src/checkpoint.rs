//! Checkpoints: the complete state of a run in one file, restored bitwise.
//!
//! Layout (all integers little-endian): the magic `TEPHRACK`, the format version (`u32`),
//! the tephra version (`u32` length and UTF-8), the hash of the scene text the run belongs
//! to (`u64`, [`scene_hash`]), the number of sections (`u32`), each section's name (`u32`
//! length and UTF-8) and bytes (`u64` length, then the bytes), and last a checksum (`u64`,
//! FNV-1a over every byte before it). A section is written by a [`StateWriter`] and read
//! back by a [`StateReader`]: `f64` as its bits, so that a restore is bitwise.
//!
//! ```
//! use tephra_io::checkpoint::{Checkpoint, StateWriter};
//! let mut w = StateWriter::default();
//! w.f64s(&[1.5, -0.0]);
//! let mut cp = Checkpoint::new("0.1.0", 42);
//! cp.add("particles", w);
//! let bytes = cp.to_bytes();
//! let back = Checkpoint::from_bytes("checkpoint.bin".as_ref(), &bytes)?;
//! let mut r = back.section("particles")?;
//! assert_eq!(r.f64s()?, vec![1.5, -0.0]);
//! r.finish()?;
//! # Ok::<(), tephra_io::checkpoint::CheckpointError>(())
//! ```
use std::path::{Path, PathBuf};

use crate::atomic::write_atomic_paused;
use crate::IoError;

/// The first eight bytes of every checkpoint.
pub const MAGIC: [u8; 8] = *b"TEPHRACK";

/// The version of the layout and of every section's content; a checkpoint of another
/// version is refused.
pub const FORMAT_VERSION: u32 = 3;

/// What reading or matching a checkpoint can fail with; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The file is not a checkpoint of this format: wrong magic, version or checksum, cut
    /// short, or a section that does not hold what it should.
    #[error("{}: not a usable checkpoint: {reason}", .path.display())]
    Invalid {
        /// The checkpoint file.
        path: PathBuf,
        /// What does not match.
        reason: String,
    },
}

/// FNV-1a (64 bit) of `bytes`: the checksum of the file and the hash of a scene's text.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The hash of a scene's text that a checkpoint records ([`fnv1a`] of its bytes).
pub fn scene_hash(text: &str) -> u64 {
    fnv1a(text.as_bytes())
}

/// A checkpoint in memory: its header and named sections.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// The tephra version that wrote it.
    pub tephra_version: String,
    /// [`scene_hash`] of the scene text the run belongs to.
    pub scene_hash: u64,
    /// The file it was read from (empty for a new one), for errors.
    path: PathBuf,
    sections: Vec<(String, Vec<u8>)>,
}

impl Checkpoint {
    /// An empty checkpoint of tephra `tephra_version` for the scene of hash `scene_hash`.
    pub fn new(tephra_version: &str, scene_hash: u64) -> Self {
        Checkpoint {
            tephra_version: tephra_version.to_string(),
            scene_hash,
            path: PathBuf::new(),
            sections: Vec::new(),
        }
    }

    /// Adds the section `name` with the bytes of `writer`.
    pub fn add(&mut self, name: &str, writer: StateWriter) {
        self.sections.push((name.to_string(), writer.bytes));
    }

    /// A reader of section `name`; an error if the checkpoint has none.
    pub fn section(&self, name: &str) -> Result<StateReader<'_>, CheckpointError> {
        let bytes = self
            .sections
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, b)| b.as_slice())
            .ok_or_else(|| invalid(&self.path, format!("it has no section `{name}`")))?;
        Ok(StateReader {
            path: &self.path,
            section: name.to_string(),
            bytes,
            at: 0,
        })
    }

    /// The file's bytes, checksum included.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = StateWriter::default();
        w.bytes.extend_from_slice(&MAGIC);
        w.u32(FORMAT_VERSION);
        w.str(&self.tephra_version);
        w.u64(self.scene_hash);
        w.u32(self.sections.len() as u32);
        for (name, bytes) in &self.sections {
            w.str(name);
            w.u64(bytes.len() as u64);
            w.bytes.extend_from_slice(bytes);
        }
        let sum = fnv1a(&w.bytes);
        w.u64(sum);
        w.bytes
    }

    /// Parses the bytes of the checkpoint file `path`: checks magic, version and checksum
    /// before anything else, so that a cut or garbled file is refused as such.
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self, CheckpointError> {
        if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
            return Err(invalid(path, "it does not start with the magic `TEPHRACK`"));
        }
        let mut r = StateReader {
            path,
            section: "header".into(),
            bytes,
            at: MAGIC.len(),
        };
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(invalid(
                path,
                format!("format version {version}, this tephra reads version {FORMAT_VERSION}"),
            ));
        }
        let Some(body) = bytes.len().checked_sub(8) else {
            return Err(invalid(path, "the file is cut short"));
        };
        let stored = u64::from_le_bytes(bytes[body..].try_into().expect("8 bytes"));
        if body < r.at || fnv1a(&bytes[..body]) != stored {
            return Err(invalid(
                path,
                "the checksum does not match (the file is cut short or damaged)",
            ));
        }
        r.bytes = &bytes[..body];
        let tephra_version = r.str()?;
        let scene_hash = r.u64()?;
        let count = r.u32()?;
        let mut sections = Vec::new();
        for _ in 0..count {
            let name = r.str()?;
            let len = r.len_u64()?;
            sections.push((name, r.take(len)?.to_vec()));
        }
        r.finish()?;
        Ok(Checkpoint {
            tephra_version,
            scene_hash,
            path: path.to_path_buf(),
            sections,
        })
    }

    /// Reads and parses the checkpoint file at `path`.
    pub fn read(path: &Path) -> Result<Self, CheckpointError> {
        let bytes = std::fs::read(path).map_err(|e| IoError::os(path, e))?;
        Checkpoint::from_bytes(path, &bytes)
    }

    /// Writes the checkpoint to `path` atomically (a temporary file beside it, fsynced,
    /// renamed over it, the folder fsynced: the previous checkpoint stays whole until the
    /// rename); `pause` runs between the temporary file's fsync and the rename (a test hook
    /// for a kill during the write; pass `|| ()`).
    pub fn write(&self, path: &Path, pause: impl FnOnce()) -> Result<(), IoError> {
        write_atomic_paused(path, &self.to_bytes(), pause)
    }
}

/// The error for `path` with `reason`.
fn invalid(path: &Path, reason: impl Into<String>) -> CheckpointError {
    CheckpointError::Invalid {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// The bytes of one section, appended value by value (little-endian; `f64` and `f32` as
/// their bits; a slice as its `u64` length, then its values).
#[derive(Debug, Clone, Default)]
pub struct StateWriter {
    bytes: Vec<u8>,
}

impl StateWriter {
    /// Appends a `u32`.
    pub fn u32(&mut self, x: u32) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }

    /// Appends a `u64`.
    pub fn u64(&mut self, x: u64) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }

    /// Appends a `u128`.
    pub fn u128(&mut self, x: u128) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }

    /// Appends an `f64` as its bits.
    pub fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }

    /// Appends a `bool` as one byte.
    pub fn bool(&mut self, x: bool) {
        self.bytes.push(u8::from(x));
    }

    /// Appends a length (as `u64`).
    pub fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }

    /// Appends a string: its length and UTF-8 bytes.
    pub fn str(&mut self, s: &str) {
        self.u32(s.len() as u32);
        self.bytes.extend_from_slice(s.as_bytes());
    }

    /// Appends a slice of `f64`: its length and the values' bits.
    pub fn f64s(&mut self, xs: &[f64]) {
        self.len(xs.len());
        xs.iter().for_each(|&x| self.f64(x));
    }

    /// Appends a slice of `u32`: its length and the values.
    pub fn u32s(&mut self, xs: &[u32]) {
        self.len(xs.len());
        xs.iter().for_each(|&x| self.u32(x));
    }

    /// Appends a slice of 3-vectors of `f64`: its length and the components' bits.
    pub fn vec3s(&mut self, xs: &[[f64; 3]]) {
        self.len(xs.len());
        xs.iter().flatten().for_each(|&x| self.f64(x));
    }

    /// Appends a slice of 3-vectors of `f32`: its length and the components' bits.
    pub fn f32x3s(&mut self, xs: &[[f32; 3]]) {
        self.len(xs.len());
        xs.iter()
            .flatten()
            .for_each(|&x| self.bytes.extend_from_slice(&x.to_bits().to_le_bytes()));
    }
}

/// Reads one section back, value by value in the order it was written; every read checks
/// that the bytes are there, so a damaged section is an error, never a panic.
#[derive(Debug)]
pub struct StateReader<'a> {
    path: &'a Path,
    section: String,
    bytes: &'a [u8],
    at: usize,
}

impl<'a> StateReader<'a> {
    /// An error of this section: `reason`, naming the file and the section.
    pub fn error(&self, reason: impl std::fmt::Display) -> CheckpointError {
        invalid(self.path, format!("section `{}`: {reason}", self.section))
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], CheckpointError> {
        match self
            .at
            .checked_add(n)
            .filter(|&end| end <= self.bytes.len())
        {
            Some(end) => {
                let out = &self.bytes[self.at..end];
                self.at = end;
                Ok(out)
            }
            None => Err(self.error(format!(
                "{n} more bytes expected at offset {}, {} left",
                self.at,
                self.bytes.len() - self.at
            ))),
        }
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], CheckpointError> {
        Ok(self.take(N)?.try_into().expect("N bytes"))
    }

    /// Reads a `u32`.
    pub fn u32(&mut self) -> Result<u32, CheckpointError> {
        Ok(u32::from_le_bytes(self.array()?))
    }

    /// Reads a `u64`.
    pub fn u64(&mut self) -> Result<u64, CheckpointError> {
        Ok(u64::from_le_bytes(self.array()?))
    }

    /// Reads a `u128`.
    pub fn u128(&mut self) -> Result<u128, CheckpointError> {
        Ok(u128::from_le_bytes(self.array()?))
    }

    /// Reads an `f64` from its bits.
    pub fn f64(&mut self) -> Result<f64, CheckpointError> {
        Ok(f64::from_bits(self.u64()?))
    }

    /// Reads a `bool`.
    pub fn bool(&mut self) -> Result<bool, CheckpointError> {
        match self.array::<1>()? {
            [0] => Ok(false),
            [1] => Ok(true),
            [b] => Err(self.error(format!("byte {b} is not a bool"))),
        }
    }

    /// Reads a `u64` length, which must fit in the bytes left.
    fn len_u64(&mut self) -> Result<usize, CheckpointError> {
        let n = self.u64()?;
        let left = (self.bytes.len() - self.at) as u64;
        if n > left {
            return Err(self.error(format!("a length of {n} with {left} bytes left")));
        }
        Ok(n as usize)
    }

    /// Reads a length written by [`StateWriter::len`], at most `left` bytes / `item` bytes.
    pub fn len(&mut self, item: usize) -> Result<usize, CheckpointError> {
        let n = self.u64()?;
        let left = (self.bytes.len() - self.at) as u64;
        if n.saturating_mul(item.max(1) as u64) > left {
            return Err(self.error(format!("{n} values of {item} bytes with {left} bytes left")));
        }
        Ok(n as usize)
    }

    /// Reads a length that must equal `expected` (the size the scene gives the array).
    pub fn len_eq(
        &mut self,
        item: usize,
        expected: usize,
        what: &str,
    ) -> Result<(), CheckpointError> {
        let n = self.len(item)?;
        if n != expected {
            return Err(self.error(format!("{what}: {n} entries, the scene has {expected}")));
        }
        Ok(())
    }

    /// Reads a string.
    pub fn str(&mut self) -> Result<String, CheckpointError> {
        let n = self.u32()? as usize;
        let bytes = self.take(n)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| self.error("a string is not UTF-8"))
    }

    /// Reads a slice of `f64`.
    pub fn f64s(&mut self) -> Result<Vec<f64>, CheckpointError> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }

    /// Reads a slice of `u32`.
    pub fn u32s(&mut self) -> Result<Vec<u32>, CheckpointError> {
        let n = self.len(4)?;
        (0..n).map(|_| self.u32()).collect()
    }

    /// Reads a slice of 3-vectors of `f64`.
    pub fn vec3s(&mut self) -> Result<Vec<[f64; 3]>, CheckpointError> {
        let n = self.len(24)?;
        (0..n)
            .map(|_| Ok([self.f64()?, self.f64()?, self.f64()?]))
            .collect()
    }

    /// Reads a slice of 3-vectors of `f32`.
    pub fn f32x3s(&mut self) -> Result<Vec<[f32; 3]>, CheckpointError> {
        let n = self.len(12)?;
        let mut one = || -> Result<f32, CheckpointError> { Ok(f32::from_bits(self.u32()?)) };
        (0..n).map(|_| Ok([one()?, one()?, one()?])).collect()
    }

    /// Checks that the whole section was read.
    pub fn finish(self) -> Result<(), CheckpointError> {
        if self.at != self.bytes.len() {
            return Err(self.error(format!(
                "{} bytes left over after its last value",
                self.bytes.len() - self.at
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<u8> {
        let mut w = StateWriter::default();
        w.u64(7);
        w.f64s(&[1.0, f64::MIN_POSITIVE, -0.0, f64::NAN]);
        w.vec3s(&[[1.0, 2.0, 3.0]]);
        w.f32x3s(&[[0.5, -1.0, 2.0]]);
        w.u32s(&[1, 2, 3]);
        w.str("glass");
        w.bool(true);
        w.u128(u128::MAX - 3);
        let mut cp = Checkpoint::new("0.1.0", scene_hash("time: {duration: 1}\n"));
        cp.add("state", w);
        cp.to_bytes()
    }

    /// Every value comes back with the bits it was written with (−0 and NaN included).
    #[test]
    fn a_round_trip_is_bitwise() {
        let bytes = sample();
        let cp = Checkpoint::from_bytes(Path::new("c.bin"), &bytes).unwrap();
        assert_eq!(cp.scene_hash, scene_hash("time: {duration: 1}\n"));
        let mut r = cp.section("state").unwrap();
        assert_eq!(r.u64().unwrap(), 7);
        let xs = r.f64s().unwrap();
        let bits: Vec<u64> = xs.iter().map(|x| x.to_bits()).collect();
        let expected: Vec<u64> = [1.0, f64::MIN_POSITIVE, -0.0, f64::NAN]
            .iter()
            .map(|x| x.to_bits())
            .collect();
        assert_eq!(bits, expected);
        assert_eq!(r.vec3s().unwrap(), vec![[1.0, 2.0, 3.0]]);
        assert_eq!(r.f32x3s().unwrap(), vec![[0.5, -1.0, 2.0]]);
        assert_eq!(r.u32s().unwrap(), vec![1, 2, 3]);
        assert_eq!(r.str().unwrap(), "glass");
        assert!(r.bool().unwrap());
        assert_eq!(r.u128().unwrap(), u128::MAX - 3);
        r.finish().unwrap();
    }

    /// A checkpoint cut at any length, or with any one byte changed, is refused with an
    /// error naming the file, never a panic.
    #[test]
    fn every_cut_and_every_flipped_byte_is_an_error() {
        let bytes = sample();
        for cut in 0..bytes.len() {
            let err = Checkpoint::from_bytes(Path::new("c.bin"), &bytes[..cut]).unwrap_err();
            assert!(err.to_string().starts_with("c.bin: "), "{err}");
        }
        for k in 0..bytes.len() {
            let mut garbled = bytes.clone();
            garbled[k] ^= 0x5a;
            let err = Checkpoint::from_bytes(Path::new("c.bin"), &garbled).unwrap_err();
            assert!(err.to_string().starts_with("c.bin: "), "byte {k}: {err}");
        }
    }

    /// Another format version is refused by its number.
    #[test]
    fn another_version_is_refused_by_number() {
        let mut bytes = sample();
        let other = FORMAT_VERSION + 1;
        bytes[8..12].copy_from_slice(&other.to_le_bytes());
        let err = Checkpoint::from_bytes(Path::new("c.bin"), &bytes).unwrap_err();
        let expected =
            format!("format version {other}, this tephra reads version {FORMAT_VERSION}");
        assert!(err.to_string().contains(&expected), "{err}");
    }

    /// A section read past its end, or with bytes left over, is an error naming it.
    #[test]
    fn a_short_or_long_section_is_an_error() {
        let mut w = StateWriter::default();
        w.u32(1);
        let mut cp = Checkpoint::new("0.1.0", 0);
        cp.add("walls", w);
        let cp = Checkpoint::from_bytes(Path::new("c.bin"), &cp.to_bytes()).unwrap();
        let mut r = cp.section("walls").unwrap();
        let err = r.u64().unwrap_err().to_string();
        assert!(err.contains("section `walls`"), "{err}");
        let err = cp.section("walls").unwrap().finish().unwrap_err();
        assert!(err.to_string().contains("4 bytes left over"), "{err}");
        assert!(cp.section("plate").is_err());
    }
}
