//! What the frame's passes draw with and into: the render targets, the mesh pool, materials,
//! environments (IBL), per-object storage, the frame slots' buffers, the pipeline variants, and
//! reading images back. Made at load or on resize; no pass here.

pub mod anisotropy;
pub mod frame;
pub mod frame_slots;
pub mod gpu_scene;
pub mod grow;
pub mod ibl;
pub mod lit_bindings;
pub mod materials;
pub mod mesh_pool;
pub mod object_store;
pub mod pipelines;
pub mod readback;
pub mod targets;
pub mod variants;
pub mod vertex_layout;
