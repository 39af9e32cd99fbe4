//! The renderer: the GPU scene, the frames in flight, the screen targets and the passes, and
//! the frame function that runs them. `submit` reads as the frame's steps: take a frame slot,
//! prepare on the CPU (cull, sort, plan shadows, bin lights), bring size-dependent resources in
//! line with the scene, upload the slot's buffers, record the passes, submit.

use crate::assets::environment::EnvironmentImage;
use crate::assets::{MeshData, SamplerDesc};
use crate::render::anisotropy::AnisotropicFilter;
use crate::render::cpu_timeline::CpuTimeline;
use crate::render::frame::FrameData;
use crate::render::frame_prep::FramePrep;
use crate::render::frame_slots::FrameSlots;
use crate::render::frame_uniforms::frame_uniforms;
use crate::render::gbuffer::PassCounters;
use crate::render::gpu_cull::{CullCounters, CullingMode};
use crate::render::gpu_scene::GpuScene;
use crate::render::gpu_types::FrameUniforms;
use crate::render::graph::GraphView;
use crate::render::ibl::{EnvironmentId, IblDesc, IblState, SkyBinding};
use crate::render::light_tiles::LightTiles;
use crate::render::materials::TextureUpload;
use crate::render::mesh_pool::{MeshPool, PooledMesh};
use crate::render::panel::PanelFrame;
use crate::render::pass::PassContext;
use crate::render::passes::{FrameInputs, GraphStats, Overlays, Passes, Recorded};
use crate::render::prep::jitter::{jitter_ndc, jitter_pixels, TemporalState};
use crate::render::present::PresentTarget;
use crate::render::present_draw::DrawTarget;
use crate::render::probe::ProbeSample;
use crate::render::readback::{read_target, Pixels};
use crate::render::recovery::{injected, recover, FaultPoint};
use crate::render::scene_input::{CubeMapId, Material, MaterialId, MeshId, RenderScene, TextureId};
use crate::render::shadow::cache::CacheOutcome;
use crate::render::shadow::maps::ShadowMaps;
use crate::render::shadow::plan::ShadowPlan;
use crate::render::split::SplitStep;
use crate::render::targets::Targets;
use crate::vk::barrier::ImageAccess;
use crate::vk::error::Context as _;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::query::SpanTiming;
use crate::vk::shader::Spirv;
use crate::vk::{Device, VkError, VkResult};
use ash::vk;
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
    /// Who filters material maps anisotropically (`Auto`: the shader on a CPU device).
    pub anisotropic_filter: AnisotropicFilter,
}

impl RendererDesc {
    pub fn headless(width: u32, height: u32) -> RendererDesc {
        RendererDesc {
            extent: vk::Extent2D { width, height },
            frames_in_flight: 1,
            pipeline_cache: None,
            anisotropic_filter: AnisotropicFilter::Auto,
        }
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
    /// Shadow views rendered this frame, and kept from an earlier one by the shadow cache.
    pub shadow_views: CacheOutcome,
    /// Bytes the HUD uploaded this frame: only the bands of text that changed (0 when steady).
    pub hud_upload_bytes: u64,
    /// The frame graph's size and CPU cost.
    pub graph: GraphStats,
    /// The render scale the frame was rendered at ([`Renderer::set_render_scale`]; 1 when it
    /// rendered at the output size).
    pub render_scale: f32,
    /// This frame's CPU steps, from the start of `submit` to reading its timings (`None` when
    /// the frame was already reported once).
    pub cpu: Option<CpuTimeline>,
    /// What GPU culling found, read back after the frame (`None`: culled on the CPU or not).
    pub gpu_cull: Option<CullCounters>,
    /// Each span's pipeline statistics, its children's included, as the timings name them (empty
    /// unless `set_pipeline_stats(true)`).
    pub pipeline_stats: Vec<crate::vk::pipeline_stats::PassCounts>,
}

impl FrameReport {
    /// The GPU milliseconds of the span named `name` (full path), if it was timed.
    pub fn gpu_ms(&self, name: &str) -> Option<f64> {
        self.passes.iter().find(|p| p.name == name).map(|p| p.ms)
    }
}

/// Texture LOD bias with TAA: the jittered frames average into a finer footprint than one
/// frame's, so textures are sampled a level sharper (FLIP against a 4x-supersampled render of
/// the demo at 640x360, `--post none`: 0.0289 at -0.5, 0.0275 at -1, 0.0273 at -1.5; at render
/// scale 0.5, 0.0396, 0.0390 and 0.0391: past a level nothing more is gained).
const TAA_LOD_BIAS: f32 = -1.0;

/// The lowest render scale (`--render-scale`): a sixteenth of the output's pixels.
pub const MIN_RENDER_SCALE: f32 = 0.25;

/// Teardown: fields drop in declaration order, every owner retiring its handles to the device,
/// which destroys them when it is dropped last.
pub struct Renderer {
    /// The frames in flight and their synchronisation.
    slots: FrameSlots,
    /// The passes, each owning its pipelines and sets.
    passes: Passes,
    /// What the viewer draws over the next frame (HUD, panel, probe, A/B split).
    overlays: Overlays,
    /// Meshes, materials, textures, cube maps and environments, uploaded at load.
    scene: GpuScene,
    /// The screen-sized targets, recreated together on resize.
    targets: Targets,
    /// Whether the targets hold a half-resolution raw AO image.
    ao_half_res: bool,
    /// Sized by the scene's shadow plan; replaced when a scene needs more.
    shadow_maps: ShadowMaps,
    /// What the composite pass's sky binding points at.
    bound_skybox: Option<SkyBinding>,
    /// The CPU side of the frame: culled, sorted draws, lights, shadow views.
    prep: FramePrep,
    /// The jitter's phase and the last frame's camera (motion vectors, TAA).
    temporal: TemporalState,
    /// The render resolution as a fraction of the output's, per axis, on frames with TAA.
    render_scale: f32,
    /// What the frame in flight recorded, reported when it finishes.
    recorded: Recorded,
    /// The render scale each frame slot's last frame was rendered at (1 at the output size).
    slot_scales: Vec<f32>,
    last_cpu_ms: f64,
    /// Timings of the most recently completed frame.
    last_report: FrameReport,
    /// Where the next frame fails, when a test asked for it (`inject_fault`).
    fault: Option<FaultPoint>,
    /// Whether frames count pipeline statistics (`set_pipeline_stats`).
    pipeline_stats: bool,
    device: Arc<Device>,
}

impl Renderer {
    pub fn new(device: &Arc<Device>, desc: &RendererDesc) -> VkResult<Renderer> {
        if !device.features.image_cube_array {
            return Err(VkError::Unsupported {
                device: device.info.name.clone(),
                lacks: "imageCubeArray, which point-light shadows need".into(),
            });
        }
        let slots = FrameSlots::new(device, desc.frames_in_flight)?;
        let targets = Targets::new(device, desc.extent, desc.extent, false, &[], None)?;
        let shadow_maps = ShadowMaps::new(device, 16, 1, 1)?;
        // First: every pipeline, the precompute's included, is made through it.
        let cache = Arc::new(PipelineCache::new(device, desc.pipeline_cache.as_deref())?);
        let scene = GpuScene::new(device, &cache, desc.anisotropic_filter.resolve(device))?;
        let n = desc.frames_in_flight.max(1);
        let passes = Passes::new(device, slots.set_layout(), n, &targets, &shadow_maps, &scene, &cache)?;
        Ok(Renderer {
            slots,
            passes,
            overlays: Overlays::default(),
            scene,
            targets,
            ao_half_res: false,
            shadow_maps,
            bound_skybox: None,
            prep: FramePrep::default(),
            temporal: TemporalState::default(),
            render_scale: 1.0,
            recorded: Recorded::default(),
            slot_scales: vec![1.0; n],
            last_cpu_ms: 0.0,
            last_report: FrameReport::default(),
            fault: None,
            pipeline_stats: false,
            device: device.clone(),
        })
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    /// The output's size: what the frame is presented or read back at.
    #[allow(
        clippy::misnamed_getters,
        reason = "the renderer's size is its output's; `targets.extent` is the render size"
    )]
    pub fn extent(&self) -> vk::Extent2D {
        self.targets.output_extent
    }

    /// The size the frame is rendered at before TAA upscales it to [`Renderer::extent`].
    pub fn render_extent(&self) -> vk::Extent2D {
        self.targets.extent
    }

    /// Renders at `scale` (0.25..=1, per axis) of the output and lets TAA upscale, on frames
    /// with TAA and no effect that reads the G-buffer per output pixel (ASCII, edges, a debug
    /// view); other frames render at the output size.
    pub fn set_render_scale(&mut self, scale: f32) {
        self.render_scale = if scale.is_finite() { scale.clamp(MIN_RENDER_SCALE, 1.0) } else { 1.0 };
    }

    pub fn render_scale(&self) -> f32 {
        self.render_scale
    }

    /// The render size `scene` asks for at the output size.
    fn render_extent_for(&self, scene: &RenderScene) -> vk::Extent2D {
        let output = self.targets.output_extent;
        let per_pixel_gbuffer = scene.debug.is_active()
            || scene
                .post
                .iter()
                .any(|e| matches!(e, crate::scene::PostEffect::Ascii(_) | crate::scene::PostEffect::Edges { .. }));
        if !scene.taa || per_pixel_gbuffer || self.render_scale >= 1.0 {
            return output;
        }
        let scaled = |n: u32| ((n as f32 * self.render_scale).round() as u32).clamp(1, n);
        vk::Extent2D { width: scaled(output.width), height: scaled(output.height) }
    }

    // Scene resources: each forwards to `GpuScene` (see its methods for what they do).

    /// [`GpuScene::add_mesh`]: queued, uploaded with the next flush or frame.
    pub fn add_mesh(&mut self, mesh: &MeshData) -> VkResult<MeshId> {
        self.scene.add_mesh(mesh)
    }

    /// [`GpuScene::add_deformable_mesh`]: a deformed object's copy of its mesh.
    pub fn add_deformable_mesh(&mut self, mesh: &MeshData) -> VkResult<MeshId> {
        self.scene.add_deformable_mesh(mesh)
    }

    /// [`GpuScene::flush_uploads`].
    pub fn flush_uploads(&mut self) -> VkResult<()> {
        self.scene.flush_uploads()
    }

    pub fn mesh(&self, id: MeshId) -> Option<&PooledMesh> {
        self.scene.mesh(id)
    }

    /// The shared vertex and index buffers every mesh lives in.
    pub fn mesh_pool(&self) -> &MeshPool {
        &self.scene.meshes
    }

    pub fn add_texture(&mut self, texture: &TextureUpload) -> VkResult<TextureId> {
        self.scene.materials.add_texture(texture)
    }

    /// [`crate::render::materials::Materials::add_texture_sampled`].
    pub fn add_texture_sampled(&mut self, t: &TextureUpload, s: &SamplerDesc, gpu_mips: bool) -> VkResult<TextureId> {
        self.scene.materials.add_texture_sampled(t, s, gpu_mips)
    }

    /// [`GpuScene::add_cube_map`].
    pub fn add_cube_map(&mut self, texture: &TextureUpload) -> VkResult<CubeMapId> {
        self.scene.add_cube_map(texture)
    }

    /// [`GpuScene::add_environment`].
    pub fn add_environment(&mut self, image: &EnvironmentImage, desc: &IblDesc) -> VkResult<EnvironmentId> {
        self.scene.add_environment(image, desc)
    }

    /// The precomputed environments (read back, one-off timings).
    pub fn ibl(&self) -> &IblState {
        &self.scene.ibl
    }

    /// Changes a material's factors from the next frame on (its uniforms only, no wait).
    pub fn edit_material(&mut self, id: MaterialId, params: &crate::render::materials::MaterialParams) -> VkResult<()> {
        self.scene.materials.edit(id, params)
    }

    /// [`crate::render::materials::Materials::add_material`]: the material's set, made once.
    pub fn add_material(&mut self, name: &str, material: &Material) -> VkResult<MaterialId> {
        self.scene.materials.add_material(name, material)
    }

    /// Whether the wireframe's line-list fallback has built its edge lists (not at load: only
    /// once a frame draws it).
    pub fn wireframe_edges_built(&self) -> bool {
        self.passes.debug.wireframe_edges_built()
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
        for pipeline in self.passes.all_pipelines().into_iter().filter(|p| p.uses_any(&names)) {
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
            for pipeline in self.passes.all_pipelines().into_iter().filter(|p| p.uses_any(&names)) {
                let _ = pipeline.rebuild();
            }
            return Err(e);
        }
        Ok(rebuilt)
    }

    /// Recreates every screen-sized target at `extent`, together, and repoints the passes.
    pub fn resize(&mut self, extent: vk::Extent2D) -> VkResult<()> {
        if extent == self.targets.output_extent {
            return Ok(());
        }
        // Rendered at the output size until the next frame says otherwise.
        self.temporal.reset();
        self.recreate_targets(extent, extent, self.ao_half_res)
    }

    fn recreate_targets(&mut self, extent: vk::Extent2D, output: vk::Extent2D, ao_half_res: bool) -> VkResult<()> {
        self.device.wait_idle()?;
        // Shared as the last frame's passes allowed (the frame's shape does not change with its
        // size), with the images they asked for at the new sizes.
        let pass_images = self.passes.pass_images_at(extent, output);
        let lives = self.targets.lives.as_ref();
        self.targets = self.targets.remade(&self.device, (extent, output, ao_half_res), &pass_images, lives)?;
        self.ao_half_res = ao_half_res;
        self.passes.resize(&self.device, &self.targets)
    }

    /// The view cut (a new scene, another camera, a jump): the next frame has no frame before
    /// it, so TAA starts its history again and motion vectors are the objects' own.
    pub fn cut(&mut self) {
        self.temporal.reset();
        self.passes.taa.reset();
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
        let slot = match self.slots.reserved() {
            Some(slot) => slot,
            None => {
                let slot = self.slots.advance();
                self.finish(slot)?;
                self.slots.reserve(slot);
                slot
            }
        };
        Ok(self.slots.get(slot).image_available.raw)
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

    /// Text to draw over every frame's output (the viewer's HUD and help), or `None`.
    pub fn set_hud(&mut self, text: Option<String>) {
        self.overlays.hud_text = text;
    }

    /// The workbench panel to draw over the next frame (`None`: hidden, no pass recorded). A
    /// frame that was set but never drawn passes its texture changes on to this one.
    pub fn set_panel(&mut self, frame: Option<PanelFrame>) {
        let panel = &mut self.overlays.panel;
        match (panel.take(), frame) {
            (Some(mut old), Some(new)) => {
                old.textures.append(new.textures);
                *panel = Some(PanelFrame { textures: old.textures, ..new });
            }
            // Hidden now: nothing is drawn, but texture changes egui already sent must still land.
            (Some(old), None) if !old.textures.is_empty() => {
                *panel = Some(PanelFrame { primitives: Vec::new(), ..old });
            }
            (_, new) => *panel = new,
        }
    }

    /// Reads back `pixel` of every target from each frame (`None`: off); the values arrive a
    /// frame later in [`Renderer::probe_sample`].
    pub fn set_probe(&mut self, pixel: Option<(u32, u32)>) {
        self.overlays.probe_pixel = pixel;
    }

    /// A/B split, side B: renders `scene` without presenting (no HUD, panel or probe) and keeps
    /// its output; the next frame composes it right of the column [`Renderer::set_split`] gives.
    pub fn render_split_side(&mut self, scene: &RenderScene) -> VkResult<()> {
        let side_b = Overlays { split: SplitStep::Keep, ..Overlays::default() };
        let side_a = std::mem::replace(&mut self.overlays, side_b);
        let result = self.submit(scene, None).map(|_| ());
        self.overlays = Overlays { split: SplitStep::Off, ..side_a };
        result
    }

    /// A/B split, side A: the next frame shows the kept side B from column `x` rightwards
    /// (`None`: no split).
    pub fn set_split(&mut self, x: Option<u32>) {
        self.overlays.split = x.map_or(SplitStep::Off, SplitStep::ComposeFrom);
    }

    /// The latest probe readback.
    pub fn probe_sample(&self) -> Option<ProbeSample> {
        self.passes.probe.latest()
    }

    /// Light culling by screen tile on (the default) or off (every pixel loops over every light;
    /// the image is the same, only slower: for comparisons).
    pub fn set_light_culling(&mut self, on: bool) {
        self.prep.light_culling = on;
    }

    /// Bloom's firefly filter (Karis' average) on (the default) or off, for comparisons.
    pub fn set_bloom_firefly_filter(&mut self, on: bool) {
        self.passes.bloom.set_firefly_filter(on);
    }

    /// The light tiles of the last frame prepared: which lights each screen tile loops over.
    pub fn light_tiles(&self) -> &LightTiles {
        &self.prep.light_tiles
    }

    /// What the lighting pass chose at `pixel` for a surface at `view_depth` in the last frame
    /// prepared: its tile's lights and each shadowed sun's cascade (the probe shows them).
    pub fn probe_lighting(
        &self,
        pixel: (u32, u32),
        view_depth: f32,
    ) -> Option<crate::render::probe_lighting::ProbeLighting> {
        let prep = &self.prep;
        crate::render::probe_lighting::probe_lighting(
            &prep.light_tiles,
            &prep.lights,
            &prep.shadow_plan.views,
            pixel,
            view_depth,
        )
    }

    /// Frustum culling on (the default) or off, for comparison (`--no-culling`).
    pub fn set_culling(&mut self, on: bool) {
        self.prep.culling = on;
    }

    /// Where culling runs: `Gpu` (the default; falls back to `Cpu` on a device without
    /// indirect-count draws), `Cpu`, or `None` (every object drawn).
    pub fn set_culling_mode(&mut self, mode: CullingMode) {
        self.prep.culling = mode != CullingMode::None;
        self.prep.gpu_culling = mode == CullingMode::Gpu;
    }

    /// Occlusion culling (two-phase, Hi-Z) on (the default, with GPU culling) or off
    /// (`--occlusion off`, for comparison; the image is the same).
    pub fn set_occlusion(&mut self, on: bool) {
        self.prep.occlusion = on;
    }

    /// Counts each pass's vertex, primitive, fragment and compute invocations
    /// (`profile --stats`); an error naming the feature where the device has no such queries.
    pub fn set_pipeline_stats(&mut self, on: bool) -> VkResult<()> {
        if on && !self.device.features.pipeline_statistics {
            return Err(VkError::Unsupported {
                device: self.device.info.name.clone(),
                lacks: "lacks pipelineStatisticsQuery, which --stats needs".into(),
            });
        }
        self.pipeline_stats = on;
        Ok(())
    }

    /// Keeps shadow maps whose view and casters did not change since they were rendered (on by
    /// default; off renders every view every frame, the same image).
    pub fn set_shadow_cache(&mut self, on: bool) {
        self.passes.shadow.cache.disabled = !on;
    }

    /// At most `budget` cascades re-rendered a frame because their light turned or a caster in
    /// them moved, the rest sampled with their kept map's view for up to
    /// [`MAX_AGE`](crate::render::shadow::cache::MAX_AGE) frames (`None`: every due cascade,
    /// the default). See `render::shadow::cache`.
    pub fn set_shadow_budget(&mut self, budget: Option<u32>) {
        self.passes.shadow.cache.budget = budget;
    }

    /// Whether occlusion culling is asked for (it runs only with GPU culling).
    pub fn occlusion(&self) -> bool {
        self.prep.occlusion
    }

    /// Who filters material maps anisotropically (resolved: `Sampler` or `Shader`).
    pub fn anisotropic_filter(&self) -> AnisotropicFilter {
        self.scene.materials.anisotropic_filter()
    }

    /// The culling the next frame uses.
    pub fn culling_mode(&self) -> CullingMode {
        match (self.prep.culling, self.prep.gpu_culling && self.device.features.indirect_draws) {
            (false, _) => CullingMode::None,
            (true, true) => CullingMode::Gpu,
            (true, false) => CullingMode::Cpu,
        }
    }

    /// For tests: the objects the GPU culler drew in the last frame of `slot` (0 headless), per
    /// bucket: the camera's buckets in draw order, then each shadow view's (waits).
    #[doc(hidden)]
    pub fn read_gpu_visible(&mut self, slot: usize) -> VkResult<Vec<Vec<u32>>> {
        self.passes.gpu_cull.read_visible(slot)
    }

    /// How many objects the last frame found changed and wrote into the kept per-object data
    /// (every object on a scene's first frame, then only those that moved).
    pub fn objects_changed(&self) -> usize {
        self.scene.objects.last_changed
    }

    /// The camera buckets of the last frame GPU culling prepared.
    pub fn gpu_camera_buckets(&self) -> usize {
        self.passes.gpu_cull.camera_buckets().len()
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
        let slot = self.slots.take_reserved()?;
        let number = self.device.begin_frame();
        match self.record_and_submit(slot, number, scene, present, started, cpu) {
            Ok(()) => Ok(slot),
            Err(e) => {
                self.targets.forget_contents();
                self.shadow_maps.forget_contents();
                self.passes.forget_contents();
                self.passes.gpu_cull.forget(slot);
                recover(&self.device, self.slots.get_mut(slot), present, number);
                Err(e)
            }
        }
    }

    /// The frame: prepare, sync resources, upload, record the passes, submit.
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
        let render_extent = self.render_extent_for(scene);
        if render_extent != self.targets.extent {
            // Another render scale (dynamic resolution, TAA turned on or off): the targets before
            // TAA are made again; its history, at the output size, is kept.
            self.recreate_targets(render_extent, self.targets.output_extent, self.ao_half_res)?;
        }
        if let Some(scale) = self.slot_scales.get_mut(slot) {
            *scale = if render_extent == self.targets.output_extent { 1.0 } else { self.render_scale };
        }
        let gpu_culled = self.culling_mode() == CullingMode::Gpu;
        self.scene.flush_uploads()?;
        self.scene.sync_objects(scene, self.slots.len())?; // only the objects that changed
        self.prep.prepare(scene, &self.scene, self.targets.extent, gpu_culled)?;
        cpu.lap("prepare");
        self.fault_at(FaultPoint::Resources)?;
        self.sync_resources(scene)?;
        // Before the plan's views are uploaded: a kept cascade is sampled with its map's view.
        self.passes.shadow.select(&mut self.prep.shadow_plan, scene, &self.scene.objects, &self.shadow_maps);
        self.fault_at(FaultPoint::Upload)?;
        let (uniforms, unjittered) = self.uniforms(scene);
        let lights: &[u8] = bytemuck::cast_slice(&self.prep.lights);
        self.passes.taa.set_still(self.temporal.lights_unchanged(lights));
        self.temporal.advance(unjittered, lights);
        let device = self.device.clone();
        let prep = &self.prep;
        let frame = self.slots.get_mut(slot);
        let data = FrameData {
            uniforms: &uniforms,
            lights: &prep.lights,
            objects: (&self.scene.objects.data, self.scene.objects.writes(slot)),
            shadow_views: &prep.shadow_plan.views,
            light_tiles: &prep.light_tiles.words,
            vertices: self.scene.meshes.vertex_buffer().map_or(vk::Buffer::null(), |b| b.raw),
        };
        let cmd = frame.begin(&device, &data)?;
        let extent = self.targets.extent;
        cull_on_gpu(&mut self.passes.gpu_cull, scene, &self.scene, prep, &frame.objects, slot, extent, gpu_culled)?;
        self.scene.objects.written(slot);
        cpu.lap("upload");

        let frame_set = frame.set;
        let mut stats = frame.pipeline_stats.as_mut().filter(|_| self.pipeline_stats);
        if let Some(q) = stats.as_deref_mut() {
            q.reset(cmd); // outside rendering, before the frame's first pass
        }
        let mut ctx = PassContext::new(&device, cmd, frame.timestamps.as_mut()).with_pipeline_stats(stats);
        self.scene.materials.record_edits(&mut ctx)?; // the panel's material edits, if any
        ctx.fail_in_pass(self.fault.take());
        let inputs = FrameInputs {
            device: &device,
            slot,
            number,
            frame_set,
            scene,
            prep,
            gpu: &self.scene,
            targets: &mut self.targets,
            shadow_maps: &mut self.shadow_maps,
            overlays: &mut self.overlays,
            present: present.as_ref(),
            gpu_culled,
        };
        let recorded = self.passes.record(&mut ctx, inputs)?;
        self.fault = ctx.unused_fault();
        self.recorded = Recorded { gbuffer: PassCounters { culled: self.prep.culled, ..recorded.gbuffer }, ..recorded };
        // SAFETY: `cmd` is recording and every pass's rendering has ended.
        unsafe { device.raw.end_command_buffer(cmd) }.call("vkEndCommandBuffer")?;
        cpu.lap("record");

        if self.fault.take() == Some(FaultPoint::Submit) {
            return Err(injected(FaultPoint::Submit));
        }
        frame.submit(&device, present.as_ref())?;
        frame.submitted = number;
        cpu.lap("submit");
        self.slots.keep_cpu_timeline(slot, cpu);
        self.last_cpu_ms = started.elapsed().as_secs_f64() * 1e3;
        Ok(())
    }

    /// Brings the resources whose size or binding depends on the scene in line with it: shadow
    /// maps, the AO target's resolution, the sky and the environment. Rare (a scene change)
    /// and done while the device is idle, since the sets they rewrite may be in use.
    fn sync_resources(&mut self, scene: &RenderScene) -> VkResult<()> {
        let plan = &self.prep.shadow_plan;
        let (size, layers, cubes) = (scene.shadows.map_size.max(16), plan.layers_2d, plan.cubes);
        if !self.shadow_maps.fits(size, layers, cubes) {
            self.device.wait_idle()?;
            let (layers, cubes) = (layers.max(self.shadow_maps.layers_2d), cubes.max(self.shadow_maps.cubes));
            self.shadow_maps = ShadowMaps::new(&self.device, size, layers, cubes)?;
            self.passes.lighting.set_shadow_maps(&self.device, &self.shadow_maps);
            self.passes.forward.set_shadow_maps(&self.device, &self.shadow_maps);
        }
        let half_res = scene.ssao.is_some_and(|s| s.half_res);
        if half_res != self.ao_half_res {
            self.recreate_targets(self.targets.extent, self.targets.output_extent, half_res)?;
        }
        let sky = IblState::sky(scene.environment.as_ref(), scene.skybox);
        if sky != self.bound_skybox {
            self.device.wait_idle()?;
            let view = match sky {
                Some(SkyBinding::Cube(id)) => Some(self.scene.cube_map_view(id)?),
                Some(SkyBinding::Environment(id, background)) => self.scene.ibl.background_view(id, background)?,
                None => None,
            };
            self.passes.tonemap.set_skybox(&self.device, view);
            self.passes.forward.set_sky(&self.device, view);
            self.bound_skybox = sky;
        }
        if let Some(views) = self.scene.ibl.rebind(scene.environment.as_ref())? {
            self.passes.lighting.set_ibl(&self.device, views.split_sum, views.sampler);
            self.passes.forward.set_ibl(&self.device, &views);
        }
        Ok(())
    }

    /// The frame's uniforms, with what depends on bound resources filled in.
    /// The frame's uniforms, and its view-projection before the jitter (the next frame's
    /// "previous").
    fn uniforms(&self, scene: &RenderScene) -> (FrameUniforms, glam::Mat4) {
        let prep = &self.prep;
        let mut uniforms = frame_uniforms(scene, self.targets.extent, prep.lights.len(), self.scene.objects.len());
        let unjittered = uniforms.view_proj;
        uniforms.previous_view_proj = self.temporal.previous_view_proj.unwrap_or(unjittered);
        if scene.taa {
            let size = glam::Vec2::new(self.targets.extent.width as f32, self.targets.extent.height as f32);
            let (ndc, offset) = jitter_ndc(jitter_pixels(self.temporal.frame), size);
            uniforms.view_proj = offset * uniforms.view_proj;
            uniforms.inverse_view_proj = uniforms.view_proj.inverse();
            uniforms.projection = offset * uniforms.projection;
            uniforms.inverse_projection = uniforms.projection.inverse();
            uniforms.temporal.x = ndc.x;
            uniforms.temporal.y = ndc.y;
            // Rendering below the output size, textures are sampled as finely as the output needs.
            let scale = self.targets.extent.width as f32 / self.targets.output_extent.width.max(1) as f32;
            uniforms.temporal.z = TAA_LOD_BIAS + scale.log2();
        }
        uniforms.post.y = u32::from(self.bound_skybox.is_some());
        uniforms.ambient.w = self.scene.ibl.max_lod(scene.environment.as_ref());
        uniforms.environment = crate::render::ibl::look_uniform(scene.environment.as_ref(), uniforms.ambient.w);
        uniforms.counts.z = prep.light_tiles.tiles_x;
        (uniforms, unjittered)
    }

    /// Waits for the last submission from `slot` (if any), frees what it retired and reads its
    /// timings into `last_report`.
    fn finish(&mut self, slot: usize) -> VkResult<()> {
        let waited = Instant::now();
        let frame = self.slots.get(slot);
        frame.fence.wait()?;
        if frame.submitted == 0 {
            return Ok(());
        }
        let submitted = frame.submitted;
        let mut cpu = self.slots.take_cpu_timeline(slot);
        if let Some(cpu) = cpu.as_mut() {
            cpu.span_since("wait", waited);
        }
        self.device.collect_garbage(submitted);
        self.passes.probe.collect(slot)?;
        let gpu_cull = self.passes.gpu_cull.read_counters(slot)?;
        let passes = match &self.slots.get(slot).timestamps {
            Some(t) => t.read()?,
            None => Vec::new(),
        };
        // Only while counting: a pool keeps the spans of the last frame that counted.
        let pipeline_stats = match self.slots.get(slot).pipeline_stats.as_ref().filter(|_| self.pipeline_stats) {
            Some(q) => q.read()?,
            None => Vec::new(),
        };
        if let Some(cpu) = cpu.as_mut() {
            cpu.lap("timings");
        }
        self.last_report = FrameReport {
            passes,
            cpu_record_ms: self.last_cpu_ms,
            cpu_prepare_ms: self.prep.cpu_prepare_ms,
            gbuffer: self.recorded.gbuffer,
            pipelines_created: self.passes.pipelines_created(),
            shadow_draws: self.recorded.shadow_draws,
            shadow_views: self.recorded.shadow_views,
            hud_upload_bytes: self.recorded.hud_upload_bytes,
            graph: self.recorded.graph,
            render_scale: self.slot_scales.get(slot).copied().unwrap_or(1.0),
            cpu,
            gpu_cull,
            pipeline_stats,
        };
        if let Some(c) = gpu_cull {
            let g = &mut self.last_report.gbuffer;
            let culled = c.frustum_culled + c.occlusion_culled;
            (g.draws, g.culled, g.triangles) = (c.drawn, g.culled + culled, c.triangles);
            self.last_report.shadow_draws = c.shadow_draws;
        }
        Ok(())
    }

    /// Draws the last frame's output into `to` as the present fallback does, and waits: for
    /// tests of that path on an image of any format, without a swapchain.
    #[doc(hidden)]
    /// `to` holds what `from` says before and is left as `leave`.
    pub fn draw_output_into(&mut self, to: &DrawTarget, from: ImageAccess, leave: ImageAccess) -> VkResult<()> {
        use crate::render::graph::{Access, Graph, Handle, Lifetime, Queue, State};
        let device = self.device.clone();
        let pipeline = self.passes.present_draw.pipeline(to.format)?;
        let (output, pass) = (&self.targets.output, &self.passes.present_draw);
        crate::vk::command::submit_and_wait(&device, "present draw", |cmd| {
            let mut g = Graph::default();
            // Last frame's output: imported, what it holds is what is drawn.
            let source = g.image("output", Lifetime::Imported, &output.image, &output.state);
            let range = vk::ImageSubresourceRange::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .level_count(1)
                .layer_count(1);
            let handle = Handle::Image { raw: to.image, range, format: to.format, extent: to.extent };
            let state = crate::render::graph::ImageState::new(std::cell::Cell::new(from));
            let into = g.resource("into", Lifetime::Imported, handle, State::Image(state));
            g.export_as(into, Access::Image(leave));
            g.pass("present", Queue::Graphics)
                .read(source, ImageAccess::FragmentSampled)
                .write(into, ImageAccess::ColorAttachmentWrite)
                .record(|ctx| {
                    pass.record(ctx, pipeline, to);
                    Ok(())
                });
            g.execute(&mut PassContext::new(&device, cmd, None)).map(|_| ())
        })
    }

    /// The GPU work done once at upload (each IBL precompute), one report per submission.
    pub fn one_off_reports(&self) -> Vec<FrameReport> {
        let one_off = self.scene.ibl.one_off_reports().iter();
        one_off
            .map(|r| FrameReport { passes: r.passes.clone(), cpu: r.cpu.clone(), ..FrameReport::default() })
            .collect()
    }

    /// Keeps a description of every frame's graph from the next frame on (`piazza graph`, the
    /// workbench): the passes, what each reads and writes, the resources.
    pub fn describe_graph(&mut self, on: bool) {
        self.passes.describe_graph = on;
    }

    /// The last recorded frame's graph, when [`Renderer::describe_graph`] is on.
    pub fn graph_view(&self) -> Option<&GraphView> {
        self.passes.last_graph.as_ref()
    }

    /// The shadow views of the last frame (cascades, spot lights, cube faces).
    pub fn shadow_plan(&self) -> &ShadowPlan {
        &self.prep.shadow_plan
    }

    /// Reads back one layer of the 2D shadow-map array (cascades and spot lights).
    pub fn read_shadow_layer(&mut self, layer: u32) -> VkResult<Pixels> {
        let device = self.device.clone();
        let maps = &self.shadow_maps;
        let mut access = maps.state_2d.get();
        let pixels = crate::render::readback::read_image_layer(&device, &maps.maps_2d, &mut access, layer);
        maps.state_2d.set(access);
        pixels
    }

    /// Reads back what the last frame left in the target `name` (see
    /// [`crate::render::targets::TARGET_NAMES`]). A target that shares memory
    /// with one used after it (later in the frame, or a target the frame did not use at all)
    /// no longer holds it: that is an error (ask for it with [`Renderer::keep_target`] before
    /// rendering).
    pub fn read_target(&mut self, name: &str) -> VkResult<Pixels> {
        let device = self.device.clone();
        let target = self
            .targets
            .get(name)
            .ok_or_else(|| VkError::Unknown { kind: "render target", id: format!("{name:?}") })?;
        if !target.holds_last_frame() {
            return Err(VkError::InvalidData {
                what: format!("render target {name}"),
                problem: "it no longer holds the last frame's contents: another target shares its \
                          memory and was used after it (Renderer::keep_target before rendering \
                          keeps it)"
                    .into(),
            });
        }
        read_target(&device, target)
    }

    /// Whether the frame's transients (the targets and the passes' images) share memory where
    /// their lives allow: on by default; off, each owns its memory, for comparing a frame drawn
    /// with and without sharing (the targets are made again, the device waited for).
    pub fn set_memory_sharing(&mut self, on: bool) -> VkResult<()> {
        if self.targets.share_memory == on {
            return Ok(());
        }
        self.targets.share_memory = on;
        self.targets.lives = None;
        let (extent, output) = (self.targets.extent, self.targets.output_extent);
        self.recreate_targets(extent, output, self.ao_half_res)
    }

    /// Keeps the target `name` readable after each frame ([`Renderer::read_target`]): the frame
    /// graph treats it as read after the frame, so no later pass's target shares its memory.
    pub fn keep_target(&mut self, name: &str) -> VkResult<()> {
        if self.targets.get(name).is_none() {
            return Err(VkError::Unknown { kind: "render target", id: format!("{name:?}") });
        }
        if !self.targets.kept.iter().any(|k| k == name) {
            self.targets.kept.push(name.to_string());
        }
        Ok(())
    }
}

#[allow(clippy::too_many_arguments)]
/// With GPU culling, writes this frame's views and draw buckets, and the objects the slot lacks,
/// into `slot`'s cull buffers (the dispatch is recorded with the passes); otherwise forgets the
/// slot's last. `models` is the slot's objects buffer, just written.
fn cull_on_gpu(
    cull: &mut crate::render::gpu_cull::GpuCull,
    scene: &RenderScene,
    gpu: &GpuScene,
    prep: &FramePrep,
    models: &crate::vk::Buffer,
    slot: usize,
    extent: vk::Extent2D,
    gpu_culled: bool,
) -> VkResult<()> {
    if !gpu_culled {
        cull.forget(slot);
        return Ok(());
    }
    let aspect = extent.width as f32 / extent.height.max(1) as f32;
    let view_proj = scene.debug.culling_view_projection(&scene.camera, aspect);
    // A frozen culling camera is not the one drawing the depth: occlusion waits for the thaw.
    let occlusion =
        (prep.occlusion && scene.debug.frozen_culling.is_none()).then(|| scene.camera.view_projection(aspect));
    cull.prepare(slot, &gpu.objects, models, &view_proj, &prep.shadow_plan.views, occlusion)
}
