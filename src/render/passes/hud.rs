//! The HUD: text rasterised on the CPU with piazza's own bitmap font (a few thousand pixels,
//! far cheaper than a glyph pipeline on any device), uploaded into a small image each frame it
//! changes, and blended over the output in a viewport at the top-left corner. Only the bands of
//! rows whose texels changed are uploaded: frame times change a few digits every frame, not the
//! whole 1 MB image.

use crate::assets::font::{render_text, Cell};
use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Lifetime, Queue};
use crate::render::pass::{kept_color, PassContext};
use crate::render::targets::{Target, OUTPUT_FORMAT};
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Buffer, BufferDesc, Device, Image, ImageDesc, Sampler, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// The HUD image's fixed size: text past it is clipped.
pub const HUD_WIDTH: u32 = 640;
pub const HUD_HEIGHT: u32 = 400;
/// Margin from the window's corner, in pixels.
const MARGIN: i32 = 8;
/// Rows compared and uploaded together: one 8 px line of text.
const BAND: u32 = 8;
const HUD_BYTES: usize = (HUD_WIDTH * HUD_HEIGHT * 4) as usize;

pub struct HudPass {
    pipeline: Pipeline,
    layout: PipelineLayout,
    set: vk::DescriptorSet,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    _sampler: Sampler,
    image: Target,
    /// One staging buffer per frame in flight, refilled when the text changes.
    staging: Vec<Buffer>,
    /// The text the image holds and the panel size it was drawn at: a steady HUD costs no
    /// rasterising and no upload.
    shown: Option<(String, u32, u32)>,
    /// The image's texels as uploaded (meaningful while `shown` is `Some`), and the next panel
    /// rasterised beside them, compared band by band to find what changed.
    held: Vec<u8>,
    next: Vec<u8>,
    /// Bytes the last recorded frame uploaded (0 when the text did not change).
    uploaded: u64,
}

impl HudPass {
    pub fn new(device: &Arc<Device>, cache: &Arc<PipelineCache>, frames_in_flight: usize) -> VkResult<HudPass> {
        let (f, sampled) = (vk::ShaderStageFlags::FRAGMENT, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let set_layout = DescriptorSetLayout::new(device, "hud", &[(0, sampled, f)])?;
        let pool = DescriptorPool::new(device, "hud", 1, &[(sampled, 1)])?;
        let set = pool.allocate(&set_layout, "hud")?;
        let layout = PipelineLayout::graphics(device, "hud layout", &[set_layout.raw], 8)?;
        let mut desc = GraphicsPipelineDesc::new("hud", shaders::FULLSCREEN_VERT, shaders::HUD_FRAG);
        desc.cull_mode = vk::CullModeFlags::NONE;
        desc.color_formats = vec![OUTPUT_FORMAT];
        desc.alpha_blend = true;
        let pipeline = Pipeline::graphics(device, &layout, &desc, cache)?;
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
            image: Target::around(image),
            shown: None,
            staging,
            held: vec![0; HUD_BYTES],
            next: vec![0; HUD_BYTES],
            uploaded: 0,
        })
    }

    /// Forgets what the image holds, after a frame that was recorded but never submitted (its
    /// upload never ran): the next frame uploads the text again, from `UNDEFINED`.
    pub fn forget_contents(&mut self) {
        self.image.forget_contents();
        self.shown = None;
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        vec![&mut self.pipeline]
    }

    /// Bytes the last recorded frame uploaded into the HUD image (0: the text was unchanged).
    pub fn uploaded_bytes(&self) -> u64 {
        self.uploaded
    }

    /// Rasterises `text` into a padded panel and stages, in `slot`'s staging buffer, the bands
    /// of it that differ from what the image holds (all of it when the image holds nothing);
    /// returns the panel size and the copies to make.
    fn stage(&mut self, slot: usize, text: &str) -> VkResult<((u32, u32), Vec<vk::BufferImageCopy>)> {
        let rendered = render_text(text, Cell::Px8, [235, 235, 225, 255], [0, 0, 0, 150]);
        let (w, h) = ((rendered.width() + 8).min(HUD_WIDTH), (rendered.height() + 8).min(HUD_HEIGHT));
        // The text inset by 4 pixels on a translucent dark background; zero outside the panel.
        self.next.fill(0);
        for y in 0..h {
            for x in 0..w {
                let i = ((y * HUD_WIDTH + x) * 4) as usize;
                let inside = x >= 4 && y >= 4 && x - 4 < rendered.width() && y - 4 < rendered.height();
                let px = if inside { rendered.get_pixel(x - 4, y - 4).0 } else { [0, 0, 0, 150] };
                self.next[i..i + 4].copy_from_slice(&px);
            }
        }
        let (dirty_w, dirty_h, compare) = match &self.shown {
            // Texels of the old panel that the new one does not cover go back to zero too.
            Some((_, old_w, old_h)) => (w.max(*old_w), h.max(*old_h), true),
            None => (w, h, false),
        };
        let mut staged = Vec::new();
        let mut copies = Vec::new();
        for y0 in (0..dirty_h).step_by(BAND as usize) {
            let rows = y0..(y0 + BAND).min(dirty_h);
            let columns =
                if compare { changed_columns(&self.held, &self.next, rows.clone(), dirty_w) } else { Some(0..dirty_w) };
            let Some(columns) = columns else { continue };
            let offset = staged.len() as u64;
            for y in rows.clone() {
                let row = ((y * HUD_WIDTH + columns.start) * 4) as usize..((y * HUD_WIDTH + columns.end) * 4) as usize;
                staged.extend_from_slice(&self.next[row]);
            }
            copies.push(
                vk::BufferImageCopy::default()
                    .buffer_offset(offset)
                    .image_subresource(
                        vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1),
                    )
                    .image_offset(vk::Offset3D { x: columns.start as i32, y: rows.start as i32, z: 0 })
                    .image_extent(vk::Extent3D { width: columns.len() as u32, height: rows.len() as u32, depth: 1 }),
            );
        }
        if !staged.is_empty() {
            self.staging[slot].write(0, &staged)?;
        }
        self.uploaded = staged.len() as u64;
        std::mem::swap(&mut self.held, &mut self.next);
        Ok(((w, h), copies))
    }

    /// Declares `hud/upload` (the bands of text that changed, copied into the HUD image; only
    /// when some did) and `hud/draw` (`text` drawn over the output at the top-left). `f.slot` is the
    /// frame in flight (whose fence has signalled, so its staging buffer is free). Returns the
    /// bytes uploaded.
    pub fn add<'a>(&'a mut self, g: &mut Graph<'a>, f: &FrameRefs<'a>, text: &str) -> VkResult<u64> {
        let slot = f.slot;
        self.uploaded = 0;
        let mut copies = Vec::new();
        if self.shown.as_ref().map(|(t, _, _)| t.as_str()) != Some(text) {
            let ((w, h), staged) = self.stage(slot, text)?;
            copies = staged;
            // Earlier frames' draws of the old text precede this copy in queue order.
            self.shown = Some((text.to_string(), w, h));
        }
        let this: &'a HudPass = self;
        let image = g.image("hud_text", Lifetime::Imported, &this.image.image, &this.image.state);
        if !copies.is_empty() {
            g.pass("hud/upload", Queue::Transfer).untimed().modify(image, ImageAccess::TransferDst).record(
                move |ctx| {
                    // SAFETY: every copy lies inside the staged bytes and the image; `cmd` is recording.
                    unsafe {
                        ctx.device.raw.cmd_copy_buffer_to_image(
                            ctx.cmd,
                            this.staging[slot].raw,
                            this.image.image.raw,
                            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                            &copies,
                        )
                    };
                    Ok(())
                },
            );
        }
        let (output, extent) = (&f.targets.output, f.targets.output_extent);
        g.pass("hud/draw", Queue::Graphics)
            .untimed()
            .read(image, ImageAccess::FragmentSampled)
            .modify(f.ids.output, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx| this.record(ctx, output, extent));
        Ok(this.uploaded)
    }

    /// Draws the text the image holds over `output` at the top-left.
    fn record(&self, ctx: &PassContext, output: &Target, extent: vk::Extent2D) -> VkResult<()> {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let (w, h) = self.shown.as_ref().map_or((0, 0), |(_, w, h)| (*w, *h));
        let color = kept_color(output.image.view);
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
        // (the pass's accesses); the viewport and scissor lie inside the output.
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layout.raw, 0, &[self.set], &[]);
            d.cmd_set_viewport(cmd, 0, &[viewport]);
            d.cmd_set_scissor(cmd, 0, &[scissor]);
            let origin = [MARGIN, MARGIN];
            d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::bytes_of(&origin));
            d.cmd_draw(cmd, 3, 1, 0, 0);
            d.cmd_end_rendering(cmd);
        }
        Ok(())
    }
}

/// The columns, within the first `width`, where `a` and `b` differ in any of `rows`; `None`
/// when the band is the same in both.
fn changed_columns(a: &[u8], b: &[u8], rows: std::ops::Range<u32>, width: u32) -> Option<std::ops::Range<u32>> {
    let mut changed: Option<std::ops::Range<u32>> = None;
    for y in rows {
        let start = (y * HUD_WIDTH * 4) as usize;
        let (ra, rb) = (&a[start..start + width as usize * 4], &b[start..start + width as usize * 4]);
        let Some(first) = ra.chunks_exact(4).zip(rb.chunks_exact(4)).position(|(p, q)| p != q) else { continue };
        let last = ra.chunks_exact(4).zip(rb.chunks_exact(4)).rposition(|(p, q)| p != q).unwrap_or(first);
        let (first, end) = (first as u32, last as u32 + 1);
        changed = Some(match changed {
            Some(c) => c.start.min(first)..c.end.max(end),
            None => first..end,
        });
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changed_columns_bound_the_texels_that_differ_in_a_band() {
        let mut a = vec![0u8; HUD_BYTES];
        let b = a.clone();
        assert_eq!(changed_columns(&a, &b, 0..8, 100), None);
        a[((3 * HUD_WIDTH + 10) * 4) as usize] = 1;
        a[((5 * HUD_WIDTH + 40) * 4 + 3) as usize] = 1;
        assert_eq!(changed_columns(&a, &b, 0..8, 100), Some(10..41));
        // Outside the compared width or rows, a difference does not count.
        assert_eq!(changed_columns(&a, &b, 0..8, 10), None);
        assert_eq!(changed_columns(&a, &b, 8..16, 100), None);
    }
}
