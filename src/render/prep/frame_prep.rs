//! A frame's CPU preparation, before anything is recorded: frustum culling, the sorted draw
//! list, the shadow plan, the GPU lights and their screen tiles. The lists are kept between
//! frames and reused (no per-frame allocation once warm). Per-object data (matrices, world
//! boxes) is kept in [`crate::render::object_store::ObjectStore`], written only as objects change; with
//! GPU culling only the blended objects are culled and sorted here, so the work does not grow
//! with the opaque objects.

use crate::assets::Aabb;
use crate::render::cull::Frustum;
use crate::render::draw_list::MeshDraw;
use crate::render::draw_list::{DrawList, KeyIds, SortKey};
use crate::render::gpu_scene::GpuScene;
use crate::render::gpu_types::{GpuLight, LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_SPOT};
use crate::render::light_tiles::LightTiles;
use crate::render::pipelines::{layered_also, MeshPass, PipelineKey};
use crate::render::scene_input::{Light, LightKind, RenderScene};
use crate::render::shadow_plan::{gpu_shadow_params, plan_shadows, ShadowPlan, MAX_2D_LAYERS, MAX_POINT_SHADOWS};
use crate::vk::{VkError, VkResult};
use ash::vk;
use glam::Vec4;
use std::time::Instant;

pub struct FramePrep {
    /// Indices into `candidates` of the draws that survive culling.
    visible: Vec<u32>,
    keys: Vec<Option<SortKey>>,
    candidates: Vec<MeshDraw>,
    draw_list: DrawList,
    /// The visible draws, sorted: the G-buffer's first, then the layered pass's, then the
    /// forward pass's.
    pub draws: Vec<MeshDraw>,
    /// Where the layered pass's draws begin in `draws`.
    layered_start: usize,
    /// Where the forward pass's (blended, back-to-front) draws begin in `draws`.
    forward_start: usize,
    /// Frustum culling on (off only to compare against).
    pub culling: bool,
    /// Culling asked to run on the GPU (where the device can; see `Renderer::culling_mode`).
    pub gpu_culling: bool,
    /// With GPU culling, also cull what this frame's depth hides (two-phase occlusion culling).
    pub occlusion: bool,
    /// Objects the frustum culler removed this frame.
    pub culled: u32,
    pub cpu_prepare_ms: f64,
    pub shadow_plan: ShadowPlan,
    shadows_dropped_reported: bool,
    pub lights: Vec<GpuLight>,
    /// Which lights reach each screen tile.
    pub light_tiles: LightTiles,
    /// Whether `light_tiles` culls (off: every tile lists every light, for comparisons).
    pub light_culling: bool,
}

impl Default for FramePrep {
    fn default() -> FramePrep {
        FramePrep {
            visible: Vec::new(),
            keys: Vec::new(),
            candidates: Vec::new(),
            draw_list: DrawList::new(),
            draws: Vec::new(),
            layered_start: 0,
            forward_start: 0,
            culling: true,
            gpu_culling: true,
            occlusion: true,
            culled: 0,
            cpu_prepare_ms: 0.0,
            shadow_plan: ShadowPlan::default(),
            shadows_dropped_reported: false,
            lights: Vec::new(),
            light_tiles: LightTiles::default(),
            light_culling: true,
        }
    }
}

impl FramePrep {
    /// The G-buffer's draws and the forward pass's (blended, back to front).
    pub fn opaque_and_blended(&self) -> (&[MeshDraw], &[MeshDraw]) {
        (&self.draws[..self.layered_start], &self.draws[self.forward_start..])
    }

    /// The layered pass's draws: G-buffer materials with extension layers, shaded again.
    pub fn layered(&self) -> &[MeshDraw] {
        &self.draws[self.layered_start..self.forward_start]
    }

    /// Fills the lists for `scene` at `extent`: GPU lights, per-object data, and the draws that
    /// survive frustum culling, sorted (reusing last frame's order, which is nearly right).
    /// With `gpu_culled`, the GPU draws the opaque objects and the list keeps only the blended
    /// ones (the forward pass sorts them back to front), unless a debug overlay needs them all.
    pub fn prepare(
        &mut self,
        scene: &RenderScene,
        gpu: &GpuScene,
        extent: vk::Extent2D,
        gpu_culled: bool,
    ) -> VkResult<()> {
        let started = Instant::now();
        let aspect = extent.width as f32 / extent.height.max(1) as f32;
        // The debug view draws boxes and counts for every object, so it takes the full path.
        let blended_only = gpu_culled && !scene.debug.is_active();
        let store = &gpu.objects;
        let boxes = &store.boxes;
        // The camera's frustum, or the one the debug view froze.
        let frustum = Frustum::from_view_projection(&scene.debug.culling_view_projection(&scene.camera, aspect));
        self.build_candidates(scene, gpu, blended_only)?;
        self.visible.clear();
        if blended_only {
            let candidates = &self.candidates;
            let visible = (0..candidates.len() as u32).filter(|&c| {
                let object = candidates[c as usize].object as usize;
                boxes.get(object).is_some_and(|b| frustum.intersects(&b))
            });
            self.visible.extend(visible);
        } else {
            if self.culling {
                frustum.visible_indices(boxes, &mut self.visible);
            } else {
                self.visible.extend(0..scene.objects.len() as u32);
            }
            self.add_visible_layered(scene.objects.len());
        }

        self.prepare_lights(scene, &store.bounds(), extent);
        self.sort_draws(scene)?;
        // With GPU culling, the opaque objects' culled count arrives with the read-back.
        let tested_here = if gpu_culled { store.buckets.blended.len() } else { scene.objects.len() };
        let objects = scene.objects.len() as u32;
        let kept = if gpu_culled {
            self.draws.len() - self.forward_start
        } else {
            self.visible.iter().filter(|&&c| c < objects).count()
        };
        self.culled = tested_here.saturating_sub(kept) as u32;
        self.cpu_prepare_ms = started.elapsed().as_secs_f64() * 1e3;
        Ok(())
    }

    /// The lights' part of [`FramePrep::prepare`]: the shadow plan for a scene whose meshes lie
    /// in `bounds`, the GPU lights, and which lights reach each screen tile. No Vulkan and no
    /// GPU scene, so the property tests run it on random scenes.
    pub fn prepare_lights(&mut self, scene: &RenderScene, bounds: &Aabb, extent: vk::Extent2D) {
        let aspect = extent.width as f32 / extent.height.max(1) as f32;
        self.shadow_plan = plan_shadows(scene, aspect, bounds);
        self.report_dropped_shadows();
        let filter = scene.shadows.filter;
        self.lights.clear();
        self.lights.extend(
            scene.lights.iter().zip(&self.shadow_plan.light_slots).map(|(l, &slot)| gpu_light(l, slot, filter)),
        );
        let view_proj = scene.camera.view_projection(aspect);
        self.light_tiles.bin(&self.lights, &view_proj, extent, self.light_culling);
    }

    fn report_dropped_shadows(&mut self) {
        if self.shadow_plan.dropped > 0 && !self.shadows_dropped_reported {
            log::warn!(
                "{} shadowed light(s) beyond the limits ({} shadow-map layers, {} point-light cubes) are lit without shadows",
                self.shadow_plan.dropped,
                MAX_2D_LAYERS,
                MAX_POINT_SHADOWS
            );
            self.shadows_dropped_reported = true;
        }
    }

    /// The layered draws (candidates from `objects` on) of the visible objects (candidates
    /// below `objects`, one per object).
    fn add_visible_layered(&mut self, objects: usize) {
        if self.candidates.len() == objects {
            return;
        }
        let mut visible = vec![false; objects];
        for &c in &self.visible {
            visible[c as usize] = true;
        }
        let layered = (objects..self.candidates.len()).filter(|&c| visible[self.candidates[c].object as usize]);
        self.visible.extend(layered.map(|c| c as u32));
    }

    /// Every object as a draw (`candidates[i].object == i`) followed by the layered pass's draw
    /// of each object with extension layers, or with `blended_only` just the blended and
    /// layered ones (the GPU culls the rest), from the store's cached bucket assignment.
    fn build_candidates(&mut self, scene: &RenderScene, gpu: &GpuScene, blended_only: bool) -> VkResult<()> {
        self.candidates.clear();
        let draw = |index: usize, layered: bool| -> VkResult<Option<MeshDraw>> {
            let object = &scene.objects[index];
            let (material, _) = gpu.materials.get(object.material).ok_or_else(|| VkError::Unknown {
                kind: "material",
                id: format!("{} (named by object {index})", object.material.0),
            })?;
            // Blended and transmissive materials go to the forward pass; everything else to the
            // G-buffer, and those with extension layers to the layered pass as well.
            let pass = match layered {
                false => MeshPass::of(material),
                true if layered_also(material) => MeshPass::Layered,
                true => return Ok(None),
            };
            let pipeline = PipelineKey::of(pass, material);
            let (first_index, index_count) = object.index_range.unwrap_or((0, 0));
            Ok(Some(MeshDraw {
                object: index as u32,
                mesh: object.mesh,
                material: object.material,
                pipeline,
                mirrored: object.world.determinant() < 0.0,
                first_index,
                index_count,
            }))
        };
        let buckets = &gpu.objects.buckets;
        if blended_only {
            for &i in &buckets.blended {
                self.candidates.extend(draw(i as usize, false)?);
            }
        } else {
            for i in 0..scene.objects.len() {
                self.candidates.extend(draw(i, false)?);
            }
        }
        // The store lists the objects with layers (a scene without any pays nothing here).
        for &i in &buckets.layered {
            self.candidates.extend(draw(i as usize, true)?);
        }
        Ok(())
    }

    /// The visible candidates' draws in pipeline, material, mesh and depth order.
    fn sort_draws(&mut self, scene: &RenderScene) -> VkResult<()> {
        let view = scene.camera.view();
        self.keys.clear();
        self.keys.resize(self.candidates.len(), None);
        for &i in &self.visible {
            let draw = &self.candidates[i as usize];
            let ids = KeyIds {
                pass: draw.pipeline.pass as u32,
                pipeline: draw.pipeline.ordinal(),
                material: draw.material.0 as u32,
                mesh: draw.mesh.0 as u32,
            };
            let depth = -view.transform_point3(scene.objects[draw.object as usize].world.w_axis.truncate()).z;
            let key = if draw.pipeline.pass == MeshPass::Forward {
                SortKey::translucent(ids, depth)
            } else {
                SortKey::opaque(ids, depth)
            };
            let key = key.map_err(|e| VkError::Internal(format!("sorting draws: {e}")))?;
            self.keys[i as usize] = Some(key);
        }
        // Pipeline, then material, then mesh, then front to back: each state changes as rarely
        // as it can, and the list is re-sorted from last frame's order.
        self.draw_list.rebuild(&self.keys);
        self.draws.clear();
        self.draws.extend(self.draw_list.entries().iter().map(|e| self.candidates[e.draw as usize]));
        // The passes sort in their order, so the layered and forward draws are the list's tail.
        let start =
            |pass: MeshPass| self.draws.iter().position(|d| d.pipeline.pass >= pass).unwrap_or(self.draws.len());
        self.layered_start = start(MeshPass::Layered);
        self.forward_start = start(MeshPass::Forward);
        Ok(())
    }
}

fn gpu_light(light: &Light, (shadow_index, shadow_views): (f32, f32), filter: u32) -> GpuLight {
    let radiance = (light.color * light.intensity).extend(0.0);
    let direction = light.direction.normalize_or(-glam::Vec3::Z);
    let (kind, range, cone) = match light.kind {
        LightKind::Directional => (LIGHT_DIRECTIONAL, 0.0, Vec4::new(1.0, 1.0, shadow_index, shadow_views)),
        LightKind::Point { range } => (LIGHT_POINT, range, Vec4::new(1.0, 1.0, shadow_index, shadow_views)),
        LightKind::Spot { range, inner_angle, outer_angle } => {
            let outer = outer_angle.clamp(0.0, std::f32::consts::FRAC_PI_2);
            // max/min, not clamp: `outer` is NaN for a NaN angle, and clamp panics on NaN bounds.
            let inner = inner_angle.max(0.0).min(outer);
            (LIGHT_SPOT, range, Vec4::new(inner.cos(), outer.cos(), shadow_index, shadow_views))
        }
    };
    let shadow = gpu_shadow_params(light, filter);
    GpuLight {
        position_range: light.position.extend(range),
        direction_kind: direction.extend(kind),
        radiance,
        cone,
        shadow,
    }
}
