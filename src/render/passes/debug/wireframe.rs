//! The wireframe overlay: every drawn object's triangles again, as lines, depth-tested against
//! the G-buffer's depth. Polygon-mode line where the device has `fillModeNonSolid`; otherwise
//! (or when asked) a line list of each triangle's three edges, built for the whole mesh pool the
//! first time it is needed (and again only when meshes were added since), never at load.

use crate::render::gbuffer::MeshDraw;
use crate::render::mesh_pool::MeshPool;
use crate::render::pass::PassContext;
use crate::render::targets::{DEPTH_FORMAT, OUTPUT_FORMAT};
use crate::render::vertex_layout::mesh_vertex_layout;
use crate::shaders;
use crate::vk::barrier::BufferAccess;
use crate::vk::descriptor::DescriptorSetLayout;
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::upload::upload_buffer;
use crate::vk::{Buffer, Device, VkResult};
use ash::vk;
use bytemuck::{Pod, Zeroable};
use glam::Vec4;
use std::sync::Arc;

/// The wireframe's colour (linear), bright enough to read over any shading.
pub const WIRE_COLOR: Vec4 = Vec4::new(0.05, 1.0, 0.35, 1.0);

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct WirePush {
    object: u32,
    pad: [u32; 3],
    color: Vec4,
}

/// Each triangle's edges as a line list, in triangle order (triangle `t` at `6 t`), so a submesh
/// `(first, count)` of the triangle list is `(2 first, 2 count)` here.
pub fn triangle_edges(indices: &[u32]) -> Vec<u32> {
    indices.chunks_exact(3).flat_map(|t| [t[0], t[1], t[1], t[2], t[2], t[0]]).collect()
}

pub struct WireframePass {
    /// `None` where the device lacks `fillModeNonSolid`.
    polygon_lines: Option<Pipeline>,
    line_list: Pipeline,
    /// Shared with the debug lines (frame set, 32 bytes of push constants).
    pub layout: PipelineLayout,
    /// The pool's edge list (mesh `m`'s at twice its `first_index`) and how many pool indices it
    /// covers; `None` until the line-list fallback is first drawn.
    edges: Option<(Buffer, usize)>,
    device: Arc<Device>,
}

impl WireframePass {
    pub fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        frame_layout: &DescriptorSetLayout,
    ) -> VkResult<WireframePass> {
        let layout = PipelineLayout::graphics(
            device,
            "debug wireframe layout",
            &[frame_layout.raw],
            std::mem::size_of::<WirePush>() as u32,
        )?;
        let describe = |name, topology, polygon_mode| {
            let mut desc = GraphicsPipelineDesc::new(name, shaders::DEBUG_WIRE_VERT, shaders::DEBUG_WIRE_FRAG);
            desc.vertex_layout = Some(mesh_vertex_layout(&[0]));
            desc.topology = topology;
            desc.polygon_mode = polygon_mode;
            desc.cull_mode = vk::CullModeFlags::NONE;
            desc.color_formats = vec![OUTPUT_FORMAT];
            desc.depth_format = Some(DEPTH_FORMAT);
            desc.depth_test = true;
            desc
        };
        let polygon_lines = if device.features.fill_mode_non_solid {
            let desc = describe("debug wireframe", vk::PrimitiveTopology::TRIANGLE_LIST, vk::PolygonMode::LINE);
            Some(Pipeline::graphics(device, &layout, &desc, cache)?)
        } else {
            None
        };
        let desc = describe("debug wireframe lines", vk::PrimitiveTopology::LINE_LIST, vk::PolygonMode::FILL);
        let line_list = Pipeline::graphics(device, &layout, &desc, cache)?;
        Ok(WireframePass { polygon_lines, line_list, layout, edges: None, device: device.clone() })
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        let mut all = vec![&mut self.line_list];
        all.extend(self.polygon_lines.as_mut());
        all
    }

    /// Whether the next [`WireframePass::record`] draws line lists (no `fillModeNonSolid`, or
    /// asked to).
    pub fn uses_line_list(&self, force_line_list: bool) -> bool {
        force_line_list || self.polygon_lines.is_none()
    }

    /// Builds and uploads the pool's edge list if the line-list fallback is about to be drawn
    /// and the list is missing or older than the pool's last mesh (a one-off, waited-for upload).
    pub fn prepare(&mut self, meshes: &MeshPool, force_line_list: bool) -> VkResult<()> {
        let indices = meshes.cpu_indices();
        if !self.uses_line_list(force_line_list) || self.edges.as_ref().is_some_and(|(_, n)| *n == indices.len()) {
            return Ok(());
        }
        let edges = triangle_edges(indices);
        let buffer = upload_buffer(
            &self.device,
            "mesh pool edges",
            vk::BufferUsageFlags::INDEX_BUFFER,
            bytemuck::cast_slice::<u32, u8>(&edges),
            BufferAccess::VertexInput,
        )?;
        self.edges = Some((buffer, indices.len()));
        Ok(())
    }

    /// Whether an edge list has been built (the line-list fallback was drawn).
    pub fn has_edges(&self) -> bool {
        self.edges.is_some()
    }

    /// Draws `draws` as lines inside the caller's rendering (output + depth, read-only).
    /// Line lists need [`WireframePass::prepare`] first (nothing is drawn without an edge list).
    pub fn record(&self, ctx: &PassContext, draws: &[MeshDraw], meshes: &MeshPool, force_line_list: bool) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let polygon = self.polygon_lines.as_ref().filter(|_| !force_line_list);
        let pipeline = polygon.unwrap_or(&self.line_list);
        let Some((vertices, triangles)) = meshes.buffers() else { return };
        let indices = match (polygon, &self.edges) {
            (Some(_), _) => triangles,
            (None, Some((edges, _))) => edges.raw,
            (None, None) => return,
        };
        // SAFETY: `cmd` is recording inside the caller's rendering; the pool and edge buffers
        // retire through the device, so they outlive the frame.
        unsafe {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
            d.cmd_bind_vertex_buffers(cmd, 0, &[vertices], &[0]);
            d.cmd_bind_index_buffer(cmd, indices, 0, vk::IndexType::UINT32);
        }
        for draw in draws {
            let Some(mesh) = meshes.get(draw.mesh) else { continue };
            let count = if draw.index_count == 0 { mesh.index_count } else { draw.index_count };
            let first = mesh.first_index + draw.first_index;
            let (first, count) = if polygon.is_some() { (first, count) } else { (first * 2, count * 2) };
            let push = WirePush { object: draw.object, pad: [0; 3], color: WIRE_COLOR };
            // SAFETY: `cmd` is recording inside the wireframe's rendering, with its pipeline and the
            // pool's buffers bound.
            unsafe {
                d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::bytes_of(&push));
                d.cmd_draw_indexed(cmd, count, 1, first, mesh.vertex_offset, 0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_triangle_becomes_its_three_edges_in_order() {
        assert_eq!(triangle_edges(&[0, 1, 2, 2, 1, 3]), vec![0, 1, 1, 2, 2, 0, 2, 1, 1, 3, 3, 2]);
    }
}
