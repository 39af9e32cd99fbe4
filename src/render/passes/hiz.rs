//! The depth pyramid (Hi-Z) for two-phase occlusion culling: built each frame from the depth
//! that phase 1 (the objects visible last frame) left, read by phase 2 (`cull/late.comp`).
//!
//! Level 0 is half the screen, each texel the farthest depth of the 2x2 below it (reverse-Z:
//! the minimum), down to 1x1; a texel of level m covers exactly 2^(m+1) pixels a side, so an
//! object whose nearest depth lies behind a texel's farthest is hidden there, with no
//! rounding of sizes to powers of two. lavapipe has no linearly filterable depth format (so no
//! min-reduction sampler over depth), hence an R32F chain reduced by a compute pass, one
//! dispatch per level with a barrier between.
//!
//! In the frame's graph each level is a resource and each dispatch a pass (`hiz/level0`...),
//! reading the level above as a storage image and writing its own; the late cull samples them
//! all. The graph records the barriers between them. The pyramid is the frame's, made with the
//! targets ([`HiZ::images`]) and sharing their memory; this pass keeps its sets.

use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Name, Queue, ResourceId};
use crate::render::pass::PassContext;
use crate::render::targets::{PassImage, Target, Targets};
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::compute::ComputePipeline;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::image::Sampler;
use crate::vk::pipeline::PipelineLayout;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Device, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

/// The pyramid's name in the frame's graph and among the targets' pass images.
const PYRAMID: &str = "hiz_pyramid";
/// The pyramid's texel format: one float depth.
pub const PYRAMID_FORMAT: vk::Format = vk::Format::R32_SFLOAT;
/// Texels per workgroup side (`local_size` in glsl/cull/hiz.comp).
const GROUP: u32 = 8;
/// Pass and resource names, one per level (no per-frame formatting): enough for a 32768-pixel
/// screen, past Vulkan's largest image; a larger count would be named as it comes.
const LEVEL_PASSES: [&str; 15] = [
    "hiz/level0",
    "hiz/level1",
    "hiz/level2",
    "hiz/level3",
    "hiz/level4",
    "hiz/level5",
    "hiz/level6",
    "hiz/level7",
    "hiz/level8",
    "hiz/level9",
    "hiz/level10",
    "hiz/level11",
    "hiz/level12",
    "hiz/level13",
    "hiz/level14",
];
const LEVEL_IMAGES: [&str; 15] = [
    "hiz_level0",
    "hiz_level1",
    "hiz_level2",
    "hiz_level3",
    "hiz_level4",
    "hiz_level5",
    "hiz_level6",
    "hiz_level7",
    "hiz_level8",
    "hiz_level9",
    "hiz_level10",
    "hiz_level11",
    "hiz_level12",
    "hiz_level13",
    "hiz_level14",
];

/// Level `m`'s name from `table`, or made from `prefix` past its end.
fn level_name(table: &'static [&'static str], prefix: &str, m: usize) -> Name {
    table.get(m).map_or_else(|| format!("{prefix}{m}").into(), |&name| name.into())
}

/// The build set's bindings: the depth target, the level above, the level written.
const BINDING_DEPTH: u32 = 0;
const BINDING_SOURCE: u32 = 1;
const BINDING_LEVEL: u32 = 2;

/// The sizes of the pyramid's levels for a `screen`-sized depth: half, rounded up, to 1x1.
pub fn level_sizes(screen: vk::Extent2D) -> Vec<vk::Extent2D> {
    let mut sizes = Vec::new();
    let (mut w, mut h) = (screen.width.max(1), screen.height.max(1));
    loop {
        (w, h) = (w.div_ceil(2), h.div_ceil(2));
        sizes.push(vk::Extent2D { width: w, height: h });
        if w == 1 && h == 1 {
            return sizes;
        }
    }
}

/// The sets that read one screen size's pyramid (replaced whenever the targets are made).
struct Pyramid {
    levels: Vec<vk::Extent2D>,
    screen: vk::Extent2D,
    /// Per level, the set its dispatch binds.
    build_sets: Vec<vk::DescriptorSet>,
    /// The late cull's set 1: every level, sampled.
    read_set: vk::DescriptorSet,
    _pool: DescriptorPool,
}

pub struct HiZ {
    pipeline: ComputePipeline,
    layout: PipelineLayout,
    build_layout: DescriptorSetLayout,
    /// The late cull's set 1 (the pyramid, sampled), made here so the pyramid's owner writes it.
    pub read_layout: DescriptorSetLayout,
    sampler: Sampler,
    /// `None` while the targets hold no pyramid (no frame culls by occlusion).
    pyramid: Option<Pyramid>,
    device: Arc<Device>,
}

impl HiZ {
    pub fn new(device: &Arc<Device>, cache: &PipelineCache) -> VkResult<HiZ> {
        use vk::DescriptorType as T;
        let compute = vk::ShaderStageFlags::COMPUTE;
        let build_layout = DescriptorSetLayout::new(
            device,
            "hiz build",
            &[
                (BINDING_DEPTH, T::COMBINED_IMAGE_SAMPLER, compute),
                (BINDING_SOURCE, T::STORAGE_IMAGE, compute),
                (BINDING_LEVEL, T::STORAGE_IMAGE, compute),
            ],
        )?;
        let read_layout = DescriptorSetLayout::new(device, "hiz read", &[(0, T::COMBINED_IMAGE_SAMPLER, compute)])?;
        let layout = PipelineLayout::compute(device, "hiz", &[build_layout.raw], 24)?;
        let pipeline = ComputePipeline::new(device, "cull/hiz", &layout, &shaders::CULL_HIZ_COMP, cache)?;
        // Nearest, and every level reachable (texelFetch picks the level; no filtering).
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(vk::LOD_CLAMP_NONE);
        let sampler = Sampler::new(device, "hiz", &info)?;
        Ok(HiZ { pipeline, layout, build_layout, read_layout, sampler, pyramid: None, device: device.clone() })
    }

    /// The image a frame that culls by occlusion asks for beside the targets, for a render size
    /// of `extent`: the pyramid, each level a part.
    pub fn images(extent: vk::Extent2D, out: &mut Vec<PassImage>) {
        let levels = level_sizes(extent);
        let usage = vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::SAMPLED;
        // Vulkan's mips halve rounding down, the levels round up: a power-of-two image holds
        // every level in its mip (each texel a level reaches lies inside the clamped screen).
        let base =
            vk::Extent2D { width: levels[0].width.next_power_of_two(), height: levels[0].height.next_power_of_two() };
        out.push(PassImage {
            mip_levels: levels.len() as u32,
            parts: &LEVEL_IMAGES[..levels.len().min(LEVEL_IMAGES.len())],
            ..PassImage::new(PYRAMID, base, PYRAMID_FORMAT, usage)
        });
    }

    /// Points the sets at the pyramid `targets` hold, if any (the device is idle).
    pub fn resize(&mut self, targets: &Targets) -> VkResult<()> {
        self.pyramid = match targets.pass_images(PYRAMID, 1) {
            Some([image]) => {
                Some(Pyramid::new(&self.device, &self.build_layout, &self.read_layout, &self.sampler, targets, image)?)
            }
            _ => None,
        };
        Ok(())
    }

    /// The late cull's set 1, valid once [`HiZ::record`] has run this frame (null without a
    /// pyramid: no frame declares the late cull then).
    pub fn read_set(&self) -> vk::DescriptorSet {
        self.pyramid.as_ref().map_or(vk::DescriptorSet::null(), |p| p.read_set)
    }

    /// Levels of the pyramid, and the screen size it was built for.
    pub fn levels(&self) -> (u32, vk::Extent2D) {
        self.pyramid.as_ref().map_or((0, vk::Extent2D::default()), |p| (p.levels.len() as u32, p.screen))
    }

    /// Declares the pyramid's build from the depth phase 1 of the G-buffer left: one pass per
    /// level. Returns the levels, which the late cull samples.
    pub fn add<'a>(&'a self, g: &mut Graph<'a>, f: &FrameRefs<'a>) -> VkResult<Vec<ResourceId>> {
        let missing = || VkError::Internal("the frame's memory holds no Hi-Z pyramid".into());
        let p = self.pyramid.as_ref().ok_or_else(missing)?;
        let Some([image]) = f.targets.pass_images(PYRAMID, 1) else { return Err(missing()) };
        let levels: Vec<ResourceId> = (0..p.levels.len())
            .map(|m| image.add_mip(g, (level_name(&LEVEL_IMAGES, "hiz_level", m), PYRAMID), m))
            .collect();
        for m in 0..levels.len() {
            let mut pass = g.pass(level_name(&LEVEL_PASSES, "hiz/level", m), Queue::Compute).untimed();
            pass = if m == 0 {
                // Level 0 reads the depth; its source binding (level 1) only has to be valid.
                let pass = pass.read(f.ids.depth, ImageAccess::ComputeSampled);
                match levels.get(1) {
                    Some(&next) => pass.write(next, ImageAccess::ComputeStorage),
                    None => pass,
                }
            } else {
                pass.read(levels[m - 1], ImageAccess::ComputeStorage)
            };
            pass.write(levels[m], ImageAccess::ComputeStorage).record(move |ctx| {
                self.record_level(ctx, p, m);
                Ok(())
            });
        }
        Ok(levels)
    }

    /// Records level `m`'s dispatch.
    fn record_level(&self, ctx: &PassContext, p: &Pyramid, m: usize) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let size = p.levels[m];
        let source = if m == 0 { p.screen } else { p.levels[m - 1] };
        let push = [size.width, size.height, source.width, source.height, u32::from(m == 0), 0];
        // SAFETY: `cmd` is recording outside any rendering; the set names this pyramid's level
        // views and the depth target, in the layouts the pass declared; the dispatch covers the
        // level (edges checked).
        unsafe {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                self.layout.raw,
                0,
                &[p.build_sets[m]],
                &[],
            );
            d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::cast_slice(&push));
            d.cmd_dispatch(cmd, size.width.div_ceil(GROUP), size.height.div_ceil(GROUP), 1);
        }
    }
}

impl Pyramid {
    fn new(
        device: &Arc<Device>,
        build_layout: &DescriptorSetLayout,
        read_layout: &DescriptorSetLayout,
        sampler: &Sampler,
        targets: &Targets,
        image: &Target,
    ) -> VkResult<Pyramid> {
        use vk::DescriptorType as T;
        let screen = targets.extent;
        let levels = level_sizes(screen);
        let n = levels.len() as u32;
        let views: Vec<vk::ImageView> = image.mips.iter().map(|(view, _)| *view).collect();
        if views.len() != levels.len() {
            return Err(VkError::Internal(format!("the Hi-Z pyramid has {} mips for {n} levels", views.len())));
        }
        let pool = DescriptorPool::new(
            device,
            "hiz",
            n + 1,
            &[(T::COMBINED_IMAGE_SAMPLER, n + 1), (T::STORAGE_IMAGE, 2 * n)],
        )?;
        let mut build_sets = Vec::new();
        for m in 0..n as usize {
            let set = pool.allocate(build_layout, &format!("hiz level {m}"))?;
            // Level 0 reads the depth target; its source binding only has to be valid.
            let source = if m > 0 { views[m - 1] } else { views[usize::from(n > 1)] };
            update_set(
                device,
                set,
                &[
                    Write::SampledImage {
                        binding: BINDING_DEPTH,
                        view: targets.depth.image.view,
                        sampler: sampler.raw,
                    },
                    Write::StorageImage { binding: BINDING_SOURCE, view: source },
                    Write::StorageImage { binding: BINDING_LEVEL, view: views[m] },
                ],
            );
            build_sets.push(set);
        }
        let read_set = pool.allocate(read_layout, "hiz read")?;
        let view = image.image.view;
        update_set(device, read_set, &[Write::SampledImage { binding: 0, view, sampler: sampler.raw }]);
        Ok(Pyramid { levels, screen, build_sets, read_set, _pool: pool })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_halve_rounding_up_down_to_one_texel() {
        let sizes: Vec<(u32, u32)> =
            level_sizes(vk::Extent2D { width: 320, height: 180 }).iter().map(|e| (e.width, e.height)).collect();
        assert_eq!(sizes, [(160, 90), (80, 45), (40, 23), (20, 12), (10, 6), (5, 3), (3, 2), (2, 1), (1, 1)]);
        assert_eq!(level_sizes(vk::Extent2D { width: 1, height: 1 }).len(), 1);
        // The power-of-two image's mip chain is as long, and each mip holds its level.
        for (w, h) in [(320u32, 180u32), (160, 90), (1, 1), (3, 1000), (1920, 1080), (97, 55)] {
            let levels = level_sizes(vk::Extent2D { width: w, height: h });
            let (bw, bh) = (levels[0].width.next_power_of_two(), levels[0].height.next_power_of_two());
            assert_eq!(levels.len() as u32, 32 - bw.max(bh).leading_zeros(), "{w}x{h}");
            for (m, l) in levels.iter().enumerate() {
                assert!((bw >> m).max(1) >= l.width && (bh >> m).max(1) >= l.height, "{w}x{h} level {m}");
            }
        }
    }
}
