//! Composite and tonemap: sky where nothing was drawn, fog from depth, then exposure and the
//! operator, from the HDR target into the first LDR image (or the output when the post chain is
//! empty), through one full-screen triangle.

use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Queue, ResourceId};
use crate::render::pass::{record_fullscreen_split_by_depth, PassContext};
use crate::render::scene_input::RenderScene;
use crate::render::targets::{Target, Targets, DEPTH_FORMAT, HDR_FORMAT, OUTPUT_FORMAT};
use crate::render::variants::Variants;
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::upload::upload_image;
use crate::vk::{Device, Image, ImageDesc, Sampler, VkResult};
use ash::vk;
use std::sync::Arc;

/// Set 1 bindings.
const BINDING_HDR: u32 = 0;
const BINDING_DEPTH: u32 = 1;
const BINDING_SKYBOX: u32 = 2;

/// Which part of `post/tonemap.frag` runs. Bloom runs between the two halves, so that it sees
/// the sky and the fog: [`TonemapStage::CompositeOnly`] writes HDR radiance for it, and
/// [`TonemapStage::TonemapOnly`] tonemaps what it left in `hdr`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TonemapStage {
    /// Sky, fog and tonemapping in one pass (no bloom).
    Full = 0,
    CompositeOnly = 1,
    TonemapOnly = 2,
}

/// A scene's (operator, fog mode) as `post/tonemap.frag` numbers them: what a pipeline variant
/// compiles in.
pub type TonemapVariant = (u32, u32);

/// `post/tonemap.frag`'s specialisation constants: what the frame's uniforms say instead.
const ANY: u32 = u32::MAX;

/// `SPEC_REGION` of `post/tonemap.frag`: the pipeline for geometry's pixels, and for the sky's.
const REGION_GEOMETRY: u32 = 1;
const REGION_SKY: u32 = 2;

/// One variant's pipelines, each a pair drawn in one pass (`record_fullscreen_split_by_depth`):
/// geometry's pixels (fog from depth, no sky), then the sky's (the sky and its fog, no depth
/// fog). Per pixel llvmpipe then runs one half's code, where one shader holding both ran both.
struct VariantPipelines {
    /// Into the LDR target.
    ldr: [Pipeline; 2],
    /// The same shader writing HDR radiance (the composite half, for bloom).
    composite: [Pipeline; 2],
}

impl VariantPipelines {
    fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        layout: &PipelineLayout,
        template: &GraphicsPipelineDesc,
        (operator, fog): TonemapVariant,
    ) -> VkResult<VariantPipelines> {
        let pair = |name: &str, format| -> VkResult<[Pipeline; 2]> {
            let mut desc = template.clone().on_geometry(DEPTH_FORMAT);
            desc.name = format!("{name} geometry");
            desc.color_formats = vec![format];
            desc.fragment_constants = vec![operator, fog, REGION_GEOMETRY];
            let geometry = Pipeline::graphics(device, layout, &desc, cache)?;
            let mut desc = desc.on_sky(DEPTH_FORMAT);
            desc.name = format!("{name} sky");
            desc.fragment_constants = vec![operator, fog, REGION_SKY];
            Ok([geometry, Pipeline::graphics(device, layout, &desc, cache)?])
        };
        Ok(VariantPipelines { ldr: pair("tonemap", OUTPUT_FORMAT)?, composite: pair("tonemap composite", HDR_FORMAT)? })
    }
}

pub struct TonemapPass {
    /// Per variant in use: the pipeline into the LDR target, and the same shader writing HDR
    /// radiance (the composite half, for bloom). Made on first use, kept for the pass's life.
    variants: Variants<TonemapVariant, VariantPipelines>,
    cache: Arc<PipelineCache>,
    /// The variant [`TonemapPass::select`] chose for this frame.
    current: TonemapVariant,
    desc: GraphicsPipelineDesc,
    layout: PipelineLayout,
    /// Written on creation, on resize and when the skybox changes (the device idle each time).
    set: vk::DescriptorSet,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    linear: Sampler,
    nearest: Sampler,
    /// Bound while the scene has no skybox (the shader draws a gradient then).
    placeholder_sky: Image,
    skybox_view: vk::ImageView,
}

impl TonemapPass {
    pub fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        frame_layout: &DescriptorSetLayout,
        targets: &Targets,
    ) -> VkResult<TonemapPass> {
        let fragment = vk::ShaderStageFlags::FRAGMENT;
        let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        let set_layout = DescriptorSetLayout::new(
            device,
            "tonemap inputs",
            &[
                (BINDING_HDR, sampled, fragment),
                (BINDING_DEPTH, sampled, fragment),
                (BINDING_SKYBOX, sampled, fragment),
            ],
        )?;
        let pool = DescriptorPool::new(device, "tonemap", 1, &[(sampled, 3)])?;
        let set = pool.allocate(&set_layout, "tonemap inputs")?;
        let layout = PipelineLayout::graphics(device, "tonemap layout", &[frame_layout.raw, set_layout.raw], 4)?;
        let mut desc = GraphicsPipelineDesc::new("tonemap", shaders::FULLSCREEN_VERT, shaders::POST_TONEMAP_FRAG);
        desc.cull_mode = vk::CullModeFlags::NONE;
        // Made when a frame first selects them; ANY (operator and fog read from the frame) until.
        let current = (ANY, ANY);
        let variants = Variants::default();
        let mut sky = ImageDesc::new_2d(
            "no skybox",
            vk::Extent2D { width: 1, height: 1 },
            vk::Format::R8G8B8A8_UNORM,
            vk::ImageUsageFlags::SAMPLED,
        );
        sky.layers = 6;
        sky.cube = true;
        let black = [0u8, 0, 0, 255];
        let placeholder_sky = upload_image(device, &sky, &[vec![&black[..]; 6]])?;
        let skybox_view = placeholder_sky.view;
        let pass = TonemapPass {
            variants,
            cache: cache.clone(),
            current,
            desc,
            layout,
            set,
            _pool: pool,
            _set_layout: set_layout,
            linear: Sampler::trilinear_clamp(device, "tonemap linear")?,
            nearest: Sampler::nearest_clamp(device, "tonemap nearest")?,
            placeholder_sky,
            skybox_view,
        };
        pass.resize(device, targets);
        Ok(pass)
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        self.variants.all_mut().flat_map(|v| v.ldr.iter_mut().chain(v.composite.iter_mut())).collect()
    }

    /// Operator and fog variants made so far.
    pub fn variants_created(&self) -> u64 {
        self.variants.created
    }

    /// Chooses the pipelines for `scene`'s operator and fog mode, making them the first time
    /// they are asked for (a scene or workbench change; steady frames make none).
    pub fn select(&mut self, device: &Arc<Device>, scene: &RenderScene) -> VkResult<()> {
        let key = (
            crate::render::frame_uniforms::tonemap_operator(scene.tonemap),
            crate::render::frame_uniforms::fog_mode(scene.fog.as_ref()),
        );
        let (template, layout, cache) = (&self.desc, &self.layout, &self.cache);
        self.variants.get_or_make(key, |&key| VariantPipelines::new(device, cache, layout, template, key))?;
        self.current = key;
        Ok(())
    }

    /// Points the pass at the (new) targets. The device must be idle.
    pub fn resize(&self, device: &Device, targets: &Targets) {
        update_set(
            device,
            self.set,
            &[
                Write::SampledImage { binding: BINDING_HDR, view: targets.hdr.image.view, sampler: self.nearest.raw },
                Write::SampledTestedDepth {
                    binding: BINDING_DEPTH,
                    view: targets.depth.image.view,
                    sampler: self.nearest.raw,
                },
                Write::SampledImage { binding: BINDING_SKYBOX, view: self.skybox_view, sampler: self.linear.raw },
            ],
        );
    }

    /// Binds `skybox` (a cube view), or the placeholder for `None`. The device must be idle.
    pub fn set_skybox(&mut self, device: &Device, skybox: Option<vk::ImageView>) {
        self.skybox_view = skybox.unwrap_or(self.placeholder_sky.view);
        update_set(
            device,
            self.set,
            &[Write::SampledImage { binding: BINDING_SKYBOX, view: self.skybox_view, sampler: self.linear.raw }],
        );
    }

    /// Declares `post/tonemap` (or, for [`TonemapStage::CompositeOnly`], bloom's
    /// `post/bloom/composite`, named by `name`): `stage` from `hdr` into `into`, the first LDR
    /// image or the output, or an HDR image for the composite.
    pub fn add<'a>(
        &'a self,
        g: &mut Graph<'a>,
        f: &FrameRefs<'a>,
        name: &'static str,
        (into, into_id): (&'a Target, ResourceId),
        stage: TonemapStage,
    ) {
        let (depth, extent, set) = (&f.targets.depth, f.targets.extent, f.set);
        g.pass(name, Queue::Graphics)
            .read(f.ids.hdr, ImageAccess::FragmentSampled)
            .read(f.ids.depth, ImageAccess::DepthTestedSampled)
            .write(into_id, ImageAccess::ColorAttachmentWrite)
            .record(move |ctx| {
                self.record(ctx, depth, into, set, extent, stage);
                Ok(())
            });
    }

    fn record(
        &self,
        ctx: &PassContext,
        depth: &Target,
        into: &Target,
        frame_set: vk::DescriptorSet,
        extent: vk::Extent2D,
        stage: TonemapStage,
    ) {
        // `select` made the current variant before the frame's post pass.
        let Some(variant) = self.variants.get(&self.current) else { return };
        let [geometry, sky] = if stage == TonemapStage::CompositeOnly { &variant.composite } else { &variant.ldr };
        let push = stage as u32;
        // SAFETY: `cmd` is recording; the layout's push range covers the fragment stage.
        unsafe {
            ctx.device.raw.cmd_push_constants(
                ctx.cmd,
                self.layout.raw,
                self.layout.push_stages,
                0,
                bytemuck::bytes_of(&push),
            )
        };
        let (pipelines, sets) = ([geometry.raw, sky.raw], [frame_set, self.set]);
        record_fullscreen_split_by_depth(
            ctx,
            into.image.view,
            depth.image.view,
            extent,
            pipelines,
            self.layout.raw,
            &sets,
        );
    }
}
