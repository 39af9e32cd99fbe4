//! The resource manager: typed handles, each file loaded once (keyed by canonical path), visible
//! fallbacks with one warning for a missing texture, and a missing mesh reported as an error.
//!
//! Teardown order: everything is CPU memory here, dropped with the manager; the renderer's GPU
//! copies, keyed by these handles, must be destroyed before it calls [`Assets::clear`] (materials
//! refer to textures, so a GPU cache frees materials first, then textures, then meshes).

use super::builtin::builtin_mesh;
use super::handle::Handle;
use super::material::{Material, MaterialDesc, TextureHandle};
use super::mesh::MeshData;
use super::mesh_cache::MeshCache;
use super::obj::{load_obj, ObjError};
use super::texture::{fallback_texture, load_cube_map, load_texture_noting, solid_cube_map, TextureData, TextureUsage};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

pub type MeshHandle = Handle<MeshData>;
pub type MaterialHandle = Handle<Material>;

/// Why a mesh could not be had.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AssetError {
    #[error("expected one of builtin:{}, found \"builtin:{0}\"", super::builtin::BUILTIN_NAMES.join(", builtin:"))]
    UnknownBuiltin(String),
    #[error("{}", obj_message(.path, .source))]
    Obj { path: PathBuf, source: ObjError },
    #[error("cannot load {}: only .obj meshes are supported", .0.display())]
    UnsupportedMesh(PathBuf),
}

/// A malformed line names its file and line itself; other OBJ errors get the path in front.
fn obj_message(path: &Path, source: &ObjError) -> String {
    match source {
        ObjError::Syntax { .. } => source.to_string(),
        _ => format!("cannot load {}: {source}", path.display()),
    }
}

/// Every mesh, texture and material a scene uses, in CPU memory.
pub struct Assets {
    pub(super) meshes: Vec<MeshData>,
    /// Per mesh: its MTL materials, indexed by `Submesh::material`.
    pub(super) mesh_materials: Vec<Vec<MaterialHandle>>,
    /// By mesh index, for glTF meshes whose primitives KHR_materials_variants maps: their
    /// materials under each variant (`material_variants.rs`).
    pub(super) mesh_variants: HashMap<usize, super::material_variants::MeshVariants>,
    mesh_keys: HashMap<PathBuf, MeshHandle>,
    textures: Vec<TextureData>,
    /// Per texture: whether it is greyscale (how a height map posing as a normal map shows).
    texture_grey: Vec<bool>,
    texture_keys: HashMap<(PathBuf, TextureUsage), TextureHandle>,
    failed_textures: HashMap<(PathBuf, TextureUsage), String>,
    fallbacks: HashMap<TextureUsage, TextureHandle>,
    materials: Vec<Material>,
    material_files: HashMap<PathBuf, MaterialHandle>,
    default_material: MaterialHandle,
    warned: HashSet<String>,
    warnings: Vec<String>,
    /// Where loaded OBJ meshes are kept between runs; `None` parses every time.
    mesh_cache: Option<MeshCache>,
    /// Loaded glTF files by canonical path (`gltf_assets.rs`).
    pub(super) gltf_files: HashMap<PathBuf, std::sync::Arc<super::gltf_assets::GltfAsset>>,
}

impl Default for Assets {
    fn default() -> Self {
        Assets::new()
    }
}

/// The key a file is loaded once under: its canonical path, or the path as given when it does
/// not exist (so a missing file is also only tried once).
pub fn canonical(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

impl Assets {
    pub fn new() -> Assets {
        Assets {
            meshes: Vec::new(),
            mesh_materials: Vec::new(),
            mesh_variants: HashMap::new(),
            mesh_keys: HashMap::new(),
            textures: Vec::new(),
            texture_grey: Vec::new(),
            texture_keys: HashMap::new(),
            failed_textures: HashMap::new(),
            fallbacks: HashMap::new(),
            materials: vec![Material::default_material()],
            material_files: HashMap::new(),
            default_material: Handle::new(0),
            warned: HashSet::new(),
            warnings: Vec::new(),
            mesh_cache: None,
            gltf_files: HashMap::new(),
        }
    }

    /// Keeps loaded OBJ meshes in `cache` (the CLI and viewer use [`MeshCache::default_dir`]).
    pub fn with_mesh_cache(mut self, cache: Option<MeshCache>) -> Assets {
        self.mesh_cache = cache;
        self
    }

    /// Drops everything (at a scene change); handles from before are invalid afterwards.
    pub fn clear(&mut self) {
        *self = Assets::new();
    }

    /// A mesh by its scene-file name: `builtin:NAME` or a path to an `.obj` file (a glTF is a
    /// tree of nodes, not one mesh: scene files name it with `gltf`, see [`Assets::load_gltf`]).
    pub fn load_mesh(&mut self, source: &str, base_dir: &Path) -> Result<MeshHandle, AssetError> {
        match source.strip_prefix("builtin:") {
            Some(name) => self.builtin(name),
            None => self.load_obj(&super::paths::resolve(base_dir, source)),
        }
    }

    pub fn builtin(&mut self, name: &str) -> Result<MeshHandle, AssetError> {
        let key = PathBuf::from(format!("builtin:{name}"));
        if let Some(&h) = self.mesh_keys.get(&key) {
            return Ok(h);
        }
        let mesh = builtin_mesh(name).ok_or_else(|| AssetError::UnknownBuiltin(name.to_string()))?;
        Ok(self.insert_mesh(key, mesh, Vec::new()))
    }

    /// Loads an OBJ (once) with its MTL materials and their textures.
    pub fn load_obj(&mut self, path: &Path) -> Result<MeshHandle, AssetError> {
        let key = canonical(path);
        if let Some(&h) = self.mesh_keys.get(&key) {
            return Ok(h);
        }
        if !path.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")) {
            return Err(AssetError::UnsupportedMesh(path.to_path_buf()));
        }
        let obj = match self.mesh_cache.as_ref().and_then(|c| c.load(path)) {
            Some(cached) => cached,
            None => {
                let obj = load_obj(path).map_err(|source| AssetError::Obj { path: path.to_path_buf(), source })?;
                if let Some(cache) = &self.mesh_cache {
                    cache.store(path, &obj);
                }
                obj
            }
        };
        for w in obj.warnings {
            self.warn(w);
        }
        let materials = obj.materials.iter().map(|d| self.add_material(d)).collect();
        Ok(self.insert_mesh(key, obj.mesh, materials))
    }

    pub(super) fn insert_mesh(&mut self, key: PathBuf, mesh: MeshData, materials: Vec<MaterialHandle>) -> MeshHandle {
        let h = Handle::new(self.meshes.len());
        self.meshes.push(mesh);
        self.mesh_materials.push(materials);
        self.mesh_keys.insert(key, h);
        h
    }

    /// Records a warning once (the same text twice is one warning). It is not logged here: the
    /// scene collects it and the command that loaded the scene prints it, once.
    pub fn warn(&mut self, message: String) {
        if self.warned.insert(message.clone()) {
            log::debug!("asset warning: {message}");
            self.warnings.push(message);
        }
    }

    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// A texture for `material`, loaded once per (file, usage). A file that cannot be loaded
    /// gets the usage's fallback and one warning naming the file and the material.
    pub fn load_texture(&mut self, path: &Path, usage: TextureUsage, material: &MaterialDesc) -> TextureHandle {
        let key = (canonical(path), usage);
        if let Some(&h) = self.texture_keys.get(&key) {
            return h;
        }
        let error = match self.failed_textures.get(&key) {
            Some(e) => e.clone(),
            None => match load_texture_noting(path, usage) {
                Ok((texture, grey, note)) => {
                    if let Some(note) = note {
                        self.warn(format!(
                            "{}: material \"{}\": texture {} {note}",
                            material.source.display(),
                            material.name,
                            path.display()
                        ));
                    }
                    let h = self.insert_texture(texture, grey);
                    self.texture_keys.insert(key, h);
                    return h;
                }
                Err(e) => {
                    self.failed_textures.insert(key, e.to_string());
                    e.to_string()
                }
            },
        };
        let fallback = self.fallback(usage);
        let name = self.textures[fallback.index()].name.clone();
        self.warn(format!(
            "{}: material \"{}\": cannot load texture {}: {error}; using {name}",
            material.source.display(),
            material.name,
            path.display()
        ));
        fallback
    }

    /// Adds an already decoded texture (glTF's, keyed by the manager's caller).
    pub(super) fn insert_texture_data(&mut self, texture: TextureData, grey: bool) -> TextureHandle {
        self.insert_texture(texture, grey)
    }

    fn insert_texture(&mut self, texture: TextureData, grey: bool) -> TextureHandle {
        let h = Handle::new(self.textures.len());
        self.textures.push(texture);
        self.texture_grey.push(grey);
        h
    }

    /// The shared stand-in texture for `usage` (checker, flat normal or white).
    pub fn fallback(&mut self, usage: TextureUsage) -> TextureHandle {
        if let Some(&h) = self.fallbacks.get(&usage) {
            return h;
        }
        let h = self.insert_texture(fallback_texture(usage), usage != TextureUsage::Color);
        self.fallbacks.insert(usage, h);
        h
    }

    /// A skybox cube map from a folder of six faces; if it cannot be loaded, a cube of
    /// `sky_color` and a warning naming the scene file.
    pub fn load_skybox(&mut self, folder: &Path, scene_file: &Path, sky_color: [f32; 3]) -> TextureHandle {
        let key = (canonical(folder), TextureUsage::Color);
        if let Some(&h) = self.texture_keys.get(&key) {
            return h;
        }
        let texture = load_cube_map(folder).unwrap_or_else(|e| {
            self.warn(format!("{}: environment.skybox: {e}; using the sky colour", scene_file.display()));
            solid_cube_map("fallback:sky", sky_color)
        });
        let h = self.insert_texture(texture, false);
        self.texture_keys.insert(key, h);
        h
    }

    /// Registers a material, loading its textures (with fallbacks and warnings).
    pub fn add_material(&mut self, desc: &MaterialDesc) -> MaterialHandle {
        let mut m = Material::untextured(desc);
        let tex = |s: &mut Self, p: &Option<PathBuf>, usage| p.as_ref().map(|p| s.load_texture(p, usage, desc));
        m.albedo_map = tex(self, &desc.albedo_map, TextureUsage::Color);
        m.normal_map = tex(self, &desc.normal_map, TextureUsage::Normal);
        m.roughness_map = tex(self, &desc.roughness_map, TextureUsage::Data);
        m.metallic_map = tex(self, &desc.metallic_map, TextureUsage::Data);
        m.ao_map = tex(self, &desc.ao_map, TextureUsage::Data);
        m.emissive_map = tex(self, &desc.emissive_map, TextureUsage::Color);
        if let (Some(h), Some(path)) = (m.normal_map, &desc.normal_map) {
            let fallback = self.fallbacks.get(&TextureUsage::Normal) == Some(&h);
            if desc.normal_map_may_be_height && !fallback && self.texture_grey[h.index()] {
                self.warn(format!(
                    "{}: material \"{}\": bump map {} is a greyscale height map, not a normal map; ignored",
                    desc.source.display(),
                    desc.name,
                    path.display()
                ));
                m.normal_map = None;
            }
        }
        let h = Handle::new(self.materials.len());
        self.materials.push(m);
        h
    }

    /// Registers a material whose textures are already handles (glTF's).
    pub fn insert_material(&mut self, material: Material) -> MaterialHandle {
        let h = Handle::new(self.materials.len());
        self.materials.push(material);
        h
    }

    /// The material already made from the material file at canonical path `file`, if any.
    pub fn material_file(&self, file: &Path) -> Option<MaterialHandle> {
        self.material_files.get(file).copied()
    }

    /// Registers the material read from the file at canonical path `file`.
    pub fn add_material_file(&mut self, file: PathBuf, desc: &MaterialDesc) -> MaterialHandle {
        let h = self.add_material(desc);
        self.material_files.insert(file, h);
        h
    }

    pub fn default_material(&self) -> MaterialHandle {
        self.default_material
    }

    pub fn mesh(&self, h: MeshHandle) -> &MeshData {
        &self.meshes[h.index()]
    }

    pub fn texture(&self, h: TextureHandle) -> &TextureData {
        &self.textures[h.index()]
    }

    pub fn material(&self, h: MaterialHandle) -> &Material {
        &self.materials[h.index()]
    }

    /// A material to edit in place (the workbench panel; the GPU copy is told separately).
    pub fn material_mut(&mut self, h: MaterialHandle) -> &mut Material {
        &mut self.materials[h.index()]
    }

    /// The MTL material of submesh `submesh` of `mesh`, if its OBJ gave it one.
    pub fn submesh_material(&self, mesh: MeshHandle, submesh: usize) -> Option<MaterialHandle> {
        let m = self.meshes[mesh.index()].submeshes.get(submesh)?.material?;
        self.mesh_materials[mesh.index()].get(m).copied()
    }

    pub fn meshes(&self) -> impl Iterator<Item = (MeshHandle, &MeshData)> {
        self.meshes.iter().enumerate().map(|(i, m)| (Handle::new(i), m))
    }

    pub fn textures(&self) -> impl Iterator<Item = (TextureHandle, &TextureData)> {
        self.textures.iter().enumerate().map(|(i, t)| (Handle::new(i), t))
    }

    pub fn materials(&self) -> impl Iterator<Item = (MaterialHandle, &Material)> {
        self.materials.iter().enumerate().map(|(i, m)| (Handle::new(i), m))
    }
}
