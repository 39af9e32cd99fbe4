//! piazza: a real-time deferred renderer and scene viewer on raw Vulkan.
//!
//! The dependency arrows point one way: `vk` knows nothing of scenes; `scene` and the CPU half of
//! `assets` name no Vulkan type; `render` builds on both; nothing depends on `app`.

pub mod app;
pub mod assets;
pub mod compare;
pub mod profile;
pub mod render;
pub mod scene;
pub mod shaders;
pub mod testing;
pub mod vk;
