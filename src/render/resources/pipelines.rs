//! Mesh pipelines, one per (material shader, pass, render state), created on first use and
//! cached for the renderer's life; a static scene creates none after its first frame.

use crate::render::anisotropy::AnisotropicFilter;
use crate::render::materials::present_maps;
use crate::render::scene_input::{Cull, Material, Shader};
use crate::render::targets::DEPTH_FORMAT;
use crate::render::variants::Variants;
use crate::render::vertex_layout::mesh_vertex_layout;
use crate::shaders;
use crate::vk::pipeline::{GraphicsPipelineDesc, Pipeline, PipelineLayout};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::shader::Spirv;
use crate::vk::{Device, VkResult};
use ash::vk;
use std::sync::Arc;

/// Which pass a mesh pipeline draws in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MeshPass {
    GBuffer,
    /// Materials with glTF extension layers (clearcoat, sheen, ...), drawn into the G-buffer
    /// as their base and shaded again after lighting over their own depth
    /// (render/passes/forward.rs).
    Layered,
    /// Blended and transmissive surfaces, after lighting (render/passes/forward.rs).
    Forward,
}

impl MeshPass {
    /// The pass that draws `material` first: blended and transmissive surfaces go to the
    /// forward pass only (a transmissive one samples the opaque scene behind it, so it must not
    /// be in the G-buffer); everything else to the G-buffer.
    pub fn of(material: &Material) -> MeshPass {
        if material.blend || material.layers.factors.transmits() {
            MeshPass::Forward
        } else {
            MeshPass::GBuffer
        }
    }
}

/// Whether `material` is also drawn by the layered pass: it has extension layers and is in
/// the G-buffer (the forward pass shades blended and transmissive layered materials itself).
pub fn layered_also(material: &Material) -> bool {
    material.layers.any() && MeshPass::of(material) == MeshPass::GBuffer
}

/// Everything that makes two mesh pipelines differ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    pub pass: MeshPass,
    pub shader: Shader,
    pub cull: Cull,
    pub wireframe: bool,
    /// The maps the material has (bit `binding - 1`, `present_maps`), compiled into the
    /// fragment shader as a specialisation constant (`common/material_sample.glsl`): llvmpipe
    /// runs an absent map's branch for a group of pixels even where no pixel takes it.
    pub maps: u32,
    /// The material's extension bits (`material_layers::bits`) in the passes that shade them
    /// (0 in the G-buffer, which draws the base only): `SPEC_LAYERS` of the layered shader.
    pub layers: u32,
}

/// Map bits a key can carry (six maps): the ordinal keeps them in its low bits.
const MAP_VARIANTS: u32 = 64;

impl PipelineKey {
    /// The pipeline `material` draws with in `pass`.
    pub fn of(pass: MeshPass, material: &Material) -> PipelineKey {
        PipelineKey {
            pass,
            shader: material.shader,
            cull: material.cull,
            wireframe: material.wireframe,
            maps: present_maps(material) % MAP_VARIANTS,
            layers: if pass == MeshPass::GBuffer { 0 } else { material.layers.factors.bits() },
        }
    }

    /// A small dense number for sort keys: pipelines with equal keys sort together.
    pub fn ordinal(&self) -> u32 {
        let cull = match self.cull {
            Cull::Back => 0,
            Cull::Front => 1,
            Cull::None => 2,
        };
        let shader = match self.shader {
            Shader::Pbr => 0,
            Shader::Unlit => 1,
        };
        // The pass has its own field in the sort key; layered keys share an ordinal whatever
        // their extension set (they sort together, at worst a rebind more) to stay in its bits.
        let layered = u32::from(self.layers != 0);
        (((layered * 2 + shader) * 3 + cull) * 2 + self.wireframe as u32) * MAP_VARIANTS + self.maps
    }
}

/// What every mesh pipeline shares: the G-buffer vertex shader and the mesh vertex layout, a
/// depth test against the scene depth, the winding as dynamic state (mirrored objects flip it).
/// The pass sets what differs: blending and depth writes. `MeshPipelines::get` adds the key's
/// cull mode, fill mode and map set.
pub fn mesh_pipeline_desc(name: &str, fragment: Spirv, color_formats: Vec<vk::Format>) -> GraphicsPipelineDesc {
    let mut desc = GraphicsPipelineDesc::new(name, shaders::GBUFFER_VERT, fragment);
    desc.vertex_layout = Some(mesh_vertex_layout(&[0, 1, 2, 3, 4, 5]));
    desc.color_formats = color_formats;
    desc.depth_format = Some(DEPTH_FORMAT);
    desc.depth_test = true;
    desc.dynamic_front_face = true;
    desc
}

pub struct MeshPipelines {
    pipelines: Variants<PipelineKey, Pipeline>,
    /// Compiled into every material shader (`SPEC_SHADER_ANISOTROPY`); fixed for the
    /// pipelines' life, like the materials' samplers it matches.
    anisotropic_filter: AnisotropicFilter,
    cache: Arc<PipelineCache>,
    device: Arc<Device>,
}

impl MeshPipelines {
    /// `anisotropic_filter`: resolved, the one the materials' samplers were made for.
    pub fn new(
        device: &Arc<Device>,
        cache: &Arc<PipelineCache>,
        anisotropic_filter: AnisotropicFilter,
    ) -> MeshPipelines {
        MeshPipelines {
            pipelines: Variants::default(),
            anisotropic_filter,
            cache: cache.clone(),
            device: device.clone(),
        }
    }

    /// The pipeline for `key`, built with `describe` the first time it is asked for.
    pub fn get(
        &mut self,
        key: PipelineKey,
        layout: &PipelineLayout,
        describe: impl FnOnce(&PipelineKey) -> GraphicsPipelineDesc,
    ) -> VkResult<vk::Pipeline> {
        let (device, cache, filter) = (&self.device, &self.cache, self.anisotropic_filter);
        let pipeline = self.pipelines.get_or_make(key, |key| {
            let mut desc = describe(key);
            desc.fragment_constants = vec![key.maps, filter.shader_constant(), key.layers];
            desc.cull_mode = match key.cull {
                Cull::Back => vk::CullModeFlags::BACK,
                Cull::Front => vk::CullModeFlags::FRONT,
                Cull::None => vk::CullModeFlags::NONE,
            };
            if key.wireframe && device.features.fill_mode_non_solid {
                desc.polygon_mode = vk::PolygonMode::LINE;
            }
            Pipeline::graphics(device, layout, &desc, cache)
        })?;
        Ok(pipeline.raw)
    }

    /// Pipelines created so far, so tests and the profiler can see a steady frame creates none.
    pub fn created(&self) -> u64 {
        self.pipelines.created
    }

    /// Every pipeline created so far, for shader hot reload to rebuild.
    pub fn all(&mut self) -> impl Iterator<Item = &mut Pipeline> {
        self.pipelines.all_mut()
    }
}
