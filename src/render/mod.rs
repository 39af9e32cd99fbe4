//! The frame: a graph of passes (graph/, passes/) over resources (resources/), fed by the CPU's
//! preparation (prep/), driven by the renderer. Depends on `vk` and on plain scene data.
//!
//! The modules of the three folders are re-exported here under their short names
//! (`render::targets`, `render::ssao`, ...): publicly where code outside the renderer (the app,
//! the profiler, tests, benches) uses them, within the crate otherwise.

pub mod cpu_timeline;
pub mod demo;
pub mod fault;
pub mod graph;
pub mod passes;
pub mod prep;
pub mod recovery;
pub mod renderer;
pub mod resources;

pub(crate) use passes::{
    ascii, ascii_dither, deform, forward, gbuffer, hiz, hud, lighting, pass, post_chain, taa, tonemap, transmission,
};
pub use passes::{bloom, calibrate, debug, gpu_cull, panel, present, present_draw, probe, shadow, split, ssao};
pub use prep::{
    cull, draw_list, frame_prep, gpu_types, probe_lighting, scene_input, scene_upload, shadow_plan, shadow_views,
};
pub(crate) use prep::{cull_buckets, frame_refs, frame_uniforms, light_tiles};
pub use resources::{anisotropy, ibl, materials, mesh_pool, pipelines, readback, sheen_lut, targets};
pub(crate) use resources::{frame, frame_slots, gpu_scene, grow, lit_bindings, object_store, variants, vertex_layout};

pub use readback::Pixels;
pub use renderer::{FrameReport, Renderer, RendererDesc, MIN_RENDER_SCALE};
pub use scene_input::{
    CameraView, Cull, DrawObject, Light, LightKind, Material, MaterialId, MeshId, ObjectChanges, RenderScene, TextureId,
};
