//! The G-buffer pass: opaque geometry, sorted by pipeline, material and mesh, into albedo +
//! metallic, normal + roughness, emissive + AO and reverse-Z depth.

use crate::render::frame_refs::FrameRefs;
use crate::render::gpu_cull::{CullIds, GpuCull};
use crate::render::gpu_types::DrawPush;
use crate::render::graph::{Graph, Queue};
use crate::render::materials::Materials;
use crate::render::mesh_pool::MeshPool;
use crate::render::pass::{set_viewport, PassContext};
use crate::render::pipelines::{mesh_pipeline_desc, MeshPipelines, PipelineKey};
use crate::render::scene_input::{MaterialId, Shader};
use crate::render::targets::{
    Targets, ALBEDO_METALLIC_FORMAT, EMISSIVE_AO_FORMAT, NORMAL_ROUGHNESS_FORMAT, VELOCITY_FORMAT,
};
use crate::shaders;
use crate::vk::barrier::{BufferAccess, ImageAccess};
use crate::vk::descriptor::DescriptorSetLayout;
use crate::vk::pipeline::{GraphicsPipelineDesc, PipelineLayout};
use crate::vk::{Device, VkResult};
use ash::vk;
use std::cell::{Cell, RefCell};
use std::sync::Arc;

pub use crate::render::draw_list::MeshDraw;

/// What a mesh pass did, for the profiler, the HUD and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PassCounters {
    pub draws: u32,
    pub culled: u32,
    pub triangles: u64,
    pub pipeline_binds: u32,
    pub descriptor_binds: u32,
    pub vertex_buffer_binds: u32,
}

/// Which of occlusion culling's two phases a G-buffer recording draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Clears the targets and draws (with GPU culling and occlusion on: what was visible
    /// last frame; otherwise everything that survived culling).
    Early,
    /// Keeps the targets and draws the GPU culler's late buckets: objects found visible
    /// against the depth pyramid that the early phase did not draw.
    Late,
}

pub struct GBufferPass {
    pub layout: PipelineLayout,
}

impl GBufferPass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        material_layout: &DescriptorSetLayout,
    ) -> VkResult<Self> {
        let layout = PipelineLayout::graphics(
            device,
            "gbuffer layout",
            &[frame_layout.raw, material_layout.raw],
            std::mem::size_of::<DrawPush>() as u32,
        )?;
        Ok(GBufferPass { layout })
    }

    fn describe(key: &PipelineKey) -> GraphicsPipelineDesc {
        let (name, fragment) = match key.shader {
            Shader::Pbr => ("gbuffer", shaders::GBUFFER_FRAG),
            Shader::Unlit => ("gbuffer unlit", shaders::GBUFFER_UNLIT_FRAG),
        };
        let formats = vec![ALBEDO_METALLIC_FORMAT, NORMAL_ROUGHNESS_FORMAT, EMISSIVE_AO_FORMAT, VELOCITY_FORMAT];
        let mut desc = mesh_pipeline_desc(name, fragment, formats);
        desc.depth_write = true;
        desc
    }

    /// Declares the G-buffer's `phase`: `gbuffer` clears and draws the frame's opaque draws (or,
    /// with GPU culling, the camera buckets of `cull`'s commands), `gbuffer_late` draws
    /// occlusion culling's newly visible over what the early phase left. Only the early phase
    /// reports its counters (into `counters`).
    pub fn add<'a, 'p: 'a>(
        &'a self,
        g: &mut Graph<'a>,
        f: &FrameRefs<'a>,
        phase: Phase,
        cull: Option<(&'a GpuCull, CullIds)>,
        pipelines: &'a RefCell<&'p mut MeshPipelines>,
        counters: &'a Cell<PassCounters>,
    ) {
        let t = f.ids;
        let name = if phase == Phase::Late { "gbuffer_late" } else { "gbuffer" };
        let mut pass = g.pass(name, Queue::Graphics);
        for (id, access) in [
            (t.albedo_metallic, ImageAccess::ColorAttachmentWrite),
            (t.normal_roughness, ImageAccess::ColorAttachmentWrite),
            (t.emissive_ao, ImageAccess::ColorAttachmentWrite),
            (t.velocity, ImageAccess::ColorAttachmentWrite),
            (t.depth, ImageAccess::DepthAttachmentWrite),
        ] {
            // The late phase draws over what the early one left (and the depth the pyramid read).
            pass = if phase == Phase::Late { pass.modify(id, access) } else { pass.write(id, access) };
        }
        if let Some((_, ids)) = cull {
            pass = pass
                .read_buffer(ids.commands, BufferAccess::IndirectRead)
                .read_buffer(ids.counts, BufferAccess::IndirectRead);
        }
        let f = *f;
        pass.record(move |ctx| {
            let opaque = if cull.is_some() { &[][..] } else { f.prep.opaque_and_blended().0 };
            let gpu = cull.map(|(c, ids)| (c, ids.slot));
            let (meshes, materials) = (&f.gpu.meshes, &f.gpu.materials);
            let mut pipelines = pipelines.borrow_mut();
            let recorded = self.record(ctx, f.targets, f.set, opaque, gpu, phase, meshes, materials, &mut pipelines)?;
            if phase == Phase::Early {
                counters.set(recorded);
            }
            Ok(())
        });
    }

    /// Records `draws` (already culled and sorted), or with `gpu` the GPU-culled buckets of
    /// that frame slot as indirect draws (`phase`'s); returns what it bound.
    #[allow(clippy::too_many_arguments)]
    fn record(
        &self,
        ctx: &PassContext,
        targets: &Targets,
        frame_set: vk::DescriptorSet,
        draws: &[MeshDraw],
        gpu: Option<(&GpuCull, usize)>,
        phase: Phase,
        meshes: &MeshPool,
        materials: &Materials,
        pipelines: &mut MeshPipelines,
    ) -> VkResult<PassCounters> {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let late = phase == Phase::Late;
        let load = if late { vk::AttachmentLoadOp::LOAD } else { vk::AttachmentLoadOp::CLEAR };
        let clear = |view| {
            vk::RenderingAttachmentInfo::default()
                .image_view(view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(load)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: [0.0, 0.0, 0.0, 1.0] } })
        };
        let colors = [
            clear(targets.albedo_metallic.image.view),
            clear(targets.normal_roughness.image.view),
            clear(targets.emissive_ao.image.view),
            clear(targets.velocity.image.view),
        ];
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(targets.depth.image.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(load)
            .store_op(vk::AttachmentStoreOp::STORE)
            // Reverse-Z: 0 is the far plane.
            .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 0.0, stencil: 0 } });
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: targets.extent })
            .layer_count(1)
            .color_attachments(&colors)
            .depth_attachment(&depth);
        // SAFETY: `cmd` is recording; the graph moved the attachments to the pass's accesses; every bound buffer
        // and set outlives the frame (owners retire through the device).
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layout.raw, 0, &[frame_set], &[]);
        }
        set_viewport(ctx.device, cmd, targets.extent);
        let counters = match gpu {
            Some((cull, slot)) => {
                record_bucket_draws(ctx, &self.layout, cull, slot, phase, meshes, materials, pipelines)?
            }
            None => record_mesh_draws(ctx, &self.layout, draws, meshes, materials, pipelines, Self::describe)?,
        };
        // SAFETY: `cmd` is recording inside the rendering begun above.
        unsafe { d.cmd_end_rendering(cmd) };
        Ok(counters)
    }
}

/// Binds and draws `draws` in order inside an open rendering scope whose frame set is bound:
/// pipeline, front face and material set each change only when the draw needs another; the
/// mesh pool's buffers are bound once (shared by the G-buffer and forward passes).
pub fn record_mesh_draws(
    ctx: &PassContext,
    layout: &PipelineLayout,
    draws: &[MeshDraw],
    meshes: &MeshPool,
    materials: &Materials,
    pipelines: &mut MeshPipelines,
    describe: fn(&PipelineKey) -> GraphicsPipelineDesc,
) -> VkResult<PassCounters> {
    let (d, cmd) = (&ctx.device.raw, ctx.cmd);
    let mut counters = PassCounters::default();
    let mut bound = Bound::default();
    if !draws.is_empty() {
        meshes.bind(d, cmd);
        counters.vertex_buffer_binds += 1;
    }
    for draw in draws {
        let (Some(mesh), Some((_, material_set))) = (meshes.get(draw.mesh), materials.get(draw.material)) else {
            continue;
        };
        let pipeline = pipelines.get(draw.pipeline, layout, describe)?;
        bound.bind(ctx, layout, (pipeline, draw.mirrored, draw.material, material_set), &mut counters);
        let push = DrawPush { object: draw.object, ..DrawPush::default() };
        let count = if draw.index_count == 0 { mesh.index_count } else { draw.index_count };
        // SAFETY: `cmd` is recording inside a rendering scope with a pipeline of `layout` bound;
        // the mesh pool's buffers are bound and the range lies inside them.
        unsafe {
            d.cmd_push_constants(cmd, layout.raw, layout.push_stages, 0, bytemuck::bytes_of(&push));
            d.cmd_draw_indexed(cmd, count, 1, mesh.first_index + draw.first_index, mesh.vertex_offset, 0);
        }
        counters.draws += 1;
        counters.triangles += u64::from(if draw.index_count == 0 { mesh.index_count } else { draw.index_count } / 3);
    }
    Ok(counters)
}

/// Draws each GPU-culled camera bucket of `slot` with one indirect multi-draw, binding pipeline,
/// front face and material set only where the bucket needs another (buckets come sorted by
/// pipeline, then material). Draw and triangle counts arrive with the frame's read-back.
#[allow(clippy::too_many_arguments)]
fn record_bucket_draws(
    ctx: &PassContext,
    layout: &PipelineLayout,
    cull: &GpuCull,
    slot: usize,
    phase: Phase,
    meshes: &MeshPool,
    materials: &Materials,
    pipelines: &mut MeshPipelines,
) -> VkResult<PassCounters> {
    let (d, cmd) = (&ctx.device.raw, ctx.cmd);
    let mut counters = PassCounters::default();
    let mut bound = Bound::default();
    meshes.bind(d, cmd);
    counters.vertex_buffer_binds += 1;
    // The object comes from firstInstance (`gl_InstanceIndex`); the pushed index stays 0.
    let push = DrawPush::default();
    for (index, bucket) in cull.camera_buckets().iter().enumerate() {
        let Some((_, material_set)) = materials.get(bucket.material) else { continue };
        let pipeline = pipelines.get(bucket.pipeline, layout, GBufferPass::describe)?;
        if bound.bind(ctx, layout, (pipeline, bucket.mirrored, bucket.material, material_set), &mut counters) {
            // SAFETY: `cmd` is recording with a pipeline of `layout` bound.
            unsafe { d.cmd_push_constants(cmd, layout.raw, layout.push_stages, 0, bytemuck::bytes_of(&push)) };
        }
        let bucket = if phase == Phase::Late { cull.late_bucket(index) } else { index };
        cull.draw_bucket(ctx.device, cmd, slot, bucket);
    }
    Ok(counters)
}

/// What a draw loop has bound, so that pipeline, front face and material set are each bound
/// (and counted) only when a draw needs another.
#[derive(Default)]
struct Bound {
    pipeline: Option<vk::Pipeline>,
    front: Option<vk::FrontFace>,
    material: Option<MaterialId>,
}

impl Bound {
    /// Binds what differs of (pipeline, mirrored winding, material and its set); true when the
    /// pipeline changed (push constants must then be pushed again).
    fn bind(
        &mut self,
        ctx: &PassContext,
        layout: &PipelineLayout,
        (pipeline, mirrored, material, set): (vk::Pipeline, bool, MaterialId, vk::DescriptorSet),
        counters: &mut PassCounters,
    ) -> bool {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        // A mirroring transform flips the winding, so the front face flips with it.
        let front = if mirrored { vk::FrontFace::CLOCKWISE } else { vk::FrontFace::COUNTER_CLOCKWISE };
        let new_pipeline = self.pipeline != Some(pipeline);
        // SAFETY: `cmd` is recording inside a rendering scope; the pipeline and the material set
        // are owned by the renderer and retired only after the frames that used them.
        unsafe {
            if new_pipeline {
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
                self.pipeline = Some(pipeline);
                counters.pipeline_binds += 1;
            }
            if self.front != Some(front) {
                d.cmd_set_front_face(cmd, front);
                self.front = Some(front);
            }
            if self.material != Some(material) {
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout.raw, 1, &[set], &[]);
                self.material = Some(material);
                counters.descriptor_binds += 1;
            }
        }
        new_pipeline
    }
}
