//! The frame: a graph of passes (graph/, passes/) over resources (resources/), fed by the CPU's
//! preparation (prep/), driven by the renderer. Depends on `vk` and on plain scene data.
//!
//! The modules of the three folders are re-exported here under their old names
//! (`render::targets`, `render::ssao`, ...), so paths outside the renderer stay short.

pub mod cpu_timeline;
pub mod demo;
pub mod fault;
pub mod graph;
pub mod passes;
pub mod prep;
pub mod recovery;
pub mod renderer;
pub mod resources;

pub use passes::{
    ascii, ascii_dither, bloom, calibrate, debug, forward, gbuffer, gpu_cull, hiz, hud, lighting, panel, pass,
    post_chain, present, present_draw, probe, shadow, split, ssao, tonemap,
};
pub use prep::{
    cull, cull_buckets, debug_settings, draw_list, frame_prep, frame_refs, frame_uniforms, gpu_types, light_tiles,
    probe_lighting, scene_input, scene_upload, shadow_plan, shadow_views,
};
pub use resources::{
    anisotropy, frame, frame_slots, gpu_scene, grow, ibl, lit_bindings, materials, mesh_pool, object_store, pipelines,
    readback, targets, variants, vertex_layout,
};

pub use readback::Pixels;
pub use renderer::{FrameReport, Renderer, RendererDesc};
pub use scene_input::{
    CameraView, Cull, DrawObject, Light, LightKind, Material, MaterialId, MeshId, ObjectChanges, RenderScene, TextureId,
};
