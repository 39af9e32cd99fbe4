//! The ASCII-art post effect, in four full-screen passes (spans `post/ascii/...`):
//! 1. `blur`: luma blurred along x by both Gaussians of the difference of Gaussians (RG32F, so
//!    the separable result is the 2-D kernel's to float rounding);
//! 2. `edges`: per pixel, an edge code (none, `|`, `-`, `/`, `\`) from the G-buffer depth and
//!    normals and the DoG (its vertical half here), into a full-size R8 image;
//! 3. `cells`: one fragment per cell averages every pixel of it (colour, luma, depth fade),
//!    counts the edge votes and picks its glyph and colours into a small RGBA16_UINT image:
//!    in `color` mode two palette entries, paper and ink, and the glyph whose ink mixes them to
//!    the cell's luminance (fill glyphs dithered over 4x4 cells, so a slow drift of tone shifts
//!    the mix instead of moving a contour); in `classic` mode the foreground's two bracketing
//!    entries (OKLab) and the high one's share;
//! 4. `compose`: each pixel draws its cell's glyph from the font atlas: in `color` mode ink and
//!    paper in the cell's two colours; in `classic` mode the ink split between the pair by each
//!    glyph's own ink order (`ascii_dither.rs`), paper the palette's nearest to the background.
//!
//! A list palette lives in a 2 KiB uniform buffer rewritten with `vkCmdUpdateBuffer` each frame
//! it is used (one copy, fenced by barriers, instead of one per frame in flight); a `levels`
//! palette is computed in the shader from the index.
//!
//! Fragment passes rather than compute: a cell's statistics are one fragment's loop, which is
//! as exact as a workgroup reduction and keeps every barrier on the full-screen path.

use crate::assets::font::FontAtlas;
use crate::render::ascii_dither::ink_thresholds;
use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Lifetime, PassBuilder, Queue, ResourceId};
use crate::render::pass::{record_fullscreen, PassContext};
use crate::render::targets::{PassImage, Target, Targets, LDR_FORMAT};
use crate::scene::environment::{AsciiMode, AsciiSettings, Palette};
use crate::scene::palette::{ascii_lab, PALETTE_MAX};
use crate::shaders;
use crate::vk::barrier::{BufferAccess, ImageAccess};
use crate::vk::buffer::{Buffer, BufferDesc};
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::upload::upload_image;
use crate::vk::{Device, Image, ImageDesc, Sampler, VkError, VkResult};
use ash::vk;
use bytemuck::{Pod, Zeroable};
use glam::Vec4;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Set 1 bindings (`ASCII_BINDING_*` in `common/ascii.glsl`).
const BINDING_SOURCE: u32 = 0;
const BINDING_DEPTH: u32 = 1;
const BINDING_NORMAL: u32 = 2;
const BINDING_EDGES: u32 = 3;
const BINDING_CELLS: u32 = 4;
const BINDING_ATLAS_8: u32 = 5;
const BINDING_ATLAS_16: u32 = 6;
const BINDING_PALETTE: u32 = 7;
const BINDING_LUMA_BLUR: u32 = 8;
const BINDING_INK_ORDER_8: u32 = 9;
const BINDING_INK_ORDER_16: u32 = 10;

/// Per-pixel edge codes (code / 4 in UNORM).
pub const EDGES_FORMAT: vk::Format = vk::Format::R8_UNORM;
/// Per cell: glyph index, two palette indices (a 16-level cube has 4096) and the second's share
/// of the ink in 1/65535: paper, ink and all of it in `color` mode; the foreground's low and
/// high entries and the high one's share in `classic` mode.
pub const CELLS_FORMAT: vk::Format = vk::Format::R16G16B16A16_UINT;
/// Per pixel: luma blurred along x by the two Gaussians.
pub const BLUR_FORMAT: vk::Format = vk::Format::R32G32_SFLOAT;
/// The smallest cell the scene format allows: the cells image is sized for it, so a change of
/// cell size never reallocates.
const MIN_CELL: u32 = 4;

/// `AsciiPush` in `common/ascii.glsl`; all four passes read the same block.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct AsciiPush {
    foreground_mode: Vec4,
    palette_info: Vec4,
    tone: Vec4,
    fade: Vec4,
}
const _: () = assert!(size_of::<AsciiPush>() == 64);

impl AsciiPush {
    fn new(s: &AsciiSettings) -> AsciiPush {
        let mode = match s.mode {
            AsciiMode::Classic => 0.0,
            AsciiMode::Color => 1.0,
        };
        let (start, end, on) = s.depth_fade.map_or((0.0, 1.0, 0.0), |(a, b)| (a, b, 1.0));
        let (levels, list_len) = match s.palette {
            Palette::Levels(n) => (n.clamp(2, 16) as f32, 0.0),
            _ => (0.0, palette_entries(&s.palette).len() as f32),
        };
        let paper = match s.palette {
            Palette::Levels(n) => Palette::Levels(n.clamp(2, 16)).nearest(s.background),
            _ => s.palette.nearest(s.background).min(PALETTE_MAX as u32 - 1),
        };
        AsciiPush {
            foreground_mode: s.foreground.extend(mode),
            palette_info: Vec4::new(levels, list_len, paper as f32, 0.0),
            tone: Vec4::new(s.exposure, s.gamma, s.edge_threshold, s.cell.clamp(MIN_CELL, 64) as f32),
            fade: Vec4::new(start, end, on, atlas_cell(s.cell) as f32),
        }
    }
}

/// `AsciiPaletteEntry` in `common/ascii_palette.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct PaletteEntry {
    color: Vec4,
    lab: Vec4,
}
const PALETTE_BYTES: u64 = (PALETTE_MAX * size_of::<PaletteEntry>()) as u64;

/// The entries a list (or named) palette uploads; none for `levels` (the shader computes them).
fn palette_entries(palette: &Palette) -> Vec<PaletteEntry> {
    if let Palette::Levels(_) = palette {
        return Vec::new();
    }
    let colors = palette.colors();
    colors
        .iter()
        .take(PALETTE_MAX)
        .map(|&c| PaletteEntry { color: c.extend(1.0), lab: ascii_lab(c).extend(0.0) })
        .collect()
}

/// The atlas a cell size draws from: 16 px glyphs for cells of 16 px and up (scaled down with
/// nearest sampling above), 8 px glyphs below.
pub fn atlas_cell(cell: u32) -> u32 {
    if cell >= 16 {
        16
    } else {
        8
    }
}

/// Cells across and down an image of `extent` (a partial cell counts).
pub fn cell_grid(extent: vk::Extent2D, cell: u32) -> vk::Extent2D {
    vk::Extent2D { width: extent.width.div_ceil(cell), height: extent.height.div_ceil(cell) }
}

pub struct AsciiPass {
    blur_pipeline: Pipeline,
    edges_pipeline: Pipeline,
    cells_pipeline: Pipeline,
    compose_pipeline: Pipeline,
    layout: PipelineLayout,
    sets: [vk::DescriptorSet; 2],
    palette: Buffer,
    _atlas8: Image,
    _atlas16: Image,
    /// Per atlas texel, when its glyph's ink takes the high colour (`ascii_dither.rs`).
    _ink_order8: Image,
    _ink_order16: Image,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    nearest: Sampler,
    device: Arc<Device>,
}

/// The effect's screen-sized images, in the order [`AsciiPass::images`] asks for them: edges,
/// cells, luma blur. The frame's, made with the targets.
const SCREEN_IMAGES: [&str; 3] = ["ascii_edges", "ascii_cells", "ascii_luma_blur"];

/// The `cell` px atlas (R8 ink) and its ink order (R32F thresholds).
fn upload_atlas(device: &Arc<Device>, cell: u32) -> VkResult<(Image, Image)> {
    let atlas = FontAtlas::new(cell).map_err(|e| VkError::Internal(format!("ascii font atlas: {e}")))?;
    let extent = vk::Extent2D { width: atlas.width(), height: atlas.height() };
    let name = format!("ascii font {cell}");
    let desc = ImageDesc::new_2d(&name, extent, vk::Format::R8_UNORM, vk::ImageUsageFlags::SAMPLED);
    let glyphs = upload_image(device, &desc, &[vec![atlas.pixels()]])?;
    let thresholds = ink_thresholds(&atlas);
    let name = format!("ascii ink order {cell}");
    let desc = ImageDesc::new_2d(&name, extent, vk::Format::R32_SFLOAT, vk::ImageUsageFlags::SAMPLED);
    let order = upload_image(device, &desc, &[vec![bytemuck::cast_slice(&thresholds)]])?;
    Ok((glyphs, order))
}

impl AsciiPass {
    /// `views`: the two images the effect may read (`ldr_a`, `ldr_b`), then depth and normals.
    pub fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        frame_layout: &DescriptorSetLayout,
        targets: &Targets,
        views: [vk::ImageView; 4],
    ) -> VkResult<AsciiPass> {
        let (fragment, sampled) = (vk::ShaderStageFlags::FRAGMENT, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let images = [
            BINDING_SOURCE,
            BINDING_DEPTH,
            BINDING_NORMAL,
            BINDING_EDGES,
            BINDING_CELLS,
            BINDING_ATLAS_8,
            BINDING_ATLAS_16,
            BINDING_LUMA_BLUR,
            BINDING_INK_ORDER_8,
            BINDING_INK_ORDER_16,
        ];
        let uniform = vk::DescriptorType::UNIFORM_BUFFER;
        let mut bindings: Vec<_> = images.iter().map(|&b| (b, sampled, fragment)).collect();
        bindings.push((BINDING_PALETTE, uniform, fragment));
        let set_layout = DescriptorSetLayout::new(device, "ascii inputs", &bindings)?;
        let pool = DescriptorPool::new(device, "ascii", 2, &[(sampled, 2 * images.len() as u32), (uniform, 2)])?;
        let sets = [pool.allocate(&set_layout, "ascii reads ldr_a")?, pool.allocate(&set_layout, "ascii reads ldr_b")?];
        let layout = PipelineLayout::graphics(
            device,
            "ascii layout",
            &[frame_layout.raw, set_layout.raw],
            size_of::<AsciiPush>() as u32,
        )?;
        let pipeline = |name: &'static str, fragment, format| {
            let mut desc = GraphicsPipelineDesc::new(name, shaders::FULLSCREEN_VERT, fragment);
            desc.cull_mode = vk::CullModeFlags::NONE;
            desc.color_formats = vec![format];
            Pipeline::graphics(device, &layout, &desc, cache)
        };
        let ((atlas8, ink_order8), (atlas16, ink_order16)) = (upload_atlas(device, 8)?, upload_atlas(device, 16)?);
        let palette = Buffer::new(
            device,
            &BufferDesc {
                name: "ascii palette",
                size: PALETTE_BYTES,
                usage: vk::BufferUsageFlags::UNIFORM_BUFFER | vk::BufferUsageFlags::TRANSFER_DST,
                location: MemoryLocation::GpuOnly,
            },
        )?;
        let pass = AsciiPass {
            blur_pipeline: pipeline("ascii blur", shaders::POST_ASCII_BLUR_FRAG, BLUR_FORMAT)?,
            edges_pipeline: pipeline("ascii edges", shaders::POST_ASCII_EDGES_FRAG, EDGES_FORMAT)?,
            cells_pipeline: pipeline("ascii cells", shaders::POST_ASCII_CELLS_FRAG, CELLS_FORMAT)?,
            compose_pipeline: pipeline("ascii compose", shaders::POST_ASCII_FRAG, LDR_FORMAT)?,
            layout,
            sets,
            palette,
            _atlas8: atlas8,
            _atlas16: atlas16,
            _ink_order8: ink_order8,
            _ink_order16: ink_order16,
            _pool: pool,
            _set_layout: set_layout,
            nearest: Sampler::nearest_clamp(device, "ascii nearest")?,
            device: device.clone(),
        };
        pass.write_sets(targets, views);
        Ok(pass)
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        vec![&mut self.blur_pipeline, &mut self.edges_pipeline, &mut self.cells_pipeline, &mut self.compose_pipeline]
    }

    /// Points the sets at `views` and the effect's images `targets` hold; without them (no
    /// frame asks for the effect) the sets are left as they are, never bound.
    fn write_sets(&self, targets: &Targets, [ldr_a, ldr_b, depth, normal]: [vk::ImageView; 4]) {
        let Some([edges, cells, luma_blur]) = targets.pass_images(SCREEN_IMAGES[0], 3) else { return };
        let s = self.nearest.raw;
        for (set, source) in self.sets.iter().zip([ldr_a, ldr_b]) {
            update_set(
                &self.device,
                *set,
                &[
                    Write::SampledImage { binding: BINDING_SOURCE, view: source, sampler: s },
                    Write::SampledImage { binding: BINDING_DEPTH, view: depth, sampler: s },
                    Write::SampledImage { binding: BINDING_NORMAL, view: normal, sampler: s },
                    Write::SampledImage { binding: BINDING_EDGES, view: edges.image.view, sampler: s },
                    Write::SampledImage { binding: BINDING_CELLS, view: cells.image.view, sampler: s },
                    Write::SampledImage { binding: BINDING_ATLAS_8, view: self._atlas8.view, sampler: s },
                    Write::SampledImage { binding: BINDING_ATLAS_16, view: self._atlas16.view, sampler: s },
                    Write::SampledImage { binding: BINDING_LUMA_BLUR, view: luma_blur.image.view, sampler: s },
                    Write::SampledImage { binding: BINDING_INK_ORDER_8, view: self._ink_order8.view, sampler: s },
                    Write::SampledImage { binding: BINDING_INK_ORDER_16, view: self._ink_order16.view, sampler: s },
                    Write::UniformBuffer { binding: BINDING_PALETTE, buffer: self.palette.raw, range: PALETTE_BYTES },
                ],
            );
        }
    }

    /// The images a frame with the effect asks for beside the targets, at the output size
    /// `extent`.
    pub fn images(extent: vk::Extent2D, out: &mut Vec<PassImage>) {
        let usage =
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_SRC;
        let [edges, cells, luma_blur] = SCREEN_IMAGES;
        out.extend([
            PassImage::new(edges, extent, EDGES_FORMAT, usage),
            PassImage::new(cells, cell_grid(extent, MIN_CELL), CELLS_FORMAT, usage),
            PassImage::new(luma_blur, extent, BLUR_FORMAT, usage),
        ]);
    }

    /// Repoints the sets at new targets. The device must be idle.
    pub fn resize(&mut self, targets: &Targets, views: [vk::ImageView; 4]) {
        self.write_sets(targets, views);
    }

    /// Declares `<name>/palette` (a list palette's upload), `<name>/blur`, `edges`, `cells` and
    /// `compose`: the effect reading `source` (an id, and which of the two sets reads it) and
    /// writing `output`.
    pub fn add<'a>(
        &'a self,
        g: &mut Graph<'a>,
        f: &FrameRefs<'a>,
        name: &str,
        settings: AsciiSettings,
        (source, source_set): (ResourceId, usize),
        (output, output_id): (&'a Target, ResourceId),
    ) -> VkResult<()> {
        let Some([edges_image, cells_image, luma_blur_image]) = f.targets.pass_images(SCREEN_IMAGES[0], 3) else {
            return Err(VkError::Internal("the frame's memory holds no ASCII images".into()));
        };
        let push = AsciiPush::new(&settings);
        let sets = [f.set, self.sets[source_set]];
        let extent = f.targets.output_extent;
        let palette = g.buffer("ascii_palette", Lifetime::Imported, &self.palette);
        let luma_blur = luma_blur_image.add_to(g, SCREEN_IMAGES[2]);
        let edges = edges_image.add_to(g, SCREEN_IMAGES[0]);
        let cells = cells_image.add_to(g, SCREEN_IMAGES[1]);
        let entries = palette_entries(&settings.palette);
        if !entries.is_empty() {
            g.pass(format!("{name}/palette"), Queue::Transfer)
                .untimed()
                .write_buffer(palette, BufferAccess::TransferDst)
                .record(move |ctx| {
                    // SAFETY: `cmd` is recording outside a rendering scope; the buffer has
                    // TRANSFER_DST and 2 KiB (under the 64 KiB limit, a multiple of 4); the graph
                    // ordered it after every earlier read.
                    unsafe {
                        ctx.device.raw.cmd_update_buffer(ctx.cmd, self.palette.raw, 0, bytemuck::cast_slice(&entries))
                    };
                    Ok(())
                });
        }
        // Every step binds the shared set, the palette in it.
        fn step<'g, 'a>(g: &'g mut Graph<'a>, name: &str, step: &str, palette: ResourceId) -> PassBuilder<'g, 'a> {
            g.pass(format!("{name}/{step}"), Queue::Graphics).read_buffer(palette, BufferAccess::ShaderRead)
        }
        let draw = move |ctx: &PassContext, target: &Target, pipeline: &Pipeline, grid: vk::Extent2D| {
            // SAFETY: `cmd` is recording; the layout's push range covers the fragment stage.
            unsafe {
                ctx.device.raw.cmd_push_constants(
                    ctx.cmd,
                    self.layout.raw,
                    self.layout.push_stages,
                    0,
                    bytemuck::bytes_of(&push),
                )
            };
            record_fullscreen(ctx, target.image.view, grid, pipeline.raw, self.layout.raw, &sets);
            Ok(())
        };
        step(g, name, "blur", palette)
            .read(source, ImageAccess::FragmentSampled)
            .write(luma_blur, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx| draw(ctx, luma_blur_image, &self.blur_pipeline, extent));
        // Every image a step's shader samples is declared (the edges and the cells sample the
        // source, the cells the depth), so that no image sharing its memory takes it over while
        // they run.
        step(g, name, "edges", palette)
            .read(source, ImageAccess::FragmentSampled)
            .read(luma_blur, ImageAccess::FragmentSampled)
            .read(f.ids.depth, ImageAccess::FragmentSampled)
            .read(f.ids.normal_roughness, ImageAccess::FragmentSampled)
            .write(edges, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx| draw(ctx, edges_image, &self.edges_pipeline, extent));
        let grid = cell_grid(extent, settings.cell.clamp(MIN_CELL, 64));
        step(g, name, "cells", palette)
            .read(source, ImageAccess::FragmentSampled)
            .read(f.ids.depth, ImageAccess::FragmentSampled)
            .read(edges, ImageAccess::FragmentSampled)
            .write(cells, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx| draw(ctx, cells_image, &self.cells_pipeline, grid));
        step(g, name, "compose", palette)
            .read(cells, ImageAccess::FragmentSampled)
            .write(output_id, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx| draw(ctx, output, &self.compose_pipeline, extent));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::environment::NamedPalette;
    use glam::Vec3;

    #[test]
    fn partial_cells_count_and_atlas_sizes_follow_the_cell() {
        let grid = cell_grid(vk::Extent2D { width: 321, height: 181 }, 16);
        assert_eq!((grid.width, grid.height), (21, 12));
        assert_eq!((atlas_cell(8), atlas_cell(12), atlas_cell(16), atlas_cell(40)), (8, 8, 16, 16));
        let push = AsciiPush::new(&AsciiSettings { palette: Palette::Levels(40), ..AsciiSettings::default() });
        assert_eq!(push.palette_info.x, 16.0, "levels are clamped to what the format allows");
        let white =
            AsciiSettings { palette: Palette::Named(NamedPalette::Pico8), background: Vec3::ONE, ..Default::default() };
        let push = AsciiPush::new(&white);
        assert_eq!((push.palette_info.x, push.palette_info.y, push.palette_info.z), (0.0, 16.0, 7.0), "pico-8's white");
        assert_eq!(size_of::<PaletteEntry>() * PALETTE_MAX, 2048);
    }
}
