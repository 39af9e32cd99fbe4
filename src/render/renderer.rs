//! The renderer: owns the targets, the passes and the frames in flight, and records a frame as
//! the list of passes in DESIGN.md's order (those built so far).

use super::bloom::BloomPass;
use super::cpu_timeline::CpuTimeline;
use super::cull::{AabbSoa, Frustum};
use super::debug::{DebugFrame, DebugPass};
use super::draw_list::{DrawList, KeyIds, SortKey};
use super::forward::ForwardPass;
use super::frame::{frame_set_layout, FrameResources};
use super::gbuffer::{GBufferPass, MeshDraw, PassCounters};
use super::gpu_types::{
    FrameUniforms, GpuLight, ObjectData, FOG_EXPONENTIAL, FOG_EXPONENTIAL_SQUARED, FOG_LINEAR, FOG_NONE,
    LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_SPOT,
};
use super::hud::HudPass;
use super::ibl::{EnvironmentId, IblDesc, IblState, SkyBinding};
use super::light_tiles::LightTiles;
use super::lighting::LightingPass;
use super::materials::{Materials, TextureUpload};
use super::panel::{PanelFrame, PanelPass};
use super::pass::PassContext;
use super::pipelines::{MeshPass, MeshPipelines, PipelineKey};
use super::post_chain::{PostChain, Source};
use super::present::{record_present, PresentTarget};
use super::present_draw::{DrawTarget, PresentDrawPass};
use super::probe::{ProbeReadback, ProbeSample};
use super::readback::{read_target, Pixels};
use super::recovery::{injected, recover, FaultPoint};
use super::scene_input::CubeMapId;
use super::scene_input::{LightKind, Material, MaterialId, MeshId, RenderScene, TextureId};
use super::shadow::maps::ShadowMaps;
use super::shadow::plan::{plan_shadows, ShadowPlan, MAX_2D_LAYERS, MAX_POINT_SHADOWS};
use super::shadow::ShadowPass;
use super::split::{SplitCompose, SplitStep};
use super::ssao::SsaoPass;
use super::targets::Targets;
use super::tonemap::{TonemapPass, TonemapStage};
use crate::assets::upload::GpuMesh;
use crate::assets::SamplerDesc;
use crate::assets::{Aabb, MeshData};
use crate::scene::{Fog, FogMode, PostEffect, TonemapOperator};
use crate::vk::descriptor::{DescriptorPool, DescriptorSetLayout};
use crate::vk::error::Context as _;
use crate::vk::pipeline::Pipeline;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::query::SpanTiming;
use crate::vk::shader::Spirv;
use crate::vk::upload::upload_image;
use crate::vk::{Device, VkError, VkResult};
use crate::vk::{Image, ImageDesc};
use ash::vk;
use glam::{UVec4, Vec4};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

#[derive(Clone, Debug)]
pub struct RendererDesc {
    pub extent: vk::Extent2D,
    /// 2 for the viewer; headless rendering waits for each frame, so 1 is enough there.
    pub frames_in_flight: usize,
    /// Where the `VkPipelineCache` is kept between runs; `None` keeps it in memory.
    pub pipeline_cache: Option<PathBuf>,
}

impl RendererDesc {
    pub fn headless(width: u32, height: u32) -> RendererDesc {
        RendererDesc { extent: vk::Extent2D { width, height }, frames_in_flight: 1, pipeline_cache: None }
    }
}

/// What one finished frame cost and did.
#[derive(Clone, Debug, Default)]
pub struct FrameReport {
    /// GPU time per pass, in the order recorded (children follow their parent).
    pub passes: Vec<SpanTiming>,
    /// CPU time spent preparing, recording and submitting, milliseconds.
    pub cpu_record_ms: f64,
    /// CPU time of the part of that spent culling and sorting, milliseconds.
    pub cpu_prepare_ms: f64,
    pub gbuffer: PassCounters,
    /// Pipelines created so far (a static scene stops creating them after its first frame).
    pub pipelines_created: u64,
    /// Shadow caster draws, over every shadow view.
    pub shadow_draws: u32,
    /// This frame's CPU steps, from the start of `submit` to reading its timings (`None` when
    /// the frame was already reported once).
    pub cpu: Option<CpuTimeline>,
}

impl FrameReport {
    /// The GPU milliseconds of the span named `name` (full path), if it was timed.
    pub fn gpu_ms(&self, name: &str) -> Option<f64> {
        self.passes.iter().find(|p| p.name == name).map(|p| p.ms)
    }
}

/// Teardown: fields drop in declaration order, every owner retiring its handles to the device,
/// which destroys them when it is dropped last.
pub struct Renderer {
    frames: Vec<FrameResources>,
    next_frame: usize,
    shadow: ShadowPass,
    gbuffer: GBufferPass,
    ssao: SsaoPass,
    lighting: LightingPass,
    forward: ForwardPass,
    tonemap: TonemapPass,
    bloom: BloomPass,
    post_chain: PostChain,
    debug: DebugPass,
    hud: HudPass,
    /// Presents by drawing where the swapchain does not allow a blit.
    present_draw: PresentDrawPass,
    /// Text the HUD pass draws over the output (`None`: no HUD).
    hud_text: Option<String>,
    /// The workbench panel (egui), drawn after the HUD; `panel_frame` is `None` while hidden.
    panel: PanelPass,
    panel_frame: Option<PanelFrame>,
    /// The pixel probe: which pixel to read back each frame (`None`: no probe pass).
    probe: ProbeReadback,
    probe_pixel: Option<(u32, u32)>,
    /// The workbench's A/B split: what the next frame keeps or composes.
    split: SplitCompose,
    split_step: SplitStep,
    pipelines: MeshPipelines,
    cube_maps: Vec<Image>,
    /// What the composite pass's sky binding points at.
    bound_skybox: Option<SkyBinding>,
    /// HDR environments precomputed for image-based lighting.
    ibl: IblState,
    /// Whether the targets hold a half-resolution raw AO image.
    ao_half_res: bool,
    materials: Materials,
    meshes: Vec<GpuMesh>,
    pub targets: Targets,
    shadow_maps: ShadowMaps,
    shadow_plan: ShadowPlan,
    shadows_dropped_reported: bool,
    _frame_descriptors: DescriptorPool,
    _frame_layout: DescriptorSetLayout,
    /// The slot `begin_frame` reserved for the next submit.
    reserved: Option<usize>,
    /// Scratch lists reused every frame (no per-frame allocation once warm).
    boxes: AabbSoa,
    visible: Vec<u32>,
    keys: Vec<Option<SortKey>>,
    candidates: Vec<MeshDraw>,
    draw_list: DrawList,
    draws: Vec<MeshDraw>,
    /// Where the forward pass's (blended, back-to-front) draws begin in `draws`.
    forward_start: usize,
    culling: bool,
    culled: u32,
    shadow_draws: u32,
    cpu_prepare_ms: f64,
    lights: Vec<GpuLight>,
    /// Which lights reach each screen tile, binned every frame in `prepare`.
    light_tiles: LightTiles,
    /// Whether `light_tiles` culls (off: every tile lists every light, for comparisons).
    light_culling: bool,
    objects: Vec<ObjectData>,
    counters: PassCounters,
    /// Timings of the most recently completed frame.
    last_report: FrameReport,
    last_cpu_ms: f64,
    /// The CPU steps of the frame in flight in each slot, until `finish` reports them.
    cpu_timelines: Vec<Option<CpuTimeline>>,
    /// Where the next frame fails, when a test asked for it (`inject_fault`).
    fault: Option<FaultPoint>,
    device: Arc<Device>,
}

impl Renderer {
    pub fn new(device: &Arc<Device>, desc: &RendererDesc) -> VkResult<Renderer> {
        let frame_layout = frame_set_layout(device)?;
        let n = desc.frames_in_flight.max(1);
        let frame_descriptors = DescriptorPool::new(
            device,
            "frames",
            n as u32,
            &[(vk::DescriptorType::UNIFORM_BUFFER, n as u32), (vk::DescriptorType::STORAGE_BUFFER, 4 * n as u32)],
        )?;
        let frames = (0..n)
            .map(|i| FrameResources::new(device, i, &frame_layout, &frame_descriptors))
            .collect::<VkResult<Vec<_>>>()?;
        let targets = Targets::new(device, desc.extent, false)?;
        if !device.features.image_cube_array {
            return Err(VkError::Other(format!(
                "{} lacks imageCubeArray, which point-light shadows need",
                device.info.name
            )));
        }
        let shadow_maps = ShadowMaps::new(device, 16, 1, 1)?;
        let materials = Materials::new(device)?;
        let cache = PipelineCache::new(device, desc.pipeline_cache.as_deref())?;
        let ibl = IblState::new(device)?;
        let mut lighting = LightingPass::new(device, &frame_layout, &targets, &shadow_maps)?;
        let (views, sampler) = ibl.placeholder_views();
        lighting.set_ibl(device, views, sampler);
        let mut forward = ForwardPass::new(device, &frame_layout, &materials.set_layout, &shadow_maps)?;
        forward.set_ibl(device, views, sampler);
        Ok(Renderer {
            frames,
            next_frame: 0,
            shadow: ShadowPass::new(device, &frame_layout)?,
            gbuffer: GBufferPass::new(device, &frame_layout, &materials.set_layout)?,
            ssao: SsaoPass::new(device, &frame_layout, &targets)?,
            lighting,
            forward,
            tonemap: TonemapPass::new(device, &frame_layout, &targets)?,
            bloom: BloomPass::new(device)?,
            post_chain: PostChain::new(device, &frame_layout, &targets)?,
            debug: DebugPass::new(device, &frame_layout, n)?,
            hud: HudPass::new(device, n)?,
            present_draw: PresentDrawPass::new(device, &targets)?,
            hud_text: None,
            panel: PanelPass::new(device, n)?,
            panel_frame: None,
            probe: ProbeReadback::new(device, n)?,
            probe_pixel: None,
            split: SplitCompose::default(),
            split_step: SplitStep::Off,
            pipelines: MeshPipelines::new(device, cache),
            cube_maps: Vec::new(),
            bound_skybox: None,
            ibl,
            ao_half_res: false,
            materials,
            meshes: Vec::new(),
            targets,
            shadow_maps,
            shadow_plan: ShadowPlan::default(),
            shadows_dropped_reported: false,
            _frame_descriptors: frame_descriptors,
            _frame_layout: frame_layout,
            reserved: None,
            boxes: AabbSoa::default(),
            visible: Vec::new(),
            keys: Vec::new(),
            candidates: Vec::new(),
            draw_list: DrawList::new(),
            draws: Vec::new(),
            forward_start: 0,
            culling: true,
            culled: 0,
            shadow_draws: 0,
            cpu_prepare_ms: 0.0,
            lights: Vec::new(),
            light_tiles: LightTiles::default(),
            light_culling: true,
            objects: Vec::new(),
            counters: PassCounters::default(),
            last_report: FrameReport::default(),
            last_cpu_ms: 0.0,
            cpu_timelines: vec![None; n],
            fault: None,
            device: device.clone(),
        })
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.targets.extent
    }

    /// Uploads `mesh` and returns the id draws refer to it by.
    pub fn add_mesh(&mut self, mesh: &MeshData) -> VkResult<MeshId> {
        self.meshes.push(GpuMesh::upload(&self.device, mesh)?);
        self.debug.add_mesh(mesh)?;
        Ok(MeshId(self.meshes.len() - 1))
    }

    pub fn mesh(&self, id: MeshId) -> Option<&GpuMesh> {
        self.meshes.get(id.0)
    }

    pub fn add_texture(&mut self, texture: &TextureUpload) -> VkResult<TextureId> {
        self.materials.add_texture(texture)
    }

    /// Uploads a texture that materials sample through `sampler` (glTF wrap and filter modes);
    /// with `gpu_mips`, `texture` is level 0 only and the mip chain is built on the GPU.
    pub fn add_texture_sampled(
        &mut self,
        texture: &TextureUpload,
        sampler: &SamplerDesc,
        gpu_mips: bool,
    ) -> VkResult<TextureId> {
        self.materials.add_texture_sampled(texture, sampler, gpu_mips)
    }

    /// Uploads a six-face cube map (each level holds the faces +X, -X, +Y, -Y, +Z, -Z back to
    /// back) for use as a skybox.
    pub fn add_cube_map(&mut self, texture: &TextureUpload) -> VkResult<CubeMapId> {
        let format = if texture.srgb { vk::Format::R8G8B8A8_SRGB } else { vk::Format::R8G8B8A8_UNORM };
        let extent = vk::Extent2D { width: texture.width, height: texture.height };
        let mut desc = ImageDesc::new_2d(texture.name, extent, format, vk::ImageUsageFlags::SAMPLED);
        desc.mip_levels = texture.levels.len() as u32;
        desc.layers = 6;
        desc.cube = true;
        let mut levels = Vec::new();
        for (i, level) in texture.levels.iter().enumerate() {
            let face = ((texture.width >> i).max(1) * (texture.height >> i).max(1) * 4) as usize;
            if level.len() != face * 6 {
                return Err(VkError::Other(format!(
                    "{}: mip {i} holds {} bytes, not six faces of {face}",
                    texture.name,
                    level.len()
                )));
            }
            levels.push(level.chunks_exact(face).collect::<Vec<_>>());
        }
        self.cube_maps.push(upload_image(&self.device, &desc, &levels)?);
        Ok(CubeMapId(self.cube_maps.len() - 1))
    }

    /// Precomputes an HDR environment for image-based lighting (GPU compute, waited for; its
    /// timings are one-off reports, [`IblState::one_off_reports`]).
    pub fn add_environment(
        &mut self,
        image: &crate::assets::environment::EnvironmentImage,
        desc: &IblDesc,
    ) -> VkResult<EnvironmentId> {
        self.ibl.add(image, desc)
    }

    /// The precomputed environments (read back, one-off timings).
    pub fn ibl(&self) -> &IblState {
        &self.ibl
    }

    /// Makes a material's descriptor set (once, at load: a steady frame writes none).
    pub fn add_material(&mut self, name: &str, material: &Material) -> VkResult<MaterialId> {
        self.materials.add_material(name, material)
    }

    /// Shader hot reload: makes each shader stand for its new SPIR-V and rebuilds the pipelines
    /// that run any of them, and only those; returns their names. Frames in flight finish with
    /// the old pipelines (retired, not destroyed). If a rebuild fails, the shaders go back to
    /// the code they ran before and the error is returned.
    pub fn replace_shaders(&mut self, shaders: &[(Spirv, Vec<u32>)]) -> VkResult<Vec<String>> {
        let names: Vec<&str> = shaders.iter().map(|(s, _)| s.name).collect();
        let library = &self.device.shaders;
        let previous: Vec<_> = shaders.iter().map(|(s, words)| library.replace(s, words)).collect();
        let mut rebuilt = Vec::new();
        let mut result = Ok(());
        for pipeline in self.all_pipelines().into_iter().filter(|p| p.uses_any(&names)) {
            result = pipeline.rebuild();
            if result.is_err() {
                break;
            }
            rebuilt.push(pipeline.name().to_string());
        }
        if let Err(e) = result {
            for ((spirv, _), before) in shaders.iter().zip(previous) {
                self.device.shaders.restore(spirv, before);
            }
            // Best effort back to one version everywhere; the first error is the one to report.
            for pipeline in self.all_pipelines().into_iter().filter(|p| p.uses_any(&names)) {
                let _ = pipeline.rebuild();
            }
            return Err(e);
        }
        Ok(rebuilt)
    }

    fn all_pipelines(&mut self) -> Vec<&mut Pipeline> {
        let mut all: Vec<&mut Pipeline> = self.pipelines.all().collect();
        all.extend(self.shadow.pipelines());
        all.extend(self.ssao.pipelines());
        all.extend(self.lighting.pipelines());
        all.extend(self.tonemap.pipelines());
        all.extend(self.bloom.pipelines());
        all.extend(self.post_chain.pipelines());
        all.extend(self.debug.pipelines());
        all.extend(self.hud.pipelines());
        all.extend(self.panel.pipelines());
        all.extend(self.present_draw.pipelines());
        all
    }

    /// Recreates every screen-sized target at `extent`, together, and repoints the passes.
    pub fn resize(&mut self, extent: vk::Extent2D) -> VkResult<()> {
        if extent == self.targets.extent {
            return Ok(());
        }
        self.recreate_targets(extent, self.ao_half_res)
    }

    fn recreate_targets(&mut self, extent: vk::Extent2D, ao_half_res: bool) -> VkResult<()> {
        self.device.wait_idle()?;
        self.targets = Targets::new(&self.device, extent, ao_half_res)?;
        self.ao_half_res = ao_half_res;
        self.ssao.resize(&self.device, &self.targets);
        self.lighting.resize(&self.device, &self.targets);
        self.tonemap.resize(&self.device, &self.targets);
        self.bloom.resize();
        self.post_chain.resize(&self.device, &self.targets)?;
        self.present_draw.resize(&self.targets);
        Ok(())
    }

    /// Renders one frame and waits for it: the headless path (PNG output, tests, profiling).
    pub fn render_and_wait(&mut self, scene: &RenderScene) -> VkResult<FrameReport> {
        let slot = self.submit(scene, None)?;
        self.finish(slot)?;
        Ok(self.last_report.clone())
    }

    /// Waits until the next frame slot is free, frees what it retired and keeps its timings.
    /// Returns the semaphore to acquire the swapchain image for this frame with.
    pub fn begin_frame(&mut self) -> VkResult<vk::Semaphore> {
        let slot = match self.reserved {
            Some(slot) => slot,
            None => {
                let slot = self.next_frame;
                self.next_frame = (self.next_frame + 1) % self.frames.len();
                self.finish(slot)?;
                self.reserved = Some(slot);
                slot
            }
        };
        Ok(self.frames[slot].image_available.raw)
    }

    /// Renders a frame into `present` (acquired with [`Renderer::begin_frame`]'s semaphore)
    /// without waiting for it; the timings arrive with a later frame ([`Renderer::last_report`]).
    pub fn render_and_present(&mut self, scene: &RenderScene, present: PresentTarget) -> VkResult<()> {
        self.submit(scene, Some(present)).map(|_| ())
    }

    /// Timings of the most recently completed frame.
    pub fn last_report(&self) -> &FrameReport {
        &self.last_report
    }

    /// Fills the scratch lists for `scene`: GPU lights, per-object data, and the draws that
    /// survive frustum culling, sorted (reusing last frame's order, which is nearly right).
    fn prepare(&mut self, scene: &RenderScene) -> VkResult<()> {
        let started = Instant::now();
        self.objects.clear();
        self.objects.extend(scene.objects.iter().map(|o| ObjectData::new(o.world)));

        self.boxes.clear();
        for object in &scene.objects {
            let bounds = self.meshes.get(object.mesh.0).map_or(Aabb::EMPTY, |m| m.aabb);
            self.boxes.push(&bounds.transformed(&object.world));
        }
        self.visible.clear();
        if self.culling {
            let aspect = self.targets.extent.width as f32 / self.targets.extent.height.max(1) as f32;
            // The camera's frustum, or the one the debug view froze.
            let view_proj = scene.debug.culling_view_projection(&scene.camera, aspect);
            Frustum::from_view_projection(&view_proj).visible_indices(&self.boxes, &mut self.visible);
        } else {
            self.visible.extend(0..scene.objects.len() as u32);
        }

        let aspect = self.targets.extent.width as f32 / self.targets.extent.height.max(1) as f32;
        let bounds = (0..self.boxes.len()).filter_map(|i| self.boxes.get(i)).fold(Aabb::EMPTY, |b, a| b.union(&a));
        self.shadow_plan = plan_shadows(scene, aspect, &bounds);
        if self.shadow_plan.dropped > 0 && !self.shadows_dropped_reported {
            log::warn!(
                "{} shadowed light(s) beyond the limits ({} shadow-map layers, {} point-light cubes) are lit without shadows",
                self.shadow_plan.dropped,
                MAX_2D_LAYERS,
                MAX_POINT_SHADOWS
            );
            self.shadows_dropped_reported = true;
        }
        let filter = scene.shadows.filter;
        self.lights.clear();
        self.lights.extend(
            scene.lights.iter().zip(&self.shadow_plan.light_slots).map(|(l, &slot)| gpu_light(l, slot, filter)),
        );
        let extent = self.targets.extent;
        let view_proj = scene.camera.view_projection(extent.width as f32 / extent.height.max(1) as f32);
        self.light_tiles.bin(&self.lights, &view_proj, extent, self.light_culling);

        let view = scene.camera.view();
        self.keys.clear();
        self.keys.resize(scene.objects.len(), None);
        self.candidates.clear();
        for (index, object) in scene.objects.iter().enumerate() {
            let (material, _) = self.materials.get(object.material).ok_or_else(|| {
                VkError::Other(format!("object {index} names material {} that was never added", object.material.0))
            })?;
            // Blended materials go to the forward pass; everything else to the G-buffer.
            let pass = if material.blend { MeshPass::Forward } else { MeshPass::GBuffer };
            let pipeline =
                PipelineKey { pass, shader: material.shader, cull: material.cull, wireframe: material.wireframe };
            let (first_index, index_count) = object.index_range.unwrap_or((0, 0));
            self.candidates.push(MeshDraw {
                object: index as u32,
                mesh: object.mesh,
                material: object.material,
                pipeline,
                mirrored: object.world.determinant() < 0.0,
                first_index,
                index_count,
            });
        }
        for &i in &self.visible {
            let draw = &self.candidates[i as usize];
            let ids = KeyIds {
                pass: draw.pipeline.pass as u32,
                pipeline: draw.pipeline.ordinal(),
                material: draw.material.0 as u32,
                mesh: draw.mesh.0 as u32,
            };
            let depth = -view.transform_point3(scene.objects[i as usize].world.w_axis.truncate()).z;
            let key = if draw.pipeline.pass == MeshPass::Forward {
                SortKey::translucent(ids, depth)
            } else {
                SortKey::opaque(ids, depth)
            };
            let key = key.map_err(|e| VkError::Other(format!("sorting draws: {e}")))?;
            self.keys[i as usize] = Some(key);
        }
        // Pipeline, then material, then mesh, then front to back: each state changes as rarely
        // as it can, and the list is re-sorted from last frame's order.
        self.draw_list.rebuild(&self.keys);
        self.draws.clear();
        self.draws.extend(self.draw_list.entries().iter().map(|e| self.candidates[e.draw as usize]));
        // The forward pass sorts after the G-buffer's, so its draws are the list's tail.
        self.forward_start =
            self.draws.iter().position(|d| d.pipeline.pass == MeshPass::Forward).unwrap_or(self.draws.len());
        self.culled = (scene.objects.len() - self.visible.len()) as u32;
        self.cpu_prepare_ms = started.elapsed().as_secs_f64() * 1e3;
        Ok(())
    }

    /// Text to draw over every frame's output (the viewer's HUD and help), or `None`.
    pub fn set_hud(&mut self, text: Option<String>) {
        self.hud_text = text;
    }

    /// The workbench panel to draw over the next frame (`None`: hidden, no pass recorded). A
    /// frame that was set but never drawn passes its texture changes on to this one.
    pub fn set_panel(&mut self, frame: Option<PanelFrame>) {
        match (self.panel_frame.take(), frame) {
            (Some(mut old), Some(new)) => {
                old.textures.append(new.textures);
                self.panel_frame = Some(PanelFrame { textures: old.textures, ..new });
            }
            // Hidden now: nothing is drawn, but texture changes egui already sent must still land.
            (Some(old), None) if !old.textures.is_empty() => {
                self.panel_frame = Some(PanelFrame { primitives: Vec::new(), ..old });
            }
            (_, new) => self.panel_frame = new,
        }
    }

    /// Reads back `pixel` of every target from each frame (`None`: off); the values arrive a
    /// frame later in [`Renderer::probe_sample`].
    pub fn set_probe(&mut self, pixel: Option<(u32, u32)>) {
        self.probe_pixel = pixel;
    }

    /// A/B split, side B: renders `scene` without presenting (no HUD, panel or probe) and keeps
    /// its output; the next frame composes it right of the column [`Renderer::set_split`] gives.
    pub fn render_split_side(&mut self, scene: &RenderScene) -> VkResult<()> {
        let overlays = (self.hud_text.take(), self.panel_frame.take(), self.probe_pixel.take());
        self.split_step = SplitStep::Keep;
        let result = self.submit(scene, None).map(|_| ());
        (self.hud_text, self.panel_frame, self.probe_pixel) = overlays;
        self.split_step = SplitStep::Off;
        result
    }

    /// A/B split, side A: the next frame shows the kept side B from column `x` rightwards
    /// (`None`: no split).
    pub fn set_split(&mut self, x: Option<u32>) {
        self.split_step = x.map_or(SplitStep::Off, SplitStep::ComposeFrom);
    }

    /// The latest probe readback.
    pub fn probe_sample(&self) -> Option<ProbeSample> {
        self.probe.latest()
    }

    /// Light culling by screen tile on (the default) or off (every pixel loops over every light;
    /// the image is the same, only slower: for comparisons).
    pub fn set_light_culling(&mut self, on: bool) {
        self.light_culling = on;
    }

    /// Bloom's firefly filter (Karis' average) on (the default) or off, for comparisons.
    pub fn set_bloom_firefly_filter(&mut self, on: bool) {
        self.bloom.set_firefly_filter(on);
    }

    /// The light tiles of the last frame prepared: which lights each screen tile loops over.
    pub fn light_tiles(&self) -> &LightTiles {
        &self.light_tiles
    }

    /// Frustum culling on (the default) or off, for comparison (`--no-culling`).
    pub fn set_culling(&mut self, on: bool) {
        self.culling = on;
    }

    /// Makes the next frame fail at `point` (once), for tests of what a failed frame leaves
    /// behind: the frame after it must complete, with no hang and no validation error.
    #[doc(hidden)]
    pub fn inject_fault(&mut self, point: FaultPoint) {
        self.fault = Some(point);
    }

    /// Fails here if a test asked for a fault at `point`.
    fn fault_at(&mut self, point: FaultPoint) -> VkResult<()> {
        match self.fault {
            Some(p) if p == point => {
                self.fault = None;
                Err(injected(point))
            }
            _ => Ok(()),
        }
    }

    /// Records and submits a frame; returns its slot. A frame that fails after reserving its
    /// slot is recovered (see `recovery.rs`) before the error is returned, so the next frame
    /// neither hangs on the slot's fence nor starts from layouts the GPU never reached.
    fn submit(&mut self, scene: &RenderScene, present: Option<PresentTarget>) -> VkResult<usize> {
        let started = Instant::now();
        let mut cpu = CpuTimeline::start();
        self.begin_frame()?;
        cpu.lap("begin");
        let slot = self.reserved.take().ok_or_else(|| VkError::Other("no frame slot reserved".into()))?;
        let number = self.device.begin_frame();
        match self.record_and_submit(slot, number, scene, present, started, cpu) {
            Ok(()) => Ok(slot),
            Err(e) => {
                self.targets.forget_contents();
                self.shadow_maps.forget_contents();
                self.post_chain.forget_contents();
                self.hud.forget_contents();
                recover(&self.device, &mut self.frames[slot], present, number);
                Err(e)
            }
        }
    }

    fn record_and_submit(
        &mut self,
        slot: usize,
        number: u64,
        scene: &RenderScene,
        present: Option<PresentTarget>,
        started: Instant,
        mut cpu: CpuTimeline,
    ) -> VkResult<()> {
        self.fault_at(FaultPoint::Prepare)?;
        self.prepare(scene)?;
        cpu.lap("prepare");
        self.fault_at(FaultPoint::Resources)?;
        let (size, layers, cubes) =
            (scene.shadows.map_size.max(16), self.shadow_plan.layers_2d, self.shadow_plan.cubes);
        if !self.shadow_maps.fits(size, layers, cubes) {
            // Rare (a scene change): new maps, and the lighting set rewritten while idle.
            self.device.wait_idle()?;
            self.shadow_maps = ShadowMaps::new(
                &self.device,
                size,
                layers.max(self.shadow_maps.layers_2d),
                cubes.max(self.shadow_maps.cubes),
            )?;
            self.lighting.set_shadow_maps(&self.device, &self.shadow_maps);
            self.forward.set_shadow_maps(&self.device, &self.shadow_maps);
        }
        let half_res = scene.ssao.is_some_and(|s| s.half_res);
        if half_res != self.ao_half_res {
            self.recreate_targets(self.targets.extent, half_res)?;
        }
        let sky = IblState::sky(scene.environment.as_ref(), scene.skybox);
        if sky != self.bound_skybox {
            // Rare (a scene change): the composite set is rewritten while nothing uses it.
            self.device.wait_idle()?;
            let view = match sky {
                Some(SkyBinding::Cube(CubeMapId(i))) => {
                    Some(self.cube_maps.get(i).ok_or_else(|| VkError::Other(format!("no cube map {i}")))?.view)
                }
                Some(SkyBinding::Environment(id, background)) => self.ibl.background_view(id, background)?,
                None => None,
            };
            self.tonemap.set_skybox(&self.device, view);
            self.bound_skybox = sky;
        }
        self.ibl.bind(&mut self.lighting, &mut self.forward, scene.environment.as_ref())?;
        let device = self.device.clone();
        let mut uniforms = frame_uniforms(scene, self.targets.extent, self.lights.len(), self.objects.len());
        uniforms.post.y = u32::from(self.bound_skybox.is_some());
        uniforms.ambient.w = self.ibl.max_lod(scene.environment.as_ref());
        uniforms.counts.z = self.light_tiles.tiles_x;
        self.fault_at(FaultPoint::Upload)?;
        let fault = self.fault.take();
        let frame = &mut self.frames[slot];
        // SAFETY: the slot's fence has signalled, so its command buffer is no longer in use.
        unsafe { device.raw.reset_command_pool(frame.pool.raw, vk::CommandPoolResetFlags::empty()) }
            .call("vkResetCommandPool")?;
        frame.upload(
            &device,
            &uniforms,
            &self.lights,
            &self.objects,
            &self.shadow_plan.views,
            &self.light_tiles.words,
        )?;
        cpu.lap("upload");

        let cmd = frame.cmd;
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the slot's pool was just reset, so `cmd` is in the initial state.
        unsafe { device.raw.begin_command_buffer(cmd, &begin) }.call("vkBeginCommandBuffer")?;
        if let Some(t) = frame.timestamps.as_mut() {
            t.reset(cmd);
        }
        let set = frame.set;
        let Renderer {
            targets,
            shadow,
            shadow_maps,
            shadow_plan,
            boxes,
            gbuffer,
            ssao,
            lighting,
            lights,
            forward,
            tonemap,
            bloom,
            post_chain,
            debug,
            hud,
            hud_text,
            panel,
            panel_frame,
            probe,
            probe_pixel,
            split,
            split_step,
            present_draw,
            meshes,
            materials,
            pipelines,
            draws,
            forward_start,
            ..
        } = self;
        let (opaque_draws, blended_draws) = draws.split_at(*forward_start);
        let mut ctx = PassContext::new(&device, cmd, frame.timestamps.as_mut());
        ctx.fail_in_pass(fault);
        // The frame, pass by pass, in DESIGN.md's order.
        let shadow_draws =
            ctx.record_pass("shadow", |ctx| shadow.record(ctx, shadow_plan, shadow_maps, set, scene, boxes, meshes))?;
        let counters = ctx.record_pass("gbuffer", |ctx| {
            gbuffer.record(ctx, targets, set, opaque_draws, meshes, materials, pipelines)
        })?;
        match &scene.ssao {
            Some(settings) => ctx.record_pass("ssao", |ctx| ssao.record(ctx, targets, set, settings))?,
            None => lighting.record_neutral_ao(&ctx, targets),
        }
        ctx.record_pass("lighting", |ctx| lighting.record(ctx, targets, set, lights))?;
        if !blended_draws.is_empty() {
            ctx.record_pass("forward", |ctx| {
                forward.record(ctx, targets, set, blended_draws, meshes, materials, pipelines)
            })?;
        }
        let effects: Vec<&PostEffect> = scene.post.iter().filter(|e| PostChain::supports(e)).collect();
        tonemap.select(&device, scene)?;
        ctx.record_pass("post", |ctx| {
            let extent = targets.extent;
            // With bloom in the list: sky and fog into HDR, bloom, its result back in `hdr`.
            let stage: TonemapStage = bloom.record(ctx, &scene.post, tonemap, targets, set)?;
            ctx.record_pass("tonemap", |ctx| {
                let Targets { hdr, depth, ldr_a, output, .. } = &mut *targets;
                let into = if effects.is_empty() { output } else { ldr_a };
                tonemap.record(ctx, hdr, depth, into, set, extent, stage);
                Ok(())
            })?;
            for (i, effect) in effects.iter().enumerate() {
                let source = if i % 2 == 0 { Source::A } else { Source::B };
                ctx.record_pass(PostChain::effect_name(effect), |ctx| {
                    post_chain.record(ctx, targets, set, effect, source, i + 1 == effects.len())
                })?;
            }
            Ok(())
        })?;
        // Debug views and overlays (issue 8), over the finished image; off unless asked for.
        if scene.debug.is_active() {
            let frame =
                DebugFrame { slot, scene, frame_set: set, targets, draws, meshes, boxes, shadow_plan, shadow_maps };
            ctx.record_pass("debug", |ctx| debug.record(ctx, frame))?;
        }
        if *split_step != SplitStep::Off {
            ctx.record_pass("split", |ctx| split.record(ctx, &device, *split_step, &mut targets.output))?;
        }
        if let Some(pixel) = *probe_pixel {
            ctx.record_pass("probe", |ctx| Ok(probe.record(ctx, slot, pixel, number, targets)))?;
        }
        if let Some(text) = hud_text.as_deref() {
            let extent = targets.extent;
            ctx.record_pass("hud", |ctx| hud.record(ctx, slot, text, &mut targets.output, extent))?;
        }
        if let Some(ui) = panel_frame.take() {
            ctx.record_pass("panel", |ctx| panel.record(ctx, slot, &ui, &mut targets.output))?;
        }
        if let Some(present) = &present {
            ctx.record_pass("present", |ctx| record_present(ctx, targets, present, present_draw))?;
        }
        let fault = ctx.unused_fault();
        drop(ctx);
        self.fault = fault;
        self.counters = PassCounters { culled: self.culled, ..counters };
        self.shadow_draws = shadow_draws;

        // SAFETY: `cmd` is recording and every pass's rendering has ended.
        unsafe { device.raw.end_command_buffer(cmd) }.call("vkEndCommandBuffer")?;
        cpu.lap("record");
        if self.fault.take() == Some(FaultPoint::Submit) {
            return Err(injected(FaultPoint::Submit));
        }
        frame.submit(&device, present.as_ref())?;
        frame.submitted = number;
        cpu.lap("submit");
        self.cpu_timelines[slot] = Some(cpu);
        self.last_cpu_ms = started.elapsed().as_secs_f64() * 1e3;
        Ok(())
    }

    /// Waits for the last submission from `slot` (if any), frees what it retired and reads its
    /// timings into `last_report`.
    fn finish(&mut self, slot: usize) -> VkResult<()> {
        let waited = Instant::now();
        let frame = &self.frames[slot];
        frame.fence.wait()?;
        if frame.submitted == 0 {
            return Ok(());
        }
        let mut cpu = self.cpu_timelines[slot].take();
        if let Some(cpu) = cpu.as_mut() {
            cpu.span_since("wait", waited);
        }
        self.device.collect_garbage(frame.submitted);
        self.probe.collect(slot)?;
        let passes = match &frame.timestamps {
            Some(t) => t.read()?,
            None => Vec::new(),
        };
        if let Some(cpu) = cpu.as_mut() {
            cpu.lap("timings");
        }
        self.last_report = FrameReport {
            passes,
            cpu_record_ms: self.last_cpu_ms,
            cpu_prepare_ms: self.cpu_prepare_ms,
            gbuffer: self.counters,
            pipelines_created: self.pipelines.created,
            shadow_draws: self.shadow_draws,
            cpu,
        };
        Ok(())
    }

    /// Draws the last frame's output into `to` as the present fallback does, and waits: for
    /// tests of that path on an image of any format, without a swapchain.
    #[doc(hidden)]
    pub fn draw_output_into(&mut self, to: &DrawTarget) -> VkResult<()> {
        let device = self.device.clone();
        let (targets, pass) = (&mut self.targets, &mut self.present_draw);
        crate::vk::command::submit_and_wait(&device, "present draw", |cmd| {
            pass.record(&PassContext::new(&device, cmd, None), targets, to)
        })
    }

    /// The shadow views of the last frame (cascades, spot lights, cube faces).
    pub fn shadow_plan(&self) -> &ShadowPlan {
        &self.shadow_plan
    }

    /// Reads back one layer of the 2D shadow-map array (cascades and spot lights).
    pub fn read_shadow_layer(&mut self, layer: u32) -> VkResult<Pixels> {
        let device = self.device.clone();
        let maps = &mut self.shadow_maps;
        super::readback::read_image_layer(&device, &maps.maps_2d, &mut maps.access_2d, layer)
    }

    /// Reads back a target by name (see [`super::targets::TARGET_NAMES`]).
    pub fn read_target(&mut self, name: &str) -> VkResult<Pixels> {
        let device = self.device.clone();
        let target =
            self.targets.get_mut(name).ok_or_else(|| VkError::Other(format!("no render target named {name:?}")))?;
        read_target(&device, target)
    }
}

fn gpu_light(light: &super::scene_input::Light, (shadow_index, shadow_views): (f32, f32), filter: u32) -> GpuLight {
    let radiance = (light.color * light.intensity).extend(0.0);
    let direction = light.direction.normalize_or(-glam::Vec3::Z);
    let (kind, range, cone) = match light.kind {
        LightKind::Directional => (LIGHT_DIRECTIONAL, 0.0, Vec4::new(1.0, 1.0, shadow_index, shadow_views)),
        LightKind::Point { range } => (LIGHT_POINT, range, Vec4::new(1.0, 1.0, shadow_index, shadow_views)),
        LightKind::Spot { range, inner_angle, outer_angle } => {
            let outer = outer_angle.clamp(0.0, std::f32::consts::FRAC_PI_2);
            let inner = inner_angle.clamp(0.0, outer);
            (LIGHT_SPOT, range, Vec4::new(inner.cos(), outer.cos(), shadow_index, shadow_views))
        }
    };
    let shadow = super::shadow::gpu_shadow_params(light, filter);
    GpuLight {
        position_range: light.position.extend(range),
        direction_kind: direction.extend(kind),
        radiance,
        cone,
        shadow,
    }
}

pub(super) fn tonemap_operator(op: TonemapOperator) -> u32 {
    match op {
        TonemapOperator::None => 0,
        TonemapOperator::Reinhard => 1,
        TonemapOperator::Aces => 2,
        TonemapOperator::Agx => 3,
        TonemapOperator::Uncharted2 => 4,
        TonemapOperator::KhronosNeutral => 5,
        TonemapOperator::AcesHill => 6,
        TonemapOperator::AcesHillExposureBoost => 7,
    }
}

/// The fog's mode as the composite shader numbers it (FOG_*).
pub(super) fn fog_mode(fog: Option<&Fog>) -> u32 {
    fog_uniforms(fog).0.w as u32
}

/// (colour with the mode in w, parameters) of the fog, as the composite shader reads them.
fn fog_uniforms(fog: Option<&Fog>) -> (Vec4, Vec4) {
    let Some(fog) = fog else { return (Vec4::new(0.0, 0.0, 0.0, FOG_NONE), Vec4::ZERO) };
    match fog.mode {
        FogMode::Linear { start, end } => (fog.color.extend(FOG_LINEAR), Vec4::new(start, end, 0.0, 0.0)),
        FogMode::Exponential { density } => (fog.color.extend(FOG_EXPONENTIAL), Vec4::new(0.0, 0.0, density, 0.0)),
        FogMode::ExponentialSquared { density } => {
            (fog.color.extend(FOG_EXPONENTIAL_SQUARED), Vec4::new(0.0, 0.0, density, 0.0))
        }
    }
}

fn frame_uniforms(scene: &RenderScene, extent: vk::Extent2D, lights: usize, objects: usize) -> FrameUniforms {
    let (w, h) = (extent.width as f32, extent.height.max(1) as f32);
    let view_proj = scene.camera.view_projection(w / h);
    let projection = scene.camera.projection(w / h);
    let (fog_color, fog_params) = fog_uniforms(scene.fog.as_ref());
    FrameUniforms {
        view_proj,
        inverse_view_proj: view_proj.inverse(),
        view: scene.camera.view(),
        camera_position: scene.camera.position().extend(1.0),
        ambient: scene.ambient.extend(0.0),
        sky_color: scene.sky_color.extend(1.0),
        exposure: Vec4::new(scene.exposure, 0.0, 0.0, 0.0),
        counts: UVec4::new(lights as u32, objects as u32, 0, 0),
        viewport: Vec4::new(w, h, 1.0 / w, 1.0 / h),
        projection,
        inverse_projection: projection.inverse(),
        fog_color,
        fog_params,
        post: UVec4::new(
            tonemap_operator(scene.tonemap),
            0,
            u32::from(scene.transparent_background),
            u32::from(scene.sample_viewer_sky),
        ),
        fog_height: scene
            .fog
            .and_then(|f| f.height)
            .map_or(Vec4::ZERO, |h| Vec4::new(h.base, h.falloff.max(1e-4), h.density, 1.0)),
    }
}
