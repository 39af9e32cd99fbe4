//! Screen-space ambient occlusion: a hemisphere-sampling pass into `ao_raw` (full or half
//! resolution) and a bilateral blur into `ao`, which the lighting pass multiplies into ambient
//! light only.

use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Queue};
use crate::render::pass::{record_fullscreen, record_fullscreen_on_geometry, PassContext};
use crate::render::passes::registry::{FramePass, MakePass, PassSetup};
use crate::render::scene_input::SsaoSettings;
use crate::render::targets::{Targets, AO_FORMAT, AO_RAW_FORMAT, DEPTH_FORMAT};
use crate::shaders;
use crate::vk::barrier::{BufferAccess, ImageAccess};
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::upload::upload_buffer;
use crate::vk::{Buffer, Device, Sampler, VkResult};
use ash::vk;
use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec4};
use std::sync::Arc;

/// The kernel's size in the shader's uniform block.
pub const MAX_SAMPLES: usize = 64;
/// Depth bias (view-space units) against self-occlusion on flat surfaces, for a radius of 0.5
/// and more; smaller radii get [`BIAS_PER_RADIUS`] of theirs, so a model a tenth of a
/// millimetre across (its radius scaled to it) is occluded as a model in metres is.
const BIAS: f32 = 0.025;
const BIAS_PER_RADIUS: f32 = BIAS / 0.5;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct SamplePush {
    sample_count: u32,
    radius: f32,
    bias: f32,
    scale: u32,
}

/// Push constants of the blur (`BlurPush`): its own layout, not a prefix of the sampler's.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct BlurPush {
    scale: u32,
    pad: [u32; 3],
}

/// The radical inverse of `i` in `base` (van der Corput): a low-discrepancy sequence in [0, 1).
fn radical_inverse(mut i: usize, base: usize) -> f32 {
    let (mut value, mut scale) = (0.0, 1.0 / base as f32);
    while i > 0 {
        value += (i % base) as f32 * scale;
        i /= base;
        scale /= base as f32;
    }
    value
}

/// Hemisphere sample offsets (z up, unit radius), more of them near the centre: length
/// `lerp(0.1, 1, u^2)` as in the reference implementations. Heights (cos theta, uniform over the
/// hemisphere) and lengths come from two low-discrepancy sequences and azimuths from the golden
/// angle, so every prefix of the kernel (the shader uses the first `samples`) covers the whole
/// hemisphere. Deterministic (no RNG), so renders are reproducible.
pub fn hemisphere_kernel(n: usize) -> Vec<Vec4> {
    (0..n)
        .map(|i| {
            let cos_theta = 1.0 - 0.95 * radical_inverse(i + 1, 2);
            let sin_theta = (1.0 - cos_theta * cos_theta).sqrt();
            let phi = i as f32 * 2.399_963;
            let dir = Vec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta);
            let scale = 0.1 + 0.9 * radical_inverse(i + 1, 3).powi(2);
            (dir * scale).extend(0.0)
        })
        .collect()
}

/// What the sample pass writes for the sky (`ssao.frag`): unoccluded, no surface (view z 0).
const SKY_AO_RAW: [f32; 4] = [1.0, 0.0, 0.0, 0.0];
/// What the blur writes for the sky: unoccluded.
const SKY_AO: [f32; 4] = [1.0; 4];

pub struct SsaoPass {
    /// Full resolution: bounded to the pixels geometry covers by a read-only depth test
    /// (`pass::record_fullscreen_on_geometry`), so the sky's pixels run no shader.
    sample_pipeline: Pipeline,
    /// Half resolution (`ssao.half_res`): the depth is not the target's size, so every pixel
    /// runs and the shader marks the sky's itself.
    sample_half_pipeline: Pipeline,
    /// Full resolution and bounded to geometry, like `sample_pipeline`.
    blur_pipeline: Pipeline,
    sample_layout: PipelineLayout,
    blur_layout: PipelineLayout,
    sample_set: vk::DescriptorSet,
    blur_set: vk::DescriptorSet,
    _pool: DescriptorPool,
    _sample_set_layout: DescriptorSetLayout,
    _blur_set_layout: DescriptorSetLayout,
    kernel: Buffer,
    nearest: Sampler,
}

impl MakePass for SsaoPass {
    /// Made the first frame that asks for SSAO (`Passes::record`).
    fn make(setup: &PassSetup) -> VkResult<SsaoPass> {
        let PassSetup { device, cache, frame_layout, targets } = *setup;
        let (f, sampled) = (vk::ShaderStageFlags::FRAGMENT, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let sample_set_layout = DescriptorSetLayout::new(
            device,
            "ssao inputs",
            &[(0, sampled, f), (1, sampled, f), (2, vk::DescriptorType::UNIFORM_BUFFER, f)],
        )?;
        let blur_set_layout =
            DescriptorSetLayout::new(device, "ssao blur inputs", &[(0, sampled, f), (1, sampled, f), (2, sampled, f)])?;
        let pool = DescriptorPool::new(device, "ssao", 2, &[(sampled, 5), (vk::DescriptorType::UNIFORM_BUFFER, 1)])?;
        let sample_set = pool.allocate(&sample_set_layout, "ssao inputs")?;
        let blur_set = pool.allocate(&blur_set_layout, "ssao blur inputs")?;
        let push = std::mem::size_of::<SamplePush>() as u32;
        let sample_layout =
            PipelineLayout::graphics(device, "ssao layout", &[frame_layout, sample_set_layout.raw], push)?;
        let blur_layout =
            PipelineLayout::graphics(device, "ssao blur layout", &[frame_layout, blur_set_layout.raw], push)?;
        let pipeline = |name, fragment, layout: &PipelineLayout, format, on_geometry: bool| {
            let mut desc = GraphicsPipelineDesc::new(name, shaders::FULLSCREEN_VERT, fragment);
            if on_geometry {
                desc = desc.on_geometry(DEPTH_FORMAT);
            }
            desc.cull_mode = vk::CullModeFlags::NONE;
            desc.color_formats = vec![format];
            Pipeline::graphics(device, layout, &desc, cache)
        };
        let kernel = upload_buffer(
            device,
            "ssao kernel",
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            bytemuck::cast_slice(&hemisphere_kernel(MAX_SAMPLES)),
            BufferAccess::ShaderRead,
        )?;
        let pass = SsaoPass {
            sample_pipeline: pipeline("ssao", shaders::SSAO_FRAG, &sample_layout, AO_RAW_FORMAT, true)?,
            sample_half_pipeline: pipeline("ssao half", shaders::SSAO_FRAG, &sample_layout, AO_RAW_FORMAT, false)?,
            blur_pipeline: pipeline("ssao blur", shaders::SSAO_BLUR_FRAG, &blur_layout, AO_FORMAT, true)?,
            sample_layout,
            blur_layout,
            sample_set,
            blur_set,
            _pool: pool,
            _sample_set_layout: sample_set_layout,
            _blur_set_layout: blur_set_layout,
            kernel,
            nearest: Sampler::nearest_clamp(device, "ssao nearest")?,
        };
        pass.point_at(device, targets);
        Ok(pass)
    }
}

impl FramePass for SsaoPass {
    fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        vec![&mut self.sample_pipeline, &mut self.sample_half_pipeline, &mut self.blur_pipeline]
    }

    fn resize(&mut self, device: &Arc<Device>, targets: &Targets) -> VkResult<()> {
        self.point_at(device, targets);
        Ok(())
    }
}

impl SsaoPass {
    /// Points the sets at the (new) targets. The device must be idle.
    fn point_at(&self, device: &Device, t: &Targets) {
        let s = self.nearest.raw;
        let depth = t.depth.image.view;
        let sample_depth = if Self::samples_on_geometry(t) {
            Write::SampledTestedDepth { binding: 0, view: depth, sampler: s }
        } else {
            Write::SampledImage { binding: 0, view: depth, sampler: s }
        };
        update_set(
            device,
            self.sample_set,
            &[
                sample_depth,
                Write::SampledImage { binding: 1, view: t.normal_roughness.image.view, sampler: s },
                Write::UniformBuffer { binding: 2, buffer: self.kernel.raw, range: self.kernel.size },
            ],
        );
        update_set(
            device,
            self.blur_set,
            &[
                Write::SampledImage { binding: 0, view: t.ao_raw.image.view, sampler: s },
                Write::SampledTestedDepth { binding: 1, view: depth, sampler: s },
                Write::SampledImage { binding: 2, view: t.normal_roughness.image.view, sampler: s },
            ],
        );
    }

    /// Whether the sample pass is at the depth's resolution, so it can test against it.
    fn samples_on_geometry(t: &Targets) -> bool {
        t.ao_extent == t.extent
    }

    /// Declares `ssao/sample` and `ssao/blur`. Where no geometry is, the targets keep their
    /// clear values, which are what the shaders write for the sky: AO 1 and view z 0 (no
    /// surface).
    pub fn add<'a>(&'a self, g: &mut Graph<'a>, f: &FrameRefs<'a>, settings: &SsaoSettings) {
        let (t, targets, set) = (f.ids, f.targets, f.set);
        let scale = targets.extent.width.div_ceil(targets.ao_extent.width).max(1);
        let push = SamplePush {
            sample_count: settings.samples.clamp(1, MAX_SAMPLES as u32),
            radius: settings.radius.max(f32::MIN_POSITIVE),
            bias: BIAS.min(settings.radius * BIAS_PER_RADIUS),
            scale,
        };
        let on_geometry = Self::samples_on_geometry(targets);
        let depth_access = if on_geometry { ImageAccess::DepthTestedSampled } else { ImageAccess::FragmentSampled };
        g.pass("ssao/sample", Queue::Graphics)
            .read(t.depth, depth_access)
            .read(t.normal_roughness, ImageAccess::FragmentSampled)
            .write(t.ao_raw, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx| {
                self.record_sample(ctx, targets, set, push, on_geometry);
                Ok(())
            });
        g.pass("ssao/blur", Queue::Graphics)
            .read(t.ao_raw, ImageAccess::FragmentSampled)
            .read(t.depth, ImageAccess::DepthTestedSampled)
            .write(t.ao, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx| {
                self.record_blur(ctx, targets, set, scale);
                Ok(())
            });
    }

    fn record_sample(
        &self,
        ctx: &PassContext,
        t: &Targets,
        frame_set: vk::DescriptorSet,
        push: SamplePush,
        on_geometry: bool,
    ) {
        // SAFETY: `cmd` is recording; the push range covers the fragment stage.
        unsafe {
            ctx.device.raw.cmd_push_constants(
                ctx.cmd,
                self.sample_layout.raw,
                self.sample_layout.push_stages,
                0,
                bytemuck::bytes_of(&push),
            )
        };
        let sets = [frame_set, self.sample_set];
        if on_geometry {
            let (view, depth) = (t.ao_raw.image.view, t.depth.image.view);
            let (pipeline, layout) = (self.sample_pipeline.raw, self.sample_layout.raw);
            record_fullscreen_on_geometry(ctx, view, SKY_AO_RAW, depth, t.extent, pipeline, layout, &sets);
        } else {
            let (pipeline, layout) = (self.sample_half_pipeline.raw, self.sample_layout.raw);
            record_fullscreen(ctx, t.ao_raw.image.view, t.ao_extent, pipeline, layout, &sets);
        }
    }

    fn record_blur(&self, ctx: &PassContext, t: &Targets, frame_set: vk::DescriptorSet, scale: u32) {
        let blur = BlurPush { scale, pad: [0; 3] };
        // SAFETY: `cmd` is recording; the push range covers the fragment stage.
        unsafe {
            ctx.device.raw.cmd_push_constants(
                ctx.cmd,
                self.blur_layout.raw,
                self.blur_layout.push_stages,
                0,
                bytemuck::bytes_of(&blur),
            )
        };
        let (pipeline, layout) = (self.blur_pipeline.raw, self.blur_layout.raw);
        let (view, depth) = (t.ao.image.view, t.depth.image.view);
        record_fullscreen_on_geometry(
            ctx,
            view,
            SKY_AO,
            depth,
            t.extent,
            pipeline,
            layout,
            &[frame_set, self.blur_set],
        );
    }
}
