//! SPIR-V modules, from the constants build.rs generates (`crate::shaders`).

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkResult};
use ash::vk;
use std::sync::Arc;

/// SPIR-V words with the shader's path under `glsl/`, for names and messages.
#[derive(Clone, Copy, Debug)]
pub struct Spirv {
    pub name: &'static str,
    pub words: &'static [u32],
}

/// A shader module; one owner. Modules are only needed while pipelines are created.
pub struct ShaderModule {
    pub raw: vk::ShaderModule,
    pub name: &'static str,
    device: Arc<Device>,
}

impl ShaderModule {
    pub fn new(device: &Arc<Device>, spirv: &Spirv) -> VkResult<ShaderModule> {
        let info = vk::ShaderModuleCreateInfo::default().code(spirv.words);
        // SAFETY: build.rs produced valid SPIR-V for Vulkan 1.3.
        let raw = unsafe { device.raw.create_shader_module(&info, None) }.call("vkCreateShaderModule")?;
        device.set_name(raw, spirv.name);
        Ok(ShaderModule { raw, name: spirv.name, device: device.clone() })
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        self.device.retire(Retired::ShaderModule(self.raw));
    }
}
