//! The deferred lighting resolve: one full-screen triangle reads the G-buffer and every light
//! from the frame's storage buffer and writes HDR radiance.

use crate::render::frame_refs::FrameRefs;
use crate::render::gpu_types::GpuLight;
use crate::render::graph::{Graph, Queue};
use crate::render::lit_bindings::{ibl_writes, shadow_writes, BINDING_IBL_FIRST, IBL_VIEWS};
use crate::render::pass::{record_fullscreen_on_geometry, PassContext};
use crate::render::shadow::maps::ShadowMaps;
use crate::render::targets::{Targets, DEPTH_FORMAT, HDR_FORMAT};
use crate::render::variants::Variants;
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Device, Sampler, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

/// Set 1 bindings: albedo+metallic, normal+roughness, emissive+AO, depth, screen-space AO,
/// then the shadow-map array and the point-light cube faces as a 2D array, then the
/// environment's prefiltered cube, irradiance cube and DFG table (src/render/resources/ibl/).
const INPUTS: u32 = BINDING_IBL_FIRST + IBL_VIEWS;
/// The scene depth, sampled while the pass also tests against it.
const BINDING_DEPTH: u32 = 3;

/// What a frame's resolve compiles in (`common/lighting_resolve.glsl`'s specialisation
/// constants, and `lighting_hard.frag` without soft shadows): llvmpipe pays for a branch's body
/// whenever a group of pixels meets it, taken or not, so code for what the frame lacks costs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LightingVariant {
    /// Some light has contact-hardening soft shadows (the PCSS blocker search).
    soft: bool,
    /// Bits 1 << kind: the lights' kinds (bits 0-2) and the shadowed lights' kinds (bits 4-6).
    light_kinds: u32,
    /// An environment lights the frame (image-based lighting), not the constant ambient.
    environment: bool,
}

impl LightingVariant {
    /// The variant for a frame with `lights`, lit by an environment or not.
    pub fn of(lights: &[GpuLight], environment: bool) -> LightingVariant {
        let mut light_kinds = 0;
        for light in lights {
            let bit = 1u32 << (light.direction_kind.w as u32).min(2);
            light_kinds |= bit;
            if light.cone.z >= 0.0 {
                light_kinds |= bit << 4;
            }
        }
        let soft = lights.iter().any(|l| l.cone.z >= 0.0 && l.shadow.w > 0.0);
        LightingVariant { soft, light_kinds, environment }
    }
}

pub struct LightingPass {
    /// One pipeline per variant in use, made on first use and kept for the pass's life.
    variants: Variants<LightingVariant, Pipeline>,
    cache: Arc<PipelineCache>,
    /// The variant [`LightingPass::select`] chose for this frame.
    current: LightingVariant,
    desc: GraphicsPipelineDesc,
    layout: PipelineLayout,
    set: vk::DescriptorSet,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    /// Nearest: inputs are read with texelFetch, and depth formats cannot be filtered linearly
    /// on lavapipe anyway.
    sampler: Sampler,
    shadow_views: (vk::ImageView, vk::ImageView),
}

impl LightingPass {
    pub fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        frame_layout: &DescriptorSetLayout,
        targets: &Targets,
        shadows: &ShadowMaps,
    ) -> VkResult<LightingPass> {
        let bindings: Vec<_> = (0..INPUTS)
            .map(|b| (b, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT))
            .collect();
        let set_layout = DescriptorSetLayout::new(device, "lighting inputs", &bindings)?;
        let pool = DescriptorPool::new(device, "lighting", 1, &[(vk::DescriptorType::COMBINED_IMAGE_SAMPLER, INPUTS)])?;
        let set = pool.allocate(&set_layout, "lighting inputs")?;
        let layout = PipelineLayout::graphics(device, "lighting layout", &[frame_layout.raw, set_layout.raw], 0)?;
        // Only pixels with geometry are resolved; the sky's stay cleared (radiance 0, coverage 0)
        // for the composite to fill.
        let mut desc = GraphicsPipelineDesc::new("lighting", shaders::FULLSCREEN_VERT, shaders::LIGHTING_FRAG)
            .on_geometry(DEPTH_FORMAT);
        desc.cull_mode = vk::CullModeFlags::NONE;
        desc.color_formats = vec![HDR_FORMAT];
        let sampler = Sampler::nearest_clamp(device, "gbuffer nearest")?;
        let shadow_views = (shadows.maps_2d.view, shadows.faces);
        // Until a frame selects its own: no lights, constant ambient.
        let current = LightingVariant { soft: false, light_kinds: 0, environment: false };
        let pass = LightingPass {
            variants: Variants::default(),
            cache: cache.clone(),
            current,
            desc,
            layout,
            set,
            _pool: pool,
            _set_layout: set_layout,
            sampler,
            shadow_views,
        };
        pass.resize(device, targets);
        Ok(pass)
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        self.variants.all_mut().collect()
    }

    /// Resolve variants made so far.
    pub fn variants_created(&self) -> u64 {
        self.variants.created
    }

    /// Chooses the resolve for a frame with `lights`, lit by an environment or not, making its
    /// pipeline the first time it is asked for (a scene change; steady frames make none).
    pub fn select(&mut self, device: &Arc<Device>, lights: &[GpuLight], environment: bool) -> VkResult<()> {
        let variant = LightingVariant::of(lights, environment);
        let (template, layout, cache) = (&self.desc, &self.layout, &self.cache);
        self.variants.get_or_make(variant, |variant| {
            let mut desc = template.clone();
            if !variant.soft {
                desc.name = "lighting hard shadows".into();
                desc.fragment = shaders::LIGHTING_HARD_FRAG;
            }
            desc.fragment_constants = vec![variant.light_kinds, variant.environment as u32];
            Pipeline::graphics(device, layout, &desc, cache)
        })?;
        self.current = variant;
        Ok(())
    }

    /// Points the pass at the (new) targets. The device must be idle.
    pub fn resize(&self, device: &Device, t: &Targets) {
        let views = [
            t.albedo_metallic.image.view,
            t.normal_roughness.image.view,
            t.emissive_ao.image.view,
            t.depth.image.view,
            t.ao.image.view,
        ];
        let writes: Vec<Write> = views
            .iter()
            .enumerate()
            .map(|(i, &view)| {
                let (binding, sampler) = (i as u32, self.sampler.raw);
                if binding == BINDING_DEPTH {
                    Write::SampledTestedDepth { binding, view, sampler }
                } else {
                    Write::SampledImage { binding, view, sampler }
                }
            })
            .collect();
        update_set(device, self.set, &writes);
    }

    /// Points the pass at (new) shadow maps. The device must be idle.
    pub fn set_shadow_maps(&mut self, device: &Device, shadows: &ShadowMaps) {
        self.shadow_views = (shadows.maps_2d.view, shadows.faces);
        update_set(device, self.set, &shadow_writes(self.shadow_views, self.sampler.raw));
    }

    /// Points the pass at an environment's (prefiltered, irradiance, DFG) views, sampled with
    /// `sampler`. The device must be idle.
    pub fn set_ibl(&mut self, device: &Device, views: [vk::ImageView; 3], sampler: vk::Sampler) {
        update_set(device, self.set, &ibl_writes(views, sampler));
    }

    /// Declares `neutral_ao`: with SSAO off, the AO input cleared to 1 (unoccluded).
    pub fn add_neutral_ao<'a>(&'a self, g: &mut Graph<'a>, f: &FrameRefs<'a>) {
        let ao = &f.targets.ao.image;
        g.pass("neutral_ao", Queue::Transfer).untimed().write(f.ids.ao, ImageAccess::TransferDst).record(move |ctx| {
            let one = vk::ClearColorValue { float32: [1.0; 4] };
            // SAFETY: the image is in TRANSFER_DST_OPTIMAL (the pass's access); `cmd` is recording.
            unsafe {
                let layout = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
                ctx.device.raw.cmd_clear_color_image(ctx.cmd, ao.raw, layout, &one, &[ao.full_range()])
            };
            Ok(())
        });
    }

    /// Declares `lighting`: the frame's lights resolved from the G-buffer, AO and shadow maps
    /// into `hdr`, with the variant [`LightingPass::select`] chose.
    pub fn add<'a>(&'a self, g: &mut Graph<'a>, f: &FrameRefs<'a>) {
        let t = f.ids;
        let (targets, set) = (f.targets, f.set);
        g.pass("lighting", Queue::Graphics)
            .read(t.albedo_metallic, ImageAccess::FragmentSampled)
            .read(t.normal_roughness, ImageAccess::FragmentSampled)
            .read(t.emissive_ao, ImageAccess::FragmentSampled)
            .read(t.depth, ImageAccess::DepthTestedSampled)
            .read(t.ao, ImageAccess::FragmentSampled)
            .read(f.shadows.maps_2d, ImageAccess::FragmentSampled)
            .read(f.shadows.cube_maps, ImageAccess::FragmentSampled)
            .write(t.hdr, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx| self.record(ctx, targets, set));
    }

    /// Resolves the frame's lights with the variant [`LightingPass::select`] chose.
    fn record(&self, ctx: &PassContext, targets: &Targets, frame_set: vk::DescriptorSet) -> VkResult<()> {
        let Some(pipeline) = self.variants.get(&self.current) else {
            return Err(VkError::Unknown { kind: "lighting variant", id: format!("{:?}", self.current) });
        };
        record_fullscreen_on_geometry(
            ctx,
            targets.hdr.image.view,
            [0.0; 4],
            targets.depth.image.view,
            targets.extent,
            pipeline.raw,
            self.layout.raw,
            &[frame_set, self.set],
        );
        Ok(())
    }
}
