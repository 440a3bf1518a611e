//! Checks of the YAML text before it is deserialised, for the mistakes whose parser message
//! would not say what is wrong, or where: a tab in the indentation, a key given twice in one
//! mapping (serde reports a struct's duplicate at the mapping's start and lets a map's
//! second entry replace the first silently).
use std::collections::BTreeSet;
use std::fmt;
use std::path::Path;

use serde::de::{self, Deserialize, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

use crate::scene::line_column;
use crate::SceneError;

/// An empty file, a tab in a line's indentation, or a key repeated in one mapping is an
/// error (at the tab, at the repeated key).
pub(crate) fn precheck(source: &str, file: &Path) -> Result<(), SceneError> {
    if source
        .lines()
        .all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'))
    {
        return Err(SceneError::at(
            file,
            None,
            "",
            "the scene file is empty: see docs/scene.md for the keys a scene needs",
        ));
    }
    for (i, line) in source.lines().enumerate() {
        let indent = &line[..line.len() - line.trim_start_matches([' ', '\t']).len()];
        if let Some(column) = indent.find('\t') {
            return Err(SceneError::at(
                file,
                Some((i + 1, column + 1)),
                "",
                "a tab character: YAML indents with spaces only (replace the tab by spaces)",
            ));
        }
    }
    let de = yaml_serde::Deserializer::from_str(source);
    let Err(e) = serde_path_to_error::deserialize::<_, Keys>(de) else {
        return Ok(());
    };
    let reason = e.inner().to_string();
    let Some(key) = reason
        .split_once("duplicate key `")
        .and_then(|(_, rest)| rest.split_once('`'))
        .map(|(key, _)| key.to_string())
    else {
        // A syntax error: the deserialisation proper reports it.
        return Ok(());
    };
    let mut start = e
        .inner()
        .location()
        .map_or(0, |l| l.index())
        .min(source.len());
    while !source.is_char_boundary(start) {
        start -= 1;
    }
    let path = e.path().to_string();
    let field = match path.as_str() {
        "." => key.clone(),
        p => format!("{p}.{key}"),
    };
    let position = repeated_key(source, start, &key).map(|at| line_column(source, at));
    Err(SceneError::at(
        file,
        position,
        field,
        format!("`{key}` is given twice in this mapping (YAML keys must be unique)"),
    ))
}

/// Offset of the second `key:` at the level of the first one found at or after `from`: the
/// same flow depth (`{`/`[` opened since `from`) and, in block style, the same column.
fn repeated_key(source: &str, from: usize, key: &str) -> Option<usize> {
    let level = |at: usize| -> (i64, Option<usize>) {
        let mut depth = 0i64;
        let mut quote = None;
        let mut comment = false;
        for c in source[from..at].chars() {
            match (quote, comment, c) {
                (_, true, '\n') => comment = false,
                (_, true, _) => {}
                (Some(q), _, c) if c == q => quote = None,
                (Some(_), _, _) => {}
                (None, _, '"' | '\'') => quote = Some(c),
                (None, _, '#') => comment = true,
                (None, _, '{' | '[') => depth += 1,
                (None, _, '}' | ']') => depth -= 1,
                _ => {}
            }
        }
        let line_start = source[..at].rfind('\n').map_or(0, |i| i + 1);
        let lead = source[line_start..at].trim_start_matches([' ', '-']);
        (depth, lead.is_empty().then_some(at - line_start))
    };
    let first = crate::scene::find_key(source, from, key, false)?;
    let mut at = first + key.len();
    while let Some(k) = crate::scene::find_key(source, at, key, false) {
        if level(k) == level(first) {
            return Some(k);
        }
        at = k + key.len();
    }
    None
}

/// A YAML document walked only to see that no mapping repeats a key.
struct Keys;

impl<'de> Deserialize<'de> for Keys {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(KeysVisitor)
    }
}

struct KeysVisitor;

impl<'de> Visitor<'de> for KeysVisitor {
    type Value = Keys;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any YAML value")
    }
    fn visit_bool<E>(self, _: bool) -> Result<Keys, E> {
        Ok(Keys)
    }
    fn visit_i64<E>(self, _: i64) -> Result<Keys, E> {
        Ok(Keys)
    }
    fn visit_u64<E>(self, _: u64) -> Result<Keys, E> {
        Ok(Keys)
    }
    fn visit_f64<E>(self, _: f64) -> Result<Keys, E> {
        Ok(Keys)
    }
    fn visit_str<E>(self, _: &str) -> Result<Keys, E> {
        Ok(Keys)
    }
    fn visit_unit<E>(self) -> Result<Keys, E> {
        Ok(Keys)
    }
    fn visit_none<E>(self) -> Result<Keys, E> {
        Ok(Keys)
    }
    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Keys, D::Error> {
        Keys::deserialize(d)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Keys, A::Error> {
        while seq.next_element::<Keys>()?.is_some() {}
        Ok(Keys)
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Keys, A::Error> {
        let mut seen = BTreeSet::new();
        while let Some(key) = map.next_key::<KeyText>()? {
            if let KeyText(Some(k)) = key {
                if !seen.insert(k.clone()) {
                    return Err(de::Error::custom(format!("duplicate key `{k}`")));
                }
            }
            map.next_value::<Keys>()?;
        }
        Ok(Keys)
    }
    fn visit_enum<A: de::EnumAccess<'de>>(self, data: A) -> Result<Keys, A::Error> {
        let (IgnoredAny, variant) = data.variant()?;
        de::VariantAccess::newtype_variant::<Keys>(variant)
    }
}

/// A mapping key as text, if it is a scalar.
struct KeyText(Option<String>);

impl<'de> Deserialize<'de> for KeyText {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = KeyText;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a mapping key")
            }
            fn visit_str<E>(self, s: &str) -> Result<KeyText, E> {
                Ok(KeyText(Some(s.to_string())))
            }
            fn visit_bool<E>(self, v: bool) -> Result<KeyText, E> {
                Ok(KeyText(Some(v.to_string())))
            }
            fn visit_i64<E>(self, v: i64) -> Result<KeyText, E> {
                Ok(KeyText(Some(v.to_string())))
            }
            fn visit_u64<E>(self, v: u64) -> Result<KeyText, E> {
                Ok(KeyText(Some(v.to_string())))
            }
            fn visit_f64<E>(self, v: f64) -> Result<KeyText, E> {
                Ok(KeyText(Some(v.to_string())))
            }
            fn visit_unit<E>(self) -> Result<KeyText, E> {
                Ok(KeyText(None))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<KeyText, A::Error> {
                IgnoredAny.visit_seq(seq).map(|_| KeyText(None))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<KeyText, A::Error> {
                IgnoredAny.visit_map(map).map(|_| KeyText(None))
            }
        }
        d.deserialize_any(V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(source: &str) -> String {
        precheck(source, Path::new("s.yaml"))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_tab_is_called_a_tab_at_its_own_line() {
        assert_eq!(
            error("time:\n  step: auto\n\tduration: 1\n"),
            "s.yaml:3:1: a tab character: YAML indents with spaces only (replace the tab by spaces)"
        );
    }

    #[test]
    fn a_repeated_key_is_reported_at_the_repetition() {
        let top = "time: {step: auto, duration: 1}\nthreads: 1\ntime: {step: auto}\n";
        assert!(
            error(top).starts_with("s.yaml:3:1: time: `time` is given twice"),
            "{}",
            error(top)
        );
        // A map's repeated entry, past a nested key of the same name at another level.
        let map = "materials:\n  glass: {density: 1}\n  steel: {glass: 2}\n  glass: {density: 2}\n";
        assert!(
            error(map).starts_with("s.yaml:4:3: materials.glass:"),
            "{}",
            error(map)
        );
        let flow = "walls: [{name: a, name: b}]\n";
        assert!(
            error(flow).starts_with("s.yaml:1:19: walls[0].name:"),
            "{}",
            error(flow)
        );
        assert!(precheck("a: {b: 1}\nc: {b: 1}\n", Path::new("s.yaml")).is_ok());
    }
}
