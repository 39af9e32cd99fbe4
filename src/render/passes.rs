//! The passes of a frame, each owning its pipelines and descriptor sets, and [`Passes::record`]:
//! the frame as the list of its passes, in docs/architecture.md's order ("The frame"). Every pass and sub-pass is a
//! labelled, timed span (`PassContext::record_pass`).

use super::bloom::BloomPass;
use super::debug::cull_fate::GpuFates;
use super::debug::{DebugFrame, DebugPass};
use super::forward::ForwardPass;
use super::frame_prep::FramePrep;
use super::gbuffer::{GBufferPass, PassCounters, Phase};
use super::gpu_cull::GpuCull;
use super::gpu_scene::GpuScene;
use super::hiz::HiZ;
use super::hud::HudPass;
use super::lighting::LightingPass;
use super::panel::{PanelFrame, PanelPass};
use super::pass::PassContext;
use super::pipelines::MeshPipelines;
use super::post_chain::{PostChain, Source};
use super::present::{record_present, PresentTarget};
use super::present_draw::PresentDrawPass;
use super::probe::ProbeReadback;
use super::scene_input::RenderScene;
use super::shadow::maps::ShadowMaps;
use super::shadow::ShadowPass;
use super::split::{SplitCompose, SplitStep};
use super::ssao::SsaoPass;
use super::targets::Targets;
use super::tonemap::{TonemapPass, TonemapStage};
use crate::scene::PostEffect;
use crate::vk::descriptor::DescriptorSetLayout;
use crate::vk::pipeline::Pipeline;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Device, VkResult};
use ash::vk;
use std::sync::Arc;

pub struct Passes {
    /// Frustum culling on the GPU: a compute pass writing the indirect draws.
    pub gpu_cull: GpuCull,
    /// The depth pyramid occlusion culling's late pass tests against.
    pub hiz: HiZ,
    pub shadow: ShadowPass,
    pub gbuffer: GBufferPass,
    pub ssao: SsaoPass,
    pub lighting: LightingPass,
    pub forward: ForwardPass,
    pub tonemap: TonemapPass,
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
        let (views, sampler) = gpu.ibl.placeholder_views();
        lighting.set_ibl(device, views, sampler);
        let mut forward = ForwardPass::new(device, frame_layout, material_layout, shadow_maps)?;
        forward.set_ibl(device, views, sampler);
        let hiz = HiZ::new(device, cache, targets)?;
        Ok(Passes {
            gpu_cull: GpuCull::new(device, cache, n, &hiz.read_layout)?,
            hiz,
            shadow: ShadowPass::new(device, cache, frame_layout)?,
            gbuffer: GBufferPass::new(device, frame_layout, material_layout)?,
            ssao: SsaoPass::new(device, cache, frame_layout, targets)?,
            lighting,
            forward,
            tonemap: TonemapPass::new(device, cache, frame_layout, targets)?,
            bloom: BloomPass::new(device, cache)?,
            post_chain: PostChain::new(device, cache, frame_layout, targets)?,
            debug: DebugPass::new(device, cache, frame_layout, n)?,
            hud: HudPass::new(device, cache, n)?,
            panel: PanelPass::new(device, cache, n)?,
            probe: ProbeReadback::new(device, n)?,
            split: SplitCompose::default(),
            present_draw: PresentDrawPass::new(device, cache, targets)?,
            pipelines: MeshPipelines::new(device, cache, gpu.materials.anisotropic_filter()),
        })
    }

    /// Every pipeline of every pass (for shader hot reload).
    pub fn all_pipelines(&mut self) -> Vec<&mut Pipeline> {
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

    /// Pipeline variants made so far: mesh pipelines, lighting resolves and tonemap operators
    /// (a static scene makes none after its first frame).
    pub fn pipelines_created(&self) -> u64 {
        self.pipelines.created() + self.lighting.variants_created() + self.tonemap.variants_created()
    }

    /// Repoints the passes that read screen-sized targets at new ones (the device is idle).
    pub fn resize(&mut self, device: &Device, targets: &Targets) -> VkResult<()> {
        self.hiz.resize(targets)?;
        self.ssao.resize(device, targets);
        self.lighting.resize(device, targets);
        self.tonemap.resize(device, targets);
        self.bloom.resize();
        self.post_chain.resize(device, targets)?;
        self.present_draw.resize(targets);
        Ok(())
    }

    /// Forgets what the passes believe their images hold, after a frame failed mid-recording.
    pub fn forget_contents(&mut self) {
        self.post_chain.forget_contents();
        self.hud.forget_contents();
    }

    /// Records the frame, pass by pass, in the order docs/architecture.md gives.
    pub fn record(&mut self, ctx: &mut PassContext, f: FrameInputs) -> VkResult<Recorded> {
        let Passes {
            gpu_cull,
            hiz,
            shadow,
            gbuffer,
            ssao,
            lighting,
            forward,
            tonemap,
            bloom,
            post_chain,
            debug,
            hud,
            panel,
            probe,
            split,
            present_draw,
            pipelines,
        } = self;
        let FrameInputs {
            device,
            slot,
            number,
            frame_set: set,
            scene,
            prep,
            gpu,
            targets,
            shadow_maps,
            overlays,
            present,
            gpu_culled,
        } = f;
        let (meshes, materials) = (&gpu.meshes, &gpu.materials);
        let (opaque_draws, blended_draws) = prep.opaque_and_blended();

        if gpu_culled {
            ctx.record_pass("cull", |ctx| {
                gpu_cull.record(ctx.device, ctx.cmd, slot);
                Ok(())
            })?;
        }
        let culled_on_gpu = gpu_culled.then_some((&*gpu_cull, slot));
        let shadow_draws = ctx.record_pass("shadow", |ctx| {
            let casters = (&gpu.objects.boxes, &gpu.objects.buckets.shadow_faces[..]);
            shadow.record(ctx, &prep.shadow_plan, shadow_maps, set, scene, casters, meshes, culled_on_gpu)
        })?;
        let counters = ctx.record_pass("gbuffer", |ctx| {
            let opaque = if gpu_culled { &[] } else { opaque_draws };
            gbuffer.record(ctx, targets, set, opaque, culled_on_gpu, Phase::Early, meshes, materials, pipelines)
        })?;
        if gpu_culled && gpu_cull.occlusion() {
            // Occlusion culling's phase 2: the pyramid from phase 1's depth, then the newly visible.
            ctx.record_pass("hiz", |ctx| {
                hiz.record(ctx.device, ctx.cmd, &mut targets.depth);
                Ok(())
            })?;
            ctx.record_pass("cull_late", |ctx| {
                gpu_cull.record_late(ctx.device, ctx.cmd, slot, hiz);
                Ok(())
            })?;
            let late = Some((&*gpu_cull, slot));
            ctx.record_pass("gbuffer_late", |ctx| {
                gbuffer.record(ctx, targets, set, &[], late, Phase::Late, meshes, materials, pipelines)
            })?;
        }
        if gpu_culled && scene.debug.bounds {
            ctx.record_pass("cull_status", |ctx| gpu_cull.record_status_copy(ctx.device, ctx.cmd, slot))?;
        }
        match &scene.ssao {
            Some(settings) => ctx.record_pass("ssao", |ctx| ssao.record(ctx, targets, set, settings))?,
            None => lighting.record_neutral_ao(ctx, targets),
        }
        lighting.select(device, &prep.lights, gpu.ibl.max_lod(scene.environment.as_ref()) > 0.0)?; // made on first use
        ctx.record_pass("lighting", |ctx| lighting.record(ctx, targets, set))?;
        if !blended_draws.is_empty() {
            ctx.record_pass("forward", |ctx| {
                forward.record(ctx, targets, set, blended_draws, meshes, materials, pipelines)
            })?;
        }
        tonemap.select(device, scene)?; // the operator and fog variant, made on first use
        ctx.record_pass("post", |ctx| record_post(ctx, scene, set, targets, tonemap, bloom, post_chain))?;
        // Debug views and overlays, over the finished image; off unless asked for.
        if scene.debug.is_active() {
            let frame = DebugFrame {
                slot,
                scene,
                frame_set: set,
                targets,
                draws: &prep.draws,
                meshes,
                boxes: &gpu.objects.boxes,
                shadow_plan: &prep.shadow_plan,
                shadow_maps,
                gpu_fates: gpu_culled.then(|| GpuFates {
                    status: gpu_cull.last_status(),
                    bucket_of_object: &gpu.objects.buckets.bucket_of_object,
                }),
            };
            ctx.record_pass("debug", |ctx| debug.record(ctx, frame))?;
        }
        if overlays.split != SplitStep::Off {
            ctx.record_pass("split", |ctx| split.record(ctx, device, overlays.split, &mut targets.output))?;
        }
        if let Some(pixel) = overlays.probe_pixel {
            ctx.record_pass("probe", |ctx| {
                probe.record(ctx, slot, pixel, number, targets);
                Ok(())
            })?;
        }
        let mut hud_upload_bytes = 0;
        if let Some(text) = overlays.hud_text.as_deref() {
            let extent = targets.extent;
            ctx.record_pass("hud", |ctx| hud.record(ctx, slot, text, &mut targets.output, extent))?;
            hud_upload_bytes = hud.uploaded_bytes();
        }
        if let Some(ui) = overlays.panel.take() {
            ctx.record_pass("panel", |ctx| panel.record(ctx, slot, &ui, &mut targets.output))?;
        }
        if let Some(present) = present {
            ctx.record_pass("present", |ctx| record_present(ctx, targets, present, present_draw))?;
        }
        Ok(Recorded { gbuffer: counters, shadow_draws, hud_upload_bytes })
    }
}

/// The post pass: (bloom,) tonemap with sky and fog, then the LDR chain, ping-ponging between
/// `ldr_a` and `ldr_b` and ending in `output`.
fn record_post(
    ctx: &mut PassContext,
    scene: &RenderScene,
    set: vk::DescriptorSet,
    targets: &mut Targets,
    tonemap: &TonemapPass,
    bloom: &mut BloomPass,
    post_chain: &mut PostChain,
) -> VkResult<()> {
    let effects: Vec<&PostEffect> = scene.post.iter().filter(|e| PostChain::supports(e)).collect();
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
}
