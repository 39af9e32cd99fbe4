//! The forward pass: blended (glTF BLEND) surfaces drawn back to front over the lit HDR image,
//! after the lighting resolve, depth-tested against the opaque depth but not writing it. Each
//! fragment is shaded with the lighting pass's lights, tiles, shadows and ambient
//! (`glsl/common/forward_fragment.glsl`) and blended "over" with its coverage in alpha, which
//! the composite uses to put the sky behind blended surfaces where nothing opaque is.

use crate::render::frame_refs::FrameRefs;
use crate::render::gbuffer::{record_mesh_draws, MeshDraw, PassCounters};
use crate::render::gpu_types::DrawPush;
use crate::render::graph::{Graph, Queue};
use crate::render::materials::Materials;
use crate::render::mesh_pool::MeshPool;
use crate::render::pass::{kept_color, kept_depth, set_viewport, PassContext};
use crate::render::pipelines::{mesh_pipeline_desc, MeshPipelines, PipelineKey};
use crate::render::scene_input::Shader;
use crate::render::shadow::maps::ShadowMaps;
use crate::render::targets::{Targets, HDR_FORMAT};
use crate::shaders;
use crate::vk::barrier::ImageAccess;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout};
use crate::vk::pipeline::{GraphicsPipelineDesc, PipelineLayout};
use crate::vk::{Device, Sampler, VkResult};
use ash::vk;
use std::cell::RefCell;
use std::sync::Arc;

// Set 2 (`SHADOW_SET` in the shader): the shadow maps and the environment, at the lighting
// pass's bindings (`lit_bindings`).
use crate::render::lit_bindings::{
    ibl_writes, shadow_writes, BINDING_IBL_FIRST, BINDING_SHADOW_FACES, BINDING_SHADOW_MAPS, IBL_VIEWS,
};

pub struct ForwardPass {
    pub layout: PipelineLayout,
    set: vk::DescriptorSet,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    /// Nearest: depth formats are not linearly filterable on lavapipe; PCF is in the shader.
    sampler: Sampler,
}

impl ForwardPass {
    pub fn new(
        device: &Arc<Device>,
        frame_layout: &DescriptorSetLayout,
        material_layout: &DescriptorSetLayout,
        shadows: &ShadowMaps,
    ) -> VkResult<ForwardPass> {
        let fragment = vk::ShaderStageFlags::FRAGMENT;
        let sampled = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        let bindings: Vec<_> = [BINDING_SHADOW_MAPS, BINDING_SHADOW_FACES]
            .into_iter()
            .chain(BINDING_IBL_FIRST..BINDING_IBL_FIRST + IBL_VIEWS)
            .map(|b| (b, sampled, fragment))
            .collect();
        let set_layout = DescriptorSetLayout::new(device, "forward shadow maps and environment", &bindings)?;
        let pool = DescriptorPool::new(device, "forward", 1, &[(sampled, bindings.len() as u32)])?;
        let set = pool.allocate(&set_layout, "forward shadow maps and environment")?;
        let layout = PipelineLayout::new(
            device,
            "forward layout",
            &[frame_layout.raw, material_layout.raw, set_layout.raw],
            std::mem::size_of::<DrawPush>() as u32,
        )?;
        let sampler = Sampler::nearest_clamp(device, "forward shadow nearest")?;
        let mut pass = ForwardPass { layout, set, _pool: pool, _set_layout: set_layout, sampler };
        pass.set_shadow_maps(device, shadows);
        Ok(pass)
    }

    /// Points the pass at (new) shadow maps. The device must be idle.
    pub fn set_shadow_maps(&mut self, device: &Device, shadows: &ShadowMaps) {
        update_set(device, self.set, &shadow_writes((shadows.maps_2d.view, shadows.faces), self.sampler.raw));
    }

    /// Points the pass at an environment's (prefiltered, irradiance, DFG) views, sampled with
    /// `sampler`, as [`crate::render::lighting::LightingPass::set_ibl`]. The device must be idle.
    pub fn set_ibl(&mut self, device: &Device, views: [vk::ImageView; 3], sampler: vk::Sampler) {
        update_set(device, self.set, &ibl_writes(views, sampler));
    }

    fn describe(key: &PipelineKey) -> GraphicsPipelineDesc {
        let (name, fragment) = match key.shader {
            Shader::Pbr => ("forward", shaders::FORWARD_FRAG),
            Shader::Unlit => ("forward unlit", shaders::FORWARD_UNLIT_FRAG),
        };
        let mut desc = mesh_pipeline_desc(name, fragment, vec![HDR_FORMAT]);
        // Blended surfaces do not hide what is behind them, nor each other.
        desc.depth_write = false;
        desc.alpha_blend = true;
        desc
    }

    /// Declares `forward`: the frame's blended draws (sorted back to front) over `hdr`. With
    /// none it declares nothing at all, so scenes without blending pay nothing.
    pub fn add<'a, 'p: 'a>(
        &'a self,
        g: &mut Graph<'a>,
        f: &FrameRefs<'a>,
        pipelines: &'a RefCell<&'p mut MeshPipelines>,
    ) {
        let blended = f.prep.opaque_and_blended().1;
        if blended.is_empty() {
            return;
        }
        let (t, targets, set) = (f.ids, f.targets, f.set);
        let (meshes, materials) = (&f.gpu.meshes, &f.gpu.materials);
        g.pass("forward", Queue::Graphics)
            .modify(t.hdr, ImageAccess::ColorAttachmentWrite)
            .modify(t.depth, ImageAccess::DepthAttachmentWrite)
            .read(f.shadows.maps_2d, ImageAccess::FragmentSampled)
            .read(f.shadows.cube_maps, ImageAccess::FragmentSampled)
            .record(move |ctx| {
                let mut pipelines = pipelines.borrow_mut();
                self.record(ctx, targets, set, blended, meshes, materials, &mut pipelines).map(|_| ())
            });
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
