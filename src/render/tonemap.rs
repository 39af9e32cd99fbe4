//! Tonemapping: the HDR target to the sRGB output through one full-screen triangle.

use super::pass::{record_fullscreen, PassContext};
use super::targets::{Targets, OUTPUT_FORMAT};
use crate::shaders;
use crate::vk::barrier::{cmd_barriers, ImageAccess};
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::{Device, Sampler, VkResult};
use ash::vk;
use std::sync::Arc;

/// Set 1 of the tonemap pipeline.
const BINDING_HDR: u32 = 0;

pub struct TonemapPass {
    pipeline: Pipeline,
    layout: PipelineLayout,
    /// Written on creation and on every resize (after the device is idle).
    set: vk::DescriptorSet,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    sampler: Sampler,
}

impl TonemapPass {
    pub fn new(device: &Arc<Device>, frame_layout: &DescriptorSetLayout, targets: &Targets) -> VkResult<TonemapPass> {
        let set_layout = DescriptorSetLayout::new(
            device,
            "tonemap inputs",
            &[(BINDING_HDR, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT)],
        )?;
        let pool = DescriptorPool::new(device, "tonemap", 1, &[(vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 1)])?;
        let set = pool.allocate(&set_layout, "tonemap inputs")?;
        let layout = PipelineLayout::new(device, "tonemap layout", &[frame_layout.raw, set_layout.raw], 0)?;
        let mut desc = GraphicsPipelineDesc::new("tonemap", shaders::FULLSCREEN_VERT, shaders::POST_TONEMAP_FRAG);
        desc.cull_mode = vk::CullModeFlags::NONE;
        desc.color_formats = vec![OUTPUT_FORMAT];
        let pipeline = Pipeline::graphics(device, &layout, &desc)?;
        let sampler = Sampler::linear_clamp(device, "tonemap hdr")?;
        let pass = TonemapPass { pipeline, layout, set, _pool: pool, _set_layout: set_layout, sampler };
        pass.resize(device, targets);
        Ok(pass)
    }

    /// Points the pass at the (new) HDR target. The device must be idle.
    pub fn resize(&self, device: &Device, targets: &Targets) {
        update_set(
            device,
            self.set,
            &[Write::SampledImage { binding: BINDING_HDR, view: targets.hdr.image.view, sampler: self.sampler.raw }],
        );
    }

    pub fn record(&self, ctx: &PassContext, targets: &mut Targets, frame_set: vk::DescriptorSet) -> VkResult<()> {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let barriers = [
            targets.hdr.transition(ImageAccess::FragmentSampled),
            targets.output.discard_to(ImageAccess::ColorAttachmentWrite),
        ];
        cmd_barriers(d, cmd, &barriers, &[]);
        record_fullscreen(
            ctx,
            targets.output.image.view,
            targets.extent,
            self.pipeline.raw,
            self.layout.raw,
            &[frame_set, self.set],
        );
        Ok(())
    }
}
