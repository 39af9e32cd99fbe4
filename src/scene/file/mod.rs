//! The scene file format: JSONC text to checked, typed descriptions, with exact error positions.

pub mod error;
pub mod jsonc;
pub mod locate;
pub mod message;
pub mod parse;
pub mod values;

pub use error::{format_path, SceneError, Seg};
pub use parse::{parse_jsonc, read_jsonc, Source};
