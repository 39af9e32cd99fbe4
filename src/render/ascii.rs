//! The ASCII-art post effect, in three full-screen passes (spans `post/ascii/...`):
//! 1. `edges`: per pixel, an edge code (none, `|`, `-`, `/`, `\`) from the G-buffer depth and
//!    normals and a difference of Gaussians on luma, into a full-size R8 image;
//! 2. `cells`: one fragment per cell averages every pixel of it (colour, luma, depth fade) and
//!    counts the edge votes, writing the glyph and its colour into a small RGBA16F image;
//! 3. `compose`: each pixel draws its cell's glyph from the font atlas as the mask between two
//!    palette colours.
//!
//! Fragment passes rather than compute: a cell's statistics are one fragment's loop, which is
//! as exact as a workgroup reduction and keeps every barrier on the full-screen path.

use super::pass::{record_fullscreen, PassContext};
use super::targets::{Target, LDR_FORMAT};
use crate::assets::font::FontAtlas;
use crate::scene::environment::{AsciiMode, AsciiSettings};
use crate::shaders;
use crate::vk::barrier::{cmd_barriers, ImageAccess};
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout, PUSH_STAGES};
use crate::vk::upload::upload_image;
use crate::vk::{Device, Image, ImageDesc, Sampler, VkError, VkResult};
use ash::vk;
use bytemuck::{Pod, Zeroable};
use glam::Vec4;
use std::sync::Arc;

/// Set 1 bindings (`ASCII_BINDING_*` in `common/ascii.glsl`).
const BINDING_SOURCE: u32 = 0;
const BINDING_DEPTH: u32 = 1;
const BINDING_NORMAL: u32 = 2;
const BINDING_EDGES: u32 = 3;
const BINDING_CELLS: u32 = 4;
const BINDING_ATLAS_8: u32 = 5;
const BINDING_ATLAS_16: u32 = 6;

/// Per-pixel edge codes (code / 4 in UNORM).
pub const EDGES_FORMAT: vk::Format = vk::Format::R8_UNORM;
/// Per cell: glyph colour (rgb, linear) and glyph index (a; exact in half floats up to 2048).
pub const CELLS_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// The smallest cell the scene format allows: the cells image is sized for it, so a change of
/// cell size never reallocates.
const MIN_CELL: u32 = 4;

/// `AsciiPush` in `common/ascii.glsl`; all three passes read the same block.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct AsciiPush {
    foreground_mode: Vec4,
    background_levels: Vec4,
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
        AsciiPush {
            foreground_mode: s.foreground.extend(mode),
            background_levels: s.background.extend(s.levels.clamp(2, 16) as f32),
            tone: Vec4::new(s.exposure, s.gamma, s.edge_threshold, s.cell.clamp(MIN_CELL, 64) as f32),
            fade: Vec4::new(start, end, on, atlas_cell(s.cell) as f32),
        }
    }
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

/// What one ASCII pass reads and writes this frame.
pub struct AsciiTargets<'a> {
    pub source: &'a mut Target,
    pub depth: &'a mut Target,
    pub normal_roughness: &'a mut Target,
    pub output: &'a mut Target,
    /// 0: the set reading `ldr_a`, 1: `ldr_b`.
    pub source_set: usize,
}

pub struct AsciiPass {
    edges_pipeline: Pipeline,
    cells_pipeline: Pipeline,
    compose_pipeline: Pipeline,
    layout: PipelineLayout,
    sets: [vk::DescriptorSet; 2],
    edges: Target,
    cells: Target,
    _atlas8: Image,
    _atlas16: Image,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    nearest: Sampler,
    device: Arc<Device>,
}

fn screen_images(device: &Arc<Device>, extent: vk::Extent2D) -> VkResult<(Target, Target)> {
    let usage =
        vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_SRC;
    let edges = Image::new(device, &ImageDesc::new_2d("ascii edges", extent, EDGES_FORMAT, usage))?;
    let grid = cell_grid(extent, MIN_CELL);
    let cells = Image::new(device, &ImageDesc::new_2d("ascii cells", grid, CELLS_FORMAT, usage))?;
    Ok((
        Target { image: edges, access: ImageAccess::Undefined },
        Target { image: cells, access: ImageAccess::Undefined },
    ))
}

fn upload_atlas(device: &Arc<Device>, cell: u32) -> VkResult<Image> {
    let atlas = FontAtlas::new(cell).map_err(|e| VkError::Other(format!("ascii font atlas: {e}")))?;
    let name = format!("ascii font {cell}");
    let extent = vk::Extent2D { width: atlas.width(), height: atlas.height() };
    let desc = ImageDesc::new_2d(&name, extent, vk::Format::R8_UNORM, vk::ImageUsageFlags::SAMPLED);
    upload_image(device, &desc, &[vec![atlas.pixels()]])
}

impl AsciiPass {
    /// `views`: the two images the effect may read (`ldr_a`, `ldr_b`), then depth and normals.
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        extent: vk::Extent2D,
        views: [vk::ImageView; 4],
    ) -> VkResult<AsciiPass> {
        let (fragment, sampled) = (vk::ShaderStageFlags::FRAGMENT, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let bindings: Vec<_> = [
            BINDING_SOURCE,
            BINDING_DEPTH,
            BINDING_NORMAL,
            BINDING_EDGES,
            BINDING_CELLS,
            BINDING_ATLAS_8,
            BINDING_ATLAS_16,
        ]
        .iter()
        .map(|&b| (b, sampled, fragment))
        .collect();
        let set_layout = DescriptorSetLayout::new(device, "ascii inputs", &bindings)?;
        let pool = DescriptorPool::new(device, "ascii", 2, &[(sampled, 2 * bindings.len() as u32)])?;
        let sets = [pool.allocate(&set_layout, "ascii reads ldr_a")?, pool.allocate(&set_layout, "ascii reads ldr_b")?];
        let layout = PipelineLayout::new(
            device,
            "ascii layout",
            &[frame_layout.raw, set_layout.raw],
            size_of::<AsciiPush>() as u32,
        )?;
        let pipeline = |name: &'static str, fragment, format| {
            let mut desc = GraphicsPipelineDesc::new(name, shaders::FULLSCREEN_VERT, fragment);
            desc.cull_mode = vk::CullModeFlags::NONE;
            desc.color_formats = vec![format];
            Pipeline::graphics(device, &layout, &desc)
        };
        let (edges, cells) = screen_images(device, extent)?;
        let pass = AsciiPass {
            edges_pipeline: pipeline("ascii edges", shaders::POST_ASCII_EDGES_FRAG, EDGES_FORMAT)?,
            cells_pipeline: pipeline("ascii cells", shaders::POST_ASCII_CELLS_FRAG, CELLS_FORMAT)?,
            compose_pipeline: pipeline("ascii compose", shaders::POST_ASCII_FRAG, LDR_FORMAT)?,
            layout,
            sets,
            edges,
            cells,
            _atlas8: upload_atlas(device, 8)?,
            _atlas16: upload_atlas(device, 16)?,
            _pool: pool,
            _set_layout: set_layout,
            nearest: Sampler::nearest_clamp(device, "ascii nearest")?,
            device: device.clone(),
        };
        pass.write_sets(views);
        Ok(pass)
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        vec![&mut self.edges_pipeline, &mut self.cells_pipeline, &mut self.compose_pipeline]
    }

    fn write_sets(&self, [ldr_a, ldr_b, depth, normal]: [vk::ImageView; 4]) {
        let s = self.nearest.raw;
        for (set, source) in self.sets.iter().zip([ldr_a, ldr_b]) {
            update_set(
                &self.device,
                *set,
                &[
                    Write::SampledImage { binding: BINDING_SOURCE, view: source, sampler: s },
                    Write::SampledImage { binding: BINDING_DEPTH, view: depth, sampler: s },
                    Write::SampledImage { binding: BINDING_NORMAL, view: normal, sampler: s },
                    Write::SampledImage { binding: BINDING_EDGES, view: self.edges.image.view, sampler: s },
                    Write::SampledImage { binding: BINDING_CELLS, view: self.cells.image.view, sampler: s },
                    Write::SampledImage { binding: BINDING_ATLAS_8, view: self._atlas8.view, sampler: s },
                    Write::SampledImage { binding: BINDING_ATLAS_16, view: self._atlas16.view, sampler: s },
                ],
            );
        }
    }

    /// Recreates the effect's own images at `extent` and repoints the sets. The device must be
    /// idle.
    pub fn resize(&mut self, extent: vk::Extent2D, views: [vk::ImageView; 4]) -> VkResult<()> {
        (self.edges, self.cells) = screen_images(&self.device, extent)?;
        self.write_sets(views);
        Ok(())
    }

    /// Forgets what its images hold (see `Targets::forget_contents`).
    pub fn forget_contents(&mut self) {
        self.edges.access = ImageAccess::Undefined;
        self.cells.access = ImageAccess::Undefined;
    }

    /// Records `edges`, `cells` and `compose` (nested in the caller's `ascii` span).
    pub fn record(
        &mut self,
        ctx: &mut PassContext,
        frame_set: vk::DescriptorSet,
        settings: &AsciiSettings,
        t: AsciiTargets,
        extent: vk::Extent2D,
    ) -> VkResult<()> {
        let push = AsciiPush::new(settings);
        let sets = [frame_set, self.sets[t.source_set]];
        // SAFETY: `cmd` is recording; the layout's push range covers the fragment stage, and the
        // three pipelines share the layout, so the constants stay bound across them.
        unsafe {
            ctx.device.raw.cmd_push_constants(ctx.cmd, self.layout.raw, PUSH_STAGES, 0, bytemuck::bytes_of(&push))
        };
        let AsciiTargets { source, depth, normal_roughness, output, .. } = t;
        let Self { edges, cells, layout, edges_pipeline, cells_pipeline, compose_pipeline, .. } = self;
        ctx.record_pass("edges", |ctx| {
            let barriers = [
                source.transition(ImageAccess::FragmentSampled),
                depth.transition(ImageAccess::FragmentSampled),
                normal_roughness.transition(ImageAccess::FragmentSampled),
                edges.discard_to(ImageAccess::ColorAttachmentWrite),
            ];
            cmd_barriers(&ctx.device.raw, ctx.cmd, &barriers, &[]);
            record_fullscreen(ctx, edges.image.view, extent, edges_pipeline.raw, layout.raw, &sets);
            Ok(())
        })?;
        ctx.record_pass("cells", |ctx| {
            let barriers =
                [edges.transition(ImageAccess::FragmentSampled), cells.discard_to(ImageAccess::ColorAttachmentWrite)];
            cmd_barriers(&ctx.device.raw, ctx.cmd, &barriers, &[]);
            let grid = cell_grid(extent, settings.cell.clamp(MIN_CELL, 64));
            record_fullscreen(ctx, cells.image.view, grid, cells_pipeline.raw, layout.raw, &sets);
            Ok(())
        })?;
        ctx.record_pass("compose", |ctx| {
            let barriers =
                [cells.transition(ImageAccess::FragmentSampled), output.discard_to(ImageAccess::ColorAttachmentWrite)];
            cmd_barriers(&ctx.device.raw, ctx.cmd, &barriers, &[]);
            record_fullscreen(ctx, output.image.view, extent, compose_pipeline.raw, layout.raw, &sets);
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_cells_count_and_atlas_sizes_follow_the_cell() {
        let grid = cell_grid(vk::Extent2D { width: 321, height: 181 }, 16);
        assert_eq!((grid.width, grid.height), (21, 12));
        assert_eq!((atlas_cell(8), atlas_cell(12), atlas_cell(16), atlas_cell(40)), (8, 8, 16, 16));
        let push = AsciiPush::new(&AsciiSettings { levels: 40, ..AsciiSettings::default() });
        assert_eq!(push.background_levels.w, 16.0, "levels are clamped to what the format allows");
    }
}
