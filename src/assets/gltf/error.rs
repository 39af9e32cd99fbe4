//! glTF load errors: each names the file and the JSON path of what is wrong
//! (`meshes[0].primitives[1].attributes.POSITION`), so a user can find it in the file.

use std::path::{Path, PathBuf};

/// Why a glTF file could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {}{message}", file.display(), if json_path.is_empty() { String::new() } else { format!("{json_path}: ") })]
pub struct GltfError {
    pub file: PathBuf,
    /// Where in the JSON, empty when the whole file is at fault (not JSON, not GLB).
    pub json_path: String,
    pub message: String,
}

impl GltfError {
    /// The message without the file name: `json.path: what is wrong` (for callers that name
    /// the file themselves).
    pub fn detail(&self) -> String {
        if self.json_path.is_empty() {
            self.message.clone()
        } else {
            format!("{}: {}", self.json_path, self.message)
        }
    }

    pub fn new(file: &Path, json_path: impl Into<String>, message: impl Into<String>) -> GltfError {
        GltfError { file: file.to_path_buf(), json_path: json_path.into(), message: message.into() }
    }
}

/// Shorthand for building errors against one file.
#[derive(Clone, Copy)]
pub struct At<'a>(pub &'a Path);

impl At<'_> {
    pub fn err(self, json_path: impl Into<String>, message: impl Into<String>) -> GltfError {
        GltfError::new(self.0, json_path, message)
    }
}
