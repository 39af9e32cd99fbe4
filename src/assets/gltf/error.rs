//! glTF load errors: each names the file and the JSON path of what is wrong
//! (`meshes[0].primitives[1].attributes.POSITION`), so a user can find it in the file, and the
//! Khronos glTF-Validator's issue code where one names the same fault, so callers can match on
//! it and a user can look it up.

use std::path::{Path, PathBuf};

/// Why a glTF file could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {}", file.display(), self.detail())]
pub struct GltfError {
    pub file: PathBuf,
    /// Where in the JSON, empty when the whole file is at fault (not JSON, not GLB).
    pub json_path: String,
    pub message: String,
    /// The glTF-Validator issue code for this fault (`BUFFER_VIEW_TOO_LONG`), where one maps.
    pub code: Option<&'static str>,
}

impl GltfError {
    /// The message without the file name: `json.path: what is wrong (CODE)` (for callers that
    /// name the file themselves).
    pub fn detail(&self) -> String {
        let code = self.code.map_or_else(String::new, |c| format!(" ({c})"));
        if self.json_path.is_empty() {
            format!("{}{code}", self.message)
        } else {
            format!("{}: {}{code}", self.json_path, self.message)
        }
    }

    pub fn new(file: &Path, json_path: impl Into<String>, message: impl Into<String>) -> GltfError {
        GltfError { file: file.to_path_buf(), json_path: json_path.into(), message: message.into(), code: None }
    }

    /// The same error, tagged with the validator's code for it.
    pub fn with_code(mut self, code: &'static str) -> GltfError {
        self.code = Some(code);
        self
    }
}

/// Shorthand for building errors against one file.
#[derive(Clone, Copy)]
pub struct At<'a>(pub &'a Path);

impl At<'_> {
    pub fn err(self, json_path: impl Into<String>, message: impl Into<String>) -> GltfError {
        GltfError::new(self.0, json_path, message)
    }

    /// A warning line naming the file, the JSON path and the validator's code.
    pub fn warning(self, json_path: &str, message: impl std::fmt::Display, code: &str) -> String {
        format!("{}: {json_path}: {message} ({code})", self.0.display())
    }
}
