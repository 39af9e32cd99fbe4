//! A glTF file through the resource manager: its meshes, materials and textures become handles
//! (each file once, each texture once per usage), and its node tree comes back for the scene
//! to turn into objects.

use super::gltf::{
    load_gltf, AlphaMode, GltfAnimation, GltfError, GltfMaterial, GltfModel, GltfNode, GltfSkin, ImageSource,
    MeshDeform, TextureRef,
};
use super::manager::{canonical, Assets, MaterialHandle, MeshHandle};
use super::material::{Cull, Material, Shader, TextureHandle};
use super::material_layers::LayerMap;
use super::material_variants::{MeshVariants, VariantSummary};
use super::texture::TextureError;
use super::texture::{texture_level0_from_bytes, TextureUsage};
use glam::Vec2;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// A texture decoded for one usage: the texture, whether it is greyscale, a note for a warning;
/// or why it could not be decoded, with the glTF-Validator's code for that where one maps.
type Decoded = Result<(super::texture::TextureData, bool, Option<String>), (String, Option<&'static str>)>;

/// How a layer map's texels are decoded: colour (sRGB), a normal map, or linear data.
fn layer_usage(which: LayerMap) -> TextureUsage {
    if which.is_color() {
        TextureUsage::Color
    } else if which.is_normal() {
        TextureUsage::Normal
    } else {
        TextureUsage::Data
    }
}

fn slot(usage: TextureUsage) -> usize {
    match usage {
        TextureUsage::Color => 0,
        TextureUsage::Normal => 1,
        TextureUsage::Data => 2,
    }
}

/// The validator's code for a texture that cannot be read or decoded.
fn image_code(e: &TextureError) -> &'static str {
    match e {
        TextureError::Io(_) => "IO_ERROR",
        TextureError::Decode(image::ImageError::Unsupported(_)) => "IMAGE_UNRECOGNIZED_FORMAT",
        TextureError::Decode(d) if d.to_string().contains("end of file") => "IMAGE_UNEXPECTED_EOS",
        _ => "IMAGE_DATA_INVALID",
    }
}

/// Decodes `image` for `usage` (level 0 only but for normal maps: the GPU builds the other mips);
/// `name` names an embedded image in messages.
fn decode_image(image: &ImageSource, name: &str, usage: TextureUsage) -> Decoded {
    let decoded = match image {
        ImageSource::Bytes(bytes) => texture_level0_from_bytes(bytes, Path::new(name), usage),
        ImageSource::File(file) => match std::fs::read(file) {
            Ok(b) => texture_level0_from_bytes(&b, file, usage),
            Err(e) => return Err((format!("cannot read {}: {e}", file.display()), Some("IO_ERROR"))),
        },
        ImageSource::Unreadable { reason, code } => return Err((reason.clone(), *code)),
    };
    decoded.map_err(|e| (e.to_string(), Some(image_code(&e))))
}

/// Decodes texture `index` of `model` for `usage`.
fn decode(model: &GltfModel, index: usize, usage: TextureUsage) -> Decoded {
    let Some(t) = model.textures.get(index) else { return Err((format!("no textures[{index}]"), None)) };
    decode_image(&t.image, &t.name, usage)
}

/// A job for the decoding threads: a texture for a usage, or an image no material uses,
/// decoded only to check it (the validator checks every image; a broken one is worth a warning
/// even when nothing draws it yet).
#[derive(Clone, Copy, PartialEq)]
enum Job {
    Texture(usize, TextureUsage),
    UnusedImage(usize),
}

/// Every (texture, usage) the materials use, decoded on all cores at once: image decoding is
/// most of a textured glTF's load time, and the images are independent. Images no material
/// uses are decoded too, and each that fails gives a warning.
fn decode_textures(model: &GltfModel, warnings: &mut Vec<String>) -> HashMap<(usize, usize), Decoded> {
    let mut wanted: Vec<Job> = Vec::new();
    for m in &model.materials {
        let uses = [
            (m.base_color_texture, TextureUsage::Color),
            (m.normal_texture, TextureUsage::Normal),
            (m.metallic_roughness_texture, TextureUsage::Data),
            (m.occlusion_texture, TextureUsage::Data),
            (m.emissive_texture, TextureUsage::Color),
        ];
        let layer_uses = LayerMap::ALL.map(|w| (m.layers.map(w), layer_usage(w)));
        for (r, usage) in uses.into_iter().chain(layer_uses) {
            if let Some(r) = r.filter(|r| r.texture < model.textures.len()) {
                if !wanted.contains(&Job::Texture(r.texture, usage)) {
                    wanted.push(Job::Texture(r.texture, usage));
                }
            }
        }
    }
    let used: Vec<usize> = wanted
        .iter()
        .filter_map(|j| match j {
            Job::Texture(t, _) => model.textures[*t].image_index,
            Job::UnusedImage(_) => None,
        })
        .collect();
    wanted.extend((0..model.images.len()).filter(|i| !used.contains(i)).map(Job::UnusedImage));
    let next = AtomicUsize::new(0);
    let out = Mutex::new(HashMap::new());
    let unused_failures = Mutex::new(Vec::new());
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get()).min(wanted.len());
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(&job) = wanted.get(i) else { break };
                match job {
                    Job::Texture(texture, usage) => {
                        let d = decode(model, texture, usage);
                        if let Ok(mut map) = out.lock() {
                            map.insert((texture, slot(usage)), d);
                        }
                    }
                    Job::UnusedImage(image) => {
                        let im = &model.images[image];
                        if let Err(e) = decode_image(&im.source, &im.name, TextureUsage::Color) {
                            if let Ok(mut list) = unused_failures.lock() {
                                list.push((image, e));
                            }
                        }
                    }
                }
            });
        }
    });
    let mut failures = unused_failures.into_inner().unwrap_or_default();
    failures.sort_by_key(|(i, _)| *i);
    for (i, (e, code)) in failures {
        let im = &model.images[i];
        let code = code.map_or_else(String::new, |c| format!(" ({c})"));
        warnings.push(format!("{}: {}: {e}; no material uses it{code}", im.name, im.json_path));
    }
    out.into_inner().unwrap_or_default()
}

/// A loaded glTF: the default scene's nodes (parents first) and the handle of each glTF mesh.
#[derive(Debug)]
pub struct GltfAsset {
    pub file: PathBuf,
    pub nodes: Vec<GltfNode>,
    /// By glTF mesh index; `None` for a mesh with no triangles (only points or lines, which
    /// are skipped): nothing to draw, so it is not a mesh of the manager's (the renderer
    /// uploads every mesh it has, and refuses an empty one).
    pub meshes: Vec<Option<MeshHandle>>,
    /// By glTF mesh index: its skin influences and morph targets, if it has any.
    pub deforms: Vec<Option<Arc<MeshDeform>>>,
    pub animations: Vec<GltfAnimation>,
    pub skins: Vec<GltfSkin>,
    /// KHR_materials_variants: the file's variants, by index (what a mesh object's `variant`
    /// indexes), with what each changes.
    pub variants: Vec<VariantSummary>,
    /// Triangles over every mesh (each mesh once), for summaries.
    pub triangles: usize,
    pub materials: usize,
    pub textures: usize,
}

/// Bits of `Material::uv1_maps`, in material binding order.
const UV1_ALBEDO: u32 = 1 << 0;
const UV1_NORMAL: u32 = 1 << 1;
const UV1_ROUGHNESS: u32 = 1 << 2;
const UV1_METALLIC: u32 = 1 << 3;
const UV1_AO: u32 = 1 << 4;
const UV1_EMISSIVE: u32 = 1 << 5;

impl Assets {
    /// Loads a `.gltf` or `.glb` once (by canonical path); later calls share the first load.
    pub fn load_gltf(&mut self, path: &Path) -> Result<Arc<GltfAsset>, GltfError> {
        let key = canonical(path);
        if let Some(a) = self.gltf_files.get(&key) {
            return Ok(a.clone());
        }
        let model = load_gltf(path)?;
        let asset = Arc::new(self.insert_gltf(path, &key, model));
        self.gltf_files.insert(key, asset.clone());
        Ok(asset)
    }

    fn insert_gltf(&mut self, path: &Path, key: &Path, model: GltfModel) -> GltfAsset {
        for w in &model.warnings {
            self.warn(w.clone());
        }
        let mut textures: Vec<[Option<TextureHandle>; 3]> = vec![[None; 3]; model.textures.len()];
        let mut image_warnings = Vec::new();
        let mut decoded = decode_textures(&model, &mut image_warnings);
        for w in image_warnings {
            self.warn(w);
        }
        let mut material_handles = Vec::with_capacity(model.materials.len());
        for m in &model.materials {
            material_handles.push(self.gltf_material(key, &model, m, &mut textures, &mut decoded));
        }
        let default = self.gltf_material(key, &model, &GltfMaterial::default_material(), &mut textures, &mut decoded);
        let mut triangles = 0;
        let deforms = model.meshes.iter().map(|m| m.deform.clone().map(Arc::new)).collect();
        let variants = VariantSummary::of_model(&model);
        let mut variant_tables: Vec<Option<MeshVariants>> = (0..model.meshes.len())
            .map(|i| MeshVariants::of_mesh(&model, i, |m| material_handles.get(m).copied()))
            .collect();
        let meshes = model
            .meshes
            .into_iter()
            .enumerate()
            .map(|(i, m)| {
                if m.data.indices.is_empty() {
                    self.warn(format!("{}: meshes[{i}] has no triangles: its nodes draw nothing", path.display()));
                    return None;
                }
                triangles += m.data.triangle_count();
                let materials = m
                    .materials
                    .iter()
                    .map(|mi| mi.and_then(|i| material_handles.get(i).copied()).unwrap_or(default))
                    .collect();
                let mesh_key = PathBuf::from(format!("{}#meshes[{i}]", key.display()));
                let handle = self.insert_mesh(mesh_key, m.data, materials);
                if let Some(table) = variant_tables.get_mut(i).and_then(Option::take) {
                    self.set_mesh_variants(handle, table);
                }
                Some(handle)
            })
            .collect();
        GltfAsset {
            file: path.to_path_buf(),
            nodes: model.nodes,
            meshes,
            deforms,
            animations: model.animations,
            skins: model.skins,
            variants,
            triangles,
            materials: material_handles.len(),
            textures: textures.iter().filter(|t| t.iter().any(Option::is_some)).count(),
        }
    }

    /// A copy of mesh `h` (same vertices, indices and materials) that one deformed object
    /// writes its skinned or morphed vertices into, its bounds `aabb` (grown to cover the
    /// animation); `key` names it uniquely (the object).
    pub fn deformed_copy(&mut self, h: MeshHandle, key: &str, aabb: crate::assets::Aabb) -> MeshHandle {
        let mut data = self.mesh(h).clone();
        data.name = format!("{} (deformed: {key})", data.name);
        data.aabb = aabb;
        let materials = self.mesh_materials[h.index()].clone();
        let copy = self.insert_mesh(PathBuf::from(format!("{}#deformed:{key}", data.name)), data, materials);
        self.copy_mesh_variants(h, copy);
        copy
    }

    /// Replaces mesh `h`'s bounds (a deformed copy's, grown to cover its animation; before
    /// the renderer uploads it).
    pub fn set_mesh_bounds(&mut self, h: MeshHandle, aabb: crate::assets::Aabb) {
        if let Some(m) = self.meshes.get_mut(h.index()) {
            m.aabb = aabb;
        }
    }

    /// The texture `r` names, decoded for `usage` (once per texture and usage); a missing or
    /// undecodable image gets the usage's fallback and one warning naming its JSON path.
    fn gltf_texture(
        &mut self,
        model: &GltfModel,
        r: Option<TextureRef>,
        usage: TextureUsage,
        cache: &mut [[Option<TextureHandle>; 3]],
        decoded: &mut HashMap<(usize, usize), Decoded>,
    ) -> Option<TextureHandle> {
        let r = r?;
        let slot = slot(usage);
        let t = model.textures.get(r.texture)?;
        if let Some(h) = cache.get(r.texture).and_then(|c| c[slot]) {
            return Some(h);
        }
        let decoded = decoded.remove(&(r.texture, slot)).unwrap_or_else(|| decode(model, r.texture, usage));
        let h = match decoded {
            Ok((mut texture, grey, note)) => {
                if let Some(note) = note {
                    self.warn(format!("{}: {}: {note}", t.name, t.json_path));
                }
                texture.sampler = t.sampler;
                self.insert_texture_data(texture, grey)
            }
            Err((e, code)) => {
                let fallback = self.fallback(usage);
                let code = code.map_or_else(String::new, |c| format!(" ({c})"));
                self.warn(format!("{}: {}: {e}; using a fallback texture{code}", t.name, t.json_path));
                fallback
            }
        };
        if let Some(c) = cache.get_mut(r.texture) {
            c[slot] = Some(h);
        }
        Some(h)
    }

    fn gltf_material(
        &mut self,
        key: &Path,
        model: &GltfModel,
        m: &GltfMaterial,
        cache: &mut [[Option<TextureHandle>; 3]],
        decoded: &mut HashMap<(usize, usize), Decoded>,
    ) -> MaterialHandle {
        let mut out = Material::default_material();
        out.name =
            format!("{}#{}", key.file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned()), m.name);
        out.shader = if m.unlit { Shader::Unlit } else { Shader::Pbr };
        out.albedo = m.base_color;
        out.albedo_map = self.gltf_texture(model, m.base_color_texture, TextureUsage::Color, cache, decoded);
        out.normal_map = self.gltf_texture(model, m.normal_texture, TextureUsage::Normal, cache, decoded);
        out.normal_scale = m.normal_scale;
        out.roughness = m.roughness;
        out.metallic = m.metallic;
        let mr = self.gltf_texture(model, m.metallic_roughness_texture, TextureUsage::Data, cache, decoded);
        out.roughness_map = mr;
        out.metallic_map = mr;
        out.packed_metallic_roughness = true;
        out.ao_map = self.gltf_texture(model, m.occlusion_texture, TextureUsage::Data, cache, decoded);
        out.occlusion_strength = m.occlusion_strength;
        out.vertex_colors = true;
        out.emissive = m.emissive;
        out.emissive_map = self.gltf_texture(model, m.emissive_texture, TextureUsage::Color, cache, decoded);
        out.layers.factors = m.layers.factors;
        for which in LayerMap::ALL {
            out.layers.maps[which.index()] =
                self.gltf_texture(model, m.layers.map(which), layer_usage(which), cache, decoded);
        }
        out.layer_uv1_maps = LayerMap::ALL
            .iter()
            .filter(|w| m.layers.map(**w).is_some_and(|r| r.tex_coord == 1))
            .map(|w| 1u32 << w.index())
            .sum();
        let bit = |r: Option<TextureRef>, b: u32| if r.is_some_and(|r| r.tex_coord == 1) { b } else { 0 };
        out.uv1_maps = bit(m.base_color_texture, UV1_ALBEDO)
            | bit(m.normal_texture, UV1_NORMAL)
            | bit(m.metallic_roughness_texture, UV1_ROUGHNESS | UV1_METALLIC)
            | bit(m.occlusion_texture, UV1_AO)
            | bit(m.emissive_texture, UV1_EMISSIVE);
        // piazza has one UV transform per material: the base colour's, else the first map's.
        let layer_refs = LayerMap::ALL.map(|w| m.layers.map(w));
        let transforms: Vec<_> = m
            .texture_refs()
            .iter()
            .map(|(_, r)| *r)
            .chain(layer_refs)
            .filter_map(|r| r.and_then(|r| r.transform))
            .collect();
        if let Some(t) = transforms.first() {
            out.uv_scale = t.scale;
            out.uv_offset = t.offset;
            out.uv_rotation = t.rotation;
            if transforms.iter().any(|o| o != t) {
                self.warn(format!(
                    "{}: material \"{}\": maps with different KHR_texture_transforms; all use the first",
                    key.display(),
                    m.name
                ));
            }
        } else {
            out.uv_scale = Vec2::ONE;
        }
        match m.alpha {
            AlphaMode::Opaque => out.albedo.w = 1.0,
            AlphaMode::Mask(cutoff) => out.alpha_cutoff = Some(cutoff.max(1e-6)),
            AlphaMode::Blend => out.blend = true,
        }
        out.cull = if m.double_sided { Cull::None } else { Cull::Back };
        self.insert_material(out)
    }
}
