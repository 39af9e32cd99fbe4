//! The frame: targets, passes, GPU structs and readback. Depends on `vk` and on plain scene data.

pub mod cull;
pub mod demo;
pub mod draw_list;
pub mod forward;
pub mod frame;
pub mod gpu_types;
pub mod pass;
pub mod present;
pub mod readback;
pub mod renderer;
pub mod scene_input;
pub mod targets;
pub mod tonemap;

pub use readback::Pixels;
pub use renderer::{FrameReport, Renderer, RendererDesc};
pub use scene_input::{CameraView, DrawObject, MeshId, RenderScene, Sun};
