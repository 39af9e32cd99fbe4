//! The present fallback: where a swapchain image cannot be blitted into (no TRANSFER_DST
//! usage, no BLIT_DST format feature) or is UNORM (a blit would store linear values, too dark),
//! the output is drawn into it as a full-screen triangle, encoded in the shader when needed.
//! One pipeline per swapchain format, made the first time that format is presented to.

use crate::render::pass::{set_viewport, PassContext};
use crate::render::targets::Targets;
use crate::shaders;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Device, Sampler, VkResult};
use ash::vk;
use std::sync::Arc;

const BINDING_OUTPUT: u32 = 0;

/// A colour image to draw the finished frame into, and the access it must be left in.
#[derive(Clone, Copy, Debug)]
pub struct DrawTarget {
    pub image: vk::Image,
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    /// Whether the shader applies the sRGB curve (the image is UNORM).
    pub encode_srgb: bool,
}

pub struct PresentDrawPass {
    /// (format, pipeline), made on first use of each format.
    pipelines: Vec<(vk::Format, Pipeline)>,
    layout: PipelineLayout,
    set: vk::DescriptorSet,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    sampler: Sampler,
    cache: Arc<PipelineCache>,
    device: Arc<Device>,
}

impl PresentDrawPass {
    pub fn new(device: &Arc<Device>, cache: &Arc<PipelineCache>, targets: &Targets) -> VkResult<PresentDrawPass> {
        let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        let set_layout =
            DescriptorSetLayout::new(device, "present", &[(BINDING_OUTPUT, sampled, vk::ShaderStageFlags::FRAGMENT)])?;
        let pool = DescriptorPool::new(device, "present", 1, &[(sampled, 1)])?;
        let set = pool.allocate(&set_layout, "present")?;
        let layout = PipelineLayout::graphics(device, "present layout", &[set_layout.raw], 4)?;
        let pass = PresentDrawPass {
            pipelines: Vec::new(),
            layout,
            set,
            _pool: pool,
            _set_layout: set_layout,
            // Linear: a resize that is still catching up scales the output, as the blit does.
            sampler: Sampler::linear_clamp(device, "present")?,
            cache: cache.clone(),
            device: device.clone(),
        };
        pass.resize(targets);
        Ok(pass)
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        self.pipelines.iter_mut().map(|(_, p)| p).collect()
    }

    /// Points the pass at the (new) output. The device must be idle.
    pub fn resize(&self, targets: &Targets) {
        update_set(
            &self.device,
            self.set,
            &[Write::SampledImage {
                binding: BINDING_OUTPUT,
                view: targets.output.image.view,
                sampler: self.sampler.raw,
            }],
        );
    }

    /// The pipeline for `format`, made the first time it is asked for.
    pub fn pipeline(&mut self, format: vk::Format) -> VkResult<vk::Pipeline> {
        if let Some((_, p)) = self.pipelines.iter().find(|(f, _)| *f == format) {
            return Ok(p.raw);
        }
        let mut desc = GraphicsPipelineDesc::new("present", shaders::FULLSCREEN_VERT, shaders::PRESENT_FRAG);
        desc.cull_mode = vk::CullModeFlags::NONE;
        desc.color_formats = vec![format];
        let pipeline = Pipeline::graphics(&self.device, &self.layout, &desc, &self.cache)?;
        let raw = pipeline.raw;
        self.pipelines.push((format, pipeline));
        Ok(raw)
    }

    /// Draws the output into `to` with `pipeline` (made for its format); the output is
    /// readable and `to` a colour attachment, as the pass that records it declared.
    pub fn record(&self, ctx: &PassContext, pipeline: vk::Pipeline, to: &DrawTarget) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let color = vk::RenderingAttachmentInfo::default()
            .image_view(to.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::DONT_CARE)
            .store_op(vk::AttachmentStoreOp::STORE);
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: to.extent })
            .layer_count(1)
            .color_attachments(std::slice::from_ref(&color));
        let encode = u32::from(to.encode_srgb);
        // SAFETY: `cmd` is recording; the output is readable and `to` a colour attachment
        // (the pass's accesses); the pipeline was made for `to.format`.
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layout.raw, 0, &[self.set], &[]);
            d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::bytes_of(&encode));
        }
        set_viewport(ctx.device, cmd, to.extent);
        // SAFETY: as above; rendering begun just before.
        unsafe {
            d.cmd_draw(cmd, 3, 1, 0, 0);
            d.cmd_end_rendering(cmd);
        }
    }
}
