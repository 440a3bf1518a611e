//! JSON output (run summaries, diagnostics).
//!
//! ```
//! let path = std::env::temp_dir().join(format!("tephra-io-doc-json-{}.json", std::process::id()));
//! tephra_io::json::write_json_atomic(&path, &[1.5, 2.0])?;
//! assert_eq!(std::fs::read_to_string(&path).unwrap(), "[\n  1.5,\n  2.0\n]\n");
//! # std::fs::remove_file(&path).unwrap();
//! # Ok::<(), tephra_io::IoError>(())
//! ```

use std::path::Path;

use serde::Serialize;

use crate::atomic::write_atomic;
use crate::{IoError, Result};

/// Writes `value` as pretty-printed JSON (with a final newline) to `path`, atomically.
pub fn write_json_atomic<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<()> {
    let mut bytes = serde_json::to_vec_pretty(value)
        .map_err(|e| IoError::invalid(path, format!("JSON serialisation failed: {e}")))?;
    bytes.push(b'\n');
    write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::TempDir;
    use std::collections::BTreeMap;

    #[test]
    fn writes_pretty_json_that_parses_back() {
        let dir = TempDir::new("json");
        let path = dir.path().join("summary.json");
        let value: BTreeMap<&str, f64> = [("steps", 1000.0), ("dt", 1e-7)].into();
        write_json_atomic(&path, &value).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("\n  \"dt\": 1e-7"), "{text}");
        let back: BTreeMap<String, f64> = serde_json::from_str(&text).unwrap();
        assert_eq!(back["dt"], 1e-7);
    }

    #[test]
    fn unserialisable_value_is_an_error_naming_the_file() {
        let dir = TempDir::new("json-bad");
        let path = dir.path().join("bad.json");
        let value: BTreeMap<(u8, u8), u8> = [((1, 2), 3)].into();
        let err = write_json_atomic(&path, &value).unwrap_err();
        assert!(err.to_string().contains("bad.json"), "{err}");
        assert!(!path.exists());
    }
}
