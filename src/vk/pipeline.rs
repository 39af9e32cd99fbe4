//! Pipeline layouts and graphics pipelines for dynamic rendering.

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkResult};
use super::pipeline_cache::PipelineCache;
use super::shader::{ShaderModule, Spirv};
use ash::vk;
use std::sync::Arc;

/// The stages a graphics layout's push-constant range covers (one range per layout).
pub const GRAPHICS_PUSH_STAGES: vk::ShaderStageFlags =
    vk::ShaderStageFlags::from_raw(vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw());

/// The stage a compute layout's push-constant range covers.
pub const COMPUTE_PUSH_STAGES: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;

/// A pipeline layout, shared by the pass that made it and every pipeline built with it: clones
/// share one handle, retired when the last of them drops, so a pipeline can always be rebuilt
/// with the layout it was made with.
#[derive(Clone)]
pub struct PipelineLayout {
    pub raw: vk::PipelineLayout,
    /// The stages its push constants reach: `vkCmdPushConstants` names exactly these. Only the
    /// stages of its own kind of pipeline, because lavapipe (Mesa 22.3) marks every stage a push
    /// names as needing its state re-emitted, and re-emits it at the next query's begin, reading
    /// the bound pipeline of that kind: with a compute stage pushed before any compute pipeline
    /// was bound it dereferences null (`profile --stats`' queries crashed it so).
    pub push_stages: vk::ShaderStageFlags,
    _owner: Arc<LayoutOwner>,
}

/// The one owner of a `VkPipelineLayout`.
struct LayoutOwner {
    raw: vk::PipelineLayout,
    device: Arc<Device>,
}

impl PipelineLayout {
    /// A layout for graphics pipelines: `push_constant_bytes` (lavapipe allows 128) are visible
    /// to the vertex and fragment stages.
    pub fn graphics(
        device: &Arc<Device>,
        name: &str,
        set_layouts: &[vk::DescriptorSetLayout],
        push_constant_bytes: u32,
    ) -> VkResult<PipelineLayout> {
        PipelineLayout::new(device, name, set_layouts, push_constant_bytes, GRAPHICS_PUSH_STAGES)
    }

    /// A layout for compute pipelines: `push_constant_bytes` are visible to the compute stage.
    pub fn compute(
        device: &Arc<Device>,
        name: &str,
        set_layouts: &[vk::DescriptorSetLayout],
        push_constant_bytes: u32,
    ) -> VkResult<PipelineLayout> {
        PipelineLayout::new(device, name, set_layouts, push_constant_bytes, COMPUTE_PUSH_STAGES)
    }

    fn new(
        device: &Arc<Device>,
        name: &str,
        set_layouts: &[vk::DescriptorSetLayout],
        push_constant_bytes: u32,
        push_stages: vk::ShaderStageFlags,
    ) -> VkResult<PipelineLayout> {
        let range = vk::PushConstantRange::default().stage_flags(push_stages).offset(0).size(push_constant_bytes);
        let ranges = if push_constant_bytes > 0 { std::slice::from_ref(&range) } else { &[] };
        let info = vk::PipelineLayoutCreateInfo::default().set_layouts(set_layouts).push_constant_ranges(ranges);
        // SAFETY: plain creation on a live device.
        let raw = unsafe { device.raw.create_pipeline_layout(&info, None) }.call("vkCreatePipelineLayout")?;
        device.set_name(raw, name);
        Ok(PipelineLayout { raw, push_stages, _owner: Arc::new(LayoutOwner { raw, device: device.clone() }) })
    }
}

impl Drop for LayoutOwner {
    fn drop(&mut self) {
        self.device.retire(Retired::PipelineLayout(self.raw));
    }
}

/// The vertex input of a pipeline: one interleaved binding.
#[derive(Clone, Debug, Default)]
pub struct VertexLayout {
    pub stride: u32,
    /// (location, format, offset).
    pub attributes: Vec<(u32, vk::Format, u32)>,
}

/// How to build a graphics pipeline. Viewport and scissor are dynamic state.
#[derive(Clone, Debug)]
pub struct GraphicsPipelineDesc {
    pub name: String,
    pub vertex: Spirv,
    pub fragment: Spirv,
    /// `None` for full-screen passes that generate vertices from `gl_VertexIndex`.
    pub vertex_layout: Option<VertexLayout>,
    pub topology: vk::PrimitiveTopology,
    pub polygon_mode: vk::PolygonMode,
    pub cull_mode: vk::CullModeFlags,
    pub front_face: vk::FrontFace,
    pub color_formats: Vec<vk::Format>,
    pub depth_format: Option<vk::Format>,
    pub depth_test: bool,
    pub depth_write: bool,
    /// Reverse-Z: nearer is greater.
    pub depth_compare: vk::CompareOp,
    pub depth_clamp: bool,
    pub alpha_blend: bool,
    /// With `alpha_blend`: the colour is already multiplied by its alpha (egui's vertices and
    /// textures), so the source factor is ONE rather than SRC_ALPHA.
    pub premultiplied_alpha: bool,
    /// Front face as dynamic state (core in 1.3), so a mirroring transform can flip it per draw.
    pub dynamic_front_face: bool,
    /// Cull mode as dynamic state too (core in 1.3): the shadow pass culls per caster class.
    pub dynamic_cull_mode: bool,
    /// Specialisation constants of the fragment stage: `constant_id` i takes value i (32 bits).
    pub fragment_constants: Vec<u32>,
}

impl GraphicsPipelineDesc {
    /// Opaque triangles, back faces culled, counter-clockwise front faces, reverse-Z depth.
    pub fn new(name: &str, vertex: Spirv, fragment: Spirv) -> Self {
        GraphicsPipelineDesc {
            name: name.to_string(),
            vertex,
            fragment,
            vertex_layout: None,
            topology: vk::PrimitiveTopology::TRIANGLE_LIST,
            polygon_mode: vk::PolygonMode::FILL,
            cull_mode: vk::CullModeFlags::BACK,
            front_face: vk::FrontFace::COUNTER_CLOCKWISE,
            color_formats: Vec::new(),
            depth_format: None,
            depth_test: false,
            depth_write: false,
            depth_compare: vk::CompareOp::GREATER_OR_EQUAL,
            depth_clamp: false,
            alpha_blend: false,
            premultiplied_alpha: false,
            dynamic_front_face: false,
            dynamic_cull_mode: false,
            fragment_constants: Vec::new(),
        }
    }

    /// A full-screen pass that runs only where geometry was drawn (`pass::record_fullscreen_on_geometry`):
    /// its triangle lies at the far plane (z 0, reverse-Z) and passes the read-only depth test
    /// where the stored depth is nearer than that, so the sky's pixels fail it before shading.
    pub fn on_geometry(mut self, depth_format: vk::Format) -> Self {
        self.depth_format = Some(depth_format);
        self.depth_test = true;
        self.depth_write = false;
        self.depth_compare = vk::CompareOp::LESS;
        self
    }

    /// The complement of [`GraphicsPipelineDesc::on_geometry`]: passes where nothing was drawn
    /// (the stored depth is the far plane's 0), so a pass can run different code for the sky's
    /// pixels and for geometry's, each pixel once (`pass::record_fullscreen_split_by_depth`).
    pub fn on_sky(self, depth_format: vk::Format) -> Self {
        let mut desc = self.on_geometry(depth_format);
        desc.depth_compare = vk::CompareOp::GREATER_OR_EQUAL;
        desc
    }
}

/// A graphics pipeline; one owner. It keeps what it was made from, so shader hot reload can
/// build it again with new code ([`Pipeline::rebuild`]).
pub struct Pipeline {
    pub raw: vk::Pipeline,
    desc: GraphicsPipelineDesc,
    /// The layout and cache it was made with, kept alive for rebuilds (shared, not borrowed).
    layout: PipelineLayout,
    cache: Arc<PipelineCache>,
    device: Arc<Device>,
}

impl Pipeline {
    /// Creates the pipeline through `cache`, the renderer's persisted `VkPipelineCache`: every
    /// pipeline piazza makes goes through one, so a second run compiles none it has seen.
    pub fn graphics(
        device: &Arc<Device>,
        layout: &PipelineLayout,
        desc: &GraphicsPipelineDesc,
        cache: &Arc<PipelineCache>,
    ) -> VkResult<Pipeline> {
        debug_assert_eq!(layout.push_stages, GRAPHICS_PUSH_STAGES, "{}: a compute layout", desc.name);
        let raw = create_graphics(device, layout.raw, desc, cache.raw)?;
        let (layout, cache) = (layout.clone(), cache.clone());
        Ok(Pipeline { raw, desc: desc.clone(), layout, cache, device: device.clone() })
    }

    pub fn name(&self) -> &str {
        &self.desc.name
    }

    /// Whether either of its stages is one of `shaders` (names under `glsl/`).
    pub fn uses_any(&self, shaders: &[&str]) -> bool {
        shaders.iter().any(|&s| s == self.desc.vertex.name || s == self.desc.fragment.name)
    }

    /// Builds the pipeline again from its description, with the code its shaders stand for now
    /// (`Device::shaders`). The old pipeline is retired, so frames in flight finish with it; on
    /// an error it stays in place.
    pub fn rebuild(&mut self) -> VkResult<()> {
        let raw = create_graphics(&self.device, self.layout.raw, &self.desc, self.cache.raw)?;
        self.device.retire(Retired::Pipeline(std::mem::replace(&mut self.raw, raw)));
        Ok(())
    }
}

fn create_graphics(
    device: &Arc<Device>,
    layout: vk::PipelineLayout,
    desc: &GraphicsPipelineDesc,
    cache: vk::PipelineCache,
) -> VkResult<vk::Pipeline> {
    let vs = ShaderModule::new(device, &desc.vertex)?;
    let fs = ShaderModule::new(device, &desc.fragment)?;
    let entries: Vec<vk::SpecializationMapEntry> = (0..desc.fragment_constants.len() as u32)
        .map(|i| vk::SpecializationMapEntry { constant_id: i, offset: i * 4, size: 4 })
        .collect();
    let specialization =
        vk::SpecializationInfo::default().map_entries(&entries).data(bytemuck::cast_slice(&desc.fragment_constants));
    let mut fragment =
        vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::FRAGMENT).module(fs.raw).name(c"main");
    if !entries.is_empty() {
        fragment = fragment.specialization_info(&specialization);
    }
    let stages = [
        vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::VERTEX).module(vs.raw).name(c"main"),
        fragment,
    ];
    let (bindings, attributes) = match &desc.vertex_layout {
        Some(l) => (
            vec![vk::VertexInputBindingDescription::default()
                .binding(0)
                .stride(l.stride)
                .input_rate(vk::VertexInputRate::VERTEX)],
            l.attributes
                .iter()
                .map(|&(location, format, offset)| {
                    vk::VertexInputAttributeDescription::default()
                        .location(location)
                        .binding(0)
                        .format(format)
                        .offset(offset)
                })
                .collect(),
        ),
        None => (Vec::new(), Vec::new()),
    };
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(&bindings)
        .vertex_attribute_descriptions(&attributes);
    let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default().topology(desc.topology);
    let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(desc.polygon_mode)
        .cull_mode(desc.cull_mode)
        .front_face(desc.front_face)
        .depth_clamp_enable(desc.depth_clamp)
        .line_width(1.0);
    let multisample =
        vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(desc.depth_test)
        .depth_write_enable(desc.depth_write)
        .depth_compare_op(desc.depth_compare);
    let blend_attachment = if desc.alpha_blend {
        vk::PipelineColorBlendAttachmentState::default()
            .blend_enable(true)
            .src_color_blend_factor(if desc.premultiplied_alpha {
                vk::BlendFactor::ONE
            } else {
                vk::BlendFactor::SRC_ALPHA
            })
            .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .color_blend_op(vk::BlendOp::ADD)
            .src_alpha_blend_factor(vk::BlendFactor::ONE)
            .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
            .alpha_blend_op(vk::BlendOp::ADD)
            .color_write_mask(vk::ColorComponentFlags::RGBA)
    } else {
        vk::PipelineColorBlendAttachmentState::default().color_write_mask(vk::ColorComponentFlags::RGBA)
    };
    let blend_attachments = vec![blend_attachment; desc.color_formats.len()];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
    let mut dynamic_states = vec![vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    if desc.dynamic_cull_mode {
        dynamic_states.push(vk::DynamicState::CULL_MODE);
    }
    if desc.dynamic_front_face {
        dynamic_states.push(vk::DynamicState::FRONT_FACE);
    }
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(&desc.color_formats)
        .depth_attachment_format(desc.depth_format.unwrap_or(vk::Format::UNDEFINED));
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout)
        .push_next(&mut rendering);
    // SAFETY: every pointer in `info` borrows locals alive for the call.
    let raw = unsafe { device.raw.create_graphics_pipelines(cache, &[info], None) }
        .map_err(|(_, result)| result)
        .call("vkCreateGraphicsPipelines")?[0];
    device.set_name(raw, &desc.name);
    Ok(raw)
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        self.device.retire(Retired::Pipeline(self.raw));
    }
}
