//! Command-line overrides of scene values (`--set path=value`) and the nearest-key hint for
//! unknown keys.
//!
//! An override names a value by its YAML path (`pairs[0].restitution`, `time.step_factor`,
//! `materials.glass.youngs_modulus`) and gives it as a YAML scalar or small inline YAML
//! (`0.3`, `rigid`, `[0, 0, -9.81]`, `{step: auto}`). Overrides are applied in order to the
//! parsed YAML tree before deserialisation, so the result is validated exactly like a file;
//! a missing map key is added (and rejected by the schema if it is not one).
//!
//! ```
//! use tephra_scene::overrides::{apply, Override};
//! let o: Override = "time.step_factor=0.1".parse().unwrap();
//! let text = apply("time: {step: auto, duration: 0.1}\n", &[o]).unwrap();
//! assert!(text.contains("step_factor: 0.1"));
//! ```
use crate::error::SceneError;
use crate::scene::SceneFile;
use std::fmt;
use std::path::Path;
use std::str::FromStr;
use yaml_serde::Value;

/// One `--set path=value` argument.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The argument as given (`pairs[0].restitution=0.3`).
    pub argument: String,
    /// The YAML path (`pairs[0].restitution`).
    pub path: String,
    /// The value's text (`0.3`).
    pub value: String,
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "--set {}", self.argument)
    }
}

impl FromStr for Override {
    type Err = String;

    /// Splits `path=value` at the first `=`; the path must not be empty.
    fn from_str(s: &str) -> Result<Self, String> {
        let (path, value) = s
            .split_once('=')
            .ok_or_else(|| format!("`{s}` is not of the form path=value"))?;
        let path = path.trim();
        if path.is_empty() {
            return Err(format!("`{s}` has an empty path"));
        }
        Ok(Override {
            argument: s.to_string(),
            path: path.to_string(),
            value: value.trim().to_string(),
        })
    }
}

/// One step of a path: a map key or a sequence index.
#[derive(Debug, Clone, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// Parses `a.b[2].c` into steps.
fn steps(path: &str) -> Result<Vec<Step>, String> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if !key.is_empty() {
            out.push(Step::Key(key.to_string()));
        } else if rest.is_empty() {
            return Err(format!("empty key in path `{path}`"));
        }
        while let Some(r) = rest.strip_prefix('[') {
            let (index, after) = r
                .split_once(']')
                .ok_or_else(|| format!("unclosed `[` in path `{path}`"))?;
            let index = index
                .trim()
                .parse()
                .map_err(|_| format!("`[{index}]` in path `{path}` is not an index"))?;
            out.push(Step::Index(index));
            rest = after;
        }
        if !rest.is_empty() {
            return Err(format!("`{rest}` after an index in path `{path}`"));
        }
    }
    Ok(out)
}

/// Sets the value at `path` in `tree`.
fn set(tree: &mut Value, o: &Override) -> Result<(), String> {
    let value: Value = yaml_serde::from_str(&o.value)
        .map_err(|e| format!("the value `{}` is not YAML: {e}", o.value))?;
    let steps = steps(&o.path)?;
    let mut node = tree;
    let mut walked = String::new();
    for (i, step) in steps.iter().enumerate() {
        let last = i + 1 == steps.len();
        let here = if walked.is_empty() {
            "the scene".to_string()
        } else {
            format!("`{walked}`")
        };
        node = match step {
            Step::Key(key) => {
                if node.is_null() {
                    *node = Value::Mapping(Default::default());
                }
                let map = node
                    .as_mapping_mut()
                    .ok_or_else(|| format!("{here} is not a map, so it has no key `{key}`"))?;
                let key_value = Value::String(key.clone());
                if !map.contains_key(&key_value) {
                    map.insert(key_value.clone(), Value::Null);
                }
                if !walked.is_empty() {
                    walked.push('.');
                }
                walked.push_str(key);
                map.get_mut(&key_value).expect("inserted above")
            }
            Step::Index(index) => {
                let seq = node
                    .as_sequence_mut()
                    .ok_or_else(|| format!("{here} is not a list, so it has no entry [{index}]"))?;
                let len = seq.len();
                walked.push_str(&format!("[{index}]"));
                seq.get_mut(*index).ok_or_else(|| {
                    format!("index {index} is out of range: {here} has {len} entries")
                })?
            }
        };
        if last {
            *node = value;
            return Ok(());
        }
    }
    unreachable!("a path has at least one step")
}

/// The scene text `source` with `overrides` applied in order, as YAML (comments dropped).
/// The error names the override and why it cannot be applied.
pub fn apply(source: &str, overrides: &[Override]) -> Result<String, String> {
    let mut tree: Value =
        yaml_serde::from_str(source).map_err(|e| format!("the scene is not YAML: {e}"))?;
    for o in overrides {
        set(&mut tree, o).map_err(|reason| format!("{o}: {reason}"))?;
    }
    yaml_serde::to_string(&tree).map_err(|e| format!("cannot write the scene: {e}"))
}

/// Whether the error at `field` is about what `path` set: the same value, a value inside
/// it, or an unknown key on the way to it.
fn concerns(field: &str, path: &str) -> bool {
    let within = |inner: &str, outer: &str| {
        inner
            .strip_prefix(outer)
            .is_some_and(|r| r.is_empty() || r.starts_with('.') || r.starts_with('['))
    };
    !field.is_empty() && (within(field, path) || within(path, field))
}

/// Reads the scene at `path`, applies `overrides` and validates the result like a file.
///
/// Returns the scene and the overridden text (the file's text if there are no overrides).
/// An error caused by an override names the `--set` argument and has no line (the value
/// came from the command line); an error that the file has without the overrides is
/// located in the file.
pub fn load_with_overrides(
    path: &Path,
    overrides: &[Override],
) -> Result<(SceneFile, String), SceneError> {
    let source = std::fs::read_to_string(path)
        .map_err(|e| SceneError::at(path, None, "", format!("cannot read the scene: {e}")))?;
    if overrides.is_empty() {
        return SceneFile::parse(&source, path).map(|s| (s, source));
    }
    let text = apply(&source, overrides).map_err(|reason| {
        let field = overrides
            .iter()
            .find(|o| reason.starts_with(&o.to_string()))
            .map_or(String::new(), |o| o.path.clone());
        SceneError::at(path, None, field, reason)
    })?;
    match SceneFile::parse(&text, path) {
        Ok(scene) => Ok((scene, text)),
        Err(mut e) => {
            if let Some(o) = overrides.iter().rev().find(|o| concerns(&e.field, &o.path)) {
                e.reason = format!("{o}: {}", e.reason);
            } else if let Err(original) = SceneFile::parse(&source, path) {
                if original.field == e.field {
                    return Err(original);
                }
            } else {
                let all: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
                e.reason = format!("{} (with {})", e.reason, all.join(", "));
            }
            e.line = None;
            e.column = None;
            Err(e)
        }
    }
}

/// Levenshtein distance between `a` and `b` (in chars).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != *cb);
            diagonal = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(diagonal + 1);
        }
    }
    row[b.len()]
}

/// The valid key nearest to `unknown` among `expected`, if it is close enough to be a
/// plausible misspelling (at most a third of the longer key's characters differ, at least 1).
pub fn nearest_key<'a>(unknown: &str, expected: &[&'a str]) -> Option<&'a str> {
    expected
        .iter()
        .map(|k| (edit_distance(unknown, k), *k))
        .filter(|(d, k)| *d <= (unknown.chars().count().max(k.chars().count()) / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

/// For a serde reason `unknown field `x`, expected one of `a`, `b`` (or `expected `a``),
/// the hint ` (did you mean `a`?)`, if one key is near enough.
pub fn did_you_mean(reason: &str) -> Option<String> {
    let rest = reason
        .strip_prefix("unknown field `")
        .or_else(|| reason.strip_prefix("unknown variant `"))?;
    let (unknown, expected) = rest.split_once('`')?;
    let keys: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    nearest_key(unknown, &keys).map(|k| format!(" (did you mean `{k}`?)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_parse_into_keys_and_indices() {
        assert_eq!(
            steps("pairs[0].restitution").unwrap(),
            [
                Step::Key("pairs".into()),
                Step::Index(0),
                Step::Key("restitution".into())
            ]
        );
        assert!(steps("a..b").is_err());
        assert!(steps("a[x]").is_err());
        assert!(steps("a[1").is_err());
    }

    #[test]
    fn nearest_key_finds_a_misspelling_and_nothing_for_a_stranger() {
        let keys = ["youngs_modulus", "poisson_ratio", "density"];
        assert_eq!(nearest_key("young_modulus", &keys), Some("youngs_modulus"));
        assert_eq!(nearest_key("densty", &keys), Some("density"));
        assert_eq!(nearest_key("colour", &keys), None);
        assert_eq!(
            did_you_mean("unknown field `threadz`, expected one of `time`, `threads`").as_deref(),
            Some(" (did you mean `threads`?)")
        );
    }
}
