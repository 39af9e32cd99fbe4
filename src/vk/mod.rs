//! Thin RAII over ash: one owner per Vulkan handle, errors as values. Knows nothing of scenes or
//! passes.
//!
//! Owners hold an `Arc<Device>`; their `Drop` hands the handle to the device's retire queue, so it
//! is destroyed after the last frame that may use it.

pub mod barrier;
pub mod buffer;
pub mod command;
pub mod compute;
pub mod context;
pub mod debug;
pub mod deferred;
pub mod descriptor;
pub mod device;
pub mod error;
pub mod features;
pub mod image;
pub mod instance;
pub mod memory;
pub mod physical;
pub mod pipeline;
pub mod pipeline_cache;
pub mod pipeline_stats;
pub mod promoted;
pub mod query;
pub mod shader;
pub mod support;
pub mod swapchain;
pub mod upload;

pub use buffer::{Buffer, BufferDesc};
pub use context::{Context, ContextDesc};
pub use device::{Device, DeviceDesc};
pub use error::{VkError, VkResult};
pub use features::Features;
pub use image::{Image, ImageDesc, Sampler};
pub use instance::{Instance, InstanceDesc};
pub use memory::SharedMemory;
pub use shader::Spirv;
