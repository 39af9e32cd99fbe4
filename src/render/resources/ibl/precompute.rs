//! The one-off IBL compute passes, recorded into one command buffer under the timed pass `ibl`:
//! `ibl/cube` (equirectangular to cube), `ibl/mips` (the cube's mip chain, 2 x 2 means),
//! `ibl/prefilter` (GGX), `ibl/sheen` (Charlie), `ibl/irradiance` and, the first time only, `ibl/dfg`.

use super::{
    EnvironmentMaps, IblDesc, DFG_SAMPLES, DFG_SIZE, ENVIRONMENT_MAX_FACE, IBL_FORMAT, IRRADIANCE_FACE,
    IRRADIANCE_SOURCE_FACE, PREFILTERED_FACE, PREFILTERED_MIPS, PREFILTER_SAMPLES,
};
use crate::assets::environment::EnvironmentImage;
use crate::render::cpu_timeline::CpuTimeline;
use crate::render::pass::PassContext;
use crate::shaders;
use crate::vk::barrier::{cmd_barriers, image_barrier, ImageAccess};
use crate::vk::command::submit_and_wait;
use crate::vk::compute::ComputePipeline;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::image::SubView;
use crate::vk::pipeline::PipelineLayout;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::query::TimestampQueries;
use crate::vk::upload::upload_image;
use crate::vk::{Device, Image, ImageDesc, Sampler, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

const BINDING_SOURCE: u32 = 0;
const BINDING_TARGET: u32 = 1;
/// Compute workgroups are 8 x 8 texels (the shaders' local size).
const GROUP: u32 = 8;

/// The compute pipelines and what they bind: one set per dispatch (source, target mip).
struct Kernels {
    sets: Vec<vk::DescriptorSet>,
    cube: ComputePipeline,
    downsample: ComputePipeline,
    prefilter: ComputePipeline,
    irradiance: ComputePipeline,
    dfg: ComputePipeline,
    layout: PipelineLayout,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
}

impl Kernels {
    fn new(device: &Arc<Device>, cache: &PipelineCache, sets: u32) -> VkResult<Kernels> {
        let stage = vk::ShaderStageFlags::COMPUTE;
        let set_layout = DescriptorSetLayout::new(
            device,
            "ibl precompute",
            &[
                (BINDING_SOURCE, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, stage),
                (BINDING_TARGET, vk::DescriptorType::STORAGE_IMAGE, stage),
            ],
        )?;
        let pool = DescriptorPool::new(
            device,
            "ibl precompute",
            sets,
            &[(vk::DescriptorType::COMBINED_IMAGE_SAMPLER, sets), (vk::DescriptorType::STORAGE_IMAGE, sets)],
        )?;
        let sets = (0..sets).map(|i| pool.allocate(&set_layout, &format!("ibl set {i}"))).collect::<VkResult<_>>()?;
        let layout = PipelineLayout::compute(device, "ibl precompute", &[set_layout.raw], 32)?;
        Ok(Kernels {
            sets,
            cube: ComputePipeline::new(device, "ibl/cube", &layout, &shaders::IBL_CUBE_COMP, cache)?,
            downsample: ComputePipeline::new(device, "ibl/mips", &layout, &shaders::IBL_DOWNSAMPLE_COMP, cache)?,
            prefilter: ComputePipeline::new(device, "ibl/prefilter", &layout, &shaders::IBL_PREFILTER_COMP, cache)?,
            irradiance: ComputePipeline::new(device, "ibl/irradiance", &layout, &shaders::IBL_IRRADIANCE_COMP, cache)?,
            dfg: ComputePipeline::new(device, "ibl/dfg", &layout, &shaders::IBL_DFG_COMP, cache)?,
            layout,
            _pool: pool,
            _set_layout: set_layout,
        })
    }

    /// Runs `pipeline` over `size` x `size` texels of `layers` layers with set `set`.
    fn dispatch(
        &self,
        ctx: &PassContext,
        pipeline: &ComputePipeline,
        set: usize,
        push: &[u32],
        size: u32,
        layers: u32,
    ) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let groups = size.div_ceil(GROUP);
        // SAFETY: `cmd` is recording; the set's images were transitioned by the caller.
        unsafe {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.layout.raw, 0, &[self.sets[set]], &[]);
            d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::cast_slice(push));
            d.cmd_dispatch(cmd, groups, groups, layers);
        }
    }
}

/// `ibl/prefilter`'s `distribution`: GGX for the specular cube, Charlie for the sheen cube.
const DISTRIBUTION_GGX: u32 = 0;
const DISTRIBUTION_CHARLIE: u32 = 1;

fn cube_desc(name: &str, size: u32, mips: u32, usage: vk::ImageUsageFlags) -> ImageDesc<'_> {
    let mut desc = ImageDesc::new_2d(name, vk::Extent2D { width: size, height: size }, IBL_FORMAT, usage);
    desc.mip_levels = mips;
    desc.layers = 6;
    desc.cube = true;
    desc
}

fn mip_range(image: &Image, mip: u32, count: u32) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(vk::ImageAspectFlags::COLOR)
        .base_mip_level(mip)
        .level_count(count)
        .base_array_layer(0)
        .layer_count(image.layers)
}

fn barrier(ctx: &PassContext, image: &Image, range: vk::ImageSubresourceRange, from: ImageAccess, to: ImageAccess) {
    cmd_barriers(&ctx.device.raw, ctx.cmd, &[], &[image_barrier(image.raw, range, from, to)], &[]);
}

/// The smallest environment face: the prefiltered cube's six mips need 32 texels.
const MIN_ENVIRONMENT_FACE: u32 = 32;

/// The face size of the environment cube for a map `width` texels around.
pub fn environment_face(width: u32) -> u32 {
    (width / 4).max(1).next_power_of_two().clamp(MIN_ENVIRONMENT_FACE, ENVIRONMENT_MAX_FACE)
}

/// Precomputes one environment (and the DFG table when `with_dfg`), waiting for the GPU.
pub fn run(
    device: &Arc<Device>,
    cache: &PipelineCache,
    image: &EnvironmentImage,
    desc: &IblDesc,
    with_dfg: bool,
) -> VkResult<(EnvironmentMaps, Option<Image>, super::OneOffReport)> {
    let mut cpu = CpuTimeline::start();
    if image.width == 0 || image.height == 0 || image.texels.len() != (image.width * image.height) as usize {
        return Err(VkError::InvalidData {
            what: image.name.clone(),
            problem: "environment image has no texels".into(),
        });
    }
    // TRANSFER_SRC on all: tests and debugging read them back.
    let storage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_SRC;
    let source_desc = ImageDesc::new_2d(
        &image.name,
        vk::Extent2D { width: image.width, height: image.height },
        vk::Format::R32G32B32A32_SFLOAT,
        vk::ImageUsageFlags::SAMPLED,
    );
    let source = upload_image(device, &source_desc, &[vec![bytemuck::cast_slice(&image.texels)]])?;
    cpu.lap("upload");

    let face = environment_face(image.width);
    let env_mips = face.ilog2() + 1;
    let mut environment = Image::new(device, &cube_desc("environment cube", face, env_mips, storage))?;
    let pre_face = PREFILTERED_FACE.min(face);
    let mut prefiltered = Image::new(device, &cube_desc("prefiltered cube", pre_face, PREFILTERED_MIPS, storage))?;
    let mut sheen = Image::new(device, &cube_desc("sheen cube", pre_face, PREFILTERED_MIPS, storage))?;
    let mut irradiance = Image::new(device, &cube_desc("irradiance cube", IRRADIANCE_FACE, 1, storage))?;
    let mut dfg = if with_dfg {
        let extent = vk::Extent2D { width: DFG_SIZE, height: DFG_SIZE };
        Some(Image::new(device, &ImageDesc::new_2d("dfg table", extent, IBL_FORMAT, storage))?)
    } else {
        None
    };

    // Views: storage views of every target mip, sampled through each image's full view.
    let store = |mip| SubView::Mip { mip, cube: false };
    let env_store: Vec<vk::ImageView> =
        (0..env_mips).map(|m| environment.sub_view(store(m))).collect::<VkResult<_>>()?;
    let pre_store: Vec<vk::ImageView> =
        (0..PREFILTERED_MIPS).map(|m| prefiltered.sub_view(store(m))).collect::<VkResult<_>>()?;
    let sheen_store: Vec<vk::ImageView> =
        (0..PREFILTERED_MIPS).map(|m| sheen.sub_view(store(m))).collect::<VkResult<_>>()?;
    let irr_store = irradiance.sub_view(store(0))?;
    let dfg_store = dfg.as_mut().map(|d| d.sub_view(store(0))).transpose()?;

    // Sets: the cube, each lower environment mip, each prefiltered and sheen mip, irradiance, dfg.
    let kernels = Kernels::new(device, cache, 2 + env_mips + 2 * PREFILTERED_MIPS)?;
    let equirect_sampler = Sampler::new(
        device,
        "ibl equirect",
        &vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .address_mode_u(vk::SamplerAddressMode::REPEAT)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE),
    )?;
    let cube_sampler = Sampler::trilinear_clamp(device, "ibl source")?;
    let sampled = |view, sampler: &Sampler| Write::SampledImage { binding: BINDING_SOURCE, view, sampler: sampler.raw };
    let target = |view| Write::StorageImage { binding: BINDING_TARGET, view };
    let s = &kernels.sets;
    update_set(device, s[0], &[sampled(source.view, &equirect_sampler), target(env_store[0])]);
    for m in 1..env_mips as usize {
        update_set(device, s[m], &[sampled(env_store[m - 1], &cube_sampler), target(env_store[m])]);
    }
    let pre_set = env_mips as usize;
    for (m, view) in pre_store.iter().enumerate() {
        update_set(device, s[pre_set + m], &[sampled(environment.view, &cube_sampler), target(*view)]);
    }
    let sheen_set = pre_set + PREFILTERED_MIPS as usize;
    for (m, view) in sheen_store.iter().enumerate() {
        update_set(device, s[sheen_set + m], &[sampled(environment.view, &cube_sampler), target(*view)]);
    }
    let irr_set = sheen_set + PREFILTERED_MIPS as usize;
    update_set(device, s[irr_set], &[sampled(environment.view, &cube_sampler), target(irr_store)]);
    if let Some(view) = &dfg_store {
        update_set(device, s[irr_set + 1], &[sampled(environment.view, &cube_sampler), target(*view)]);
    }

    let mut timestamps = TimestampQueries::new(device, "ibl timestamps", 16)?;
    cpu.lap("prepare");
    let radians = desc.rotation_degrees.to_radians();
    submit_and_wait(device, "ibl precompute", |cmd| {
        if let Some(t) = timestamps.as_mut() {
            t.reset(cmd);
        }
        let mut ctx = PassContext::new(device, cmd, timestamps.as_mut());
        ctx.record_pass("ibl", |ctx| {
            let full = |image: &Image| mip_range(image, 0, image.mip_levels);
            let src_range = vk::ImageSubresourceRange::default()
                .aspect_mask(vk::ImageAspectFlags::COLOR)
                .level_count(1)
                .layer_count(1);
            ctx.record_pass("cube", |ctx| {
                barrier(ctx, &source, src_range, ImageAccess::FragmentSampled, ImageAccess::ComputeSampled);
                barrier(
                    ctx,
                    &environment,
                    mip_range(&environment, 0, 1),
                    ImageAccess::Undefined,
                    ImageAccess::ComputeStorage,
                );
                let push = [face, desc.intensity.to_bits(), radians.cos().to_bits(), radians.sin().to_bits()];
                kernels.dispatch(ctx, &kernels.cube, 0, &push, face, 6);
                Ok(())
            })?;
            ctx.record_pass("mips", |ctx| {
                for mip in 1..env_mips {
                    barrier(
                        ctx,
                        &environment,
                        mip_range(&environment, mip - 1, 1),
                        ImageAccess::ComputeStorage,
                        ImageAccess::ComputeSampled,
                    );
                    barrier(
                        ctx,
                        &environment,
                        mip_range(&environment, mip, 1),
                        ImageAccess::Undefined,
                        ImageAccess::ComputeStorage,
                    );
                    let size = (face >> mip).max(1);
                    kernels.dispatch(ctx, &kernels.downsample, mip as usize, &[size], size, 6);
                }
                let last = mip_range(&environment, env_mips - 1, 1);
                barrier(ctx, &environment, last, ImageAccess::ComputeStorage, ImageAccess::ComputeSampled);
                Ok(())
            })?;
            // The GGX cube, then the Charlie one the sheen lobe reads: the same kernel.
            for (name, cube, first_set, distribution) in [
                ("prefilter", &prefiltered, pre_set, DISTRIBUTION_GGX),
                ("sheen", &sheen, sheen_set, DISTRIBUTION_CHARLIE),
            ] {
                ctx.record_pass(name, |ctx| {
                    barrier(ctx, cube, full(cube), ImageAccess::Undefined, ImageAccess::ComputeStorage);
                    for m in 0..PREFILTERED_MIPS {
                        let size = (pre_face >> m).max(1);
                        let roughness = m as f32 / (PREFILTERED_MIPS - 1) as f32;
                        let push = [
                            size,
                            PREFILTER_SAMPLES,
                            roughness.to_bits(),
                            (face as f32).to_bits(),
                            ((env_mips - 1) as f32).to_bits(),
                            distribution,
                        ];
                        kernels.dispatch(ctx, &kernels.prefilter, first_set + m as usize, &push, size, 6);
                    }
                    barrier(ctx, cube, full(cube), ImageAccess::ComputeStorage, ImageAccess::FragmentSampled);
                    Ok(())
                })?;
            }
            ctx.record_pass("irradiance", |ctx| {
                barrier(ctx, &irradiance, full(&irradiance), ImageAccess::Undefined, ImageAccess::ComputeStorage);
                let lod = (face / IRRADIANCE_SOURCE_FACE).ilog2() as f32;
                let push = [IRRADIANCE_FACE, IRRADIANCE_SOURCE_FACE, lod.to_bits()];
                kernels.dispatch(ctx, &kernels.irradiance, irr_set, &push, IRRADIANCE_FACE, 6);
                barrier(ctx, &irradiance, full(&irradiance), ImageAccess::ComputeStorage, ImageAccess::FragmentSampled);
                Ok(())
            })?;
            if let Some(table) = &dfg {
                ctx.record_pass("dfg", |ctx| {
                    barrier(ctx, table, full(table), ImageAccess::Undefined, ImageAccess::ComputeStorage);
                    kernels.dispatch(ctx, &kernels.dfg, irr_set + 1, &[DFG_SIZE, DFG_SAMPLES], DFG_SIZE, 1);
                    barrier(ctx, table, full(table), ImageAccess::ComputeStorage, ImageAccess::FragmentSampled);
                    Ok(())
                })?;
            }
            barrier(ctx, &environment, full(&environment), ImageAccess::ComputeSampled, ImageAccess::FragmentSampled);
            Ok(())
        })?;
        cpu.lap("record");
        Ok(())
    })?;
    cpu.lap("submit");
    let passes = match &timestamps {
        Some(t) => t.read()?,
        None => Vec::new(),
    };
    cpu.lap("timings");
    let report = super::OneOffReport { passes, cpu: Some(cpu) };
    let maps = EnvironmentMaps { environment, prefiltered, sheen, irradiance };
    Ok((maps, dfg, report))
}
