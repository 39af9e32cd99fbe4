//! What the frame's passes draw with and into: the render targets, the mesh pool, materials,
//! environments (IBL), per-object storage, the frame slots' buffers, the pipeline variants, and
//! reading images back. Made at load or on resize; no pass here.

pub mod anisotropy;
pub(crate) mod frame;
pub(crate) mod frame_slots;
pub(crate) mod gpu_scene;
pub(crate) mod grow;
pub mod ibl;
pub(crate) mod lit_bindings;
pub mod materials;
pub mod mesh_pool;
pub(crate) mod object_store;
pub mod pipelines;
pub mod readback;
pub mod sheen_lut;
pub mod targets;
pub(crate) mod variants;
pub(crate) mod vertex_layout;
