//! Compute pipelines (the one-off IBL precompute). Not hot-reloaded: they run once per
//! environment, and a reload re-runs nothing.

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkResult};
use super::pipeline::PipelineLayout;
use super::shader::{ShaderModule, Spirv};
use ash::vk;
use std::sync::Arc;

/// A compute pipeline; one owner.
pub struct ComputePipeline {
    pub raw: vk::Pipeline,
    device: Arc<Device>,
}

impl ComputePipeline {
    pub fn new(device: &Arc<Device>, name: &str, layout: &PipelineLayout, shader: &Spirv) -> VkResult<ComputePipeline> {
        let module = ShaderModule::new(device, shader)?;
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module.raw)
            .name(c"main");
        let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout.raw);
        // SAFETY: every pointer in `info` borrows locals alive for the call.
        let raw = unsafe { device.raw.create_compute_pipelines(vk::PipelineCache::null(), &[info], None) }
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
