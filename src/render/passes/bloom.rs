//! HDR bloom before tonemapping, after Jimenez 2014 ("Next Generation Post Processing in Call of
//! Duty: Advanced Warfare"): the composited image (sky and fog included) is downsampled through
//! a chain of half-size levels with a 13-tap filter (Karis' average on the first step against
//! fireflies), summed back up with a 3x3 tent at each level, and mixed into the image as
//! `mix(image, bloom, intensity)`. Each level is its own timed pass (`bloom/down0`, ...,
//! `bloom/up0`, `bloom/mix`); the result is left in `hdr` for the tonemap.
//!
//! The chain's images are the frame's: the pass asks for them ([`BloomPass::images`]) on every
//! frame with bloom, and the graph makes them with the targets, sharing memory with those not
//! in use while bloom runs (a scene without bloom has none and records nothing). The pass keeps
//! only the descriptor sets that read them, written again whenever they are made.

use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Queue, ResourceId};
use crate::render::pass::{record_fullscreen, PassContext};
use crate::render::targets::{PassImage, Target, Targets, HDR_FORMAT};
use crate::render::tonemap::{TonemapPass, TonemapStage};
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

/// Set 0 bindings (`common/bloom.glsl`).
const BINDING_SOURCE: u32 = 0;
const BINDING_DETAIL: u32 = 1;
/// Jimenez uses 5-8 levels; fewer leave the glow too tight, more add little past the screen.
pub const MIN_LEVELS: u32 = 5;
pub const MAX_LEVELS: u32 = 8;
/// The chain stops once the smallest level's short side would drop below about this (pixels).
const SMALLEST_SIDE: u32 = 8;
/// Pass and resource names, one per level (no per-frame formatting).
const DOWN_PASSES: [&str; MAX_LEVELS as usize] = [
    "post/bloom/down0",
    "post/bloom/down1",
    "post/bloom/down2",
    "post/bloom/down3",
    "post/bloom/down4",
    "post/bloom/down5",
    "post/bloom/down6",
    "post/bloom/down7",
];
const UP_PASSES: [&str; MAX_LEVELS as usize] = [
    "post/bloom/up0",
    "post/bloom/up1",
    "post/bloom/up2",
    "post/bloom/up3",
    "post/bloom/up4",
    "post/bloom/up5",
    "post/bloom/up6",
    "post/bloom/up7",
];
const DOWN_IMAGES: [&str; MAX_LEVELS as usize] = [
    "bloom_down0",
    "bloom_down1",
    "bloom_down2",
    "bloom_down3",
    "bloom_down4",
    "bloom_down5",
    "bloom_down6",
    "bloom_down7",
];
const UP_IMAGES: [&str; MAX_LEVELS as usize] =
    ["bloom_up0", "bloom_up1", "bloom_up2", "bloom_up3", "bloom_up4", "bloom_up5", "bloom_up6", "bloom_up7"];

/// The bloom settings of a post list (its one bloom effect), if it has one.
pub fn bloom_of(post: &[PostEffect]) -> Option<(f32, f32)> {
    post.iter().find_map(|e| match *e {
        PostEffect::Bloom { intensity, radius } => Some((intensity, radius)),
        _ => None,
    })
}

/// How many levels the chain has for a target of `extent`: until the short side is about
/// [`SMALLEST_SIDE`] pixels, within [`MIN_LEVELS`]..=[`MAX_LEVELS`] (720 lines: 6 levels).
pub fn level_count(extent: vk::Extent2D) -> u32 {
    let short = extent.width.min(extent.height).max(1);
    (short / SMALLEST_SIDE).max(1).ilog2().clamp(MIN_LEVELS, MAX_LEVELS)
}

/// The size of each level: half the one above, rounded up (level 0 is half the target).
pub fn level_extents(extent: vk::Extent2D) -> Vec<vk::Extent2D> {
    let mut size = extent;
    (0..level_count(extent))
        .map(|_| {
            size = vk::Extent2D { width: size.width.div_ceil(2).max(1), height: size.height.div_ceil(2).max(1) };
            size
        })
        .collect()
}

/// Push constants of every bloom pass (`common/bloom.glsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct BloomPush {
    /// xy one texel of the source in uv, z the tent radius in those texels, w Karis (0/1).
    params0: Vec4,
    /// x intensity, y 1 / levels.
    params1: Vec4,
}

/// The chain's images, in the order [`BloomPass::images`] asks for them: the composited image
/// (sky and fog in, full size: bloom's input and the mix's base); each level m downsampled,
/// m = 0 (half size) ..; level m summed with every level below it (the smallest has none: its
/// sum is itself).
#[derive(Clone, Copy)]
struct Images<'t> {
    scene: &'t Target,
    down: &'t [Target],
    up: &'t [Target],
}

impl<'t> Images<'t> {
    /// The chain of `levels` among `targets`' pass images, if they hold it.
    fn of(targets: &'t Targets, levels: usize) -> Option<Images<'t>> {
        let all = targets.pass_images("bloom_scene", 2 * levels)?;
        let (scene, rest) = all.split_first()?;
        let (down, up) = rest.split_at(levels);
        Some(Images { scene, down, up })
    }
}

/// The descriptor sets that read one chain.
struct Chain {
    /// Levels downsampled (`level_count` of the render size).
    levels: usize,
    /// Set of `down[m]` (reading the level above), of `up[m]` (the level below) and of the mix.
    down_sets: Vec<vk::DescriptorSet>,
    up_sets: Vec<vk::DescriptorSet>,
    mix_set: vk::DescriptorSet,
    _pool: DescriptorPool,
}

pub struct BloomPass {
    down: Pipeline,
    up: Pipeline,
    mix: Pipeline,
    layout: PipelineLayout,
    set_layout: DescriptorSetLayout,
    linear: Sampler,
    /// `None` while the targets hold no chain.
    chain: Option<Chain>,
    /// Karis' average on the first downsample (on unless turned off to compare).
    firefly_filter: bool,
    device: Arc<Device>,
}

impl BloomPass {
    pub fn new(device: &Arc<Device>, cache: &Arc<PipelineCache>) -> VkResult<BloomPass> {
        let (fragment, sampled) = (vk::ShaderStageFlags::FRAGMENT, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let set_layout = DescriptorSetLayout::new(
            device,
            "bloom inputs",
            &[(BINDING_SOURCE, sampled, fragment), (BINDING_DETAIL, sampled, fragment)],
        )?;
        let layout = PipelineLayout::graphics(
            device,
            "bloom layout",
            &[set_layout.raw],
            std::mem::size_of::<BloomPush>() as u32,
        )?;
        let pipeline = |name: &str, fragment| {
            let mut desc = GraphicsPipelineDesc::new(name, shaders::FULLSCREEN_VERT, fragment);
            desc.cull_mode = vk::CullModeFlags::NONE;
            desc.color_formats = vec![HDR_FORMAT];
            Pipeline::graphics(device, &layout, &desc, cache)
        };
        Ok(BloomPass {
            down: pipeline("bloom down", shaders::POST_BLOOM_DOWN_FRAG)?,
            up: pipeline("bloom up", shaders::POST_BLOOM_UP_FRAG)?,
            mix: pipeline("bloom mix", shaders::POST_BLOOM_MIX_FRAG)?,
            layout,
            set_layout,
            linear: mirrored_linear(device)?,
            chain: None,
            firefly_filter: true,
            device: device.clone(),
        })
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        vec![&mut self.down, &mut self.up, &mut self.mix]
    }

    /// Karis' average on the first downsample on (the default) or off. Off, the chain is
    /// linear and keeps the image's energy exactly, but one very bright pixel lights a wide
    /// blob; on, it removes energy where one 4x4 box outshines its neighbours: for comparisons.
    pub fn set_firefly_filter(&mut self, on: bool) {
        self.firefly_filter = on;
    }

    /// The images a frame with bloom asks for beside the targets, for a render size of `extent`.
    pub fn images(extent: vk::Extent2D, out: &mut Vec<PassImage>) {
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::SAMPLED;
        let image = |name, extent| PassImage::new(name, extent, HDR_FORMAT, usage);
        let sizes = level_extents(extent);
        out.push(image("bloom_scene", extent));
        out.extend(sizes.iter().zip(DOWN_IMAGES).map(|(&size, name)| image(name, size)));
        out.extend(sizes[..sizes.len() - 1].iter().zip(UP_IMAGES).map(|(&size, name)| image(name, size)));
    }

    /// Points the sets at the chain `targets` hold, if any (the device is idle).
    pub fn resize(&mut self, targets: &Targets) -> VkResult<()> {
        let levels = level_count(targets.extent) as usize;
        self.chain = match Images::of(targets, levels) {
            Some(images) => Some(self.make_chain(&images)?),
            None => None,
        };
        Ok(())
    }

    /// With bloom in the frame's post list, declares `post/bloom`: the composite half of the
    /// tonemap pass into this pass's scene image, the chain down and up, and the mix into
    /// `hdr`; returns the stage the tonemap pass runs next. Without bloom declares nothing and
    /// the tonemap runs whole.
    pub fn add<'a>(
        &'a mut self,
        g: &mut Graph<'a>,
        f: &FrameRefs<'a>,
        tonemap: &'a TonemapPass,
    ) -> VkResult<TonemapStage> {
        let Some((intensity, radius)) = bloom_of(&f.scene.post) else { return Ok(TonemapStage::Full) };
        let this: &'a BloomPass = self;
        let missing = || VkError::Internal("the frame's memory holds no bloom chain".into());
        let chain = this.chain.as_ref().ok_or_else(missing)?;
        let levels = chain.levels;
        let Images { scene: scene_image, down: down_images, up: up_images } =
            Images::of(f.targets, levels).ok_or_else(missing)?;
        let weight = 1.0 / levels as f32;
        let karis = if this.firefly_filter { 1.0 } else { 0.0 };
        let scene = scene_image.add_to(g, "bloom_scene");
        let down: Vec<ResourceId> = down_images.iter().zip(DOWN_IMAGES).map(|(t, name)| t.add_to(g, name)).collect();
        let up: Vec<ResourceId> = up_images.iter().zip(UP_IMAGES).map(|(t, name)| t.add_to(g, name)).collect();
        tonemap.add(g, f, "post/bloom/composite", (scene_image, scene), TonemapStage::CompositeOnly);
        for (m, name) in DOWN_PASSES.into_iter().enumerate().take(levels) {
            let (source, source_id) = if m == 0 { (scene_image, scene) } else { (&down_images[m - 1], down[m - 1]) };
            let push = BloomPush {
                params0: texel(source).extend(0.0).extend(if m == 0 { karis } else { 0.0 }),
                params1: Vec4::ZERO,
            };
            let output = &down_images[m];
            g.pass(name, Queue::Graphics)
                .read(source_id, ImageAccess::FragmentSampled)
                .write(down[m], ImageAccess::ColorAttachmentWrite)
                .record(move |ctx| {
                    this.draw(ctx, &this.down, chain.down_sets[m], output, push);
                    Ok(())
                });
        }
        for m in (0..levels - 1).rev() {
            let (below, below_id) =
                if m + 1 == levels - 1 { (&down_images[m + 1], down[m + 1]) } else { (&up_images[m + 1], up[m + 1]) };
            let push = BloomPush {
                params0: texel(below).extend(radius).extend(0.0),
                params1: Vec4::new(intensity, weight, 0.0, 0.0),
            };
            let output = &up_images[m];
            g.pass(UP_PASSES[m], Queue::Graphics)
                .read(below_id, ImageAccess::FragmentSampled)
                .read(down[m], ImageAccess::FragmentSampled)
                .write(up[m], ImageAccess::ColorAttachmentWrite)
                .record(move |ctx| {
                    this.draw(ctx, &this.up, chain.up_sets[m], output, push);
                    Ok(())
                });
        }
        let push = BloomPush {
            params0: texel(&up_images[0]).extend(radius).extend(0.0),
            params1: Vec4::new(intensity, weight, 0.0, 0.0),
        };
        let hdr = &f.targets.hdr;
        g.pass("post/bloom/mix", Queue::Graphics)
            .read(up[0], ImageAccess::FragmentSampled)
            .read(scene, ImageAccess::FragmentSampled)
            .write(f.ids.hdr, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx| {
                this.draw(ctx, &this.mix, chain.mix_set, hdr, push);
                Ok(())
            });
        Ok(TonemapStage::TonemapOnly)
    }

    /// Draws one step of the chain into `output` with `pipeline`.
    fn draw(&self, ctx: &PassContext, pipeline: &Pipeline, set: vk::DescriptorSet, output: &Target, push: BloomPush) {
        let layout = self.layout.raw;
        // SAFETY: `cmd` is recording; the layout's push range covers the fragment stage.
        unsafe {
            ctx.device.raw.cmd_push_constants(ctx.cmd, layout, self.layout.push_stages, 0, bytemuck::bytes_of(&push))
        };
        record_fullscreen(ctx, output.image.view, output.image.extent, pipeline.raw, layout, &[set]);
    }

    /// The sets that read `images`.
    fn make_chain(&self, images: &Images) -> VkResult<Chain> {
        let device = &self.device;
        let Images { scene, down, up } = *images;
        let levels = down.len();
        let sets = 2 * levels as u32;
        let pool =
            DescriptorPool::new(device, "bloom", sets, &[(vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 2 * sets)])?;
        let write = |name: &str, source: &Target, detail: &Target| -> VkResult<vk::DescriptorSet> {
            let set = pool.allocate(&self.set_layout, name)?;
            let sampler = self.linear.raw;
            update_set(
                device,
                set,
                &[
                    Write::SampledImage { binding: BINDING_SOURCE, view: source.image.view, sampler },
                    Write::SampledImage { binding: BINDING_DETAIL, view: detail.image.view, sampler },
                ],
            );
            Ok(set)
        };
        let down_sets = (0..levels)
            .map(|m| write(&format!("bloom down{m}"), if m == 0 { scene } else { &down[m - 1] }, scene))
            .collect::<VkResult<Vec<_>>>()?;
        let up_sets = (0..levels - 1)
            .map(|m| {
                let below = if m + 1 == levels - 1 { &down[m + 1] } else { &up[m + 1] };
                write(&format!("bloom up{m}"), below, &down[m])
            })
            .collect::<VkResult<Vec<_>>>()?;
        let mix_set = write("bloom mix", &up[0], scene)?;
        Ok(Chain { levels, down_sets, up_sets, mix_set, _pool: pool })
    }
}

/// Bilinear, mirrored at the edges: a blur reflected at the image's edge keeps all its energy
/// where clamping loses what blurs off screen (2.5% of a centred disc on a 128 x 64 image in a
/// CPU model of this chain; mirrored keeps it exactly while every level halves evenly).
fn mirrored_linear(device: &Arc<Device>) -> VkResult<Sampler> {
    let mirror = vk::SamplerAddressMode::MIRRORED_REPEAT;
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(vk::Filter::LINEAR)
        .min_filter(vk::Filter::LINEAR)
        .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
        .address_mode_u(mirror)
        .address_mode_v(mirror)
        .address_mode_w(mirror)
        .max_lod(0.0);
    Sampler::new(device, "bloom mirrored linear", &info)
}

/// One texel of `target` in uv.
fn texel(target: &Target) -> glam::Vec2 {
    let e = target.image.extent;
    glam::Vec2::new(1.0 / e.width as f32, 1.0 / e.height as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn extent(width: u32, height: u32) -> vk::Extent2D {
        vk::Extent2D { width, height }
    }

    #[test]
    fn the_chain_has_five_to_eight_levels_sized_from_the_target() {
        assert_eq!(level_count(extent(1280, 720)), 6);
        assert_eq!(level_count(extent(1920, 1080)), 7);
        assert_eq!(level_count(extent(3840, 2160)), 8);
        assert_eq!(level_count(extent(7680, 4320)), 8);
        assert_eq!(level_count(extent(320, 180)), 5);
        assert_eq!(level_count(extent(1, 1)), 5);
        let sizes = level_extents(extent(320, 180));
        assert_eq!(sizes[0], extent(160, 90));
        assert_eq!(sizes[2], extent(40, 23));
        assert_eq!(sizes[4], extent(10, 6));
    }

    #[test]
    fn the_post_list_s_bloom_is_found_wherever_it_is_listed() {
        let bloom = PostEffect::Bloom { intensity: 0.1, radius: 2.0 };
        assert_eq!(bloom_of(&[PostEffect::Fxaa, bloom]), Some((0.1, 2.0)));
        assert_eq!(bloom_of(&[PostEffect::Fxaa]), None);
    }
}
