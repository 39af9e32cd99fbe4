//! `piazza profile --calibrate`: the floor a full-screen pass stands on. At the profile's size it
//! times passes that do (almost) nothing: a constant into each target format the frame uses, the
//! G-buffer's attachments at once, a copy of one target into another (the copy floor every pass
//! is stated against), and N texel fetches per pixel. A pass's time over the copy floor says how
//! much of it is its own work and how much the driver's cost of touching every pixel at all.

use crate::render::graph::{Graph, ImageState, Lifetime, Queue, ResourceId};
use crate::render::pass::{set_viewport, PassContext};
use crate::render::targets::{
    ALBEDO_METALLIC_FORMAT, AO_FORMAT, DEPTH_FORMAT, EMISSIVE_AO_FORMAT, HDR_FORMAT, NORMAL_ROUGHNESS_FORMAT,
    OUTPUT_FORMAT,
};
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::command::submit_and_wait;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout, GRAPHICS_PUSH_STAGES};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::query::TimestampQueries;
use crate::vk::{Device, Image, ImageDesc, Sampler, VkResult};
use ash::vk;
use std::sync::Arc;

/// The span name of the copy floor (one texel read from an RGBA16F target, one written).
pub const COPY_FLOOR: &str = "copy/rgba16f_to_rgba16f";

/// Fetch counts measured by the `taps/N` passes.
pub const TAP_COUNTS: [u32; 4] = [4, 9, 16, 25];

/// One calibration pass: what it touches per pixel, and its GPU time per repeat.
#[derive(Clone, Debug)]
pub struct CalibrationPass {
    /// `null/rgba16f`, `copy/...`, `taps/16`, ...
    pub name: String,
    pub bytes_read_per_pixel: u32,
    pub bytes_written_per_pixel: u32,
    /// Texel fetches per pixel.
    pub taps: u32,
    /// Milliseconds, one sample per repeat.
    pub samples_ms: Vec<f64>,
}

/// Bytes of one texel of the formats calibrated.
fn texel_bytes(format: vk::Format) -> u32 {
    match format {
        vk::Format::R8_UNORM => 1,
        vk::Format::R16G16B16A16_SFLOAT => 8,
        _ => 4, // RGBA8 (sRGB or UNORM), D32
    }
}

/// A short name for a format in span names.
fn format_name(format: vk::Format) -> &'static str {
    match format {
        vk::Format::R8_UNORM => "r8",
        vk::Format::R8G8B8A8_SRGB => "rgba8_srgb",
        vk::Format::R16G16B16A16_SFLOAT => "rgba16f",
        vk::Format::D32_SFLOAT => "d32",
        _ => "other",
    }
}

/// What one pass draws: its pipeline, attachments and push constant.
struct Job {
    name: String,
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    colors: Vec<usize>,
    depth: Option<usize>,
    /// Samples `images[0]` (the RGBA16F source) through the set.
    reads: bool,
    taps: u32,
}

/// Runs every calibration pass `repeats` times at `extent` (each repeat one submission, the
/// passes in a fixed order, so load that comes and goes touches them alike).
pub fn calibrate(
    device: &Arc<Device>,
    cache: &Arc<PipelineCache>,
    extent: vk::Extent2D,
    repeats: usize,
) -> VkResult<Vec<CalibrationPass>> {
    use vk::ImageUsageFlags as U;
    let color_formats = [AO_FORMAT, ALBEDO_METALLIC_FORMAT, HDR_FORMAT];
    debug_assert!(OUTPUT_FORMAT == ALBEDO_METALLIC_FORMAT && NORMAL_ROUGHNESS_FORMAT == HDR_FORMAT);
    // images[0]: the RGBA16F source; then one image per colour format, a second RGBA16F (the
    // G-buffer's two), and depth.
    let mut images = vec![Image::new(
        device,
        &ImageDesc::new_2d("calibrate source", extent, HDR_FORMAT, U::COLOR_ATTACHMENT | U::SAMPLED),
    )?];
    for format in color_formats {
        images.push(Image::new(device, &ImageDesc::new_2d("calibrate target", extent, format, U::COLOR_ATTACHMENT))?);
    }
    images.push(Image::new(
        device,
        &ImageDesc::new_2d("calibrate target 2", extent, EMISSIVE_AO_FORMAT, U::COLOR_ATTACHMENT),
    )?);
    images.push(Image::new(
        device,
        &ImageDesc::new_2d("calibrate depth", extent, DEPTH_FORMAT, U::DEPTH_STENCIL_ATTACHMENT),
    )?);
    images.push(Image::new(
        device,
        &ImageDesc::new_2d("calibrate target 3", extent, OUTPUT_FORMAT, U::COLOR_ATTACHMENT),
    )?);
    let (r8, rgba8, rgba16f, rgba16f_2, depth, rgba8_2) = (1, 2, 3, 4, 5, 6);

    let fragment = vk::ShaderStageFlags::FRAGMENT;
    let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
    let set_layout = DescriptorSetLayout::new(device, "calibrate source", &[(0, sampled, fragment)])?;
    let pool = DescriptorPool::new(device, "calibrate", 1, &[(sampled, 1)])?;
    let set = pool.allocate(&set_layout, "calibrate source")?;
    let sampler = Sampler::nearest_clamp(device, "calibrate nearest")?;
    update_set(device, set, &[Write::SampledImage { binding: 0, view: images[0].view, sampler: sampler.raw }]);
    let null_layout = PipelineLayout::graphics(device, "calibrate null layout", &[], 0)?;
    let taps_layout = PipelineLayout::graphics(device, "calibrate taps layout", &[set_layout.raw], 4)?;

    let mut pipelines: Vec<Pipeline> = Vec::new();
    let mut jobs: Vec<Job> = Vec::new();
    let mut pipeline = |desc: &GraphicsPipelineDesc, layout: &PipelineLayout| -> VkResult<vk::Pipeline> {
        let p = Pipeline::graphics(device, layout, desc, cache)?;
        let raw = p.raw;
        pipelines.push(p);
        Ok(raw)
    };
    let fullscreen = |name: &str, frag, colors: Vec<vk::Format>| {
        let mut desc = GraphicsPipelineDesc::new(name, shaders::FULLSCREEN_VERT, frag);
        desc.cull_mode = vk::CullModeFlags::NONE;
        desc.color_formats = colors;
        desc
    };
    let job = |name: String, pipeline, layout: &PipelineLayout, colors: Vec<usize>, depth, reads, taps| Job {
        name,
        pipeline,
        layout: layout.raw,
        colors,
        depth,
        reads,
        taps,
    };
    for (i, format) in color_formats.into_iter().enumerate() {
        let name = format!("null/{}", format_name(format));
        let p = pipeline(&fullscreen(&name, shaders::CALIBRATE_NULL_FRAG, vec![format]), &null_layout)?;
        jobs.push(job(name, p, &null_layout, vec![r8 + i], None, false, 0));
    }
    let mut depth_desc = fullscreen("null/d32", shaders::CALIBRATE_DEPTH_NULL_FRAG, vec![]);
    depth_desc.depth_format = Some(DEPTH_FORMAT);
    depth_desc.depth_test = true;
    depth_desc.depth_write = true;
    depth_desc.depth_compare = vk::CompareOp::ALWAYS;
    let p = pipeline(&depth_desc, &null_layout)?;
    jobs.push(job("null/d32".into(), p, &null_layout, vec![], Some(depth), false, 0));
    let gbuffer_formats = vec![ALBEDO_METALLIC_FORMAT, NORMAL_ROUGHNESS_FORMAT, EMISSIVE_AO_FORMAT];
    let mut mrt = fullscreen("null/gbuffer", shaders::CALIBRATE_NULL_FRAG, gbuffer_formats);
    mrt.depth_format = depth_desc.depth_format;
    mrt.depth_test = true;
    mrt.depth_write = true;
    mrt.depth_compare = vk::CompareOp::ALWAYS;
    let p = pipeline(&mrt, &null_layout)?;
    jobs.push(job("null/gbuffer".into(), p, &null_layout, vec![rgba8, rgba16f, rgba16f_2], Some(depth), false, 0));
    let copy_16f = pipeline(&fullscreen(COPY_FLOOR, shaders::CALIBRATE_TAPS_FRAG, vec![HDR_FORMAT]), &taps_layout)?;
    jobs.push(job(COPY_FLOOR.into(), copy_16f, &taps_layout, vec![rgba16f], None, true, 1));
    let to_8 = pipeline(&fullscreen("taps", shaders::CALIBRATE_TAPS_FRAG, vec![OUTPUT_FORMAT]), &taps_layout)?;
    jobs.push(job("copy/rgba16f_to_rgba8_srgb".into(), to_8, &taps_layout, vec![rgba8], None, true, 1));
    // Consecutive passes into one target would share one llvmpipe scene, which bins every draw
    // per tile and runs the tiles in turn, so a timestamp between them separates nothing:
    // alternate the targets, as the frame's passes do.
    for (i, taps) in TAP_COUNTS.into_iter().enumerate() {
        let target = if i % 2 == 0 { rgba8_2 } else { rgba8 };
        jobs.push(job(format!("taps/{taps}"), to_8, &taps_layout, vec![target], None, true, taps));
    }

    let mut results: Vec<CalibrationPass> = jobs
        .iter()
        .map(|j| {
            let written: u32 = j.colors.iter().map(|&c| texel_bytes(images[c].format)).sum::<u32>()
                + j.depth.map_or(0, |d| texel_bytes(images[d].format));
            CalibrationPass {
                name: j.name.clone(),
                bytes_read_per_pixel: if j.reads { j.taps * texel_bytes(HDR_FORMAT) } else { 0 },
                bytes_written_per_pixel: written,
                taps: j.taps,
                samples_ms: Vec::with_capacity(repeats),
            }
        })
        .collect();
    // A span per job and one per group of them (`taps/...` share `taps`).
    let Some(mut timestamps) = TimestampQueries::new(device, "calibrate", 2 * jobs.len() as u32 + 1)? else {
        return Ok(results); // no timestamps on this queue: nothing can be measured
    };
    // The source holds something (a null pass into it), once, before the timed passes.
    let fill = pipeline(&fullscreen("fill", shaders::CALIBRATE_NULL_FRAG, vec![HDR_FORMAT]), &null_layout)?;
    // Each run is a graph: the jobs in order (kept whatever reads them: they are measured), each
    // writing its attachments after the previous job that wrote them.
    let states: Vec<ImageState> = images.iter().map(|_| ImageState::default()).collect();
    for repeat in 0..repeats.max(1) + 1 {
        submit_and_wait(device, "calibrate", |cmd| {
            timestamps.reset(cmd);
            let mut ctx = PassContext::new(device, cmd, Some(&mut timestamps));
            let mut g = Graph::default();
            let ids: Vec<ResourceId> = images
                .iter()
                .zip(&states)
                .enumerate()
                .map(|(i, (image, state))| g.image(format!("calibrate {i}"), Lifetime::Imported, image, state))
                .collect();
            let images = &images;
            if repeat == 0 {
                g.pass("fill", Queue::Graphics).untimed().modify(ids[0], ImageAccess::ColorAttachmentWrite).record(
                    move |ctx| {
                        draw(ctx, images, extent, &[0], None, fill, null_layout.raw, &[], 0);
                        Ok(())
                    },
                );
            }
            for j in &jobs {
                let mut pass = g.pass(j.name.clone(), Queue::Graphics).side_effects();
                for &c in &j.colors {
                    pass = pass.modify(ids[c], ImageAccess::ColorAttachmentWrite);
                }
                if let Some(d) = j.depth {
                    pass = pass.modify(ids[d], ImageAccess::DepthAttachmentWrite);
                }
                if j.reads {
                    pass = pass.read(ids[0], ImageAccess::FragmentSampled);
                }
                let sets: &[vk::DescriptorSet] = if j.reads { std::slice::from_ref(&set) } else { &[] };
                pass.record(move |ctx| {
                    draw(ctx, images, extent, &j.colors, j.depth, j.pipeline, j.layout, sets, j.taps);
                    Ok(())
                });
            }
            g.execute(&mut ctx).map(|_| ())
        })?;
        if repeat == 0 {
            continue; // the first run JITs every shader
        }
        for span in timestamps.read()? {
            if let Some(r) = results.iter_mut().find(|r| r.name == span.name) {
                r.samples_ms.push(span.ms);
            }
        }
    }
    drop(pipelines);
    Ok(results)
}

/// One full-screen triangle into `colors` (and `depth`), contents not loaded.
#[allow(clippy::too_many_arguments)]
fn draw(
    ctx: &PassContext,
    images: &[Image],
    extent: vk::Extent2D,
    colors: &[usize],
    depth: Option<usize>,
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    sets: &[vk::DescriptorSet],
    taps: u32,
) {
    let attachment = |view, layout| {
        vk::RenderingAttachmentInfo::default()
            .image_view(view)
            .image_layout(layout)
            .load_op(vk::AttachmentLoadOp::DONT_CARE)
            .store_op(vk::AttachmentStoreOp::STORE)
    };
    let color: Vec<_> =
        colors.iter().map(|&c| attachment(images[c].view, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)).collect();
    let depth_info = depth.map(|d| attachment(images[d].view, vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL));
    let mut rendering = vk::RenderingInfo::default()
        .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
        .layer_count(1)
        .color_attachments(&color);
    if let Some(d) = depth_info.as_ref() {
        rendering = rendering.depth_attachment(d);
    }
    let (d, cmd) = (&ctx.device.raw, ctx.cmd);
    // SAFETY: `cmd` is recording; `barriers` moved every attachment to its attachment layout and
    // the sampled source to a shader read; the pipeline's formats match the attachments.
    unsafe {
        d.cmd_begin_rendering(cmd, &rendering);
        d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
        if !sets.is_empty() {
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, sets, &[]);
            d.cmd_push_constants(cmd, layout, GRAPHICS_PUSH_STAGES, 0, &taps.to_ne_bytes());
        }
    }
    set_viewport(ctx.device, cmd, extent);
    // SAFETY: rendering was begun just above with the pipeline bound.
    unsafe {
        d.cmd_draw(cmd, 3, 1, 0, 0);
        d.cmd_end_rendering(cmd);
    }
}
