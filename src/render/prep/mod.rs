//! The frame's CPU preparation, before any command is recorded: the scene as the renderer
//! draws it (scene_input), culling and sorting, light tiles, the uniforms and the GPU structs
//! they fill, and what the passes' declarations borrow (frame_refs).

pub mod cull;
pub(crate) mod cull_buckets;
pub(crate) mod debug_settings;
pub mod draw_list;
pub mod frame_prep;
pub(crate) mod frame_refs;
pub(crate) mod frame_uniforms;
pub mod gpu_types;
pub mod jitter;
pub(crate) mod light_tiles;
pub mod probe_lighting;
pub mod scene_input;
pub mod scene_upload;
pub mod shadow_plan;
pub mod shadow_views;
