//! The HUD: text rasterised on the CPU with piazza's own bitmap font (a few thousand pixels,
//! far cheaper than a glyph pipeline on any device), uploaded into a small image each frame it
//! changes, and blended over the output in a viewport at the top-left corner.

use super::pass::PassContext;
use super::targets::{Target, OUTPUT_FORMAT};
use crate::assets::font::{render_text, Cell};
use crate::shaders;
use crate::vk::barrier::{cmd_barriers, image_barrier, ImageAccess};
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout, PUSH_STAGES};
use crate::vk::{Buffer, BufferDesc, Device, Image, ImageDesc, Sampler, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// The HUD image's fixed size: text past it is clipped.
pub const HUD_WIDTH: u32 = 640;
pub const HUD_HEIGHT: u32 = 400;
/// Margin from the window's corner, in pixels.
const MARGIN: i32 = 8;

pub struct HudPass {
    pipeline: Pipeline,
    layout: PipelineLayout,
    set: vk::DescriptorSet,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    _sampler: Sampler,
    image: Image,
    access: ImageAccess,
    /// One staging buffer per frame in flight, refilled when the text changes.
    staging: Vec<Buffer>,
    /// The text the image holds and the panel size it was drawn at: a steady HUD costs no
    /// rasterising and no upload.
    shown: Option<(String, u32, u32)>,
}

impl HudPass {
    pub fn new(device: &Arc<Device>, frames_in_flight: usize) -> VkResult<HudPass> {
        let (f, sampled) = (vk::ShaderStageFlags::FRAGMENT, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let set_layout = DescriptorSetLayout::new(device, "hud", &[(0, sampled, f)])?;
        let pool = DescriptorPool::new(device, "hud", 1, &[(sampled, 1)])?;
        let set = pool.allocate(&set_layout, "hud")?;
        let layout = PipelineLayout::new(device, "hud layout", &[set_layout.raw], 8)?;
        let mut desc = GraphicsPipelineDesc::new("hud", shaders::FULLSCREEN_VERT, shaders::HUD_FRAG);
        desc.cull_mode = vk::CullModeFlags::NONE;
        desc.color_formats = vec![OUTPUT_FORMAT];
        desc.alpha_blend = true;
        let pipeline = Pipeline::graphics(device, &layout, &desc)?;
        let extent = vk::Extent2D { width: HUD_WIDTH, height: HUD_HEIGHT };
        // sRGB like the output, so text colours pass through the blend unchanged.
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let image = Image::new(device, &ImageDesc::new_2d("hud", extent, vk::Format::R8G8B8A8_SRGB, usage))?;
        let sampler = Sampler::linear_clamp(device, "hud")?;
        update_set(device, set, &[Write::SampledImage { binding: 0, view: image.view, sampler: sampler.raw }]);
        let size = (HUD_WIDTH * HUD_HEIGHT * 4) as u64;
        let staging = (0..frames_in_flight.max(1))
            .map(|i| {
                Buffer::new(
                    device,
                    &BufferDesc {
                        name: &format!("hud staging {i}"),
                        size,
                        usage: vk::BufferUsageFlags::TRANSFER_SRC,
                        location: MemoryLocation::CpuToGpu,
                    },
                )
            })
            .collect::<VkResult<Vec<_>>>()?;
        Ok(HudPass {
            pipeline,
            layout,
            set,
            _pool: pool,
            _set_layout: set_layout,
            _sampler: sampler,
            image,
            access: ImageAccess::Undefined,
            shown: None,
            staging,
        })
    }

    /// Forgets what the image holds, after a frame that was recorded but never submitted (its
    /// upload never ran): the next frame uploads the text again, from `UNDEFINED`.
    pub fn forget_contents(&mut self) {
        self.access = ImageAccess::Undefined;
        self.shown = None;
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        vec![&mut self.pipeline]
    }

    /// Rasterises `text` into a padded panel in `slot`'s staging buffer; returns the panel size.
    fn stage(&mut self, slot: usize, text: &str) -> VkResult<(u32, u32)> {
        let rendered = render_text(text, Cell::Px8, [235, 235, 225, 255], [0, 0, 0, 150]);
        let (w, h) = ((rendered.width() + 8).min(HUD_WIDTH), (rendered.height() + 8).min(HUD_HEIGHT));
        // The text inset by 4 pixels on a translucent dark background.
        let mut panel = vec![0u8; (HUD_WIDTH * HUD_HEIGHT * 4) as usize];
        for y in 0..h {
            for x in 0..w {
                let i = ((y * HUD_WIDTH + x) * 4) as usize;
                let inside = x >= 4 && y >= 4 && x - 4 < rendered.width() && y - 4 < rendered.height();
                let px = if inside { rendered.get_pixel(x - 4, y - 4).0 } else { [0, 0, 0, 150] };
                panel[i..i + 4].copy_from_slice(&px);
            }
        }
        self.staging[slot].write(0, &panel)?;
        Ok((w, h))
    }

    /// Draws `text` over `output` at the top-left. `slot` is the frame in flight (whose fence has
    /// signalled, so its staging buffer is free).
    pub fn record(
        &mut self,
        ctx: &PassContext,
        slot: usize,
        text: &str,
        output: &mut Target,
        extent: vk::Extent2D,
    ) -> VkResult<()> {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        if self.shown.as_ref().map(|(t, _, _)| t.as_str()) != Some(text) {
            let (w, h) = self.stage(slot, text)?;
            let range = self.image.full_range();
            let old = std::mem::replace(&mut self.access, ImageAccess::FragmentSampled);
            cmd_barriers(d, cmd, &[image_barrier(self.image.raw, range, old, ImageAccess::TransferDst)], &[]);
            let region = vk::BufferImageCopy::default()
                .buffer_row_length(HUD_WIDTH)
                .image_subresource(
                    vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1),
                )
                .image_extent(vk::Extent3D { width: HUD_WIDTH, height: HUD_HEIGHT, depth: 1 });
            // SAFETY: the staging buffer holds the whole image; `cmd` is recording.
            unsafe {
                d.cmd_copy_buffer_to_image(
                    cmd,
                    self.staging[slot].raw,
                    self.image.raw,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[region],
                )
            };
            cmd_barriers(
                d,
                cmd,
                &[image_barrier(self.image.raw, range, ImageAccess::TransferDst, ImageAccess::FragmentSampled)],
                &[],
            );
            // Earlier frames' draws of the old text precede this copy in queue order.
            self.shown = Some((text.to_string(), w, h));
        }
        let (w, h) = self.shown.as_ref().map_or((0, 0), |(_, w, h)| (*w, *h));
        cmd_barriers(d, cmd, &[output.transition(ImageAccess::ColorAttachmentWrite)], &[]);
        let color = vk::RenderingAttachmentInfo::default()
            .image_view(output.image.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::LOAD)
            .store_op(vk::AttachmentStoreOp::STORE);
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
            .layer_count(1)
            .color_attachments(std::slice::from_ref(&color));
        let (pw, ph) =
            (w.min(extent.width.saturating_sub(MARGIN as u32)), h.min(extent.height.saturating_sub(MARGIN as u32)));
        if pw == 0 || ph == 0 {
            return Ok(()); // a window too small for a HUD
        }
        // A negative-height viewport over the panel's rectangle, so the full-screen triangle
        // covers exactly the panel and gl_FragCoord - origin is the HUD texel.
        let viewport = vk::Viewport {
            x: MARGIN as f32,
            y: (MARGIN as u32 + ph) as f32,
            width: pw as f32,
            height: -(ph as f32),
            min_depth: 0.0,
            max_depth: 1.0,
        };
        let scissor = vk::Rect2D {
            offset: vk::Offset2D { x: MARGIN, y: MARGIN },
            extent: vk::Extent2D { width: pw, height: ph },
        };
        // SAFETY: `cmd` is recording; the HUD image is readable and the output a colour attachment
        // (barriers above); the viewport and scissor lie inside the output.
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layout.raw, 0, &[self.set], &[]);
            d.cmd_set_viewport(cmd, 0, &[viewport]);
            d.cmd_set_scissor(cmd, 0, &[scissor]);
            let origin = [MARGIN, MARGIN];
            d.cmd_push_constants(cmd, self.layout.raw, PUSH_STAGES, 0, bytemuck::bytes_of(&origin));
            d.cmd_draw(cmd, 3, 1, 0, 0);
            d.cmd_end_rendering(cmd);
        }
        Ok(())
    }
}
