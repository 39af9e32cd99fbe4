//! Headless rendering: a scene file at a size and time, to pixels, with per-pass GPU timings.
//! What `piazza render`, `piazza profile` and `view` on a machine without a display run.

use super::capture::FrameCapture;
use super::overrides::Overrides;
use crate::assets::mesh_cache::MeshCache;
use crate::assets::Assets;
use crate::profile::memory::{self, MemorySample};
use crate::render::scene_upload::SceneGpu;
use crate::render::{FrameReport, Pixels, Renderer, RendererDesc};
use crate::scene::{AntiAliasing, Scene};
use crate::vk::debug::ValidationCounts;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Context, ContextDesc};
use anyhow::Context as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct HeadlessDesc {
    pub scene: PathBuf,
    pub size: (u32, u32),
    /// Scene time in seconds (advanced in fixed 1/60 s steps).
    pub time: f64,
    /// Seconds the scene clock moves between the kept frames (`profile --time-step`): the
    /// script, animations and lights move as in the viewer. `None`: every kept frame at `time`.
    pub time_step: Option<f64>,
    /// Which glTF clips play (`all`, `none`, a name or an index; `None`: as the scene says).
    pub animation: Option<String>,
    /// Each clip wraps at its duration (the glTF Sample Viewer's playback) instead of holding
    /// its last keyframe.
    pub looping: bool,
    /// The KHR_materials_variants variant every glTF that has it is drawn with (`--variant`;
    /// `None`: as the scene says).
    pub variant: Option<String>,
    pub camera: Option<String>,
    pub validation: bool,
    pub gpu: Option<String>,
    /// Frames to render before the ones that are kept: the first includes shader compilation
    /// (on lavapipe ~100x a steady frame).
    pub warmup_frames: usize,
    /// Frames whose timings are kept (at least 1); the image is the last one.
    pub frames: usize,
    /// Where frustum culling runs (`None` only to compare against).
    pub culling: crate::render::gpu_cull::CullingMode,
    /// Light culling by screen tile (off only to compare against: the image is the same).
    pub light_culling: bool,
    /// Occlusion culling with GPU culling (off only to compare against: the image is the same).
    pub occlusion: bool,
    /// Keep shadow maps whose view and casters did not change (off only to compare against: the
    /// image is the same).
    pub shadow_cache: bool,
    /// At most this many due shadow cascades re-rendered a frame (`None`: all, the default; see
    /// `Renderer::set_shadow_budget`).
    pub shadow_budget: Option<u32>,
    /// The render size as a fraction of the output size (with TAA; 1 = native).
    pub render_scale: f32,
    /// Who filters textures anisotropically (`Auto`: the shader on a CPU device).
    pub anisotropic_filter: crate::render::anisotropy::AnisotropicFilter,
    pub overrides: Overrides,
    /// Sample the process's resident memory after the upload and after every frame.
    pub memory: bool,
    /// Draw the model as this Render-Fidelity scenario frames it (camera, background).
    pub scenario: Option<crate::scene::scenario::Scenario>,
    /// Draw the workbench panel over every frame, as the viewer does on F1 (`profile --panel`).
    pub panel: bool,
    /// Keep the last frame's graph (`piazza graph`).
    pub describe_graph: bool,
    /// Capture this kept frame (1 = the first after the warm-up) with RenderDoc; an error, before
    /// any work, where piazza is not running under RenderDoc.
    pub capture_frame: Option<usize>,
    /// Count each top-level pass's pipeline statistics (`profile --stats`); an error where the
    /// device cannot.
    pub pipeline_stats: bool,
}

impl HeadlessDesc {
    /// `piazza --validation render SCENE --size WxH` with every other option at its default:
    /// time 0, one warm-up frame and one kept, the device `PIAZZA_GPU` names (else the default).
    pub fn new(scene: impl Into<PathBuf>, size: (u32, u32)) -> HeadlessDesc {
        HeadlessDesc {
            scene: scene.into(),
            size,
            time: 0.0,
            time_step: None,
            animation: None,
            looping: false,
            variant: None,
            camera: None,
            validation: true,
            gpu: std::env::var("PIAZZA_GPU").ok(),
            warmup_frames: 1,
            frames: 1,
            culling: Default::default(),
            light_culling: true,
            occlusion: true,
            shadow_cache: true,
            shadow_budget: None,
            render_scale: 1.0,
            anisotropic_filter: Default::default(),
            overrides: Overrides::default(),
            memory: false,
            scenario: None,
            panel: false,
            describe_graph: false,
            capture_frame: None,
            pipeline_stats: false,
        }
    }
}

pub struct HeadlessRender {
    pub image: Pixels,
    /// The kept frames, in order.
    pub reports: Vec<FrameReport>,
    /// The warm-up frames, in order (the first includes shader compilation).
    pub warmup_reports: Vec<FrameReport>,
    /// GPU work done once at upload, before any frame (the IBL precompute), one per submission.
    pub one_off_reports: Vec<FrameReport>,
    /// Milliseconds reading the scene file and every file it names (CPU only).
    pub load_ms: f64,
    /// Milliseconds from before the Vulkan context was created until the scene was on the GPU.
    pub setup_ms: f64,
    /// The culling the frames ran with (`gpu` asked for on a device without indirect-count
    /// draws runs `cpu`).
    pub culling_mode: crate::render::gpu_cull::CullingMode,
    /// Who filtered textures anisotropically (resolved: `Sampler` or `Shader`).
    pub anisotropic_filter: crate::render::anisotropy::AnisotropicFilter,
    pub device_name: String,
    /// The instance's validation counts, alive after the instance is gone (its destruction
    /// messages are counted too).
    pub validation: Option<Arc<ValidationCounts>>,
    /// With `memory`: after the upload (frame 0), then after every frame, warm-up included.
    pub memory: Vec<MemorySample>,
    /// With `panel`: the CPU milliseconds of each kept frame's panel (egui's layout and
    /// tessellation), in order; empty without.
    pub panel_cpu_ms: Vec<f64>,
    /// With `describe_graph`: the last frame's graph.
    pub graph: Option<crate::render::graph::GraphView>,
    /// With `capture_frame`: the RenderDoc capture file written.
    pub capture: Option<PathBuf>,
}

/// Frames rendered before the one a TAA `render` keeps at the output resolution, 1/60 s apart:
/// two cycles of the 16-phase jitter, as many samples as a still view's history holds
/// (`MAX_STILL_HISTORY_WEIGHT`), so a still image has settled and a moving one's history is as
/// the viewer's would be. Below it, see [`taa_lead_in_frames`].
pub const TAA_LEAD_IN_FRAMES: usize = 32;

/// The lead-in at `render_scale`: an output pixel takes a sample of its own in about
/// `render_scale^2` of the frames, so as many samples take that many times more frames.
pub fn taa_lead_in_frames(render_scale: f32) -> usize {
    let share = render_scale.clamp(crate::render::MIN_RENDER_SCALE, 1.0).powi(2);
    (TAA_LEAD_IN_FRAMES as f32 / share).ceil() as usize
}

/// Loads `path` with every file it names (CPU only), printing the scene's warnings, with the
/// camera chosen and the time advanced.
pub fn load_scene(path: &Path, camera: Option<&str>, time: f64) -> anyhow::Result<(Scene, Assets)> {
    let mut assets = Assets::new().with_mesh_cache(MeshCache::default_dir().map(MeshCache::new));
    let mut scene = Scene::load(path, &mut assets).map_err(|e| anyhow::anyhow!("{e}"))?;
    for warning in &scene.warnings {
        log::warn!("{warning}");
    }
    if let Some(name) = camera {
        scene.set_active_camera(name).map_err(|e| anyhow::anyhow!("--camera {name}: {e}"))?;
    }
    scene.advance_to(time);
    Ok((scene, assets))
}

pub fn render_headless(desc: &HeadlessDesc) -> anyhow::Result<HeadlessRender> {
    let mut capturer = desc.capture_frame.map(|_| FrameCapture::connect()).transpose().context("--capture")?;
    let mut capture = None;
    // The scene is read before any Vulkan work, so a bad file fails fast and names itself.
    let load = std::time::Instant::now();
    let (mut scene, mut assets) = match &desc.scenario {
        Some(scenario) => super::scenario::load_scene(&desc.scene, scenario, 0.0)?,
        None => load_scene(&desc.scene, desc.camera.as_deref(), 0.0)?,
    };
    if let Some(choice) = &desc.animation {
        scene.choose_clips(choice).map_err(|e| anyhow::anyhow!("--animation {choice}: {e}"))?;
    }
    if desc.looping {
        scene.set_animation_looping(true);
    }
    if let Some(name) = &desc.variant {
        scene.choose_variant(name).map_err(|e| anyhow::anyhow!("--variant {name}: {e}"))?;
    }
    // With TAA the image is what the viewer shows at `time`: the frames before it, 1/60 s
    // apart, are rendered first, so the history holds them.
    let taa = desc.overrides.anti_aliasing.or(scene.settings.anti_aliasing) == Some(AntiAliasing::Taa);
    let lead_in = if taa { taa_lead_in_frames(desc.render_scale) } else { 0 };
    let time_of_lead_in = |k: usize| (desc.time - (lead_in - k) as f64 / 60.0).max(0.0);
    scene.advance_to(if lead_in > 0 { time_of_lead_in(0) } else { desc.time });
    let load_ms = load.elapsed().as_secs_f64() * 1e3;
    let setup = std::time::Instant::now();
    let ctx = Context::new(&ContextDesc {
        validation: desc.validation,
        gpu: desc.gpu.clone(),
        surface_extensions: vec![],
        max_api: None,
    })?;
    let validation = desc.validation.then(|| ctx.instance.validation_counts());
    let device_name = ctx.device.info.name.clone();
    let setup_ms;
    let culling_mode;
    let anisotropic_filter;
    let mut memory_samples = Vec::with_capacity(if desc.memory { desc.warmup_frames + desc.frames + 2 } else { 0 });
    let mut panel_cpu_ms = Vec::with_capacity(if desc.panel { desc.frames } else { 0 });
    let graph;
    let (image, warmup_reports, reports, one_off_reports) = {
        let mut renderer_desc = RendererDesc::headless(desc.size.0, desc.size.1);
        renderer_desc.pipeline_cache = crate::vk::pipeline_cache::default_cache_path();
        renderer_desc.anisotropic_filter = desc.anisotropic_filter;
        let mut renderer = Renderer::new(&ctx.device, &renderer_desc)?;
        renderer.set_culling_mode(desc.culling);
        renderer.set_pipeline_stats(desc.pipeline_stats).context("--stats")?;
        culling_mode = renderer.culling_mode();
        anisotropic_filter = renderer.anisotropic_filter();
        renderer.set_light_culling(desc.light_culling);
        renderer.set_occlusion(desc.occlusion);
        renderer.set_shadow_cache(desc.shadow_cache);
        renderer.set_shadow_budget(desc.shadow_budget);
        renderer.set_render_scale(desc.render_scale);
        renderer.describe_graph(desc.describe_graph);
        let gpu = SceneGpu::upload(&mut renderer, &assets, &scene).context("uploading the scene")?;
        let frame_of = |scene: &Scene, assets: &Assets| {
            let mut frame = gpu.frame(scene, assets);
            if let Some(scenario) = &desc.scenario {
                super::scenario::apply(scenario, scene, assets, desc.size, &mut frame);
            }
            desc.overrides.apply(&mut frame);
            frame
        };
        let mut frame = frame_of(&scene, &assets);
        setup_ms = setup.elapsed().as_secs_f64() * 1e3;
        let frames = desc.frames.max(1);
        let mut sample = |n: usize| {
            if desc.memory {
                memory_samples.extend(memory::sample(n));
            }
        };
        sample(0);
        let (mut warmup, mut reports) = (Vec::with_capacity(desc.warmup_frames), Vec::with_capacity(frames));
        let mut panel = desc.panel.then(|| super::workbench::HeadlessPanel::new(desc.size));
        for n in 1..=desc.warmup_frames + lead_in + frames {
            let lead_in_frame = n.checked_sub(desc.warmup_frames + 1).filter(|&k| k < lead_in);
            if let Some(k) = lead_in_frame {
                scene.advance_to(time_of_lead_in(k));
                frame = frame_of(&scene, &assets);
            } else if n == desc.warmup_frames + lead_in + 1 && lead_in > 0 {
                scene.advance_to(desc.time);
                frame = frame_of(&scene, &assets);
            } else if let Some(step) = desc.time_step.filter(|_| n > desc.warmup_frames + lead_in + 1) {
                let k = n - (desc.warmup_frames + lead_in + 1);
                scene.advance_to(desc.time + k as f64 * step);
                frame = frame_of(&scene, &assets);
            }
            if let Some(panel) = &mut panel {
                let (ui, ms) = panel.run(&mut scene, &mut assets, &frame, renderer.last_report());
                renderer.set_panel(Some(ui));
                if n > desc.warmup_frames {
                    panel_cpu_ms.push(ms);
                }
            }
            let kept = n.checked_sub(desc.warmup_frames + lead_in).filter(|&k| k > 0);
            let capturing = capturer.as_mut().filter(|_| kept.is_some() && kept == desc.capture_frame);
            let report = match capturing {
                Some(capturer) => {
                    // The captured frame draws its shadow maps, kept ones too, so the capture
                    // holds all the frame's work (the image is the same: the cache only skips).
                    renderer.set_shadow_cache(false);
                    capturer.begin();
                    let report = renderer.render_and_wait(&frame);
                    capture = Some(capturer.end(&format!("frame {}", kept.unwrap_or(0)))?);
                    renderer.set_shadow_cache(desc.shadow_cache);
                    report?
                }
                None => renderer.render_and_wait(&frame)?,
            };
            if n <= desc.warmup_frames + lead_in {
                warmup.push(report);
            } else {
                reports.push(report);
            }
            sample(n);
        }
        graph = renderer.graph_view().cloned();
        (renderer.read_target("output")?, warmup, reports, renderer.one_off_reports())
    };
    drop(ctx);
    Ok(HeadlessRender {
        image,
        reports,
        warmup_reports,
        one_off_reports,
        load_ms,
        setup_ms,
        culling_mode,
        anisotropic_filter,
        device_name,
        validation,
        memory: memory_samples,
        panel_cpu_ms,
        graph,
        capture,
    })
}

/// The floor passes of `piazza profile --calibrate` at `size`, `repeats` times each, on a
/// context of their own (after the scene's, so they do not share its warm caches), with the
/// validation counts when the layer is on.
pub fn calibrate_headless(
    size: (u32, u32),
    repeats: usize,
    gpu: Option<String>,
    validation: bool,
) -> anyhow::Result<(Vec<crate::render::calibrate::CalibrationPass>, Option<Arc<ValidationCounts>>)> {
    let ctx = Context::new(&ContextDesc { validation, gpu, surface_extensions: vec![], max_api: None })?;
    let counts = validation.then(|| ctx.instance.validation_counts());
    let extent = ash::vk::Extent2D { width: size.0, height: size.1 };
    let cache_path = crate::vk::pipeline_cache::default_cache_path();
    let cache = Arc::new(PipelineCache::new(&ctx.device, cache_path.as_deref())?);
    let passes = crate::render::calibrate::calibrate(&ctx.device, &cache, extent, repeats).context("calibrating")?;
    drop((cache, ctx));
    Ok((passes, counts))
}
