//! Screen-sized render targets, owned in one place and recreated together on resize. The frame
//! graph makes them ([`make_transients`]), binding those whose uses in a frame never overlap to
//! shared memory. Each carries how it was last used ([`ImageState`]), which the frame graph
//! moves from access to access: no pass transitions a target itself.

use crate::render::graph::{
    make_transients, AliasSlot, FrameLives, Graph, ImageState, Lifetime, Name, ResourceId, TransientMemory,
};
use crate::vk::barrier::ImageAccess;
use crate::vk::image::SubView;
use crate::vk::{Device, Image, ImageDesc, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

/// Albedo (sRGB-encoded for precision where the eye needs it) and metallic in alpha (linear).
pub const ALBEDO_METALLIC_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// World-space normal (xyz) and perceptual roughness (a).
pub const NORMAL_ROUGHNESS_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Emissive radiance (rgb, HDR) and material AO (a).
pub const EMISSIVE_AO_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Screen motion since the last frame, in UV units (`gbuffer_fragment.glsl`): what TAA
/// reprojects its history by.
pub const VELOCITY_FORMAT: vk::Format = vk::Format::R16G16_SFLOAT;
/// Screen-space ambient occlusion, 1 = unoccluded.
pub const AO_FORMAT: vk::Format = vk::Format::R8_UNORM;
/// SSAO before its blur: AO, view-space z and the octahedral view normal, so that every blur
/// tap is one fetch (ssao_blur.frag).
pub const AO_RAW_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Linear HDR radiance (the lighting output, before tonemapping).
pub const HDR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Reverse-Z depth: 1 at the near plane, cleared to 0.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// Two values (0 and 1) in a depth format, for a depth test that picks pixels.
pub const EDGE_MASK_FORMAT: vk::Format = vk::Format::D16_UNORM;
/// The final image; sRGB so the hardware encodes on write and readback gives display bytes.
pub const OUTPUT_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// The LDR post chain ping-pongs between two images like the output.
pub const LDR_FORMAT: vk::Format = OUTPUT_FORMAT;

/// The names tests and debug views use to ask for a target.
pub const TARGET_NAMES: [&str; 8] =
    ["albedo_metallic", "normal_roughness", "emissive_ao", "velocity", "depth", "ao", "hdr", "output"];

/// An image a pass asks the frame for beside the targets (the bloom chain, the ASCII effect's
/// images, TAA's neighbourhood summary, Hi-Z's pyramid): made with them by the graph, and
/// sharing their memory where the frame's lives allow. `name` is the image's resource in the
/// frame's graph; an image of several mips whose levels are resources of their own (`parts`,
/// each a [`Target::add_mip`]) lives from the first part's first use to the last's last.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PassImage {
    pub name: &'static str,
    pub extent: vk::Extent2D,
    pub format: vk::Format,
    pub usage: vk::ImageUsageFlags,
    pub mip_levels: u32,
    pub parts: &'static [&'static str],
}

impl PassImage {
    /// A single-mip image, itself one resource.
    pub fn new(name: &'static str, extent: vk::Extent2D, format: vk::Format, usage: vk::ImageUsageFlags) -> Self {
        PassImage { name, extent, format, usage, mip_levels: 1, parts: &[] }
    }
}

pub struct Target {
    pub image: Image,
    /// How the image was last used (`Undefined`: its contents are not kept).
    pub state: ImageState,
    /// The memory it shares with other targets, if any.
    pub alias: Option<AliasSlot>,
    /// For a pass image whose levels are resources of their own: each mip's view and how it
    /// was last used.
    pub mips: Vec<(vk::ImageView, ImageState)>,
}

impl Target {
    /// A target around `image`, nothing rendered into it yet.
    pub fn around(image: Image) -> Target {
        Target { image, state: ImageState::default(), alias: None, mips: Vec::new() }
    }

    /// Adds mip `m` to `graph` as the transient `name`, a part of the image `of` with its own
    /// state.
    pub fn add_mip(&self, graph: &mut Graph, (name, of): (impl Into<Name>, &'static str), m: usize) -> ResourceId {
        let range = vk::ImageSubresourceRange { base_mip_level: m as u32, level_count: 1, ..self.image.full_range() };
        let id = graph.image_part((name, of), Lifetime::Transient, &self.image, range, &self.mips[m].1);
        if let Some(slot) = &self.alias {
            graph.set_alias(id, slot.clone());
        }
        id
    }

    /// How the image was last used.
    pub fn access(&self) -> ImageAccess {
        self.state.get()
    }

    /// Forgets what it holds: its next use starts from `UNDEFINED`.
    pub fn forget_contents(&self) {
        self.state.set(ImageAccess::Undefined);
        for (_, state) in &self.mips {
            state.set(ImageAccess::Undefined);
        }
        if let Some(slot) = &self.alias {
            slot.last_use.set(Default::default());
        }
    }

    /// Adds it to `graph` as the transient `name`.
    pub fn add_to(&self, graph: &mut Graph, name: impl Into<Name>) -> ResourceId {
        graph.transient_image(name, &self.image, &self.state, self.alias.as_ref())
    }

    /// Whether what the last frame left in it is still there: not when it shares memory with a
    /// target another pass used after it.
    pub fn holds_last_frame(&self) -> bool {
        self.alias.as_ref().is_none_or(|slot| slot.last_use.get().image == self.image.raw)
    }

    /// Adds it to `graph` as `name`, with its lifetime.
    pub fn add_as(&self, graph: &mut Graph, name: impl Into<Name>, lifetime: Lifetime) -> ResourceId {
        graph.image(name, lifetime, &self.image, &self.state)
    }
}

pub struct Targets {
    /// The render resolution: every target before TAA (the G-buffer, lighting, tonemapping).
    pub extent: vk::Extent2D,
    /// The output resolution: TAA's result and everything after it (the LDR chain, the HUD,
    /// the panel, the output). The same as `extent` unless TAA upscales.
    pub output_extent: vk::Extent2D,
    pub albedo_metallic: Target,
    pub normal_roughness: Target,
    pub emissive_ao: Target,
    pub velocity: Target,
    pub depth: Target,
    /// SSAO before its blur (full or half resolution).
    pub ao_raw: Target,
    pub ao: Target,
    pub hdr: Target,
    /// The tonemapped frame at the render resolution, which TAA resolves into `ldr_a` (or the
    /// output) at the output resolution.
    pub taa_input: Target,
    pub ldr_a: Target,
    pub ldr_b: Target,
    /// FXAA's edge mask (depth 1 on edge pixels, 0 elsewhere): its second half depth-tests
    /// against it, so only edges run the search (`post_chain.rs`).
    pub edge_mask: Target,
    pub output: Target,
    /// The size SSAO samples at (half of `extent` with `half_res`).
    pub ao_extent: vk::Extent2D,
    pub ao_half_res: bool,
    /// The frame lives the targets were made for (`None`: each owns its memory), and the device
    /// memory they take.
    pub lives: Option<FrameLives>,
    pub memory: TransientMemory,
    /// Targets read after the frame (`Renderer::keep_target`): exported, so none shares memory
    /// with a later pass's.
    pub kept: Vec<String>,
    /// Whether images whose lives never overlap share memory (on unless turned off to compare:
    /// `Renderer::set_memory_sharing`); off, each owns its own.
    pub share_memory: bool,
    /// What the passes asked for beside the targets, and the images made for it, in order.
    pass_images: Vec<PassImage>,
    pass_targets: Vec<Target>,
}

impl Targets {
    /// Targets rendering at `extent` into an output of `output_extent` (the same without
    /// upscaling), with the passes' own `pass_images`. `ao_half_res`: SSAO samples at half the
    /// resolution (its blur brings it back to full).
    pub fn new(
        device: &Arc<Device>,
        extent: vk::Extent2D,
        output_extent: vk::Extent2D,
        ao_half_res: bool,
        pass_images: &[PassImage],
        lives: Option<&FrameLives>,
    ) -> VkResult<Targets> {
        use vk::ImageUsageFlags as U;
        let color = U::COLOR_ATTACHMENT | U::SAMPLED;
        let ao_extent = if ao_half_res {
            vk::Extent2D { width: extent.width.div_ceil(2), height: extent.height.div_ceil(2) }
        } else {
            extent
        };
        let descs: Vec<ImageDesc> =
            [
                ("albedo_metallic", extent, ALBEDO_METALLIC_FORMAT, color),
                ("normal_roughness", extent, NORMAL_ROUGHNESS_FORMAT, color),
                ("emissive_ao", extent, EMISSIVE_AO_FORMAT, color),
                ("velocity", extent, VELOCITY_FORMAT, color),
                ("depth", extent, DEPTH_FORMAT, U::DEPTH_STENCIL_ATTACHMENT | U::SAMPLED),
                ("ao_raw", ao_extent, AO_RAW_FORMAT, color),
                ("ao", extent, AO_FORMAT, color | U::TRANSFER_DST),
                // TRANSFER_SRC: the transmission source copies it (render/passes/transmission.rs).
                ("hdr", extent, HDR_FORMAT, color | U::TRANSFER_SRC),
                ("taa_input", extent, LDR_FORMAT, color),
                ("ldr_a", output_extent, LDR_FORMAT, color),
                ("ldr_b", output_extent, LDR_FORMAT, color),
                ("edge_mask", output_extent, EDGE_MASK_FORMAT, U::DEPTH_STENCIL_ATTACHMENT),
                // Sampled by the present fallback (a draw where a blit is not allowed); TRANSFER_DST:
                // the workbench's A/B split copies the other side's columns over it.
                ("output", output_extent, OUTPUT_FORMAT, U::COLOR_ATTACHMENT | U::SAMPLED | U::TRANSFER_DST),
            ]
            .into_iter()
            // Every target can be read back.
            .map(|(name, extent, format, usage)| ImageDesc::new_2d(name, extent, format, usage | U::TRANSFER_SRC))
            .chain(pass_images.iter().map(|p| ImageDesc {
                mip_levels: p.mip_levels,
                ..ImageDesc::new_2d(p.name, p.extent, p.format, p.usage)
            }))
            .collect();
        // Each image's life in the frame the targets are made for: a pass image of several parts
        // lives while any of them does.
        let frame_lives = lives.cloned();
        let lives = lives.map(|lives| {
            let targets = descs[..descs.len() - pass_images.len()].iter().map(|d| lives.get(d.name));
            let parts = pass_images.iter().map(|p| match p.parts {
                [] => lives.get(p.name),
                parts => lives.spanning(parts),
            });
            targets.chain(parts).collect::<Vec<_>>()
        });
        let (made, memory) = make_transients(device, &descs, lives.as_deref())?;
        let mut made = made.into_iter().zip(&descs).map(|(t, desc)| -> VkResult<Target> {
            let mut image = t.image;
            // Per-mip views (owned by the image) for an image whose levels are parts.
            let mips = match desc.mip_levels {
                1 => Vec::new(),
                n => (0..n)
                    .map(|m| Ok((image.sub_view(SubView::Mip2d(m))?, ImageState::default())))
                    .collect::<VkResult<_>>()?,
            };
            Ok(Target { image, state: ImageState::default(), alias: t.alias, mips })
        });
        let mut next = || made.next().ok_or_else(|| VkError::Internal("a target was not made".into()))?;
        Ok(Targets {
            extent,
            output_extent,
            albedo_metallic: next()?,
            normal_roughness: next()?,
            emissive_ao: next()?,
            velocity: next()?,
            depth: next()?,
            ao_raw: next()?,
            ao: next()?,
            hdr: next()?,
            taa_input: next()?,
            ldr_a: next()?,
            ldr_b: next()?,
            edge_mask: next()?,
            output: next()?,
            ao_extent,
            ao_half_res,
            lives: frame_lives,
            memory,
            kept: Vec::new(),
            share_memory: true,
            pass_images: pass_images.to_vec(),
            pass_targets: made.collect::<VkResult<_>>()?,
        })
    }

    /// The same targets made again for `lives` (the device is idle): what they hold is lost.
    pub fn remade_for(&self, device: &Arc<Device>, lives: &FrameLives) -> VkResult<Targets> {
        let sizes = (self.extent, self.output_extent, self.ao_half_res);
        self.remade(device, sizes, &self.pass_images, Some(lives))
    }

    /// The same targets with `pass_images` for the passes instead of the ones they hold (the
    /// device is idle), each alone until a frame's lives are known.
    pub fn remade_with(&self, device: &Arc<Device>, pass_images: &[PassImage]) -> VkResult<Targets> {
        self.remade(device, (self.extent, self.output_extent, self.ao_half_res), pass_images, None)
    }

    /// Targets at `(extent, output_extent, ao_half_res)` with `pass_images`, sharing memory as
    /// `lives` allow, keeping what these keep and whether they share memory (the device is
    /// idle).
    pub fn remade(
        &self,
        device: &Arc<Device>,
        (extent, output_extent, ao_half_res): (vk::Extent2D, vk::Extent2D, bool),
        pass_images: &[PassImage],
        lives: Option<&FrameLives>,
    ) -> VkResult<Targets> {
        let lives = lives.filter(|_| self.share_memory);
        let mut targets = Targets::new(device, extent, output_extent, ao_half_res, pass_images, lives)?;
        targets.kept = self.kept.clone();
        targets.share_memory = self.share_memory;
        Ok(targets)
    }

    /// Whether they hold exactly the images the passes ask for.
    pub fn hold(&self, pass_images: &[PassImage]) -> bool {
        self.pass_images == pass_images
    }

    /// The `count` pass images from the one named `first` on, in the order they were asked for.
    pub fn pass_images(&self, first: &str, count: usize) -> Option<&[Target]> {
        let start = self.pass_images.iter().position(|p| p.name == first)?;
        self.pass_targets.get(start..start + count)
    }

    /// Whether they were made without a frame's lives (each alone): the first frame makes them
    /// again to share memory.
    pub fn unplanned(&self) -> bool {
        self.share_memory && self.lives.is_none()
    }

    /// Forgets what every target holds: after a frame whose commands were recorded but never
    /// submitted, the layouts tracked on the CPU no longer match the images, so the next use
    /// of each must start from `UNDEFINED` (always a valid old layout).
    pub fn forget_contents(&mut self) {
        // Every field named (no `..`), so a new target cannot be left out.
        let Targets {
            extent: _,
            output_extent: _,
            ao_extent: _,
            ao_half_res: _,
            lives: _,
            memory: _,
            kept: _,
            share_memory: _,
            pass_images: _,
            pass_targets,
            albedo_metallic,
            normal_roughness,
            emissive_ao,
            velocity,
            depth,
            ao_raw,
            ao,
            hdr,
            taa_input,
            ldr_a,
            ldr_b,
            edge_mask,
            output,
        } = self;
        let all = [
            albedo_metallic,
            normal_roughness,
            emissive_ao,
            velocity,
            depth,
            ao_raw,
            ao,
            hdr,
            taa_input,
            ldr_a,
            ldr_b,
            edge_mask,
            output,
        ];
        for target in all.into_iter().chain(pass_targets.iter_mut()) {
            target.forget_contents();
        }
    }

    /// Adds every target to `graph` as a transient under its own name; those kept for reading
    /// after the frame are exported.
    pub fn add_to(&self, graph: &mut Graph) -> TargetIds {
        let mut add = |target: &Target, name: &'static str| {
            let id = target.add_to(graph, name);
            if self.kept.iter().any(|k| k == name) {
                graph.export(id);
            }
            id
        };
        TargetIds {
            albedo_metallic: add(&self.albedo_metallic, "albedo_metallic"),
            normal_roughness: add(&self.normal_roughness, "normal_roughness"),
            emissive_ao: add(&self.emissive_ao, "emissive_ao"),
            velocity: add(&self.velocity, "velocity"),
            depth: add(&self.depth, "depth"),
            ao_raw: add(&self.ao_raw, "ao_raw"),
            ao: add(&self.ao, "ao"),
            hdr: add(&self.hdr, "hdr"),
            taa_input: add(&self.taa_input, "taa_input"),
            ldr_a: add(&self.ldr_a, "ldr_a"),
            ldr_b: add(&self.ldr_b, "ldr_b"),
            edge_mask: add(&self.edge_mask, "edge_mask"),
            output: add(&self.output, "output"),
        }
    }

    pub fn get(&self, name: &str) -> Option<&Target> {
        Some(match name {
            "albedo_metallic" => &self.albedo_metallic,
            "normal_roughness" => &self.normal_roughness,
            "emissive_ao" => &self.emissive_ao,
            "velocity" => &self.velocity,
            "depth" => &self.depth,
            "ao_raw" => &self.ao_raw,
            "ao" => &self.ao,
            "hdr" => &self.hdr,
            "ldr_a" => &self.ldr_a,
            "ldr_b" => &self.ldr_b,
            "output" => &self.output,
            _ => return None,
        })
    }

    pub fn get_mut(&mut self, name: &str) -> Option<&mut Target> {
        Some(match name {
            "albedo_metallic" => &mut self.albedo_metallic,
            "normal_roughness" => &mut self.normal_roughness,
            "emissive_ao" => &mut self.emissive_ao,
            "velocity" => &mut self.velocity,
            "depth" => &mut self.depth,
            "ao_raw" => &mut self.ao_raw,
            "ao" => &mut self.ao,
            "hdr" => &mut self.hdr,
            "ldr_a" => &mut self.ldr_a,
            "ldr_b" => &mut self.ldr_b,
            "output" => &mut self.output,
            _ => return None,
        })
    }
}

/// The targets as resources of one frame's graph.
#[derive(Clone, Copy, Debug)]
pub struct TargetIds {
    pub albedo_metallic: ResourceId,
    pub normal_roughness: ResourceId,
    pub emissive_ao: ResourceId,
    pub velocity: ResourceId,
    pub depth: ResourceId,
    pub ao_raw: ResourceId,
    pub ao: ResourceId,
    pub hdr: ResourceId,
    pub taa_input: ResourceId,
    pub ldr_a: ResourceId,
    pub ldr_b: ResourceId,
    pub edge_mask: ResourceId,
    pub output: ResourceId,
}
