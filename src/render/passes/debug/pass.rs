//! The debug pass, recorded after post into the output: a full-screen view (if any), then the
//! wireframe, then lines, each its own span (`debug/views`, `debug/wireframe`, `debug/lines`).

use super::cull_fate::{fate_colors, GpuFates};
use super::lines::{LineList, LineVertex, CASCADE_COLORS, FRUSTUM};
use super::views::{ViewPush, ViewsPass};
use super::wireframe::WireframePass;
use super::{DebugSettings, DebugView};
use crate::render::cull::AabbSoa;
use crate::render::frame_refs::FrameRefs;
use crate::render::gbuffer::MeshDraw;
use crate::render::graph::{Graph, PassBuilder, Queue};
use crate::render::pass::{kept_color, kept_depth, set_viewport, PassContext};
use crate::render::scene_input::{LightKind, RenderScene};
use crate::render::shadow::plan::ShadowPlan;
use crate::render::targets::{TargetIds, Targets, DEPTH_FORMAT, OUTPUT_FORMAT};
use crate::scene::Projection;
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::descriptor::DescriptorSetLayout;
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout, VertexLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Buffer, BufferDesc, Device, VkResult};
use ash::vk;
use glam::Vec4;
use gpu_allocator::MemoryLocation;
use std::mem::offset_of;
use std::sync::Arc;

/// Vertices the per-slot line buffers start with; they grow to the next power of two.
const INITIAL_LINE_VERTICES: usize = 4096;
/// How far a view volume with an infinite (or very far) far plane is drawn, world units.
const MAX_FRUSTUM_LENGTH: f32 = 1000.0;

pub struct DebugPass {
    views: ViewsPass,
    wireframe: WireframePass,
    depth_tested: Pipeline,
    on_top: Pipeline,
    /// One mapped vertex buffer per frame in flight (written only once its slot is idle).
    line_buffers: Vec<Option<Buffer>>,
    lines: LineList,
    device: Arc<Device>,
}

impl DebugPass {
    pub fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        frame_layout: &DescriptorSetLayout,
        slots: usize,
    ) -> VkResult<DebugPass> {
        let wireframe = WireframePass::new(device, cache, frame_layout)?;
        // One layout for lines and wireframe (same push range), so the frame set bound once
        // stays compatible across both.
        let layout = &wireframe.layout;
        let line_pipeline = |name, depth_test| {
            let mut desc = GraphicsPipelineDesc::new(name, shaders::DEBUG_LINES_VERT, shaders::DEBUG_LINES_FRAG);
            desc.vertex_layout = Some(VertexLayout {
                stride: std::mem::size_of::<LineVertex>() as u32,
                attributes: vec![
                    (0, vk::Format::R32G32B32A32_SFLOAT, offset_of!(LineVertex, position) as u32),
                    (1, vk::Format::R32G32B32A32_SFLOAT, offset_of!(LineVertex, color) as u32),
                ],
            });
            desc.topology = vk::PrimitiveTopology::LINE_LIST;
            desc.cull_mode = vk::CullModeFlags::NONE;
            desc.color_formats = vec![OUTPUT_FORMAT];
            desc.depth_format = Some(DEPTH_FORMAT);
            desc.depth_test = depth_test;
            Pipeline::graphics(device, layout, &desc, cache)
        };
        let (depth_tested, on_top) = (line_pipeline("debug lines", true)?, line_pipeline("debug lines on top", false)?);
        Ok(DebugPass {
            views: ViewsPass::new(device, cache, frame_layout, slots)?,
            wireframe,
            depth_tested,
            on_top,
            line_buffers: (0..slots).map(|_| None).collect(),
            lines: LineList::default(),
            device: device.clone(),
        })
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        let mut all = vec![&mut self.depth_tested, &mut self.on_top];
        all.extend(self.views.pipelines());
        all.extend(self.wireframe.pipelines());
        all
    }

    /// Whether the wireframe's line-list edges were ever built (only the fallback needs them).
    pub fn wireframe_edges_built(&self) -> bool {
        self.wireframe.has_edges()
    }

    /// Declares everything the frame's debug settings ask for over the output: `debug/views`,
    /// `debug/wireframe`, `debug/lines` (each only when asked for). `gpu_fates`: with GPU
    /// culling, what it found per object (a frame late), for the bounds' colours.
    pub fn add<'a>(
        &'a mut self,
        g: &mut Graph<'a>,
        f: &FrameRefs<'a>,
        gpu_fates: Option<GpuFates<'a>>,
    ) -> VkResult<()> {
        let (scene, plan, boxes, draws) = (f.scene, &f.prep.shadow_plan, &f.gpu.objects.boxes, &f.prep.draws[..]);
        let (meshes, targets, set, slot) = (&f.gpu.meshes, f.targets, f.set, f.slot);
        let settings = &scene.debug;
        if settings.wireframe {
            self.wireframe.prepare(meshes, settings.line_list_wireframe)?;
        }
        let mut lines = None;
        if settings.has_lines() {
            self.build_lines(settings, scene, boxes, plan, draws, gpu_fates);
            if !self.lines.vertices.is_empty() {
                let count = self.lines.vertices.len();
                let buffer = line_buffer(&self.device, &mut self.line_buffers, slot, count)?;
                buffer.write(0, bytemuck::cast_slice(&self.lines.vertices))?;
                lines = Some((buffer.raw, count as u32));
            }
        }
        let this: &'a DebugPass = self;
        let t = f.ids;
        if let Some(view) = settings.view {
            let push = view_push(settings, scene, plan, boxes);
            let shadow_maps = f.shadow_maps;
            g.pass("debug/views", Queue::Graphics)
                .read(t.albedo_metallic, ImageAccess::FragmentSampled)
                .read(t.normal_roughness, ImageAccess::FragmentSampled)
                .read(t.emissive_ao, ImageAccess::FragmentSampled)
                .read(t.depth, ImageAccess::FragmentSampled)
                .read(t.ao, ImageAccess::FragmentSampled)
                .read(t.velocity, ImageAccess::FragmentSampled)
                .read(f.shadows.maps_2d, ImageAccess::FragmentSampled)
                .read(f.shadows.cube_maps, ImageAccess::FragmentSampled)
                .modify(t.output, ImageAccess::ColorAttachmentWrite)
                .record(move |ctx| {
                    this.views.record(ctx, slot, targets, shadow_maps, set, view, push);
                    Ok(())
                });
        }
        // Drawn over the output, tested against the G-buffer depth.
        fn overlay<'g, 'a>(g: &'g mut Graph<'a>, name: &'static str, t: TargetIds) -> PassBuilder<'g, 'a> {
            g.pass(name, Queue::Graphics)
                .modify(t.output, ImageAccess::ColorAttachmentWrite)
                .modify(t.depth, ImageAccess::DepthAttachmentWrite)
        }
        if settings.wireframe {
            let line_list = settings.line_list_wireframe;
            overlay(g, "debug/wireframe", t).record(move |ctx| {
                begin_overlay(ctx, targets, set, &this.wireframe.layout);
                this.wireframe.record(ctx, draws, meshes, line_list);
                // SAFETY: `cmd` is recording inside the rendering begun above.
                unsafe { ctx.device.raw.cmd_end_rendering(ctx.cmd) };
                Ok(())
            });
        }
        if let Some((raw, count)) = lines {
            let pipeline = if settings.on_top { this.on_top.raw } else { this.depth_tested.raw };
            overlay(g, "debug/lines", t).record(move |ctx| {
                begin_overlay(ctx, targets, set, &this.wireframe.layout);
                // SAFETY: inside the rendering begun above; the buffer is this slot's, idle
                // until this frame's fence (it is retired, not destroyed, if it grows).
                unsafe {
                    let (d, cmd) = (&ctx.device.raw, ctx.cmd);
                    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
                    d.cmd_bind_vertex_buffers(cmd, 0, &[raw], &[0]);
                    d.cmd_draw(cmd, count, 1, 0, 0);
                    d.cmd_end_rendering(cmd);
                }
                Ok(())
            });
        }
        Ok(())
    }

    fn build_lines(
        &mut self,
        settings: &DebugSettings,
        scene: &RenderScene,
        boxes: &AabbSoa,
        plan: &ShadowPlan,
        draws: &[MeshDraw],
        gpu_fates: Option<GpuFates>,
    ) {
        let lines = &mut self.lines;
        lines.clear();
        if settings.bounds {
            // Each box in the colour of what culling did with it (cull_fate.rs).
            let colors = fate_colors(boxes.len(), draws, gpu_fates);
            for (i, &color) in colors.iter().enumerate() {
                if let Some(b) = boxes.get(i) {
                    lines.aabb(&b, color);
                }
            }
        }
        if settings.axes {
            for object in &scene.objects {
                lines.axes(&object.world);
            }
        }
        if settings.lights {
            for light in &scene.lights {
                lines.light(light);
            }
        }
        for view_proj in settings.frusta.iter().chain(&settings.frozen_culling) {
            lines.frustum(view_proj, FRUSTUM, MAX_FRUSTUM_LENGTH);
        }
        if settings.view == Some(DebugView::Cascades) {
            if let Some((first, count)) = first_sun_cascades(scene, plan) {
                for c in 0..count {
                    let view = &plan.views[(first + c) as usize];
                    lines.frustum(&view.view_proj, CASCADE_COLORS[c as usize % 4], MAX_FRUSTUM_LENGTH);
                }
            }
        }
    }
}

/// This slot's line buffer, grown to hold this frame's lines.
fn line_buffer<'a>(
    device: &Arc<Device>,
    buffers: &'a mut [Option<Buffer>],
    slot: usize,
    vertices: usize,
) -> VkResult<&'a mut Buffer> {
    let needed = (vertices * std::mem::size_of::<LineVertex>()) as u64;
    let slot = slot % buffers.len();
    let entry = &mut buffers[slot];
    if !matches!(entry, Some(b) if b.size >= needed) {
        let vertices = vertices.max(INITIAL_LINE_VERTICES).next_power_of_two();
        // The old buffer (if any) is retired to the frame being recorded, so a frame still
        // drawing from it keeps it.
        *entry = Some(Buffer::new(
            device,
            &BufferDesc {
                name: &format!("debug lines {slot}"),
                size: (vertices * std::mem::size_of::<LineVertex>()) as u64,
                usage: vk::BufferUsageFlags::VERTEX_BUFFER,
                location: MemoryLocation::CpuToGpu,
            },
        )?);
    }
    entry.as_mut().ok_or_else(|| crate::vk::VkError::Internal("debug line buffer missing".into()))
}

/// The first shadowed directional light's (first shadow view, cascade count), if any.
fn first_sun_cascades(scene: &RenderScene, plan: &ShadowPlan) -> Option<(u32, u32)> {
    scene.lights.iter().zip(&plan.light_slots).find_map(|(light, &(index, count))| {
        (light.kind == LightKind::Directional && index >= 0.0 && count > 0.0).then_some((index as u32, count as u32))
    })
}

fn view_push(settings: &DebugSettings, scene: &RenderScene, plan: &ShadowPlan, boxes: &AabbSoa) -> ViewPush {
    let (near, far) = match scene.camera.projection {
        Projection::Perspective { near, far, .. } | Projection::Orthographic { near, far, .. } => (near, far),
    };
    // The depth view spans near to the farthest corner of the scene (not the far plane, which
    // would squeeze a small scene into a few grey levels).
    let view = scene.camera.view();
    let deepest = (0..boxes.len())
        .filter_map(|i| boxes.get(i))
        .filter(|b| !b.is_empty())
        .flat_map(|b| {
            (0..8).map(move |k| {
                glam::Vec3::new(
                    if k & 1 == 0 { b.min.x } else { b.max.x },
                    if k & 2 == 0 { b.min.y } else { b.max.y },
                    if k & 4 == 0 { b.min.z } else { b.max.z },
                )
            })
        })
        .map(|p| -view.transform_point3(p).z)
        .filter(|d| d.is_finite())
        .fold(0.0f32, f32::max);
    let far = if deepest > near { deepest.min(far) } else { far };
    let (first_layer, layer_count, face_count) = match settings.shadow_layer {
        Some(layer) => (layer.min(plan.layers_2d.saturating_sub(1)), 1, 0),
        None => (0, plan.layers_2d, plan.cubes * 6),
    };
    let (first_view, view_count) = first_sun_cascades(scene, plan).unwrap_or((0, 0));
    ViewPush {
        mode: 0,
        first_layer,
        layer_count,
        first_view,
        view_count,
        face_count,
        pad: [0; 2],
        params: Vec4::new(near.max(1e-4), far.max(near + 1e-3), 0.0, 0.0),
    }
}

/// Begins rendering over the output with the G-buffer depth to test against (not written).
fn begin_overlay(ctx: &PassContext, targets: &Targets, frame_set: vk::DescriptorSet, layout: &PipelineLayout) {
    let (d, cmd) = (&ctx.device.raw, ctx.cmd);
    let color = kept_color(targets.output.image.view);
    let depth = kept_depth(targets.depth.image.view);
    let rendering = vk::RenderingInfo::default()
        .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: targets.output_extent })
        .layer_count(1)
        .color_attachments(std::slice::from_ref(&color))
        .depth_attachment(&depth);
    // SAFETY: `cmd` is recording; the pass declared both attachments' accesses; the frame set
    // outlives the frame. Every debug pipeline layout starts with the frame set.
    unsafe {
        d.cmd_begin_rendering(cmd, &rendering);
        d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout.raw, 0, &[frame_set], &[]);
    }
    set_viewport(ctx.device, cmd, targets.output_extent);
}
