//! Assets: meshes, textures, materials. Only `upload.rs` (later) touches Vulkan.

pub mod builtin;
pub mod mesh;

pub use builtin::{builtin_mesh, BUILTIN_NAMES};
pub use mesh::{Aabb, MeshData, Submesh, Vertex};
pub mod upload;
