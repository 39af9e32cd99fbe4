//! The forward passes, after the lighting resolve, over the lit HDR image:
//! - `forward/layered`: materials with glTF's PBR extensions (clearcoat, sheen, ...), which the
//!   G-buffer drew as their base, shaded again with every layer over their own depth (depth
//!   test GREATER_OR_EQUAL against the G-buffer's, which the same vertex stage wrote), so
//!   SSAO, motion vectors and occlusion culling see them as any opaque surface;
//! - `transmission/*` (only in frames with a transmissive surface): the opaque scene so far,
//!   copied with a mip chain (`transmission.rs`);
//! - `forward`: blended (glTF BLEND) and transmissive surfaces, back to front, depth-tested
//!   against the opaque depth (a transmissive one writing it).
//!
//! Each fragment is shaded with the lighting pass's lights, tiles, shadows and ambient
//! (`glsl/common/forward_fragment.glsl`, or `glsl/forward_layered.frag` with layers) and
//! blended "over" with its coverage in alpha, which the composite uses to put the sky behind
//! blended surfaces where nothing opaque is.

use crate::assets::material_layers::bits;
use crate::render::frame_refs::FrameRefs;
use crate::render::gbuffer::{record_mesh_draws, MeshDraw, PassCounters};
use crate::render::gpu_types::DrawPush;
use crate::render::graph::{Graph, Queue};
use crate::render::ibl::IblViews;
use crate::render::materials::Materials;
use crate::render::mesh_pool::MeshPool;
use crate::render::pass::{kept_color, kept_depth, set_viewport, PassContext};
use crate::render::pipelines::{mesh_pipeline_desc, MeshPipelines, PipelineKey};
use crate::render::scene_input::Shader;
use crate::render::shadow::maps::ShadowMaps;
use crate::render::sheen_lut::{sheen_lut_texels, SHEEN_LUT_SIZE};
use crate::render::targets::{Targets, HDR_FORMAT};
use crate::render::transmission::TransmissionSource;
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::{GraphicsPipelineDesc, PipelineLayout};
use crate::vk::upload::upload_image;
use crate::vk::{Device, Image, ImageDesc, Sampler, VkResult};
use ash::vk;
use std::cell::RefCell;
use std::sync::Arc;

// Set 2 (`SHADOW_SET` in the shader): the shadow maps and the environment, at the lighting
// pass's bindings (`lit_bindings`).
use crate::render::lit_bindings::{
    ibl_writes, shadow_writes, BINDING_IBL_FIRST, BINDING_SHADOW_FACES, BINDING_SHADOW_MAPS, IBL_VIEWS,
};

/// Set 2's bindings after the environment's: the sheen albedo table and the transmission source.
const BINDING_SHEEN_LUT: u32 = 10;
const BINDING_TRANSMISSION: u32 = 11;
/// The sky the composite draws (skybox or environment background), which a transmissive surface
/// sees where the opaque scene is empty.
const BINDING_SKY: u32 = 12;
/// The environment's Charlie-prefiltered cube, which the sheen lobe reflects.
const BINDING_SHEEN_ENVIRONMENT: u32 = 13;

pub struct ForwardPass {
    pub layout: PipelineLayout,
    set: vk::DescriptorSet,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    /// Nearest: depth formats are not linearly filterable on lavapipe; PCF is in the shader.
    sampler: Sampler,
    /// Trilinear, clamped: the sheen table and the transmission source's chain.
    linear: Sampler,
    sheen_lut: Image,
    transmission: TransmissionSource,
    /// A cube bound where no sky is (never read then: `FrameUniforms.post.y` says so).
    placeholder_sky: vk::ImageView,
}

impl ForwardPass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        material_layout: &DescriptorSetLayout,
        shadows: &ShadowMaps,
        targets: &Targets,
        placeholder_sky: vk::ImageView,
    ) -> VkResult<ForwardPass> {
        let fragment = vk::ShaderStageFlags::FRAGMENT;
        let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        let bindings: Vec<_> = [BINDING_SHADOW_MAPS, BINDING_SHADOW_FACES]
            .into_iter()
            .chain(BINDING_IBL_FIRST..BINDING_IBL_FIRST + IBL_VIEWS)
            .chain([BINDING_SHEEN_LUT, BINDING_TRANSMISSION, BINDING_SKY, BINDING_SHEEN_ENVIRONMENT])
            .map(|b| (b, sampled, fragment))
            .collect();
        let set_layout = DescriptorSetLayout::new(device, "forward shadow maps and environment", &bindings)?;
        let pool = DescriptorPool::new(device, "forward", 1, &[(sampled, bindings.len() as u32)])?;
        let set = pool.allocate(&set_layout, "forward shadow maps and environment")?;
        let layout = PipelineLayout::graphics(
            device,
            "forward layout",
            &[frame_layout.raw, material_layout.raw, set_layout.raw],
            std::mem::size_of::<DrawPush>() as u32,
        )?;
        let sampler = Sampler::nearest_clamp(device, "forward shadow nearest")?;
        let linear = Sampler::trilinear_clamp(device, "forward trilinear clamp")?;
        let size = vk::Extent2D { width: SHEEN_LUT_SIZE, height: SHEEN_LUT_SIZE };
        let lut = ImageDesc::new_2d("sheen albedo", size, vk::Format::R8G8B8A8_UNORM, vk::ImageUsageFlags::SAMPLED);
        let sheen_lut = upload_image(device, &lut, &[vec![sheen_lut_texels()]])?;
        let transmission = TransmissionSource::new(device, targets.extent)?;
        let mut pass = ForwardPass {
            layout,
            set,
            _pool: pool,
            _set_layout: set_layout,
            sampler,
            linear,
            sheen_lut,
            transmission,
            placeholder_sky,
        };
        pass.set_shadow_maps(device, shadows);
        pass.write_layer_views(device);
        pass.set_sky(device, None);
        Ok(pass)
    }

    /// Binds the composite's sky (a cube view), or the placeholder for `None`, as
    /// [`crate::render::tonemap::TonemapPass::set_skybox`]. The device must be idle.
    pub fn set_sky(&mut self, device: &Device, sky: Option<vk::ImageView>) {
        let view = sky.unwrap_or(self.placeholder_sky);
        update_set(device, self.set, &[Write::SampledImage { binding: BINDING_SKY, view, sampler: self.linear.raw }]);
    }

    fn write_layer_views(&self, device: &Device) {
        let writes = [
            Write::SampledImage { binding: BINDING_SHEEN_LUT, view: self.sheen_lut.view, sampler: self.linear.raw },
            Write::SampledImage {
                binding: BINDING_TRANSMISSION,
                view: self.transmission.image.view,
                sampler: self.linear.raw,
            },
        ];
        update_set(device, self.set, &writes);
    }

    /// A transmission source at the targets' new size. The device must be idle.
    pub fn resize(&mut self, device: &Arc<Device>, targets: &Targets) -> VkResult<()> {
        self.transmission = TransmissionSource::new(device, targets.extent)?;
        self.write_layer_views(device);
        Ok(())
    }

    /// Points the pass at (new) shadow maps. The device must be idle.
    pub fn set_shadow_maps(&mut self, device: &Device, shadows: &ShadowMaps) {
        update_set(device, self.set, &shadow_writes((shadows.maps_2d.view, shadows.faces), self.sampler.raw));
    }

    /// Points the pass at an environment's views (the split-sum terms, as
    /// [`crate::render::lighting::LightingPass::set_ibl`], and the sheen cube). The device must
    /// be idle.
    pub fn set_ibl(&mut self, device: &Device, views: &IblViews) {
        let [prefiltered, irradiance, dfg] = ibl_writes(views.split_sum, views.sampler);
        let sheen =
            Write::SampledImage { binding: BINDING_SHEEN_ENVIRONMENT, view: views.sheen, sampler: views.sampler };
        update_set(device, self.set, &[prefiltered, irradiance, dfg, sheen]);
    }

    fn describe(key: &PipelineKey) -> GraphicsPipelineDesc {
        let (name, fragment) = match key.shader {
            Shader::Pbr if key.layers != 0 => ("forward layered", shaders::FORWARD_LAYERED_FRAG),
            Shader::Pbr => ("forward", shaders::FORWARD_FRAG),
            Shader::Unlit => ("forward unlit", shaders::FORWARD_UNLIT_FRAG),
        };
        let mut desc = mesh_pipeline_desc(name, fragment, vec![HDR_FORMAT]);
        // Blended surfaces do not hide what is behind them, nor each other; a transmissive one
        // does (its own far side, what is drawn after it), as the Sample Renderer draws it.
        desc.depth_write = key.layers & bits::TRANSMISSION != 0;
        desc.alpha_blend = true;
        desc
    }

    /// Declares `forward/layered` (the layered materials' draws), the transmission source
    /// when a forward draw transmits, and `forward` (the blended and transmissive draws, back
    /// to front) over `hdr`. A frame without such draws declares none of them, so scenes
    /// without layers or blending pay nothing.
    pub fn add<'a, 'p: 'a>(
        &'a self,
        g: &mut Graph<'a>,
        f: &FrameRefs<'a>,
        pipelines: &'a RefCell<&'p mut MeshPipelines>,
    ) {
        let (layered, blended) = (f.prep.layered(), f.prep.opaque_and_blended().1);
        let transmits = blended.iter().any(|d| d.pipeline.layers & bits::TRANSMISSION != 0);
        // The layered shader binds the source whether or not it samples it: the first frame
        // that draws with it moves the chain out of its undefined layout.
        let any_layers = layered.iter().chain(blended).any(|d| d.pipeline.layers != 0);
        let source = if transmits {
            Some(self.transmission.add(g, f.ids.hdr, f.targets.hdr.image.raw, f.targets.extent))
        } else {
            any_layers.then(|| self.transmission.levels(g))
        };
        for (name, draws) in [("forward/layered", layered), ("forward", blended)] {
            if draws.is_empty() {
                continue;
            }
            let (t, targets, set) = (f.ids, f.targets, f.set);
            let (meshes, materials) = (&f.gpu.meshes, &f.gpu.materials);
            let mut pass = g
                .pass(name, Queue::Graphics)
                .modify(t.hdr, ImageAccess::ColorAttachmentWrite)
                .modify(t.depth, ImageAccess::DepthAttachmentWrite)
                .read(f.shadows.maps_2d, ImageAccess::FragmentSampled)
                .read(f.shadows.cube_maps, ImageAccess::FragmentSampled);
            for &level in source.iter().flatten() {
                pass = pass.read(level, ImageAccess::FragmentSampled);
            }
            pass.record(move |ctx| {
                let mut pipelines = pipelines.borrow_mut();
                self.record(ctx, targets, set, draws, meshes, materials, &mut pipelines).map(|_| ())
            });
        }
    }

    /// Draws `draws` (blended, sorted back to front) over `targets.hdr`.
    #[allow(clippy::too_many_arguments)]
    fn record(
        &self,
        ctx: &PassContext,
        targets: &Targets,
        frame_set: vk::DescriptorSet,
        draws: &[MeshDraw],
        meshes: &MeshPool,
        materials: &Materials,
        pipelines: &mut MeshPipelines,
    ) -> VkResult<PassCounters> {
        if draws.is_empty() {
            return Ok(PassCounters::default());
        }
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let color = [kept_color(targets.hdr.image.view)];
        let depth = kept_depth(targets.depth.image.view);
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: targets.extent })
            .layer_count(1)
            .color_attachments(&color)
            .depth_attachment(&depth);
        // SAFETY: `cmd` is recording; the attachments were transitioned above; the sets outlive
        // the frame (their owners retire through the device).
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            let graphics = vk::PipelineBindPoint::GRAPHICS;
            d.cmd_bind_descriptor_sets(cmd, graphics, self.layout.raw, 0, &[frame_set], &[]);
            d.cmd_bind_descriptor_sets(cmd, graphics, self.layout.raw, 2, &[self.set], &[]);
        }
        set_viewport(ctx.device, cmd, targets.extent);
        let counters = record_mesh_draws(ctx, &self.layout, draws, meshes, materials, pipelines, Self::describe)?;
        // SAFETY: closes the scope begun above.
        unsafe { d.cmd_end_rendering(cmd) };
        Ok(counters)
    }
}
