//! The LDR post chain: the scene's `post` list in its order, each effect one full-screen
//! triangle that reads the previous image (ping-ponging between `ldr_a` and `ldr_b`) and the
//! G-buffer, the last one writing the output.

use crate::render::ascii::AsciiPass;
use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Queue};
use crate::render::pass::{record_fullscreen, record_fullscreen_marked};
use crate::render::targets::{Targets, EDGE_MASK_FORMAT, LDR_FORMAT};
use crate::scene::PostEffect;
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Device, Sampler, VkError, VkResult};
use ash::vk;
use bytemuck::{Pod, Zeroable};
use glam::Vec4;
use std::sync::Arc;

/// Set 1 bindings (`common/post.glsl`).
const BINDING_SOURCE: u32 = 0;
const BINDING_DEPTH: u32 = 1;
const BINDING_NORMAL: u32 = 2;

/// Push constants of every effect: two vec4s of parameters.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct PostPush {
    params0: Vec4,
    params1: Vec4,
}

pub struct PostChain {
    sharpen: Pipeline,
    edges: Pipeline,
    /// FXAA's two halves, drawn in one rendering with the edge mask (`record_fullscreen_marked`):
    /// the contrast test on every pixel, marking edges, then the search on marked pixels only.
    fxaa_mark: Pipeline,
    fxaa: Pipeline,
    ascii: AsciiPass,
    layout: PipelineLayout,
    /// One set reading `ldr_a`, one reading `ldr_b`; written at creation and on resize.
    sets: [vk::DescriptorSet; 2],
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    linear: Sampler,
    nearest: Sampler,
}

impl PostChain {
    pub fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        frame_layout: &DescriptorSetLayout,
        targets: &Targets,
    ) -> VkResult<PostChain> {
        let (fragment, sampled) = (vk::ShaderStageFlags::FRAGMENT, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let set_layout = DescriptorSetLayout::new(
            device,
            "post inputs",
            &[
                (BINDING_SOURCE, sampled, fragment),
                (BINDING_DEPTH, sampled, fragment),
                (BINDING_NORMAL, sampled, fragment),
            ],
        )?;
        let pool = DescriptorPool::new(device, "post", 2, &[(sampled, 6)])?;
        let sets = [pool.allocate(&set_layout, "post reads ldr_a")?, pool.allocate(&set_layout, "post reads ldr_b")?];
        let layout = PipelineLayout::graphics(
            device,
            "post layout",
            &[frame_layout.raw, set_layout.raw],
            std::mem::size_of::<PostPush>() as u32,
        )?;
        let desc = |name: &'static str, fragment| {
            let mut desc = GraphicsPipelineDesc::new(name, shaders::FULLSCREEN_VERT, fragment);
            desc.cull_mode = vk::CullModeFlags::NONE;
            desc.color_formats = vec![LDR_FORMAT];
            desc
        };
        let pipeline = |name: &'static str, fragment| Pipeline::graphics(device, &layout, &desc(name, fragment), cache);
        let mut mark = desc("fxaa mark", shaders::POST_FXAA_MARK_FRAG);
        (mark.depth_format, mark.depth_test, mark.depth_write) = (Some(EDGE_MASK_FORMAT), true, true);
        mark.depth_compare = vk::CompareOp::ALWAYS;
        // Passes where the mask is above 0: the marked pixels.
        let marked = desc("fxaa", shaders::POST_FXAA_FRAG).on_geometry(EDGE_MASK_FORMAT);
        let linear = Sampler::linear_clamp(device, "post linear")?;
        let ascii = AsciiPass::new(device, cache, frame_layout, targets, ascii_views(targets))?;
        let chain = PostChain {
            sharpen: pipeline("sharpen", shaders::POST_SHARPEN_FRAG)?,
            edges: pipeline("edges", shaders::POST_EDGES_FRAG)?,
            fxaa_mark: Pipeline::graphics(device, &layout, &mark, cache)?,
            fxaa: Pipeline::graphics(device, &layout, &marked, cache)?,
            ascii,
            layout,
            sets,
            _pool: pool,
            _set_layout: set_layout,
            linear,
            nearest: Sampler::nearest_clamp(device, "post nearest")?,
        };
        chain.write_sets(device, targets);
        Ok(chain)
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        let mut all = vec![&mut self.sharpen, &mut self.edges, &mut self.fxaa_mark, &mut self.fxaa];
        all.extend(self.ascii.pipelines());
        all
    }

    /// Points the sets at the (new) targets, the ASCII effect's too. The device must be idle.
    pub fn resize(&mut self, device: &Device, t: &Targets) {
        self.ascii.resize(t, ascii_views(t));
        self.write_sets(device, t);
    }

    fn write_sets(&self, device: &Device, t: &Targets) {
        for (set, source) in self.sets.iter().zip([t.ldr_a.image.view, t.ldr_b.image.view]) {
            update_set(
                device,
                *set,
                &[
                    Write::SampledImage { binding: BINDING_SOURCE, view: source, sampler: self.linear.raw },
                    Write::SampledImage { binding: BINDING_DEPTH, view: t.depth.image.view, sampler: self.nearest.raw },
                    Write::SampledImage {
                        binding: BINDING_NORMAL,
                        view: t.normal_roughness.image.view,
                        sampler: self.nearest.raw,
                    },
                ],
            );
        }
    }

    /// The span name of an effect (`post/<name>`).
    pub fn effect_name(effect: &PostEffect) -> &'static str {
        match effect {
            PostEffect::Sharpen { .. } => "sharpen",
            PostEffect::Edges { .. } => "edges",
            PostEffect::Fxaa => "fxaa",
            PostEffect::Ascii(_) => "ascii",
            PostEffect::Bloom { .. } => "bloom",
        }
    }

    /// Whether the LDR chain draws `effect`: every effect but bloom, which runs in HDR before
    /// tonemapping (`render::bloom`) wherever the list names it.
    pub fn supports(effect: &PostEffect) -> bool {
        !matches!(effect, PostEffect::Bloom { .. })
    }

    /// Declares the LDR chain: `post/<effect>` for each of `effects` in turn, reading `ldr_a`
    /// or `ldr_b` and writing the other, the last one writing the output.
    pub fn add<'a>(&'a mut self, g: &mut Graph<'a>, f: &FrameRefs<'a>, effects: Vec<PostEffect>) -> VkResult<()> {
        let this: &'a PostChain = self;
        let (t, targets) = (f.ids, f.targets);
        for (i, effect) in effects.iter().enumerate() {
            let (last, index) = (i + 1 == effects.len(), i % 2);
            let (src, dst) = match (index, last) {
                (0, false) => (t.ldr_a, (&targets.ldr_b, t.ldr_b)),
                (_, false) => (t.ldr_b, (&targets.ldr_a, t.ldr_a)),
                (0, true) => (t.ldr_a, (&targets.output, t.output)),
                (_, true) => (t.ldr_b, (&targets.output, t.output)),
            };
            // An effect listed again gets a span of its own (`post/sharpen#2`).
            let earlier = effects[..i].iter().filter(|e| Self::effect_name(e) == Self::effect_name(effect)).count();
            let name = match earlier {
                0 => format!("post/{}", Self::effect_name(effect)),
                n => format!("post/{}#{}", Self::effect_name(effect), n + 1),
            };
            let (pipeline, push) = match *effect {
                PostEffect::Sharpen { strength } => {
                    (&this.sharpen, PostPush { params0: Vec4::new(strength, 0.0, 0.0, 0.0), params1: Vec4::ZERO })
                }
                PostEffect::Edges { threshold, color } => {
                    let push = PostPush { params0: Vec4::new(threshold, 0.0, 0.0, 0.0), params1: color.extend(1.0) };
                    (&this.edges, push)
                }
                PostEffect::Fxaa => (&this.fxaa, PostPush { params0: Vec4::ZERO, params1: Vec4::ZERO }),
                PostEffect::Ascii(settings) => {
                    this.ascii.add(g, f, &name, settings, (src, index), dst)?;
                    continue;
                }
                PostEffect::Bloom { .. } => return Err(VkError::Internal("bloom is not an LDR effect".into())),
            };
            let fxaa = matches!(effect, PostEffect::Fxaa);
            let mut pass = g
                .pass(name, Queue::Graphics)
                .read(src, ImageAccess::FragmentSampled)
                .read(t.depth, ImageAccess::FragmentSampled)
                .read(t.normal_roughness, ImageAccess::FragmentSampled)
                .write(dst.1, ImageAccess::ColorAttachmentWrite);
            if fxaa {
                pass = pass.write(t.edge_mask, ImageAccess::DepthAttachmentWrite);
            }
            let (set, frame_set, extent) = (this.sets[index], f.set, targets.output_extent);
            let (dst, mask) = (dst.0, &targets.edge_mask);
            pass.record(move |ctx| {
                // SAFETY: `cmd` is recording; the layout's push range covers the fragment stage.
                unsafe {
                    let bytes = bytemuck::bytes_of(&push);
                    ctx.device.raw.cmd_push_constants(ctx.cmd, this.layout.raw, this.layout.push_stages, 0, bytes)
                };
                let sets = [frame_set, set];
                if fxaa {
                    let pipelines = [this.fxaa_mark.raw, this.fxaa.raw];
                    let (view, mask) = (dst.image.view, mask.image.view);
                    record_fullscreen_marked(ctx, view, mask, extent, pipelines, this.layout.raw, &sets);
                } else {
                    record_fullscreen(ctx, dst.image.view, extent, pipeline.raw, this.layout.raw, &sets);
                }
                Ok(())
            });
        }
        Ok(())
    }
}

/// What the ASCII effect's sets read: `ldr_a`, `ldr_b`, depth, normals.
fn ascii_views(t: &Targets) -> [vk::ImageView; 4] {
    [t.ldr_a.image.view, t.ldr_b.image.view, t.depth.image.view, t.normal_roughness.image.view]
}
