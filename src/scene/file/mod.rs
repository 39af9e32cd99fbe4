//! The scene file format: JSONC text to checked, typed scenes, with exact error positions.

pub mod error;
pub mod jsonc;
pub mod load;
mod load_env;
mod load_objects;
pub mod locate;
pub mod message;
pub mod parse;
pub mod raw;
pub mod raw_env;
pub mod raw_material;
pub mod values;

pub use error::{format_path, SceneError, Seg};
pub use load::parse_material_str;
pub use parse::{parse_jsonc, read_jsonc, Source};
