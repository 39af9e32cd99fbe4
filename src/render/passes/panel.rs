//! The workbench panel's pass: egui's tessellated meshes drawn over the output with piazza's own
//! pipeline (one textured, premultiplied-alpha, scissored pipeline) after the HUD. egui's texture
//! deltas (the font atlas, at first and when it grows) are uploaded in the same command buffer
//! through a per-frame staging buffer, so a steady panel uploads nothing but its vertices.
//!
//! Not `egui-ash-renderer`: it needs gpu-allocator 0.28 and piazza is on 0.27, and what it would
//! bring (one pipeline, a texture map, vertex buffers) is this file.

use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Lifetime, Queue, ResourceId};
use crate::render::pass::{kept_color, PassContext};
use crate::render::targets::{Target, OUTPUT_FORMAT};
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout, VertexLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Buffer, BufferDesc, Device, Image, ImageDesc, Sampler, VkError, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::collections::HashMap;
use std::sync::Arc;

/// Textures egui may hold at once (the font atlas, and any image a panel section shows).
const MAX_TEXTURES: u32 = 16;
/// egui's `Vertex`: position and uv in f32 pairs, then sRGBA8 colour (20 bytes, no padding).
const VERTEX_STRIDE: u32 = 20;
const TEXTURE_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

/// One frame of the panel as egui produced it.
#[derive(Default)]
pub struct PanelFrame {
    pub primitives: Vec<egui::ClippedPrimitive>,
    /// Textures to create or update before drawing, and to free after.
    pub textures: egui::TexturesDelta,
    /// Physical pixels per egui point (the window's scale factor times egui's zoom).
    pub pixels_per_point: f32,
}

struct PanelTexture {
    image: Target,
    set: vk::DescriptorSet,
}

/// Teardown: the textures and buffers retire their handles; the pool frees the sets.
pub struct PanelPass {
    pipeline: Pipeline,
    layout: PipelineLayout,
    textures: HashMap<egui::TextureId, PanelTexture>,
    /// Sets of freed textures, reused (after a wait: an earlier frame may still read them).
    spare_sets: Vec<vk::DescriptorSet>,
    /// Per frame slot: vertices then indices, and texture uploads; grown when too small.
    geometry: Vec<Option<Buffer>>,
    staging: Vec<Option<Buffer>>,
    pool: DescriptorPool,
    set_layout: DescriptorSetLayout,
    sampler: Sampler,
    /// The frame being declared (its primitives, which the draw reads), and the textures the
    /// last one said to free once it was drawn (freed when the next frame is declared).
    frame: Option<PanelFrame>,
    to_free: Vec<egui::TextureId>,
    device: Arc<Device>,
}

impl PanelPass {
    pub fn new(device: &Arc<Device>, cache: &Arc<PipelineCache>, frames_in_flight: usize) -> VkResult<PanelPass> {
        let (f, sampled) = (vk::ShaderStageFlags::FRAGMENT, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let set_layout = DescriptorSetLayout::new(device, "panel", &[(0, sampled, f)])?;
        let pool = DescriptorPool::new(device, "panel", MAX_TEXTURES, &[(sampled, MAX_TEXTURES)])?;
        let layout = PipelineLayout::graphics(device, "panel layout", &[set_layout.raw], 8)?;
        let mut desc = GraphicsPipelineDesc::new("panel", shaders::PANEL_VERT, shaders::PANEL_FRAG);
        desc.cull_mode = vk::CullModeFlags::NONE;
        desc.color_formats = vec![OUTPUT_FORMAT];
        desc.alpha_blend = true;
        desc.premultiplied_alpha = true;
        desc.vertex_layout = Some(VertexLayout {
            stride: VERTEX_STRIDE,
            attributes: vec![
                (0, vk::Format::R32G32_SFLOAT, 0),
                (1, vk::Format::R32G32_SFLOAT, 8),
                (2, vk::Format::R8G8B8A8_UNORM, 16),
            ],
        });
        let pipeline = Pipeline::graphics(device, &layout, &desc, cache)?;
        let n = frames_in_flight.max(1);
        Ok(PanelPass {
            pipeline,
            layout,
            textures: HashMap::new(),
            spare_sets: Vec::new(),
            geometry: (0..n).map(|_| None).collect(),
            staging: (0..n).map(|_| None).collect(),
            pool,
            set_layout,
            sampler: Sampler::linear_clamp(device, "panel")?,
            frame: None,
            to_free: Vec::new(),
            device: device.clone(),
        })
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        vec![&mut self.pipeline]
    }

    /// Declares `panel/upload` (the textures `frame` creates or patches, copied in; only when
    /// it has some) and `panel/draw` (`frame` drawn over the output). `f.slot` is the frame in flight
    /// (its fence has signalled, so its buffers are free to overwrite).
    pub fn add<'a>(&'a mut self, g: &mut Graph<'a>, f: &FrameRefs<'a>, frame: PanelFrame) -> VkResult<()> {
        let slot = f.slot;
        for id in std::mem::take(&mut self.to_free) {
            if let Some(t) = self.textures.remove(&id) {
                self.spare_sets.push(t.set); // its image retired with the frame that last drew it
            }
        }
        let copies = self.stage_textures(slot, &frame.textures)?;
        let (vertex_bytes, index_bytes) = mesh_bytes(&frame);
        if vertex_bytes > 0 {
            let buffer = grown(
                &self.device,
                &mut self.geometry[slot],
                &format!("panel geometry {slot}"),
                (vertex_bytes + index_bytes) as u64,
                vk::BufferUsageFlags::VERTEX_BUFFER | vk::BufferUsageFlags::INDEX_BUFFER,
            )?;
            let mapped = buffer.mapped_mut()?;
            let (mut v, mut i) = (0, vertex_bytes);
            for (_, mesh) in meshes(&frame) {
                let bytes: &[u8] = bytemuck::cast_slice(&mesh.vertices);
                mapped[v..v + bytes.len()].copy_from_slice(bytes);
                v += bytes.len();
                let bytes: &[u8] = bytemuck::cast_slice(&mesh.indices);
                mapped[i..i + bytes.len()].copy_from_slice(bytes);
                i += bytes.len();
            }
        }
        self.to_free = frame.textures.free.clone();
        self.frame = Some(frame);
        let this: &'a PanelPass = self;
        let textures: HashMap<egui::TextureId, ResourceId> = this
            .textures
            .iter()
            .map(|(id, t)| {
                (*id, g.image(format!("panel_texture_{id:?}"), Lifetime::Imported, &t.image.image, &t.image.state))
            })
            .collect();
        if !copies.is_empty() {
            let mut upload = g.pass("panel/upload", Queue::Transfer).untimed();
            for (id, _) in &copies {
                upload = upload.modify(textures[id], ImageAccess::TransferDst);
            }
            upload.record(move |ctx| {
                let staging =
                    this.staging[slot].as_ref().ok_or_else(|| VkError::Internal("panel staging missing".into()))?;
                for (id, region) in &copies {
                    let image = this.textures[id].image.image.raw;
                    // SAFETY: the region lies inside the staging buffer and the image; `cmd` is
                    // recording; the pass declared the image a transfer destination.
                    unsafe {
                        let layout = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
                        ctx.device.raw.cmd_copy_buffer_to_image(ctx.cmd, staging.raw, image, layout, &[*region])
                    };
                }
                Ok(())
            });
        }
        let mut pass =
            g.pass("panel/draw", Queue::Graphics).untimed().modify(f.ids.output, ImageAccess::ColorAttachmentWrite);
        for &id in textures.values() {
            pass = pass.read(id, ImageAccess::FragmentSampled);
        }
        let output = &f.targets.output;
        pass.record(move |ctx| {
            let Some(frame) = this.frame.as_ref() else { return Ok(()) };
            this.draw(ctx, slot, frame.pixels_per_point, &meshes(frame), vertex_bytes, output);
            Ok(())
        });
        Ok(())
    }

    fn draw(
        &self,
        ctx: &PassContext,
        slot: usize,
        pixels_per_point: f32,
        meshes: &[(&egui::Rect, &egui::epaint::Mesh)],
        index_offset: usize,
        output: &Target,
    ) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let extent = output.image.extent;
        let (Some(buffer), false) = (self.geometry[slot].as_ref(), meshes.is_empty()) else { return };
        let color = kept_color(output.image.view);
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
            .layer_count(1)
            .color_attachments(std::slice::from_ref(&color));
        // egui's y runs down: a positive-height viewport puts its top row at NDC y = -1.
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: extent.width as f32,
            height: extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        let ppp = pixels_per_point.max(1e-3);
        let screen_points = [extent.width as f32 / ppp, extent.height as f32 / ppp];
        // SAFETY: `cmd` is recording; the buffer was filled above and lives until this slot's
        // fence (it is only replaced, and so retired, by a later frame of the same slot).
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            d.cmd_set_viewport(cmd, 0, &[viewport]);
            d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::bytes_of(&screen_points));
            d.cmd_bind_vertex_buffers(cmd, 0, &[buffer.raw], &[0]);
            d.cmd_bind_index_buffer(cmd, buffer.raw, index_offset as u64, vk::IndexType::UINT32);
        }
        let (mut first_index, mut first_vertex) = (0u32, 0i32);
        for (clip, mesh) in meshes {
            let (count, vertices) = (mesh.indices.len() as u32, mesh.vertices.len() as i32);
            let scissor = scissor_of(clip, ppp, extent);
            if let (Some(scissor), Some(texture)) = (scissor, self.textures.get(&mesh.texture_id)) {
                // SAFETY: as above; the set's image was made ready for sampling this frame or earlier.
                unsafe {
                    d.cmd_set_scissor(cmd, 0, &[scissor]);
                    d.cmd_bind_descriptor_sets(
                        cmd,
                        vk::PipelineBindPoint::GRAPHICS,
                        self.layout.raw,
                        0,
                        &[texture.set],
                        &[],
                    );
                    d.cmd_draw_indexed(cmd, count, 1, first_index, first_vertex, 0);
                }
            }
            first_index += count;
            first_vertex += vertices;
        }
        // SAFETY: rendering began above.
        unsafe { d.cmd_end_rendering(cmd) };
    }

    /// Creates or replaces the textures `delta` sets and stages every texel it sets in `slot`'s
    /// staging buffer; returns the copies, by texture, for the upload pass.
    fn stage_textures(
        &mut self,
        slot: usize,
        delta: &egui::TexturesDelta,
    ) -> VkResult<Vec<(egui::TextureId, vk::BufferImageCopy)>> {
        if delta.set.is_empty() {
            return Ok(Vec::new());
        }
        let pixels: Vec<Vec<egui::Color32>> = delta
            .set
            .iter()
            .map(|(_, d)| match &d.image {
                egui::ImageData::Color(image) => image.pixels.clone(),
                egui::ImageData::Font(font) => font.srgba_pixels(None).collect(),
            })
            .collect();
        let total: usize = pixels.iter().map(|p| p.len() * 4).sum();
        let device = self.device.clone();
        for (id, image) in &delta.set {
            if image.pos.is_none() {
                let [w, h] = image.image.size().map(|s| s as u32);
                self.create_texture(&device, *id, w, h)?;
            }
        }
        let staging = grown(
            &device,
            &mut self.staging[slot],
            &format!("panel staging {slot}"),
            total as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
        )?;
        let mut offset = 0;
        let mut copies = Vec::new();
        for ((id, image), texels) in delta.set.iter().zip(&pixels) {
            staging.write(offset, bytemuck::cast_slice(texels))?;
            let [w, h] = image.image.size().map(|s| s as u32);
            let at = image.pos.map_or([0, 0], |p| p.map(|s| s as i32));
            if !self.textures.contains_key(id) {
                return Err(VkError::Internal(format!("egui patched texture {id:?} before creating it (panel pass)")));
            }
            let region = vk::BufferImageCopy::default()
                .buffer_offset(offset as u64)
                .image_subresource(
                    vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1),
                )
                .image_offset(vk::Offset3D { x: at[0], y: at[1], z: 0 })
                .image_extent(vk::Extent3D { width: w, height: h, depth: 1 });
            copies.push((*id, region));
            offset += texels.len() * 4;
        }
        Ok(copies)
    }

    /// A new image for `id` (replacing any it had: egui sends a whole new atlas when it grows).
    fn create_texture(&mut self, device: &Arc<Device>, id: egui::TextureId, w: u32, h: u32) -> VkResult<()> {
        let name = format!("panel texture {id:?}");
        let usage = vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST;
        let extent = vk::Extent2D { width: w.max(1), height: h.max(1) };
        let image = Image::new(device, &ImageDesc::new_2d(&name, extent, TEXTURE_FORMAT, usage))?;
        let set = match self.textures.remove(&id).map(|t| t.set).or_else(|| self.spare_sets.pop()) {
            Some(set) => {
                // Rare (the atlas grew, or a texture came back): an earlier frame in flight may
                // still read this set, and a set may not be written while in use.
                device.wait_idle()?;
                set
            }
            None => self.pool.allocate(&self.set_layout, &name)?,
        };
        update_set(device, set, &[Write::SampledImage { binding: 0, view: image.view, sampler: self.sampler.raw }]);
        self.textures.insert(id, PanelTexture { image: Target::around(image), set });
        Ok(())
    }
}

/// `slot`'s buffer, replaced by a larger one when it holds less than `size` bytes (the old one
/// retires until the frames that used it are done).
fn grown<'a>(
    device: &Arc<Device>,
    slot: &'a mut Option<Buffer>,
    name: &str,
    size: u64,
    usage: vk::BufferUsageFlags,
) -> VkResult<&'a mut Buffer> {
    if slot.as_ref().is_none_or(|b| b.size < size) {
        let size = size.next_power_of_two().max(4096);
        *slot = Some(Buffer::new(device, &BufferDesc { name, size, usage, location: MemoryLocation::CpuToGpu })?);
    }
    slot.as_mut().ok_or_else(|| VkError::Internal(format!("{name}: no buffer")))
}

/// The clip rectangle in pixels, inside the image; `None` when nothing of it is visible.
fn scissor_of(clip: &egui::Rect, pixels_per_point: f32, extent: vk::Extent2D) -> Option<vk::Rect2D> {
    let x0 = (clip.min.x * pixels_per_point).round().clamp(0.0, extent.width as f32) as u32;
    let y0 = (clip.min.y * pixels_per_point).round().clamp(0.0, extent.height as f32) as u32;
    let x1 = (clip.max.x * pixels_per_point).round().clamp(0.0, extent.width as f32) as u32;
    let y1 = (clip.max.y * pixels_per_point).round().clamp(0.0, extent.height as f32) as u32;
    (x1 > x0 && y1 > y0).then(|| vk::Rect2D {
        offset: vk::Offset2D { x: x0 as i32, y: y0 as i32 },
        extent: vk::Extent2D { width: x1 - x0, height: y1 - y0 },
    })
}

/// The frame's meshes (piazza's panel paints no custom callbacks), with their clip rectangles.
fn meshes(frame: &PanelFrame) -> Vec<(&egui::Rect, &egui::epaint::Mesh)> {
    frame
        .primitives
        .iter()
        .filter_map(|p| match &p.primitive {
            egui::epaint::Primitive::Mesh(m) if !m.indices.is_empty() => Some((&p.clip_rect, m)),
            _ => None,
        })
        .collect()
}

/// Bytes of the frame's vertices and of its indices.
fn mesh_bytes(frame: &PanelFrame) -> (usize, usize) {
    let meshes = meshes(frame);
    let vertices = meshes.iter().map(|(_, m)| m.vertices.len() * VERTEX_STRIDE as usize).sum();
    let indices = meshes.iter().map(|(_, m)| m.indices.len() * 4).sum();
    (vertices, indices)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scissors_are_clip_rects_in_pixels_clamped_to_the_image() {
        let extent = vk::Extent2D { width: 100, height: 50 };
        let clip = egui::Rect::from_min_max(egui::pos2(-5.0, 10.0), egui::pos2(30.0, 40.0));
        let s = scissor_of(&clip, 2.0, extent).unwrap();
        assert_eq!((s.offset.x, s.offset.y, s.extent.width, s.extent.height), (0, 20, 60, 30));
        let outside = egui::Rect::from_min_max(egui::pos2(60.0, 0.0), egui::pos2(80.0, 10.0));
        assert!(scissor_of(&outside, 2.0, extent).is_none());
    }

    #[test]
    fn the_vertex_stride_is_eguis_vertex() {
        assert_eq!(std::mem::size_of::<egui::epaint::Vertex>(), VERTEX_STRIDE as usize);
    }
}
