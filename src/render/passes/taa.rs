//! Temporal anti-aliasing: this frame's jittered, tonemapped image at the render resolution
//! blended into a history kept at the output resolution, so that TAA also upscales
//! (`--render-scale`). At the native resolution one pass, `post/taa`, blends each pixel's sample
//! and history, fetching the sample's neighbourhood itself. When upscaling, many output pixels
//! take their sample from one input texel (16 at a render scale of 0.25), so a first pass,
//! `post/taa_neighbourhood`, sums up each texel's neighbourhood (mean and deviation, dilated
//! velocity) at the render resolution and `post/taa` reads that summary where it would fetch
//! ten texels: on lavapipe at 960x540 from 0.25, 21 ms against 25-38 ms. (At the native
//! resolution the split costs more than it saves: 45 ms against 30-41.) The two history
//! images take turns: a frame reads the one the frame before wrote and writes the other, which
//! the graph knows as history resources.
//!
//! The history is dropped (the next frame starts from its own sample) when it was never
//! written, after a resize, a failed frame, or when the renderer is told the view cut
//! ([`TaaPass::reset`]).

use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Lifetime, Queue, ResourceId};
use crate::render::pass::{record_fullscreen_into, PassContext};
use crate::render::targets::{PassImage, Target, Targets, LDR_FORMAT};
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Device, Image, ImageDesc, Sampler, VkError, VkResult};
use ash::vk;
use bytemuck::{Pod, Zeroable};
use glam::Vec4;
use std::sync::Arc;

/// The history's format: 16 bits, so that blending a thirty-second of each frame in does not
/// stall on 8-bit steps (an 8-bit history cannot move by less than 1/255 per frame); UNORM, not
/// float, because the values blended are tonemapped (0..1) and a float's steps are coarse near 1
/// (2^-11): lavapipe rounds a shader's output to a half float towards zero, so with a long
/// history a still view darkened by a step a frame until its blend moved by more than a step,
/// 16/255 below the frame at a weight of 32 (FLIP of the demo against a supersampled frame:
/// 0.0296 after 16 frames, 0.0348 after 128; steady with UNORM). Alpha holds the history's
/// weight over `HISTORY_WEIGHT_SCALE` (64, in `post/taa.frag`).
pub const HISTORY_FORMAT: vk::Format = vk::Format::R16G16B16A16_UNORM;
/// The most weight the history holds, in samples at a pixel's centre, where the pixel moves: a
/// new sample adds at least 1/4 of itself. A moving history is resampled every frame, and each
/// resampling softens it a little: kept longer it blurs thin detail (FLIP against a supersampled
/// frame of a fence under a moving camera, docs/performance.md: 0.0114 at 2, 0.0112 at 3, 0.0116
/// at 4, 0.0132 at 6, 0.0172 at 10, 0.0162 without anti-aliasing).
pub const MAX_HISTORY_WEIGHT: f32 = 3.0;
/// The most weight it holds where the history is trusted and the pixel still: two cycles of the
/// 16-phase jitter, so a still view settles to their mean.
pub const MAX_STILL_HISTORY_WEIGHT: f32 = 32.0;

/// Set 1 bindings (`post/taa.frag`).
const BINDING_CURRENT: u32 = 0;
const BINDING_DEPTH: u32 = 1;
const BINDING_VELOCITY: u32 = 2;
const BINDING_HISTORY: u32 = 3;
const BINDING_MOTION_HISTORY: u32 = 4;
const BINDING_NEIGHBOURHOOD_MEAN: u32 = 5;
const BINDING_NEIGHBOURHOOD_SIGMA: u32 = 6;

/// The neighbourhood summary's format: YCoCg mean or deviation, and a velocity component (the
/// velocity target's own precision, `VELOCITY_FORMAT`).
pub const NEIGHBOURHOOD_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

/// The motion history's format: the velocity each output pixel was reprojected by (UV units).
pub const MOTION_FORMAT: vk::Format = vk::Format::R16G16_SFLOAT;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct TaaPush {
    /// x 1 with a history, y the most weight the history may hold, zw the output size.
    params: Vec4,
    /// x 1 when the lights are as the frame before: where the history's motion agrees with
    /// this frame's, it is kept unclipped.
    mode: Vec4,
}

/// The two history images at the output size, each with the motion it was reprojected by.
struct History {
    images: [Target; 2],
    motion: [Target; 2],
    extent: vk::Extent2D,
}

/// The names of `post/taa_neighbourhood`'s output at the render size, the mean and the
/// deviation images: the frame's, made with the targets ([`TaaPass::images`]).
const NEIGHBOURHOOD_IMAGES: [&str; 2] = ["taa_neighbourhood_mean", "taa_neighbourhood_sigma"];

pub struct TaaPass {
    /// At the native resolution (`post/taa.frag`).
    pipeline: Pipeline,
    /// Upscaling (`post/taa_upscale.frag`), after `neighbourhood_pipeline`.
    upscale_pipeline: Pipeline,
    neighbourhood_pipeline: Pipeline,
    layout: PipelineLayout,
    /// `sets[w]` is read by the frame that writes history `w` (it reads history `1 - w`).
    sets: [vk::DescriptorSet; 2],
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    linear: Sampler,
    nearest: Sampler,
    history: Option<History>,
    /// 1x1 stand-ins for the neighbourhood summary, which the sets name at the native
    /// resolution (where it goes unread): lavapipe reads every descriptor of a bound set.
    stand_in: [Target; 2],
    /// The history image the next frame writes.
    next: usize,
    /// Whether the image the next frame reads holds the frame before's result.
    valid: bool,
    /// Whether the next frame's lights are the frame before's (see [`TaaPass::set_still`]).
    still: bool,
}

impl TaaPass {
    pub fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        frame_layout: &DescriptorSetLayout,
    ) -> VkResult<TaaPass> {
        let (fragment, sampled) = (vk::ShaderStageFlags::FRAGMENT, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let set_layout = DescriptorSetLayout::new(
            device,
            "taa inputs",
            &[
                (BINDING_CURRENT, sampled, fragment),
                (BINDING_DEPTH, sampled, fragment),
                (BINDING_VELOCITY, sampled, fragment),
                (BINDING_HISTORY, sampled, fragment),
                (BINDING_MOTION_HISTORY, sampled, fragment),
                (BINDING_NEIGHBOURHOOD_MEAN, sampled, fragment),
                (BINDING_NEIGHBOURHOOD_SIGMA, sampled, fragment),
            ],
        )?;
        let pool = DescriptorPool::new(device, "taa", 2, &[(sampled, 14)])?;
        let sets =
            [pool.allocate(&set_layout, "taa writes history 0")?, pool.allocate(&set_layout, "taa writes history 1")?];
        let layout = PipelineLayout::graphics(
            device,
            "taa layout",
            &[frame_layout.raw, set_layout.raw],
            std::mem::size_of::<TaaPush>() as u32,
        )?;
        let mut desc = GraphicsPipelineDesc::new("taa", shaders::FULLSCREEN_VERT, shaders::POST_TAA_FRAG);
        desc.cull_mode = vk::CullModeFlags::NONE;
        desc.color_formats = vec![HISTORY_FORMAT, MOTION_FORMAT, LDR_FORMAT];
        let mut upscale = desc.clone();
        upscale.name = "taa_upscale".into();
        upscale.fragment = shaders::POST_TAA_UPSCALE_FRAG;
        let mut neighbourhood = GraphicsPipelineDesc::new(
            "taa_neighbourhood",
            shaders::FULLSCREEN_VERT,
            shaders::POST_TAA_NEIGHBOURHOOD_FRAG,
        );
        neighbourhood.cull_mode = vk::CullModeFlags::NONE;
        neighbourhood.color_formats = vec![NEIGHBOURHOOD_FORMAT; 2];
        Ok(TaaPass {
            pipeline: Pipeline::graphics(device, &layout, &desc, cache)?,
            upscale_pipeline: Pipeline::graphics(device, &layout, &upscale, cache)?,
            neighbourhood_pipeline: Pipeline::graphics(device, &layout, &neighbourhood, cache)?,
            layout,
            sets,
            _pool: pool,
            _set_layout: set_layout,
            linear: Sampler::linear_clamp(device, "taa linear")?,
            nearest: Sampler::nearest_clamp(device, "taa nearest")?,
            history: None,
            stand_in: make_stand_in(device)?,
            next: 0,
            valid: false,
            still: false,
        })
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        vec![&mut self.pipeline, &mut self.upscale_pipeline, &mut self.neighbourhood_pipeline]
    }

    /// Drops the history: the next frame is its own sample alone (a camera cut, a new scene).
    pub fn reset(&mut self) {
        self.valid = false;
    }

    /// Tells the next frame whether the lights are as they were the frame before. Then where a
    /// pixel's motion agrees with the motion its history was reprojected by last frame (it
    /// shows the surface it showed, not one uncovered), the history cannot have gone stale and
    /// is kept as it is rather than clipped to this frame's neighbourhood: the clip is what
    /// loses detail thinner than a pixel, which a single jittered frame sees only now and then.
    pub fn set_still(&mut self, still: bool) {
        self.still = still;
    }

    /// Which history the next frame reads and whether it holds anything: what declaring a
    /// frame moves on, kept to be put back if the frame is declared again.
    pub fn frame_state(&self) -> (usize, bool) {
        (self.next, self.valid)
    }

    /// Puts back what [`TaaPass::frame_state`] gave, before the frame is declared again.
    pub fn restore_frame_state(&mut self, (next, valid): (usize, bool)) {
        self.next = next;
        self.valid = valid && self.history.is_some();
    }

    /// Whether the next frame blends into a history.
    pub fn has_history(&self) -> bool {
        self.valid
    }

    /// Forgets the history after a failed frame (see `Targets::forget_contents`).
    pub fn forget_contents(&mut self) {
        if let Some(h) = &self.history {
            h.images.iter().chain(&h.motion).for_each(Target::forget_contents);
        }
        self.valid = false;
    }

    /// The images an upscaling frame asks for beside the targets, at the render size `extent`:
    /// the neighbourhood summary.
    pub fn images(extent: vk::Extent2D, out: &mut Vec<PassImage>) {
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::SAMPLED;
        out.extend(NEIGHBOURHOOD_IMAGES.map(|name| PassImage::new(name, extent, NEIGHBOURHOOD_FORMAT, usage)));
    }

    /// Points the pass at new targets (the device is idle). At the same output size the history
    /// is kept (a new render scale reprojects into it as any frame does); at another it is freed,
    /// and made again at the next frame that asks for TAA.
    pub fn resize(&mut self, device: &Device, targets: &Targets) {
        match self.history.take() {
            Some(history) if history.extent == targets.output_extent => {
                self.write_sets(device, targets, &history);
                self.history = Some(history);
            }
            _ => self.valid = false,
        }
    }

    /// Declares `post/taa`: the tonemapped `taa_input` and last frame's history into the new
    /// history and `into` (the first LDR image, or the output).
    pub fn add<'a>(
        &'a mut self,
        g: &mut Graph<'a>,
        f: &FrameRefs<'a>,
        (into, into_id): (&'a Target, ResourceId),
    ) -> VkResult<()> {
        let extent = into.image.extent;
        let render_extent = f.targets.taa_input.image.extent;
        let new_history = self.history.as_ref().is_none_or(|h| h.extent != extent);
        let upscale = render_extent != extent;
        // Made at the first frame that asks for TAA and after a resize, when the device is idle
        // (no frame reads the sets): both sets are written once here.
        if new_history {
            let history = make_history(f.device, extent)?;
            self.write_sets(f.device, f.targets, &history);
            self.history = Some(history);
            self.valid = false;
        }
        let (write, read) = (self.next, 1 - self.next);
        self.next = read;
        let valid = std::mem::replace(&mut self.valid, true);
        let still = self.still;
        let this: &'a TaaPass = self;
        let Some(history) = this.history.as_ref() else { return Ok(()) };
        let before = history.images[read].add_as(g, "taa_history_before", Lifetime::History);
        let after = history.images[write].add_as(g, "taa_history", Lifetime::History);
        let motion_before = history.motion[read].add_as(g, "taa_motion_before", Lifetime::History);
        let motion_after = history.motion[write].add_as(g, "taa_motion", Lifetime::History);
        if !valid {
            // The history the shader is told to ignore is still bound, so it must be readable:
            // cleared (no weight, no motion) rather than read as whatever memory it was made in.
            let (image, motion) = (&history.images[read].image, &history.motion[read].image);
            g.pass("post/taa_clear", Queue::Transfer)
                .untimed()
                .write(before, ImageAccess::TransferDst)
                .write(motion_before, ImageAccess::TransferDst)
                .record(move |ctx| {
                    let zero = vk::ClearColorValue { float32: [0.0; 4] };
                    let layout = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
                    for target in [image, motion] {
                        // SAFETY: the image is in TRANSFER_DST_OPTIMAL (the pass's access); `cmd`
                        // is recording.
                        unsafe {
                            ctx.device.raw.cmd_clear_color_image(
                                ctx.cmd,
                                target.raw,
                                layout,
                                &zero,
                                &[target.full_range()],
                            )
                        };
                    }
                    Ok(())
                });
        }
        let push = TaaPush {
            params: Vec4::new(
                if valid { 1.0 } else { 0.0 },
                MAX_HISTORY_WEIGHT,
                extent.width as f32,
                extent.height as f32,
            ),
            mode: Vec4::new(if still { 1.0 } else { 0.0 }, MAX_STILL_HISTORY_WEIGHT, 0.0, 0.0),
        };
        let (set, frame_set, target, motion) =
            (this.sets[write], f.set, &history.images[write], &history.motion[write]);
        // Upscaling: the summary of each texel's neighbourhood first, read in its place.
        let summary = f.targets.pass_images(NEIGHBOURHOOD_IMAGES[0], 2).filter(|_| upscale);
        if upscale && summary.is_none() {
            return Err(VkError::Internal("the frame's memory holds no TAA neighbourhood summary".into()));
        }
        let (pipeline, neighbourhood_inputs) = match summary {
            Some(summary) => {
                let mean = summary[0].add_to(g, NEIGHBOURHOOD_IMAGES[0]);
                let sigma = summary[1].add_to(g, NEIGHBOURHOOD_IMAGES[1]);
                g.pass("post/taa_neighbourhood", Queue::Graphics)
                    .read(f.ids.taa_input, ImageAccess::FragmentSampled)
                    .read(f.ids.depth, ImageAccess::FragmentSampled)
                    .read(f.ids.velocity, ImageAccess::FragmentSampled)
                    .write(mean, ImageAccess::ColorAttachmentWrite)
                    .write(sigma, ImageAccess::ColorAttachmentWrite)
                    .record(move |ctx: &mut PassContext| {
                        let views = [summary[0].image.view, summary[1].image.view];
                        let (pipeline, layout) = (this.neighbourhood_pipeline.raw, this.layout.raw);
                        record_fullscreen_into(ctx, &views, render_extent, pipeline, layout, &[frame_set, set]);
                        Ok(())
                    });
                (this.upscale_pipeline.raw, [mean, sigma])
            }
            None => (this.pipeline.raw, [f.ids.depth, f.ids.velocity]),
        };
        g.pass("post/taa", Queue::Graphics)
            .read(f.ids.taa_input, ImageAccess::FragmentSampled)
            .read(neighbourhood_inputs[0], ImageAccess::FragmentSampled)
            .read(neighbourhood_inputs[1], ImageAccess::FragmentSampled)
            .read(before, ImageAccess::FragmentSampled)
            .read(motion_before, ImageAccess::FragmentSampled)
            .write(after, ImageAccess::ColorAttachmentWrite)
            .write(motion_after, ImageAccess::ColorAttachmentWrite)
            .write(into_id, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx: &mut PassContext| {
                // SAFETY: `cmd` is recording; the layout's push range covers the fragment stage.
                unsafe {
                    let bytes = bytemuck::bytes_of(&push);
                    ctx.device.raw.cmd_push_constants(ctx.cmd, this.layout.raw, this.layout.push_stages, 0, bytes)
                };
                let views = [target.image.view, motion.image.view, into.image.view];
                record_fullscreen_into(ctx, &views, extent, pipeline, this.layout.raw, &[frame_set, set]);
                Ok(())
            });
        Ok(())
    }
}

impl TaaPass {
    /// Writes both sets: the summary's bindings name the targets' summary when upscaling, the
    /// stand-ins otherwise.
    fn write_sets(&self, device: &Device, t: &Targets, history: &History) {
        let summary = t.pass_images(NEIGHBOURHOOD_IMAGES[0], 2).unwrap_or(&self.stand_in);
        for (write, set) in self.sets.iter().enumerate() {
            let mut writes = vec![
                Write::SampledImage {
                    binding: BINDING_CURRENT,
                    view: t.taa_input.image.view,
                    sampler: self.linear.raw,
                },
                Write::SampledImage { binding: BINDING_DEPTH, view: t.depth.image.view, sampler: self.nearest.raw },
                Write::SampledImage {
                    binding: BINDING_VELOCITY,
                    view: t.velocity.image.view,
                    sampler: self.nearest.raw,
                },
                Write::SampledImage {
                    binding: BINDING_HISTORY,
                    view: history.images[1 - write].image.view,
                    sampler: self.linear.raw,
                },
                Write::SampledImage {
                    binding: BINDING_MOTION_HISTORY,
                    view: history.motion[1 - write].image.view,
                    sampler: self.nearest.raw,
                },
            ];
            writes.push(Write::SampledImage {
                binding: BINDING_NEIGHBOURHOOD_MEAN,
                view: summary[0].image.view,
                sampler: self.nearest.raw,
            });
            writes.push(Write::SampledImage {
                binding: BINDING_NEIGHBOURHOOD_SIGMA,
                view: summary[1].image.view,
                sampler: self.nearest.raw,
            });
            update_set(device, *set, &writes);
        }
    }
}

fn make_history(device: &Arc<Device>, extent: vk::Extent2D) -> VkResult<History> {
    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT
        | vk::ImageUsageFlags::SAMPLED
        | vk::ImageUsageFlags::TRANSFER_SRC
        | vk::ImageUsageFlags::TRANSFER_DST;
    let image = |name: &str, format: vk::Format| -> VkResult<Target> {
        Ok(Target::around(Image::new(device, &ImageDesc::new_2d(name, extent, format, usage))?))
    };
    Ok(History {
        images: [image("taa history 0", HISTORY_FORMAT)?, image("taa history 1", HISTORY_FORMAT)?],
        motion: [image("taa motion 0", MOTION_FORMAT)?, image("taa motion 1", MOTION_FORMAT)?],
        extent,
    })
}

fn make_stand_in(device: &Arc<Device>) -> VkResult<[Target; 2]> {
    let (usage, extent) = (vk::ImageUsageFlags::SAMPLED, vk::Extent2D { width: 1, height: 1 });
    let image = |name: &str| -> VkResult<Target> {
        Ok(Target::around(Image::new(device, &ImageDesc::new_2d(name, extent, NEIGHBOURHOOD_FORMAT, usage))?))
    };
    Ok([image("taa neighbourhood mean stand-in")?, image("taa neighbourhood sigma stand-in")?])
}
