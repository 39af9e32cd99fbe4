//! Reads a JSONC document into a serde type, turning every failure into a [`SceneError`] with
//! file, line:column, field path and an `expected ..., found ...` message.

use super::error::{format_path, SceneError, Seg};
use super::jsonc::{line_col, strip_comments};
use super::locate::{find_key, locate};
use super::message::humanize;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// A parsed file's name and comment-stripped text, kept to place errors found after parsing.
#[derive(Clone, Debug)]
pub struct Source {
    pub file: PathBuf,
    pub text: String,
}

impl Source {
    /// An error about the value at `path` (or, with `at_key`, about its key), positioned by
    /// finding the path in the text.
    pub fn error_at(&self, path: &[Seg], message: impl Into<String>) -> SceneError {
        let position = locate(&self.text, path).map(|f| line_col(&self.text, f.value));
        SceneError { file: self.file.clone(), position, field: format_path(path), message: message.into() }
    }

    /// An error positioned at the key of the last segment of `path`.
    pub fn error_at_key(&self, path: &[Seg], message: impl Into<String>) -> SceneError {
        let position = locate(&self.text, path).map(|f| line_col(&self.text, f.key.unwrap_or(f.value)));
        SceneError { file: self.file.clone(), position, field: format_path(path), message: message.into() }
    }
}

/// Reads `file` and parses it as JSONC into `T`.
pub fn read_jsonc<T: DeserializeOwned>(file: &Path) -> Result<(T, Source), SceneError> {
    let bytes = std::fs::read(file).map_err(|e| SceneError::file(file, format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let (line, col) = line_col(&String::from_utf8_lossy(e.as_bytes()), e.utf8_error().valid_up_to());
        SceneError {
            file: file.into(),
            position: Some((line, col)),
            field: String::new(),
            message: "not UTF-8 text".into(),
        }
    })?;
    parse_jsonc(file, &text)
}

/// Parses JSONC `text` (named `file` in messages) into `T`. Nesting depth is limited only by
/// memory: serde_stacker grows the stack on the heap instead of serde_json's 128-level limit.
pub fn parse_jsonc<T: DeserializeOwned>(file: &Path, text: &str) -> Result<(T, Source), SceneError> {
    let stripped = strip_comments(text).map_err(|e| SceneError {
        file: file.into(),
        position: Some(line_col(text, e.0)),
        field: String::new(),
        message: "unterminated block comment (/* without */)".into(),
    })?;
    let source = Source { file: file.into(), text: stripped };
    // serde lets a struct be written as an array, so `[1]` would be read as a scene whose name
    // is 1 and reported as `[0]: expected a string`. Every file here holds one object: an array
    // is refused as a whole, in T's own words (what reading `[]` into it says).
    let start = source.text.len() - source.text.trim_start().len();
    if source.text[start..].starts_with('[') {
        if let Err(e) = serde_json::from_str::<T>("[]") {
            let message = humanize(e.to_string().split(" at line ").next().unwrap_or_default());
            return Err(SceneError {
                file: file.into(),
                position: Some(line_col(&source.text, start)),
                field: String::new(),
                message,
            });
        }
    }
    let mut json = serde_json::Deserializer::from_str(&source.text);
    json.disable_recursion_limit();
    let stacked = serde_stacker::Deserializer::new(&mut json);
    let value: T = match serde_path_to_error::deserialize(stacked) {
        Ok(v) => v,
        Err(e) => {
            let path = segments(e.path());
            return Err(describe(&source, &path, e.inner()));
        }
    };
    json.end().map_err(|e| describe(&source, &[], &e))?;
    Ok((value, source))
}

fn segments(path: &serde_path_to_error::Path) -> Vec<Seg> {
    use serde_path_to_error::Segment;
    path.iter()
        .filter_map(|s| match s {
            Segment::Seq { index } => Some(Seg::Index(*index)),
            Segment::Map { key } => Some(Seg::Key(key.clone())),
            Segment::Enum { variant } => Some(Seg::Key(variant.clone())),
            Segment::Unknown => None,
        })
        .collect()
}

/// Turns a serde_json error into the user-facing error. Data errors (wrong type, bad value) are
/// placed at the start of the offending value, found from the field path, since serde_json
/// reports them where it stopped reading (the end of the value, or of its object); syntax errors
/// keep serde_json's position.
fn describe(source: &Source, path: &[Seg], e: &serde_json::Error) -> SceneError {
    let raw = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    let message = humanize(raw.strip_suffix(&suffix).unwrap_or(&raw));
    let json_position = (e.line() > 0).then(|| (e.line(), e.column().max(1)));
    let mut field = path.to_vec();
    let position = if e.is_data() {
        let key_position = unknown_field_name(&raw).and_then(|name| {
            // Point at the unknown key itself. Depending on the type, serde's path ends at the
            // object holding it or at the key already.
            if path.last() == Some(&Seg::Key(name.to_string())) {
                let found = locate(&source.text, path)?;
                return found.key.map(|k| line_col(&source.text, k));
            }
            let object = locate(&source.text, path)?;
            let (key, _) = find_key(source.text.as_bytes(), object.value, name)?;
            field.push(Seg::Key(name.to_string()));
            Some(line_col(&source.text, key))
        });
        key_position.or_else(|| locate(&source.text, path).map(|f| line_col(&source.text, f.value))).or(json_position)
    } else {
        json_position
    };
    SceneError { file: source.file.clone(), position, field: format_path(&field), message }
}

fn unknown_field_name(raw: &str) -> Option<&str> {
    let rest = raw.strip_prefix("unknown field `")?;
    rest.split_once('`').map(|(name, _)| name)
}
