//! The passes of a frame, each owning its pipelines and descriptor sets, and [`Passes::record`]:
//! the frame as the list of its passes, in docs/architecture.md's order ("The frame"). Every pass and sub-pass is a
//! labelled, timed span (`PassContext::record_pass`).

pub(crate) mod ascii;
pub(crate) mod ascii_dither;
pub mod bloom;
pub mod calibrate;
pub mod debug;
pub(crate) mod deform;
pub(crate) mod forward;
pub(crate) mod gbuffer;
pub mod gpu_cull;
pub(crate) mod hiz;
pub(crate) mod hud;
pub(crate) mod lighting;
pub mod panel;
pub(crate) mod pass;
pub(crate) mod post_chain;
pub mod present;
pub mod present_draw;
pub mod probe;
pub mod registry;
pub mod shadow;
pub mod split;
pub mod ssao;
pub(crate) mod taa;
pub(crate) mod tonemap;
pub(crate) mod transmission;

use crate::render::ascii::AsciiPass;
use crate::render::bloom::{bloom_of, BloomPass};
use crate::render::debug::cull_fate::GpuFates;
use crate::render::debug::DebugPass;
use crate::render::deform::DeformPass;
use crate::render::forward::ForwardPass;
use crate::render::frame_prep::FramePrep;
use crate::render::frame_refs::FrameRefs;
use crate::render::gbuffer::{GBufferPass, PassCounters, Phase};
use crate::render::gpu_cull::{CullFrame, GpuCull};
use crate::render::gpu_scene::GpuScene;
use crate::render::graph::{FrameLives, Graph, GraphReuse, GraphView, TransientMemory};
use crate::render::hiz::HiZ;
use crate::render::hud::HudPass;
use crate::render::lighting::LightingPass;
use crate::render::panel::{PanelFrame, PanelPass};
use crate::render::pass::PassContext;
use crate::render::pipelines::MeshPipelines;
use crate::render::post_chain::PostChain;
use crate::render::present::{add_present, PresentTarget};
use crate::render::present_draw::PresentDrawPass;
use crate::render::probe::ProbeReadback;
use crate::render::scene_input::RenderScene;
use crate::render::shadow::cache::CacheOutcome;
use crate::render::shadow::maps::ShadowMaps;
use crate::render::shadow::ShadowPass;
use crate::render::split::{SplitCompose, SplitStep};
use crate::render::ssao::SsaoPass;
use crate::render::taa::TaaPass;
use crate::render::targets::{PassImage, Targets};
use crate::render::tonemap::TonemapPass;
use crate::scene::PostEffect;
use crate::vk::descriptor::DescriptorSetLayout;
use crate::vk::pipeline::Pipeline;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Device, VkResult};
use ash::vk;
use registry::{PassRegistry, PassSetup};
use std::cell::{Cell, RefCell};
use std::sync::Arc;

pub struct Passes {
    /// Morph targets and skins, into each deformed object's mesh copy.
    pub deform: DeformPass,
    /// Frustum culling on the GPU: a compute pass writing the indirect draws.
    pub gpu_cull: GpuCull,
    /// The depth pyramid occlusion culling's late pass tests against.
    pub hiz: HiZ,
    pub shadow: ShadowPass,
    pub gbuffer: GBufferPass,
    pub lighting: LightingPass,
    pub forward: ForwardPass,
    pub tonemap: TonemapPass,
    /// Temporal anti-aliasing (with a scene's `taa`), between the tonemap and the LDR chain.
    pub taa: TaaPass,
    pub bloom: BloomPass,
    pub post_chain: PostChain,
    pub debug: DebugPass,
    pub hud: HudPass,
    /// The workbench panel (egui), drawn after the HUD.
    pub panel: PanelPass,
    /// The pixel probe's per-slot readback.
    pub probe: ProbeReadback,
    /// The workbench's A/B split.
    pub split: SplitCompose,
    /// Presents by drawing where the swapchain does not allow a blit.
    pub present_draw: PresentDrawPass,
    /// The G-buffer's and forward pass's pipelines, one per material variant.
    pub pipelines: MeshPipelines,
    /// The passes made on first use (SSAO), and what they are made from.
    pub registry: PassRegistry,
    cache: Arc<PipelineCache>,
    /// The frame's set layout (its owner, the renderer's frame slots, outlives the passes).
    frame_layout: vk::DescriptorSetLayout,
    /// Keep a description of each frame's graph (`piazza graph`, the workbench's graph view).
    pub describe_graph: bool,
    /// The last recorded frame's graph, when `describe_graph` is on.
    pub last_graph: Option<GraphView>,
    /// What the last frame's graph left for the next: its lists' memory, its aliasing figures.
    graph_reuse: GraphReuse,
    /// What the last frame asked of the passes with images in the frame's memory, and the
    /// images that came to at its sizes (listed again only when either changes).
    wants: ImageWants,
    wanted: Vec<PassImage>,
    wanted_for: Option<(ImageWants, vk::Extent2D, vk::Extent2D)>,
}

/// What a frame asks of the passes whose images the graph makes with the targets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ImageWants {
    pub bloom: bool,
    pub taa: bool,
    pub ascii: bool,
    /// GPU culling with occlusion: Hi-Z's pyramid.
    pub occlusion: bool,
}

impl ImageWants {
    pub fn of(scene: &RenderScene, occlusion: bool) -> ImageWants {
        ImageWants {
            occlusion,
            bloom: bloom_of(&scene.post).is_some(),
            taa: scene.taa,
            ascii: scene.post.iter().any(|e| matches!(e, PostEffect::Ascii(_))),
        }
    }
}

/// What a frame's graph cost on the CPU and planned.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GraphStats {
    /// Passes declared, and of those culled.
    pub passes: usize,
    pub culled: usize,
    pub resources: usize,
    /// Image and buffer barriers the graph recorded.
    pub barriers: usize,
    /// The transients' memory: each alone, as bound (the targets' shared blocks once), and as
    /// the aliasing plan would share every transient.
    pub transient_bytes: u64,
    pub aliased_bytes: u64,
    pub planned_bytes: u64,
    /// The screen-sized targets' device memory as bound, and each alone (what the driver asks
    /// for, alignment included).
    pub target_memory: TransientMemory,
    /// CPU milliseconds declaring the passes (with what they make for the frame), and checking,
    /// culling and planning the graph; recording the passes themselves is not counted.
    pub declare_ms: f64,
    pub plan_ms: f64,
}

/// What is drawn over a frame's output, set by the viewer between frames.
#[derive(Default)]
pub struct Overlays {
    /// Text the HUD pass draws over the output (`None`: no HUD).
    pub hud_text: Option<String>,
    /// The workbench panel's next frame (`None`: hidden, no pass recorded).
    pub panel: Option<PanelFrame>,
    /// Which pixel the probe reads back (`None`: no probe pass).
    pub probe_pixel: Option<(u32, u32)>,
    /// What this frame keeps or composes for the A/B split.
    pub split: SplitStep,
}

/// Everything one frame's recording reads and writes, besides the passes themselves.
pub struct FrameInputs<'a> {
    pub device: &'a Arc<Device>,
    pub slot: usize,
    /// The device frame number (for the probe's readback).
    pub number: u64,
    pub frame_set: vk::DescriptorSet,
    pub scene: &'a RenderScene,
    pub prep: &'a FramePrep,
    pub gpu: &'a GpuScene,
    pub targets: &'a mut Targets,
    pub shadow_maps: &'a mut ShadowMaps,
    pub overlays: &'a mut Overlays,
    pub present: Option<&'a PresentTarget>,
    /// Whether the opaque draws come from the GPU culler's indirect commands.
    pub gpu_culled: bool,
}

/// What the recorded passes report back.
#[derive(Clone, Copy, Debug, Default)]
pub struct Recorded {
    pub gbuffer: PassCounters,
    /// Shadow caster draws, over every shadow view.
    pub shadow_draws: u32,
    /// Bytes the HUD uploaded (only the bands of text that changed).
    pub hud_upload_bytes: u64,
    pub graph: GraphStats,
    /// Shadow views rendered, and kept from an earlier frame by the shadow cache.
    pub shadow_views: CacheOutcome,
}

impl GraphStats {
    /// `22 passes (0 culled), 29 resources, 72 barriers; transients 54.5 MiB alone, 36.2 MiB
    /// aliased (31.7 MiB planned)`.
    pub fn summary(&self) -> String {
        let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
        format!(
            "{} passes ({} culled), {} resources, {} barriers; transients {:.1} MiB alone, {:.1} MiB aliased \
             ({:.1} MiB planned)",
            self.passes,
            self.culled,
            self.resources,
            self.barriers,
            mib(self.transient_bytes),
            mib(self.aliased_bytes),
            mib(self.planned_bytes)
        )
    }
}

impl Passes {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        frames_in_flight: usize,
        targets: &Targets,
        shadow_maps: &ShadowMaps,
        gpu: &GpuScene,
        cache: &Arc<PipelineCache>,
    ) -> VkResult<Passes> {
        let n = frames_in_flight;
        let material_layout = &gpu.materials.set_layout;
        let mut lighting = LightingPass::new(device, cache, frame_layout, targets, shadow_maps)?;
        let views = gpu.ibl.placeholder_views();
        lighting.set_ibl(device, views.split_sum, views.sampler);
        let mut forward =
            ForwardPass::new(device, frame_layout, material_layout, shadow_maps, targets, views.split_sum[0])?;
        forward.set_ibl(device, &views);
        let hiz = HiZ::new(device, cache)?;
        Ok(Passes {
            deform: DeformPass::new(device, cache, n)?,
            gpu_cull: GpuCull::new(device, cache, n, &hiz.read_layout)?,
            hiz,
            shadow: ShadowPass::new(device, cache, frame_layout)?,
            gbuffer: GBufferPass::new(device, frame_layout, material_layout)?,
            lighting,
            forward,
            tonemap: TonemapPass::new(device, cache, frame_layout, targets)?,
            taa: TaaPass::new(device, cache, frame_layout)?,
            bloom: BloomPass::new(device, cache)?,
            post_chain: PostChain::new(device, cache, frame_layout, targets)?,
            debug: DebugPass::new(device, cache, frame_layout, n)?,
            hud: HudPass::new(device, cache, n)?,
            panel: PanelPass::new(device, cache, n)?,
            probe: ProbeReadback::new(device, n)?,
            split: SplitCompose::default(),
            present_draw: PresentDrawPass::new(device, cache, targets)?,
            pipelines: MeshPipelines::new(device, cache, gpu.materials.anisotropic_filter()),
            registry: PassRegistry::default(),
            cache: cache.clone(),
            frame_layout: frame_layout.raw,
            describe_graph: false,
            last_graph: None,
            graph_reuse: GraphReuse::default(),
            wants: ImageWants::default(),
            wanted: Vec::new(),
            wanted_for: None,
        })
    }

    /// Every pipeline of every pass (for shader hot reload).
    pub fn all_pipelines(&mut self) -> Vec<&mut Pipeline> {
        let mut all: Vec<&mut Pipeline> = self.pipelines.all().collect();
        all.extend(self.shadow.pipelines());
        all.extend(self.registry.iter_mut().flat_map(|p| p.pipelines()));
        all.extend(self.lighting.pipelines());
        all.extend(self.tonemap.pipelines());
        all.extend(self.taa.pipelines());
        all.extend(self.bloom.pipelines());
        all.extend(self.post_chain.pipelines());
        all.extend(self.debug.pipelines());
        all.extend(self.hud.pipelines());
        all.extend(self.panel.pipelines());
        all.extend(self.present_draw.pipelines());
        all
    }

    /// Pipeline variants made so far: mesh pipelines, lighting resolves and tonemap operators
    /// (a static scene makes none after its first frame).
    pub fn pipelines_created(&self) -> u64 {
        self.pipelines.created() + self.lighting.variants_created() + self.tonemap.variants_created()
    }

    /// Repoints the passes that read screen-sized targets at new ones (the device is idle).
    pub fn resize(&mut self, device: &Arc<Device>, targets: &Targets) -> VkResult<()> {
        self.hiz.resize(targets)?;
        for pass in self.registry.iter_mut() {
            pass.resize(device, targets)?;
        }
        self.lighting.resize(device, targets);
        self.forward.resize(device, targets)?;
        self.tonemap.resize(device, targets);
        self.taa.resize(device, targets);
        self.bloom.resize(targets)?;
        self.post_chain.resize(device, targets);
        self.present_draw.resize(targets);
        Ok(())
    }

    /// Forgets what the passes believe their images hold, after a frame failed mid-recording.
    pub fn forget_contents(&mut self) {
        self.registry.iter_mut().for_each(|p| p.forget_contents());
        self.taa.forget_contents();
        self.hud.forget_contents();
    }

    /// The images the passes ask for beside the targets, for `wants` at these sizes (the render
    /// size, the output size): what `Targets` makes with its own.
    pub fn pass_images(wants: ImageWants, extent: vk::Extent2D, output_extent: vk::Extent2D, out: &mut Vec<PassImage>) {
        if wants.bloom {
            BloomPass::images(extent, out);
        }
        if wants.taa && extent != output_extent {
            TaaPass::images(extent, out);
        }
        if wants.ascii {
            AsciiPass::images(output_extent, out);
        }
        if wants.occlusion {
            HiZ::images(extent, out);
        }
    }

    /// The images the last frame's passes would ask for at these sizes (targets made for a new
    /// size are made with them, so the next frame need not make them again).
    pub fn pass_images_at(&self, extent: vk::Extent2D, output_extent: vk::Extent2D) -> Vec<PassImage> {
        let mut images = Vec::new();
        Passes::pass_images(self.wants, extent, output_extent, &mut images);
        images
    }

    /// Records the frame: each pass declares what it reads and writes into the frame's graph,
    /// in the order docs/architecture.md gives, and the graph records the barriers and the
    /// passes. What the passes make for this frame (pipeline variants, debug geometry, buffers,
    /// and the images they ask the targets for: the bloom chain, ASCII's images, TAA's summary,
    /// Hi-Z's pyramid) is made before, so the declarations only borrow.
    ///
    /// A frame may be declared more than once before it is recorded (a pass asked for the first
    /// time is made, or the targets are made again for the frame's lives), so a declaration must
    /// leave its pass as it found it, or be put back here (TAA's history index): the shadow pass
    /// copies its selection rather than taking it. The HUD and the panel, which consume what
    /// they draw, are declared after the last point that can send the frame round again.
    pub fn record(&mut self, ctx: &mut PassContext, f: FrameInputs) -> VkResult<Recorded> {
        let declaring = std::time::Instant::now();
        let FrameInputs { device, slot, scene, prep, gpu, gpu_culled, .. } = f;
        self.lighting.select(device, &prep.lights, gpu.ibl.max_lod(scene.environment.as_ref()) > 0.0)?; // made on first use
        self.tonemap.select(device, scene)?; // the operator and fog variant, made on first use
        self.deform.prepare(slot, scene, &gpu.meshes)?; // joint matrices and weights into the slot's buffer
        let culling = gpu_culled.then(|| self.gpu_cull.begin_frame(slot, scene.debug.bounds)).transpose()?;
        let mut f = f;
        self.wants = ImageWants::of(scene, culling.is_some() && self.gpu_cull.occlusion());
        let wanted_for = Some((self.wants, f.targets.extent, f.targets.output_extent));
        if self.wanted_for != wanted_for {
            self.wanted.clear();
            Passes::pass_images(self.wants, f.targets.extent, f.targets.output_extent, &mut self.wanted);
            self.wanted_for = wanted_for;
        }
        if !f.targets.hold(&self.wanted) {
            // A pass asks for images the frame's memory lacks (the first frame with bloom, TAA
            // upscaling or ASCII), or no longer uses some: made with the targets while nothing
            // of the frame is recorded. Rare, so the device is waited for.
            device.wait_idle()?;
            *f.targets = f.targets.remade_with(device, &self.wanted)?;
            self.resize(device, f.targets)?;
        }
        let taa = self.taa.frame_state();
        loop {
            match self.declare_and_record(ctx, &mut f, culling, declaring)? {
                Declared::Recorded(recorded) => return Ok(recorded),
                Declared::MakePasses => {
                    // Passes asked for the first time, made while nothing of the frame is recorded.
                    let setup =
                        PassSetup { device, cache: &self.cache, frame_layout: self.frame_layout, targets: f.targets };
                    self.registry.make_wanted(&setup)?;
                }
                Declared::Replan(lives) => {
                    // The targets share memory as another frame's passes used them: made again
                    // for this frame's (a frame of another shape: a debug view, another post
                    // chain), while nothing of the frame is recorded yet. Rare, so the device is
                    // waited for.
                    device.wait_idle()?;
                    *f.targets = f.targets.remade_for(device, &lives)?;
                    self.resize(device, f.targets)?;
                }
            }
            self.taa.restore_frame_state(taa);
        }
    }

    /// Declares the frame's passes and, if its targets' memory is shared as this frame allows,
    /// records them; otherwise records nothing and gives back the lives to make them for.
    fn declare_and_record(
        &mut self,
        ctx: &mut PassContext,
        f: &mut FrameInputs,
        culling: Option<CullFrame>,
        declaring: std::time::Instant,
    ) -> VkResult<Declared> {
        let Passes {
            deform,
            gpu_cull,
            hiz,
            shadow,
            gbuffer,
            lighting,
            forward,
            tonemap,
            taa,
            bloom,
            post_chain,
            debug,
            hud,
            panel,
            probe,
            split,
            present_draw,
            pipelines,
            registry,
            cache: _,
            frame_layout: _,
            describe_graph,
            last_graph,
            graph_reuse,
            wants: _,
            wanted: _,
            wanted_for: _,
        } = self;
        let registry: &PassRegistry = registry;
        let FrameInputs {
            device,
            slot,
            number,
            frame_set: set,
            scene,
            prep,
            gpu,
            ref targets,
            ref shadow_maps,
            ref mut overlays,
            present,
            gpu_culled,
        } = *f;
        let gpu_cull: &GpuCull = gpu_cull;
        let (targets, shadow_maps): (&Targets, &ShadowMaps) = (targets, shadow_maps);
        // What the passes report, and the mesh pipelines two passes make variants of; declared
        // before the graph, which borrows them.
        let (counters, shadow_draws) = (Cell::new(PassCounters::default()), Cell::new(0));
        let pipelines = RefCell::new(pipelines);
        let mut g = Graph::reusing(graph_reuse);
        let (ids, shadows) = (targets.add_to(&mut g), shadow_maps.add_to(&mut g));
        g.export(ids.output);
        let f = FrameRefs { device, slot, number, set, scene, prep, gpu, targets, shadow_maps, ids, shadows };
        let deform: &DeformPass = deform;
        deform.add(&mut g, &f); // skinned and morphed vertices, before anything draws them
        let cull = culling.map(|c| gpu_cull.add_to(&mut g, c));
        let culled = cull.map(|c| (gpu_cull, c));

        let shadow_views = shadow.add(&mut g, &f, culled, &shadow_draws);
        gbuffer.add(&mut g, &f, Phase::Early, culled, &pipelines, &counters);
        if let Some(cull) = cull.as_ref().filter(|_| gpu_cull.occlusion()) {
            // Occlusion culling's phase 2: the pyramid from phase 1's depth, then the newly visible.
            let hiz: &HiZ = hiz;
            let pyramid = hiz.add(&mut g, &f)?;
            gpu_cull.add_late(&mut g, cull, hiz, &pyramid);
            gbuffer.add(&mut g, &f, Phase::Late, culled, &pipelines, &counters);
        }
        if let Some(cull) = cull.as_ref().filter(|_| scene.debug.bounds) {
            gpu_cull.add_status_copy(&mut g, cull);
        }
        match &scene.ssao {
            Some(settings) => registry.with::<SsaoPass>(|ssao| ssao.add(&mut g, &f, settings)),
            None => lighting.add_neutral_ao(&mut g, &f),
        }
        lighting.add(&mut g, &f);
        forward.add(&mut g, &f, &pipelines);
        add_post(&mut g, &f, tonemap, taa, bloom, post_chain)?;
        if scene.debug.is_active() {
            let fates = gpu_culled.then(|| GpuFates {
                status: gpu_cull.last_status(),
                bucket_of_object: &gpu.objects.buckets.bucket_of_object,
            });
            debug.add(&mut g, &f, fates)?;
        }
        split.add(&mut g, &f, device, overlays.split)?;
        if let Some(pixel) = overlays.probe_pixel {
            probe.add(&mut g, &f, pixel);
        }
        if registry.wants_more() {
            return Ok(Declared::MakePasses);
        }
        // Every reader of the targets is declared (the HUD and the panel only draw over the
        // output): do the targets share memory as this frame's passes allow?
        if let Some(lives) = g.transients_to_remake(targets.unplanned())? {
            return Ok(Declared::Replan(lives));
        }
        let hud_upload_bytes = match overlays.hud_text.as_deref() {
            Some(text) => hud.add(&mut g, &f, text)?,
            None => 0,
        };
        if let Some(ui) = overlays.panel.take() {
            panel.add(&mut g, &f, ui)?;
        }
        if let Some(present) = present {
            add_present(&mut g, &f, present, present_draw)?;
        }
        let passes = g.declarations().count();
        *last_graph = describe_graph.then(|| GraphView::of(&g));
        let declare_ms = declaring.elapsed().as_secs_f64() * 1e3;
        let executed = g.execute_reusing(ctx, graph_reuse)?;
        let graph = GraphStats {
            passes,
            culled: executed.culled.len(),
            resources: executed.resources,
            barriers: executed.barriers,
            transient_bytes: executed.aliasing.transient_bytes,
            aliased_bytes: executed.aliasing.aliased_bytes,
            planned_bytes: executed.aliasing.planned_bytes,
            target_memory: targets.memory,
            declare_ms,
            plan_ms: executed.plan_ms,
        };
        Ok(Declared::Recorded(Recorded {
            gbuffer: counters.get(),
            shadow_draws: shadow_draws.get(),
            hud_upload_bytes,
            graph,
            shadow_views,
        }))
    }
}

/// What declaring a frame came to.
enum Declared {
    Recorded(Recorded),
    /// A pass was asked for that is not made yet: made before the frame is declared again.
    MakePasses,
    /// The targets must be made again for these lives before the frame is recorded.
    Replan(FrameLives),
}

/// The post passes: (bloom,) tonemap with sky and fog, (TAA,) then the LDR chain, ping-ponging
/// between `ldr_a` and `ldr_b` and ending in `output`.
fn add_post<'a>(
    g: &mut Graph<'a>,
    f: &FrameRefs<'a>,
    tonemap: &'a TonemapPass,
    taa: &'a mut TaaPass,
    bloom: &'a mut BloomPass,
    post_chain: &'a mut PostChain,
) -> VkResult<()> {
    let effects: Vec<PostEffect> = f.scene.post.iter().filter(|e| PostChain::supports(e)).cloned().collect();
    // With bloom in the list: sky and fog into HDR, bloom, its result back in `hdr`.
    let stage = bloom.add(g, f, tonemap)?;
    let into = if effects.is_empty() { (&f.targets.output, f.ids.output) } else { (&f.targets.ldr_a, f.ids.ldr_a) };
    if f.scene.taa {
        tonemap.add(g, f, "post/tonemap", (&f.targets.taa_input, f.ids.taa_input), stage);
        taa.add(g, f, into)?;
    } else {
        tonemap.add(g, f, "post/tonemap", into, stage);
    }
    post_chain.add(g, f, effects)
}
