//! The full-screen debug views: one triangle reading the G-buffer, SSAO and the 2D shadow-map
//! array, alpha-blended over the output (raw views write alpha 1 and so replace it; the cascades
//! view tints it).

use super::DebugView;
use crate::render::pass::{kept_color, set_viewport, PassContext};
use crate::render::shadow::maps::ShadowMaps;
use crate::render::targets::{Targets, OUTPUT_FORMAT};
use crate::shaders;
use crate::vk::deferred::Retired;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::error::Context as _;
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Device, Sampler, VkResult};
use ash::vk;
use bytemuck::{Pod, Zeroable};
use glam::Vec4;
use std::sync::Arc;

/// Set 1 bindings (`glsl/debug/views.frag`).
const BINDING_ALBEDO_METALLIC: u32 = 0;
const BINDING_NORMAL_ROUGHNESS: u32 = 1;
const BINDING_EMISSIVE_AO: u32 = 2;
const BINDING_DEPTH: u32 = 3;
const BINDING_AO: u32 = 4;
const BINDING_SHADOW_MAPS: u32 = 5;
const BINDING_CUBE_FACES: u32 = 6;
const BINDING_VELOCITY: u32 = 7;
const BINDINGS: u32 = 8;

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct ViewPush {
    pub mode: u32,
    pub first_layer: u32,
    pub layer_count: u32,
    pub first_view: u32,
    pub view_count: u32,
    /// shadow: point-light cube faces tiled after the 2D layers.
    pub face_count: u32,
    pub pad: [u32; 2],
    /// x camera near, y camera far.
    pub params: Vec4,
}

const _: () = assert!(std::mem::size_of::<ViewPush>() == 48);

pub struct ViewsPass {
    pipeline: Pipeline,
    layout: PipelineLayout,
    /// One set per frame in flight, rewritten when a view is drawn from that slot (its last
    /// frame has finished by then), so resizes and new shadow maps need no hook here.
    sets: Vec<vk::DescriptorSet>,
    _pool: DescriptorPool,
    _set_layout: DescriptorSetLayout,
    nearest: Sampler,
    device: Arc<Device>,
}

impl ViewsPass {
    pub fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        frame_layout: &DescriptorSetLayout,
        slots: usize,
    ) -> VkResult<ViewsPass> {
        let (fragment, sampled) = (vk::ShaderStageFlags::FRAGMENT, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let bindings: Vec<_> = (0..BINDINGS).map(|b| (b, sampled, fragment)).collect();
        let set_layout = DescriptorSetLayout::new(device, "debug view inputs", &bindings)?;
        let pool = DescriptorPool::new(device, "debug views", slots as u32, &[(sampled, BINDINGS * slots as u32)])?;
        let sets = (0..slots)
            .map(|i| pool.allocate(&set_layout, &format!("debug view inputs {i}")))
            .collect::<VkResult<Vec<_>>>()?;
        let layout = PipelineLayout::graphics(
            device,
            "debug views layout",
            &[frame_layout.raw, set_layout.raw],
            std::mem::size_of::<ViewPush>() as u32,
        )?;
        let mut desc = GraphicsPipelineDesc::new("debug views", shaders::FULLSCREEN_VERT, shaders::DEBUG_VIEWS_FRAG);
        desc.cull_mode = vk::CullModeFlags::NONE;
        desc.color_formats = vec![OUTPUT_FORMAT];
        desc.alpha_blend = true;
        let pipeline = Pipeline::graphics(device, &layout, &desc, cache)?;
        Ok(ViewsPass {
            pipeline,
            layout,
            sets,
            _pool: pool,
            _set_layout: set_layout,
            nearest: Sampler::nearest_clamp(device, "debug views nearest")?,
            device: device.clone(),
        })
    }

    /// Its pipelines, for shader hot reload to rebuild.
    pub fn pipelines(&mut self) -> Vec<&mut Pipeline> {
        vec![&mut self.pipeline]
    }

    /// Draws `view` over the output.
    #[allow(clippy::too_many_arguments)]
    pub fn record(
        &self,
        ctx: &PassContext,
        slot: usize,
        targets: &Targets,
        shadow_maps: &ShadowMaps,
        frame_set: vk::DescriptorSet,
        view: DebugView,
        push: ViewPush,
    ) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let set = self.sets[slot % self.sets.len()];
        // The cube array seen as a 2D array of faces, made for this frame only (retired with
        // it, so a recreated cube array never leaves a stale view behind).
        let faces = match FacesView::new(&self.device, shadow_maps) {
            Ok(v) => v,
            Err(e) => {
                log::warn!("debug view: no view of the shadow cube faces: {e}");
                return;
            }
        };
        let sampled = |binding, view| Write::SampledImage { binding, view, sampler: self.nearest.raw };
        update_set(
            ctx.device,
            set,
            &[
                sampled(BINDING_ALBEDO_METALLIC, targets.albedo_metallic.image.view),
                sampled(BINDING_NORMAL_ROUGHNESS, targets.normal_roughness.image.view),
                sampled(BINDING_EMISSIVE_AO, targets.emissive_ao.image.view),
                sampled(BINDING_DEPTH, targets.depth.image.view),
                sampled(BINDING_AO, targets.ao.image.view),
                sampled(BINDING_SHADOW_MAPS, shadow_maps.maps_2d.view),
                sampled(BINDING_CUBE_FACES, faces.raw),
                sampled(BINDING_VELOCITY, targets.velocity.image.view),
            ],
        );
        let color = kept_color(targets.output.image.view);
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: targets.output_extent })
            .layer_count(1)
            .color_attachments(std::slice::from_ref(&color));
        let push = ViewPush { mode: view.mode(), ..push };
        // SAFETY: `cmd` is recording; the pass declared every image the set names sampled and the
        // output a colour attachment; the set's slot finished its last frame.
        unsafe {
            d.cmd_begin_rendering(cmd, &rendering);
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout.raw,
                0,
                &[frame_set, set],
                &[],
            );
            d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::bytes_of(&push));
        }
        set_viewport(ctx.device, cmd, targets.output_extent);
        // SAFETY: `cmd` is recording; every image the set names was made readable above and the
        // output a colour attachment.
        unsafe {
            d.cmd_draw(cmd, 3, 1, 0, 0);
            d.cmd_end_rendering(cmd);
        }
    }
}

/// Every face of the shadow cube array as layers of a 2D array view; one owner, retired to the
/// frame being recorded when dropped.
struct FacesView {
    raw: vk::ImageView,
    device: Arc<Device>,
}

impl FacesView {
    fn new(device: &Arc<Device>, maps: &ShadowMaps) -> VkResult<FacesView> {
        let image = &maps.cube_maps;
        let range =
            vk::ImageSubresourceRange::default().aspect_mask(image.aspect).level_count(1).layer_count(maps.cubes * 6);
        let info = vk::ImageViewCreateInfo::default()
            .image(image.raw)
            .view_type(vk::ImageViewType::TYPE_2D_ARRAY)
            .format(image.format)
            .subresource_range(range);
        // SAFETY: the range is the image's own (cubes x 6 layers); a 2D-array view of a
        // cube-compatible image is allowed.
        let raw = unsafe { device.raw.create_image_view(&info, None) }.call("vkCreateImageView")?;
        device.set_name(raw, "debug view: shadow cube faces");
        Ok(FacesView { raw, device: device.clone() })
    }
}

impl Drop for FacesView {
    fn drop(&mut self) {
        self.device.retire(Retired::ImageView(self.raw));
    }
}
