//! Compute pipelines: GPU culling, Hi-Z and the one-off IBL precompute. Not hot-reloaded (a
//! reload rebuilds the graphics pipelines; the precompute runs once per environment anyway).

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkResult};
use super::pipeline::PipelineLayout;
use super::pipeline_cache::PipelineCache;
use super::shader::{ShaderModule, Spirv};
use ash::vk;
use std::sync::Arc;

/// A compute pipeline; one owner.
pub struct ComputePipeline {
    pub raw: vk::Pipeline,
    device: Arc<Device>,
}

impl ComputePipeline {
    /// Creates the pipeline through `cache`, as every graphics pipeline is.
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        layout: &PipelineLayout,
        shader: &Spirv,
        cache: &PipelineCache,
    ) -> VkResult<ComputePipeline> {
        debug_assert_eq!(layout.push_stages, super::pipeline::COMPUTE_PUSH_STAGES, "{name}: a graphics layout");
        let module = ShaderModule::new(device, shader)?;
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module.raw)
            .name(c"main");
        let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout.raw);
        // SAFETY: every pointer in `info` borrows locals alive for the call.
        let raw = unsafe { device.raw.create_compute_pipelines(cache.raw, &[info], None) }
            .map_err(|(_, result)| result)
            .call("vkCreateComputePipelines")?[0];
        device.set_name(raw, name);
        Ok(ComputePipeline { raw, device: device.clone() })
    }
}

impl Drop for ComputePipeline {
    fn drop(&mut self) {
        self.device.retire(Retired::Pipeline(self.raw));
    }
}
