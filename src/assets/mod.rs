//! Assets: meshes, textures, materials: CPU data that loads, checks and benchmarks anywhere, with
//! no Vulkan (the GPU copies are `render::mesh_pool` and `render::materials`).

pub mod builtin;
pub mod environment;
pub mod font;
pub mod gen;
pub mod gltf;
pub mod gltf_assets;
pub mod gltf_conformance;
pub mod handle;
pub mod manager;
pub mod material;
pub mod material_layers;
pub mod material_variants;
pub mod mesh;
pub mod mesh_cache;
pub mod mips;
pub mod mtl;
pub mod mtl_parse;
pub mod obj;
pub mod obj_conformance;
pub mod obj_parse;
pub mod obj_text;
pub mod paths;
pub mod polygon;
pub mod tangents;
pub mod texture;

pub use builtin::{builtin_mesh, BUILTIN_NAMES};
pub use gltf_assets::GltfAsset;
pub use handle::Handle;
pub use manager::{AssetError, Assets, MaterialHandle, MeshHandle};
pub use material::{Cull, Material, MaterialDesc, Shader, TextureHandle};
pub use material_variants::VariantSummary;
pub use mesh::{Aabb, MeshData, Submesh, Vertex};
pub use obj::{load_obj, parse_obj, ObjError, ObjMesh};
pub use texture::{SamplerDesc, TextureData, TextureUsage, Wrap};
