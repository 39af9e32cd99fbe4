//! Materials: what a file asks for ([`MaterialDesc`], with texture paths) and what the renderer
//! gets ([`Material`], with texture handles).

use super::handle::Handle;
use super::material_layers::MaterialLayers;
use super::texture::TextureData;
use glam::{Vec2, Vec3, Vec4};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Which shading model draws a material.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Shader {
    /// Metallic-roughness PBR (Cook-Torrance).
    #[default]
    Pbr,
    /// Albedo (and emissive) only, no lighting.
    Unlit,
}

/// Which faces are culled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Cull {
    #[default]
    Back,
    Front,
    None,
}

/// A material as written: factors and texture file paths (already resolved against the file
/// that named them). Serialisable so the mesh cache can keep an OBJ's MTL materials.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
pub struct MaterialDesc {
    /// For messages: the material's name in the scene or MTL.
    pub name: String,
    /// The file it was written in, for messages.
    pub source: PathBuf,
    pub shader: Shader,
    /// Linear RGBA; multiplies `albedo_map`.
    pub albedo: Vec4,
    pub albedo_map: Option<PathBuf>,
    pub normal_map: Option<PathBuf>,
    /// The normal map came from an MTL `bump`/`map_Bump`, which is often a height map: the loader
    /// checks and drops it with a warning if it is one.
    pub normal_map_may_be_height: bool,
    pub normal_scale: f32,
    pub roughness: f32,
    /// Red channel, multiplies `roughness`.
    pub roughness_map: Option<PathBuf>,
    pub metallic: f32,
    /// Red channel, multiplies `metallic`.
    pub metallic_map: Option<PathBuf>,
    pub ao_map: Option<PathBuf>,
    /// Linear RGB radiance; multiplies `emissive_map`.
    pub emissive: Vec3,
    pub emissive_map: Option<PathBuf>,
    pub uv_scale: Vec2,
    pub uv_offset: Vec2,
    /// Alpha-tested when set: fragments with alpha below it are discarded.
    pub alpha_cutoff: Option<f32>,
    pub cull: Cull,
    pub wireframe: bool,
}

impl MaterialDesc {
    /// The defaults every field falls back to (documented in docs/scene-format.md).
    pub fn new(name: impl Into<String>, source: impl Into<PathBuf>) -> MaterialDesc {
        MaterialDesc {
            name: name.into(),
            source: source.into(),
            shader: Shader::Pbr,
            albedo: Vec4::new(0.8, 0.8, 0.8, 1.0),
            albedo_map: None,
            normal_map: None,
            normal_map_may_be_height: false,
            normal_scale: 1.0,
            roughness: 0.5,
            roughness_map: None,
            metallic: 0.0,
            metallic_map: None,
            ao_map: None,
            emissive: Vec3::ZERO,
            emissive_map: None,
            uv_scale: Vec2::ONE,
            uv_offset: Vec2::ZERO,
            alpha_cutoff: None,
            cull: Cull::Back,
            wireframe: false,
        }
    }
}

pub type TextureHandle = Handle<TextureData>;

/// A material ready to draw: factors and loaded textures (a missing file has already been
/// replaced by its fallback texture, so a `Some` always points at real pixels).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    pub shader: Shader,
    pub albedo: Vec4,
    pub albedo_map: Option<TextureHandle>,
    pub normal_map: Option<TextureHandle>,
    pub normal_scale: f32,
    pub roughness: f32,
    pub roughness_map: Option<TextureHandle>,
    pub metallic: f32,
    pub metallic_map: Option<TextureHandle>,
    pub ao_map: Option<TextureHandle>,
    pub emissive: Vec3,
    pub emissive_map: Option<TextureHandle>,
    pub uv_scale: Vec2,
    pub uv_offset: Vec2,
    /// Radians, counter-clockwise, after the scale and before the offset (KHR_texture_transform).
    pub uv_rotation: f32,
    /// Bit `i`: the map at material binding `i + 1` reads the second UV set (glTF texCoord 1).
    pub uv1_maps: u32,
    /// Roughness in G and metallic in B of their maps (glTF's packing) instead of both in R.
    pub packed_metallic_roughness: bool,
    /// 0 ignores the AO map, 1 applies it fully (glTF occlusion strength).
    pub occlusion_strength: f32,
    /// The vertex colour multiplies the albedo (glTF materials).
    pub vertex_colors: bool,
    pub alpha_cutoff: Option<f32>,
    /// Blended over what lies behind (glTF BLEND): drawn by the forward pass, back to front.
    pub blend: bool,
    pub cull: Cull,
    pub wireframe: bool,
    /// glTF's PBR extensions: clearcoat, sheen, specular, transmission, ... (none for OBJ and
    /// scene materials).
    pub layers: MaterialLayers<TextureHandle>,
    /// Bit `i`: layer map `i` (`LayerMap::index`) reads the second UV set.
    pub layer_uv1_maps: u32,
}

impl Material {
    /// The material a mesh gets when neither the scene nor its MTL names one.
    pub fn default_material() -> Material {
        Material::untextured(&MaterialDesc::new("default", ""))
    }

    /// The factors of `desc` with no textures (the manager fills those in).
    pub fn untextured(desc: &MaterialDesc) -> Material {
        Material {
            name: desc.name.clone(),
            shader: desc.shader,
            albedo: desc.albedo,
            albedo_map: None,
            normal_map: None,
            normal_scale: desc.normal_scale,
            roughness: desc.roughness,
            roughness_map: None,
            metallic: desc.metallic,
            metallic_map: None,
            ao_map: None,
            emissive: desc.emissive,
            emissive_map: None,
            uv_scale: desc.uv_scale,
            uv_offset: desc.uv_offset,
            uv_rotation: 0.0,
            uv1_maps: 0,
            packed_metallic_roughness: false,
            occlusion_strength: 1.0,
            vertex_colors: false,
            alpha_cutoff: desc.alpha_cutoff,
            blend: false,
            cull: desc.cull,
            wireframe: desc.wireframe,
            layers: MaterialLayers::default(),
            layer_uv1_maps: 0,
        }
    }
}
