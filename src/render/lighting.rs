//! The deferred lighting resolve: one full-screen triangle reads the G-buffer and every light
//! from the frame's storage buffer and writes HDR radiance.

use super::gpu_types::GpuLight;
use super::pass::{record_fullscreen, PassContext};
use super::shadow::maps::ShadowMaps;
use super::targets::{Targets, HDR_FORMAT};
use crate::shaders;
use crate::vk::barrier::{cmd_barriers, ImageAccess};
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::{Device, Sampler, VkResult};
use ash::vk;
use std::sync::Arc;

/// Set 1 bindings: albedo+metallic, normal+roughness, emissive+AO, depth, screen-space AO,
/// then the shadow-map array and the point-light cube faces as a 2D array, then the
/// environment's prefiltered cube, irradiance cube and DFG table (src/render/ibl/).
const INPUTS: u32 = 10;
const BINDING_SHADOW_MAPS: u32 = 5;
const BINDING_SHADOW_FACES: u32 = 6;
const BINDING_IBL_FIRST: u32 = 7;

pub struct LightingPass {
    pipeline: Pipeline,
    /// The same resolve without the soft-shadow (PCSS) code, for frames where no light has it:
    /// llvmpipe pays for a branch's body even where no pixel takes it.
    hard_shadows: Pipeline,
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
        let layout = PipelineLayout::new(device, "lighting layout", &[frame_layout.raw, set_layout.raw], 0)?;
        let mut desc = GraphicsPipelineDesc::new("lighting", shaders::FULLSCREEN_VERT, shaders::LIGHTING_FRAG);
        desc.cull_mode = vk::CullModeFlags::NONE;
        desc.color_formats = vec![HDR_FORMAT];
        let pipeline = Pipeline::graphics(device, &layout, &desc)?;
        desc.name = "lighting hard shadows".into();
        desc.fragment = shaders::LIGHTING_HARD_FRAG;
        let hard_shadows = Pipeline::graphics(device, &layout, &desc)?;
        let sampler = Sampler::nearest_clamp(device, "gbuffer nearest")?;
        let shadow_views = (shadows.maps_2d.view, shadows.faces);
        let pass = LightingPass {
            pipeline,
            hard_shadows,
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
        vec![&mut self.pipeline, &mut self.hard_shadows]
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
            .map(|(i, &view)| Write::SampledImage { binding: i as u32, view, sampler: self.sampler.raw })
            .collect();
        update_set(device, self.set, &writes);
    }

    /// Points the pass at (new) shadow maps. The device must be idle.
    pub fn set_shadow_maps(&mut self, device: &Device, shadows: &ShadowMaps) {
        self.shadow_views = (shadows.maps_2d.view, shadows.faces);
        let s = self.sampler.raw;
        update_set(
            device,
            self.set,
            &[
                Write::SampledImage { binding: BINDING_SHADOW_MAPS, view: self.shadow_views.0, sampler: s },
                Write::SampledImage { binding: BINDING_SHADOW_FACES, view: self.shadow_views.1, sampler: s },
            ],
        );
    }

    /// Points the pass at an environment's (prefiltered, irradiance, DFG) views, sampled with
    /// `sampler`. The device must be idle.
    pub fn set_ibl(&mut self, device: &Device, views: [vk::ImageView; 3], sampler: vk::Sampler) {
        let writes: Vec<Write> = views
            .iter()
            .enumerate()
            .map(|(i, &view)| Write::SampledImage { binding: BINDING_IBL_FIRST + i as u32, view, sampler })
            .collect();
        update_set(device, self.set, &writes);
    }

    /// With SSAO off, the AO input is cleared to 1 (unoccluded).
    pub fn record_neutral_ao(&self, ctx: &PassContext, targets: &mut Targets) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        cmd_barriers(d, cmd, &[targets.ao.discard_to(ImageAccess::TransferDst)], &[]);
        let one = vk::ClearColorValue { float32: [1.0; 4] };
        let range = targets.ao.image.full_range();
        // SAFETY: the image is in TRANSFER_DST_OPTIMAL (barrier above); `cmd` is recording.
        unsafe {
            d.cmd_clear_color_image(cmd, targets.ao.image.raw, vk::ImageLayout::TRANSFER_DST_OPTIMAL, &one, &[range])
        };
    }

    /// Resolves the frame's `lights` (the variant without soft shadows where none has them).
    pub fn record(
        &self,
        ctx: &PassContext,
        targets: &mut Targets,
        frame_set: vk::DescriptorSet,
        lights: &[GpuLight],
    ) -> VkResult<()> {
        let soft = lights.iter().any(|l| l.cone.z >= 0.0 && l.shadow.w > 0.0);
        let pipeline = if soft { &self.pipeline } else { &self.hard_shadows };
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let barriers = [
            targets.albedo_metallic.transition(ImageAccess::FragmentSampled),
            targets.normal_roughness.transition(ImageAccess::FragmentSampled),
            targets.emissive_ao.transition(ImageAccess::FragmentSampled),
            targets.depth.transition(ImageAccess::FragmentSampled),
            targets.ao.transition(ImageAccess::FragmentSampled),
            targets.hdr.discard_to(ImageAccess::ColorAttachmentWrite),
        ];
        cmd_barriers(d, cmd, &barriers, &[]);
        record_fullscreen(
            ctx,
            targets.hdr.image.view,
            targets.extent,
            pipeline.raw,
            self.layout.raw,
            &[frame_set, self.set],
        );
        Ok(())
    }
}
