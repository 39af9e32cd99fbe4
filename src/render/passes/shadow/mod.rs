//! Shadows: cascaded directional maps, spot-light maps and point-light cube maps, rendered
//! depth-only before the G-buffer, each view drawing only the casters inside its own frustum
//! (not the camera's: an object outside the view still casts into it).

pub mod cache;
pub mod maps;

pub use crate::render::prep::shadow_plan::gpu_shadow_params;
pub use crate::render::prep::{shadow_plan as plan, shadow_views as views};

use crate::render::cull::{AabbSoa, Frustum};
use crate::render::frame_refs::FrameRefs;
use crate::render::gpu_cull::{CullIds, GpuCull};
use crate::render::graph::{Graph, Queue};
use crate::render::mesh_pool::MeshPool;
use crate::render::object_store::ObjectStore;
use crate::render::pass::PassContext;
use crate::render::scene_input::RenderScene;
use crate::render::vertex_layout::mesh_vertex_layout;
use crate::shaders;
use crate::shaders::constants::{SHADOW_FACES_BOTH, SHADOW_FACES_CCW, SHADOW_FACES_CW, SHADOW_FACES_NONE};
use crate::vk::barrier::{BufferAccess, ImageAccess};
use crate::vk::descriptor::DescriptorSetLayout;
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Device, VkResult};
use ash::vk;
use bytemuck::{Pod, Zeroable};
use cache::{CacheOutcome, CasterState, ShadowCache};
use maps::{ShadowMaps, SHADOW_FORMAT};
use plan::{ShadowPlan, ShadowTarget};
use std::cell::Cell;
use std::sync::Arc;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ShadowPush {
    object: u32,
    view: u32,
}

/// Which casters a shadow view draws: the CPU-culled list (with every object's shadow faces),
/// or the GPU-culled buckets.
enum Casters<'a> {
    Cpu(&'a [u32], &'a RenderScene, &'a [u32]),
    Gpu((&'a GpuCull, usize)),
}

/// A shadow view's depth target, and whether it is rendered mirrored (a cube face: x flipped,
/// so a face wound counter-clockwise in the world is clockwise on it).
#[derive(Clone, Copy)]
struct ShadowViewTarget {
    view: vk::ImageView,
    extent: vk::Extent2D,
    mirrored: bool,
}

/// Sets the face culling that draws casters of class `faces` (`SHADOW_FACES_*`) into a view.
fn set_faces(d: &ash::Device, cmd: vk::CommandBuffer, faces: u32, mirrored: bool) {
    let (cull, front) = match faces {
        SHADOW_FACES_CCW | SHADOW_FACES_CW => {
            // A mirrored view turns every triangle's winding over.
            let keep_ccw = (faces == SHADOW_FACES_CCW) != mirrored;
            (
                vk::CullModeFlags::BACK,
                if keep_ccw { vk::FrontFace::COUNTER_CLOCKWISE } else { vk::FrontFace::CLOCKWISE },
            )
        }
        _ => (vk::CullModeFlags::NONE, vk::FrontFace::COUNTER_CLOCKWISE),
    };
    // SAFETY: `cmd` is recording with the shadow pipeline bound, whose cull mode and front face
    // are dynamic.
    unsafe {
        d.cmd_set_cull_mode(cmd, cull);
        d.cmd_set_front_face(cmd, front);
    }
}

pub struct ShadowPass {
    pipeline: Pipeline,
    layout: PipelineLayout,
    /// Scratch list of casters visible to one view.
    visible: Vec<u32>,
    /// Which maps still hold what a render would write.
    pub cache: ShadowCache,
    /// This frame's renders the cache could not keep ([`ShadowPass::select`]), by render index.
    selected: Vec<bool>,
}

impl ShadowPass {
    pub fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        frame_layout: &DescriptorSetLayout,
    ) -> VkResult<ShadowPass> {
        let layout = PipelineLayout::graphics(
            device,
            "shadow layout",
            &[frame_layout.raw],
            std::mem::size_of::<ShadowPush>() as u32,
        )?;
        let mut desc = GraphicsPipelineDesc::new("shadow", shaders::SHADOW_VERT, shaders::SHADOW_FRAG);
        desc.vertex_layout = Some(mesh_vertex_layout(&[0]));
        desc.depth_format = Some(SHADOW_FORMAT);
        desc.depth_test = true;
        desc.depth_write = true;
        // Each caster with the faces its material draws (`cull_buckets::shadow_faces`), set per
        // casting class: half the triangles of a closed mesh, the same map.
        desc.dynamic_cull_mode = true;
        desc.dynamic_front_face = true;
        let pipeline = Pipeline::graphics(device, &layout, &desc, cache)?;
        Ok(ShadowPass { pipeline, layout, visible: Vec::new(), cache: ShadowCache::default(), selected: Vec::new() })
    }

    /// Its pipelines, for shader hot reload to rebuild (which may change what a render writes:
    /// the cached maps are forgotten).
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        self.cache.invalidate();
        vec![&mut self.pipeline]
    }

    /// Chooses the frame's renders the cache cannot keep, before the plan's views are uploaded:
    /// a cascade kept across a small drift is sampled with its map's view, written into `plan`
    /// here (see [`ShadowCache::select`]). Called once a frame, before [`ShadowPass::add`].
    pub fn select(&mut self, plan: &mut ShadowPlan, scene: &RenderScene, store: &ObjectStore, maps: &ShadowMaps) {
        let moved = moved_casters(scene, store);
        let casters = CasterState { moved: &moved, epoch: store.epoch() };
        self.selected = self.cache.select(plan, &casters, maps.lost(), maps.size);
    }

    /// Declares `shadow`: the views of the frame's plan whose maps the cache cannot keep, rendered
    /// into the shadow maps, `draws` set to the caster draws it recorded (with GPU culling, each
    /// view draws its buckets of `cull`'s commands and the count arrives with the frame's
    /// read-back: 0 here). An array every one of whose views is rendered is discarded first; one
    /// that keeps some is modified. No view to render: no pass (the maps are read as they are).
    pub fn add<'a>(
        &'a mut self,
        g: &mut Graph<'a>,
        f: &FrameRefs<'a>,
        cull: Option<(&'a GpuCull, CullIds)>,
        draws: &'a Cell<u32>,
    ) -> CacheOutcome {
        let plan = &f.prep.shadow_plan;
        // Cloned, not taken: a frame may be declared twice (its targets made again in between).
        let selected = self.selected.clone();
        debug_assert_eq!(selected.len(), plan.renders.len(), "ShadowPass::select runs before add");
        let outcome = self.cache.outcome(&selected);
        if outcome.rendered == 0 {
            return outcome;
        }
        let is_layer = |t: &ShadowTarget| matches!(t, ShadowTarget::Layer(_));
        let keeps =
            |layers: bool| plan.renders.iter().zip(&selected).any(|(r, &s)| !s && is_layer(&r.target) == layers);
        let mut pass = g.pass("shadow", Queue::Graphics);
        for (id, keeps) in [(f.shadows.maps_2d, keeps(true)), (f.shadows.cube_maps, keeps(false))] {
            pass = match keeps {
                true => pass.modify(id, ImageAccess::DepthAttachmentWrite),
                false => pass.write(id, ImageAccess::DepthAttachmentWrite),
            };
        }
        if let Some((_, ids)) = cull {
            pass = pass
                .read_buffer(ids.commands, BufferAccess::IndirectRead)
                .read_buffer(ids.counts, BufferAccess::IndirectRead);
        }
        let f = *f;
        pass.record(move |ctx| {
            let casters = (&f.gpu.objects.boxes, &f.gpu.objects.buckets.shadow_faces[..]);
            let gpu = cull.map(|(c, ids)| (c, ids.slot));
            let scene = (f.set, f.scene, casters, &f.gpu.meshes);
            draws.set(self.record(ctx, &f.prep.shadow_plan, &selected, f.shadow_maps, scene, gpu)?);
            Ok(())
        });
        outcome
    }

    /// Renders the views of `plan` that `selected` marks into `maps`; returns the caster draws
    /// recorded. `faces` is each object's `SHADOW_FACES_*` (non-casters are skipped).
    fn record(
        &mut self,
        ctx: &mut PassContext,
        plan: &ShadowPlan,
        selected: &[bool],
        maps: &ShadowMaps,
        (frame_set, scene, (boxes, faces), meshes): (vk::DescriptorSet, &RenderScene, (&AabbSoa, &[u32]), &MeshPool),
        gpu: Option<(&GpuCull, usize)>,
    ) -> VkResult<u32> {
        let mut draws = 0;
        let extent = vk::Extent2D { width: maps.size, height: maps.size };
        let renders: Vec<_> = plan.renders.iter().zip(selected).filter(|(_, &s)| s).map(|(r, _)| r).collect();
        // One span per light with a view to render, its cascades or cube faces nested inside.
        for group in renders.chunk_by(|a, b| a.light == b.light) {
            draws += ctx.record_pass(&group[0].light, |ctx| {
                let mut draws = 0;
                for &render in group {
                    let view = match render.target {
                        ShadowTarget::Layer(l) => maps.layer_views[l as usize],
                        ShadowTarget::CubeFace { cube, face } => maps.face_views[(cube * 6 + face) as usize],
                    };
                    // Cube faces are rendered with x flipped (views::point_face_view_projs).
                    let mirrored = matches!(render.target, ShadowTarget::CubeFace { .. });
                    if gpu.is_none() {
                        let view_proj = plan.views[render.view as usize].view_proj;
                        Frustum::from_view_projection(&view_proj).visible_indices(boxes, &mut self.visible);
                        self.visible.retain(|&i| faces.get(i as usize).is_some_and(|&f| f != SHADOW_FACES_NONE));
                    }
                    let (visible, pass) = (&self.visible, &*self);
                    let record = |ctx: &mut PassContext| {
                        let casters = match gpu {
                            Some(cull) => Casters::Gpu(cull),
                            None => Casters::Cpu(visible, scene, faces),
                        };
                        let target = ShadowViewTarget { view, extent, mirrored };
                        pass.record_view(ctx, target, frame_set, render.view, casters, meshes);
                        Ok(if gpu.is_some() { 0 } else { visible.len() as u32 })
                    };
                    draws += match &render.part {
                        Some(part) => ctx.record_pass(part, record)?,
                        None => record(ctx)?,
                    };
                }
                Ok(draws)
            })?;
        }
        Ok(draws)
    }

    fn record_view(
        &self,
        ctx: &PassContext,
        target: ShadowViewTarget,
        frame_set: vk::DescriptorSet,
        view: u32,
        casters: Casters,
        meshes: &MeshPool,
    ) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let extent = target.extent;
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(target.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::STORE)
            // Reverse-Z: 0 is as far from the light as the map reaches.
            .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 0.0, stencil: 0 } });
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
            .layer_count(1)
            .depth_attachment(&depth);
        // SAFETY: `cmd` is recording; the maps were moved to depth-attachment layout above; the
        // meshes and sets outlive the frame.
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.layout.raw, 0, &[frame_set], &[]);
        }
        crate::render::pass::set_viewport(ctx.device, cmd, extent);
        meshes.bind(d, cmd);
        let (visible, scene, faces) = match casters {
            Casters::Gpu((cull, slot)) => {
                let push = ShadowPush { object: 0, view };
                // SAFETY: `cmd` is recording inside this view's rendering with the shadow pipeline bound.
                unsafe {
                    d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::bytes_of(&push))
                };
                for (class, faces) in [SHADOW_FACES_BOTH, SHADOW_FACES_CCW, SHADOW_FACES_CW].into_iter().enumerate() {
                    set_faces(d, cmd, faces, target.mirrored);
                    cull.draw_bucket(ctx.device, cmd, slot, cull.shadow_bucket(view, class));
                }
                // SAFETY: `cmd` is recording inside the rendering begun for this view.
                unsafe { d.cmd_end_rendering(cmd) };
                return;
            }
            Casters::Cpu(visible, scene, faces) => (visible, scene, faces),
        };
        let mut bound = None;
        for &i in visible {
            let object = &scene.objects[i as usize];
            let Some(mesh) = meshes.get(object.mesh) else { continue };
            let f = faces.get(i as usize).copied().unwrap_or(SHADOW_FACES_NONE);
            if bound != Some(f) {
                set_faces(d, cmd, f, target.mirrored);
                bound = Some(f);
            }
            let (first, count) = match object.index_range {
                Some((first, count)) => (first, count),
                None => (0, mesh.index_count),
            };
            let push = ShadowPush { object: i, view };
            // SAFETY: `cmd` is recording inside this view's rendering, with the shadow pipeline and the
            // mesh pool bound.
            unsafe {
                d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::bytes_of(&push));
                d.cmd_draw_indexed(cmd, count, 1, mesh.first_index + first, mesh.vertex_offset, 0);
            }
        }
        // SAFETY: `cmd` is recording inside the rendering begun for this view.
        unsafe { d.cmd_end_rendering(cmd) };
    }
}

/// The world boxes of this frame's moving casters: those the object store saw move, and every
/// object drawing a mesh the deform pass rewrites this frame, whose shape changes in place
/// (its box covers every pose).
fn moved_casters(scene: &RenderScene, store: &ObjectStore) -> Vec<crate::assets::Aabb> {
    let mut moved = store.moved().to_vec();
    if !scene.deforms.is_empty() {
        let deformed = |mesh| scene.deforms.iter().any(|d| d.target == mesh);
        let objects = scene.objects.iter().enumerate().filter(|(_, o)| deformed(o.mesh));
        moved.extend(objects.filter_map(|(i, _)| store.boxes.get(i)).filter(|b| !b.is_empty()));
    }
    moved
}
