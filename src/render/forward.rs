//! The first frame's lit mesh pass: forward PBR shading of every object under one sun, into the
//! HDR target with reverse-Z depth. The deferred G-buffer and lighting passes replace it; the
//! targets, `record_pass` and readback around it stay.

use super::gpu_types::DrawPush;
use super::pass::{set_viewport, PassContext};
use super::scene_input::RenderScene;
use super::targets::{Targets, DEPTH_FORMAT, HDR_FORMAT};
use crate::assets::upload::GpuMesh;
use crate::assets::Vertex;
use crate::shaders;
use crate::vk::barrier::{cmd_barriers, ImageAccess};
use crate::vk::descriptor::DescriptorSetLayout;
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout, VertexLayout};
use crate::vk::{Device, VkResult};
use ash::vk;
use std::mem::offset_of;
use std::sync::Arc;

pub struct ForwardPass {
    pipeline: Pipeline,
    layout: PipelineLayout,
}

/// The mesh vertex layout with the attributes at `locations` (0 position, 1 normal, 2 uv,
/// 3 tangent): a pipeline declares only what its vertex shader reads, since the validation
/// layer warns about attributes no shader consumes.
pub fn mesh_vertex_layout(locations: &[u32]) -> VertexLayout {
    let all = [
        (0, vk::Format::R32G32B32_SFLOAT, offset_of!(Vertex, position) as u32),
        (1, vk::Format::R32G32B32_SFLOAT, offset_of!(Vertex, normal) as u32),
        (2, vk::Format::R32G32_SFLOAT, offset_of!(Vertex, uv) as u32),
        (3, vk::Format::R32G32B32A32_SFLOAT, offset_of!(Vertex, tangent) as u32),
    ];
    VertexLayout {
        stride: std::mem::size_of::<Vertex>() as u32,
        attributes: all.into_iter().filter(|(l, _, _)| locations.contains(l)).collect(),
    }
}

impl ForwardPass {
    pub fn new(device: &Arc<Device>, frame_layout: &DescriptorSetLayout) -> VkResult<ForwardPass> {
        let layout =
            PipelineLayout::new(device, "forward layout", &[frame_layout.raw], std::mem::size_of::<DrawPush>() as u32)?;
        let mut desc = GraphicsPipelineDesc::new("forward", shaders::FORWARD_VERT, shaders::FORWARD_FRAG);
        desc.vertex_layout = Some(mesh_vertex_layout(&[0, 1]));
        desc.color_formats = vec![HDR_FORMAT];
        desc.depth_format = Some(DEPTH_FORMAT);
        desc.depth_test = true;
        desc.depth_write = true;
        desc.dynamic_front_face = true;
        let pipeline = Pipeline::graphics(device, &layout, &desc)?;
        Ok(ForwardPass { pipeline, layout })
    }

    pub fn record(
        &self,
        ctx: &PassContext,
        targets: &mut Targets,
        frame_set: vk::DescriptorSet,
        scene: &RenderScene,
        meshes: &[GpuMesh],
    ) -> VkResult<()> {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let barriers = [
            targets.hdr.discard_to(ImageAccess::ColorAttachmentWrite),
            targets.depth.discard_to(ImageAccess::DepthAttachmentWrite),
        ];
        cmd_barriers(d, cmd, &barriers, &[]);
        let sky = scene.sky_color;
        let color = vk::RenderingAttachmentInfo::default()
            .image_view(targets.hdr.image.view)
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: [sky.x, sky.y, sky.z, 1.0] } });
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(targets.depth.image.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            // Reverse-Z: 0 is the far plane.
            .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 0.0, stencil: 0 } });
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: targets.extent })
            .layer_count(1)
            .color_attachments(std::slice::from_ref(&color))
            .depth_attachment(&depth);
        // SAFETY: `cmd` is recording; the attachments were just transitioned to these layouts;
        // every buffer bound below outlives the frame (owners retire through the device).
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layout.raw, 0, &[frame_set], &[]);
        }
        set_viewport(ctx.device, cmd, targets.extent);
        for object in &scene.objects {
            let Some(mesh) = meshes.get(object.mesh.0) else {
                continue;
            };
            let push = DrawPush {
                model: object.world,
                albedo_roughness: object.albedo.extend(object.roughness),
                metallic: glam::Vec4::new(object.metallic, 0.0, 0.0, 0.0),
            };
            // A mirroring transform flips the winding, so the front face flips with it.
            let front = if object.world.determinant() < 0.0 {
                vk::FrontFace::CLOCKWISE
            } else {
                vk::FrontFace::COUNTER_CLOCKWISE
            };
            unsafe {
                d.cmd_set_front_face(cmd, front);
                d.cmd_push_constants(
                    cmd,
                    self.layout.raw,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT | vk::ShaderStageFlags::COMPUTE,
                    0,
                    bytemuck::bytes_of(&push),
                );
                d.cmd_bind_vertex_buffers(cmd, 0, &[mesh.vertices.raw], &[0]);
                d.cmd_bind_index_buffer(cmd, mesh.indices.raw, 0, vk::IndexType::UINT32);
                d.cmd_draw_indexed(cmd, mesh.index_count, 1, 0, 0, 0);
            }
        }
        unsafe { d.cmd_end_rendering(cmd) };
        Ok(())
    }
}
