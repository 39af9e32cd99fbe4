//! The frame: targets, passes, GPU structs and readback. Depends on `vk` and on plain scene data.

pub mod anisotropy;
pub mod ascii;
pub mod ascii_dither;
pub mod bloom;
pub mod calibrate;
pub mod cpu_timeline;
pub mod cull;
pub mod cull_buckets;
pub mod debug;
pub mod demo;
pub mod draw_list;
pub mod forward;
pub mod frame;
pub mod frame_prep;
pub mod frame_slots;
pub mod frame_uniforms;
pub mod gbuffer;
pub mod gpu_cull;
pub mod gpu_scene;
pub mod gpu_types;
pub mod graph;
pub mod hiz;
pub mod hud;
pub mod ibl;
pub mod light_tiles;
pub mod lighting;
pub mod lit_bindings;
pub mod materials;
pub mod mesh_pool;
pub mod object_store;
pub mod panel;
pub mod pass;
pub mod passes;
pub mod pipelines;
pub mod post_chain;
pub mod present;
pub mod present_draw;
pub mod probe;
pub mod probe_lighting;
pub mod readback;
pub mod recovery;
pub mod renderer;
pub mod scene_input;
pub mod scene_upload;
pub mod shadow;
pub mod split;
pub mod ssao;
pub mod targets;
pub mod tonemap;
pub mod variants;
pub mod vertex_layout;

pub use readback::Pixels;
pub use renderer::{FrameReport, Renderer, RendererDesc};
pub use scene_input::{
    CameraView, Cull, DrawObject, Light, LightKind, Material, MaterialId, MeshId, ObjectChanges, RenderScene, TextureId,
};
