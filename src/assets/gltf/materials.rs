//! glTF materials and textures as plain data: metallic-roughness factors and texture references
//! (with their UV set and KHR_texture_transform), alpha mode, double-sidedness, unlit, emissive
//! strength; textures as their still-encoded image and sampler.

use super::buffers::{decode_data_uri, uri_file};
use super::error::{At, GltfError};
use super::material_layers::LayerReader;
use crate::assets::material_layers::MaterialLayers;
use crate::assets::{SamplerDesc, Wrap};
use glam::{Vec2, Vec3, Vec4};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where a texture's image is.
#[derive(Clone, Debug)]
pub enum ImageSource {
    /// Embedded (a GLB buffer view or a data URI).
    Bytes(Arc<[u8]>),
    File(PathBuf),
    /// No image piazza can read: why, and the validator's issue code where one maps. The
    /// material gets a fallback texture and a warning.
    Unreadable {
        reason: String,
        code: Option<&'static str>,
    },
}

/// One of the file's images, for the check of images no material uses.
#[derive(Clone, Debug)]
pub struct GltfImage {
    /// The image's file, or `file.gltf#images[i]`.
    pub name: String,
    /// `images[i]`.
    pub json_path: String,
    pub source: ImageSource,
}

#[derive(Clone, Debug)]
pub struct GltfTexture {
    /// Its `source`: an index into the model's images (`None`: it has none).
    pub image_index: Option<usize>,
    /// `file.gltf#textures[i]` (or the image's file), for messages and debug names.
    pub name: String,
    /// The JSON path of the image, for messages.
    pub json_path: String,
    pub image: ImageSource,
    pub sampler: SamplerDesc,
}

/// KHR_texture_transform: scale, then rotate (radians, counter-clockwise), then offset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    pub offset: Vec2,
    pub rotation: f32,
    pub scale: Vec2,
}

impl Default for UvTransform {
    fn default() -> Self {
        UvTransform { offset: Vec2::ZERO, rotation: 0.0, scale: Vec2::ONE }
    }
}

/// A material's use of a texture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureRef {
    pub texture: usize,
    /// 0 or 1: which TEXCOORD_n set it reads (after KHR_texture_transform's override).
    pub tex_coord: u32,
    pub transform: Option<UvTransform>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    Opaque,
    /// Discard below the cutoff.
    Mask(f32),
    Blend,
}

#[derive(Clone, Debug, PartialEq)]
pub struct GltfMaterial {
    pub name: String,
    /// Linear RGBA.
    pub base_color: Vec4,
    pub base_color_texture: Option<TextureRef>,
    pub metallic: f32,
    pub roughness: f32,
    /// Roughness in G, metallic in B.
    pub metallic_roughness_texture: Option<TextureRef>,
    pub normal_texture: Option<TextureRef>,
    pub normal_scale: f32,
    /// Occlusion in R.
    pub occlusion_texture: Option<TextureRef>,
    pub occlusion_strength: f32,
    /// Linear RGB, KHR_materials_emissive_strength already applied.
    pub emissive: Vec3,
    pub emissive_texture: Option<TextureRef>,
    pub alpha: AlphaMode,
    pub double_sided: bool,
    pub unlit: bool,
    /// The PBR extensions (clearcoat, sheen, ... : `material_layers`).
    pub layers: MaterialLayers<TextureRef>,
}

impl GltfMaterial {
    /// The spec's default material (for primitives with none): white, fully metallic and rough.
    pub fn default_material() -> GltfMaterial {
        GltfMaterial {
            name: "glTF default".into(),
            base_color: Vec4::ONE,
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            metallic_roughness_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            occlusion_texture: None,
            occlusion_strength: 1.0,
            emissive: Vec3::ZERO,
            emissive_texture: None,
            alpha: AlphaMode::Opaque,
            double_sided: false,
            unlit: false,
            layers: MaterialLayers::default(),
        }
    }

    /// Every texture reference with its map name, in a fixed order.
    pub fn texture_refs(&self) -> [(&'static str, Option<TextureRef>); 5] {
        [
            ("baseColorTexture", self.base_color_texture),
            ("normalTexture", self.normal_texture),
            ("metallicRoughnessTexture", self.metallic_roughness_texture),
            ("occlusionTexture", self.occlusion_texture),
            ("emissiveTexture", self.emissive_texture),
        ]
    }
}

fn wrap(mode: gltf::texture::WrappingMode) -> Wrap {
    match mode {
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    }
}

fn sampler(s: &gltf::texture::Sampler) -> SamplerDesc {
    use gltf::texture::{MagFilter, MinFilter};
    let (min_nearest, mip_nearest, no_mipmaps) = match s.min_filter() {
        None | Some(MinFilter::LinearMipmapLinear) => (false, false, false),
        Some(MinFilter::Nearest) => (true, false, true),
        Some(MinFilter::Linear) => (false, false, true),
        Some(MinFilter::NearestMipmapNearest) => (true, true, false),
        Some(MinFilter::LinearMipmapNearest) => (false, true, false),
        Some(MinFilter::NearestMipmapLinear) => (true, false, false),
    };
    SamplerDesc {
        wrap_u: wrap(s.wrap_s()),
        wrap_v: wrap(s.wrap_t()),
        mag_nearest: s.mag_filter() == Some(MagFilter::Nearest),
        min_nearest,
        mip_nearest,
        no_mipmaps,
    }
}

/// Every image's source and every texture's (image and sampler). Embedded images are sliced
/// out of their buffer view (checked); files are only named here and read when a material
/// needs them. An image piazza cannot read (a malformed data URI, a texture with no `source`
/// because an extension it lacks names the image) is `Unreadable`, for a fallback and a warning.
pub fn textures(
    at: At,
    doc: &gltf::Document,
    buffers: &[Vec<u8>],
    gltf_file: &Path,
) -> Result<(Vec<GltfImage>, Vec<GltfTexture>), GltfError> {
    let mut images: Vec<GltfImage> = Vec::new();
    for image in doc.images() {
        let path = format!("images[{}]", image.index());
        let embedded = format!("{}#{path}", gltf_file.display());
        let (name, source) = match image.source() {
            // A view past its buffer was refused before (BUFFER_VIEW_TOO_LONG): what fails here is
            // a view of a buffer with no data (a placeholder), which leaves the image unreadable.
            gltf::image::Source::View { view, .. } => match super::accessor::view_bytes(at, &view, buffers) {
                Ok(bytes) => (embedded, ImageSource::Bytes(bytes.into())),
                Err(e) => (embedded, ImageSource::Unreadable { reason: e.detail(), code: None }),
            },
            gltf::image::Source::Uri { uri, .. } => match decode_data_uri(at, &format!("{path}.uri"), uri) {
                Some(Ok(bytes)) => (embedded, ImageSource::Bytes(bytes.into())),
                Some(Err(e)) => (embedded, ImageSource::Unreadable { reason: e.message, code: Some("INVALID_URI") }),
                None => {
                    let file = uri_file(at, &format!("{path}.uri"), gltf_file, uri)?;
                    (file.display().to_string(), ImageSource::File(file))
                }
            },
        };
        images.push(GltfImage { name, json_path: path, source });
    }
    let textures = doc
        .textures()
        .map(|t| {
            let here = format!("textures[{}]", t.index());
            let image = t.source().map(|i| i.index()).and_then(|i| images.get(i).map(|image| (i, image)));
            let (name, json_path, source) = match image {
                Some((i, image)) => (image.name.clone(), format!("{here}.source (images[{i}])"), image.source.clone()),
                None => (
                    format!("{}#{here}", gltf_file.display()),
                    here,
                    ImageSource::Unreadable {
                        reason: "has no source: its image is only in an extension piazza does not support".into(),
                        code: None,
                    },
                ),
            };
            GltfTexture {
                image_index: image.map(|(i, _)| i),
                name,
                json_path,
                image: source,
                sampler: sampler(&t.sampler()),
            }
        })
        .collect();
    Ok((images, textures))
}

fn texture_ref(info: Option<gltf::texture::Info>) -> Option<TextureRef> {
    info.map(|i| {
        let transform = i.texture_transform();
        TextureRef {
            texture: i.texture().index(),
            tex_coord: transform.as_ref().and_then(|t| t.tex_coord()).unwrap_or(i.tex_coord()),
            transform: transform.map(|t| UvTransform {
                offset: Vec2::from(t.offset()),
                rotation: t.rotation(),
                scale: Vec2::from(t.scale()),
            }),
        }
    })
}

/// A material's factors and texture references. Values the spec bounds are clamped to their
/// range (a validator would flag them; drawing them clamped is the kinder failure).
/// `textures`: how many the file has (an extension's texture index past them is dropped).
pub fn material(at: At, m: &gltf::Material, textures: usize, warnings: &mut Vec<String>) -> GltfMaterial {
    let index = m.index().unwrap_or(0);
    let pbr = m.pbr_metallic_roughness();
    let finite4 = |v: [f32; 4]| Vec4::from(v.map(|c| if c.is_finite() { c } else { 1.0 }));
    let emissive_strength = m.emissive_strength().unwrap_or(1.0);
    let emissive = Vec3::from(m.emissive_factor()) * emissive_strength;
    let normal = m.normal_texture();
    let occlusion = m.occlusion_texture();
    let mut out = GltfMaterial {
        name: m.name().map_or_else(|| format!("materials[{index}]"), str::to_string),
        base_color: finite4(pbr.base_color_factor()).clamp(Vec4::ZERO, Vec4::ONE),
        base_color_texture: texture_ref(pbr.base_color_texture()),
        metallic: pbr.metallic_factor().clamp(0.0, 1.0),
        roughness: pbr.roughness_factor().clamp(0.0, 1.0),
        metallic_roughness_texture: texture_ref(pbr.metallic_roughness_texture()),
        normal_texture: None,
        normal_scale: normal.as_ref().map_or(1.0, |n| n.scale()),
        occlusion_texture: None,
        occlusion_strength: occlusion.as_ref().map_or(1.0, |o| o.strength().clamp(0.0, 1.0)),
        emissive: if emissive.is_finite() { emissive.max(Vec3::ZERO) } else { Vec3::ZERO },
        emissive_texture: texture_ref(m.emissive_texture()),
        alpha: match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => AlphaMode::Mask(m.alpha_cutoff().unwrap_or(0.5)),
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        },
        double_sided: m.double_sided(),
        unlit: m.unlit(),
        layers: LayerReader::new(at, format!("materials[{index}]"), textures, warnings).read(m.extensions()),
    };
    // normalTexture and occlusionTexture are their own info types with the same fields.
    out.normal_texture =
        normal.map(|n| TextureRef { texture: n.texture().index(), tex_coord: n.tex_coord(), transform: None });
    out.occlusion_texture =
        occlusion.map(|o| TextureRef { texture: o.texture().index(), tex_coord: o.tex_coord(), transform: None });
    for (name, r) in out.texture_refs() {
        if r.is_some_and(|r| r.tex_coord > 1) {
            warnings.push(format!(
                "{}: materials[{index}].{name}: texCoord {} is not supported (TEXCOORD_0 and _1 are); using TEXCOORD_0",
                at.0.display(),
                r.map_or(0, |r| r.tex_coord)
            ));
        }
    }
    out
}
