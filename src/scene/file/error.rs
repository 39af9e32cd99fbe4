//! The one error a scene or material file produces: `file:line:col: field.path: message`.

use std::fmt;
use std::path::{Path, PathBuf};

/// A segment of a field path: a key in an object or an index in an array.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Seg {
    Key(String),
    Index(usize),
}

/// Formats a field path as users write it: `objects[2].light.type`.
pub fn format_path(path: &[Seg]) -> String {
    let mut s = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) if s.is_empty() => s.push_str(k),
            Seg::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// What went wrong loading a scene, with where: its `Display` is the exact message a user reads,
/// `file:line:col: field.path: expected ..., found ...` (line:col and the field when known).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    pub file: PathBuf,
    /// 1-based line and byte column; column 0 when only the line is known (an OBJ's line, for a
    /// model file opened as a scene).
    pub position: Option<(usize, usize)>,
    /// The field path (`objects[2].light.type`), empty for the whole file.
    pub field: String,
    pub message: String,
}

impl SceneError {
    /// An error about the whole file (it cannot be read, say).
    pub fn file(file: &Path, message: impl Into<String>) -> SceneError {
        SceneError { file: file.to_path_buf(), position: None, field: String::new(), message: message.into() }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        match self.position {
            Some((line, 0)) => write!(f, ":{line}")?,
            Some((line, col)) => write!(f, ":{line}:{col}")?,
            None => {}
        }
        if !self.field.is_empty() {
            write!(f, ": {}", self.field)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for SceneError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_has_every_part_it_knows() {
        let e = SceneError {
            file: "scenes/a.jsonc".into(),
            position: Some((7, 12)),
            field: format_path(&[Seg::Key("objects".into()), Seg::Index(2), Seg::Key("light".into())]),
            message: "expected an object, found 3".into(),
        };
        assert_eq!(e.to_string(), "scenes/a.jsonc:7:12: objects[2].light: expected an object, found 3");
        assert_eq!(SceneError::file(Path::new("x.jsonc"), "cannot read").to_string(), "x.jsonc: cannot read");
        let line_only = SceneError { position: Some((3, 0)), ..SceneError::file(Path::new("a.obj"), "f: bad") };
        assert_eq!(line_only.to_string(), "a.obj:3: f: bad");
    }
}
