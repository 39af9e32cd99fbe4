//! glTF 2.0 (`.gltf` with external or data-URI buffers, `.glb`) into piazza's CPU data: meshes
//! with a submesh per triangle primitive, materials, textures (still encoded: the manager decodes
//! each once, for the usage it is needed for), and the default scene's node tree with cameras
//! and KHR_lights_punctual lights. No Vulkan, no scene types: `scene` turns the nodes into
//! objects and the manager turns the rest into handles.
//!
//! Parsing is the `gltf` crate's (JSON, GLB chunks, index validation); reading accessors is
//! ours (`accessor.rs`), so every byte range is checked and every error names its JSON path.

pub mod accessor;
pub mod buffers;
pub mod error;
pub mod geometry;
pub mod materials;
pub mod meshes;
pub mod nodes;
pub mod precheck;

pub use error::GltfError;
pub use materials::{AlphaMode, GltfMaterial, GltfTexture, ImageSource, TextureRef, UvTransform};
pub use meshes::GltfMesh;
pub use nodes::{GltfCamera, GltfLight, GltfLightKind, GltfNode};

use error::At;
use std::path::Path;

/// Extensions piazza implements; a file whose `extensionsRequired` names another is refused.
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_unlit",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
];

/// A glTF file's content as CPU data.
#[derive(Clone, Debug)]
pub struct GltfModel {
    pub meshes: Vec<GltfMesh>,
    pub materials: Vec<GltfMaterial>,
    pub textures: Vec<GltfTexture>,
    /// The scene's nodes, parents before their children.
    pub nodes: Vec<GltfNode>,
    /// Things worth a warning that did not stop the load (each once).
    pub warnings: Vec<String>,
}

/// Reads a `.gltf` or `.glb` file (and the buffers it names beside it).
pub fn load_gltf(path: &Path) -> Result<GltfModel, GltfError> {
    let bytes = std::fs::read(path).map_err(|e| GltfError::new(path, "", format!("cannot read: {e}")))?;
    parse_gltf(&bytes, path)
}

/// Parses glTF JSON or GLB `bytes`; `path` names the file in messages and is where relative
/// URIs are resolved from.
pub fn parse_gltf(bytes: &[u8], path: &Path) -> Result<GltfModel, GltfError> {
    let at = At(path);
    let gltf::Gltf { document, blob } = parse_document(at, bytes)?;
    let mut warnings = Vec::new();
    let unsupported: Vec<&str> = document.extensions_used().filter(|e| !SUPPORTED_EXTENSIONS.contains(e)).collect();
    if !unsupported.is_empty() {
        warnings.push(format!(
            "{}: extensionsUsed: {} not supported by piazza; the file is drawn without {}",
            path.display(),
            unsupported.join(", "),
            if unsupported.len() == 1 { "it" } else { "them" }
        ));
    }
    if document.animations().next().is_some() || document.skins().next().is_some() {
        warnings.push(format!("{}: animations and skins are not played; drawn in the rest pose", path.display()));
    }
    let buffers = buffers::load_buffers(at, &document, blob, path)?;
    let textures = materials::textures(at, &document, &buffers, path)?;
    let materials: Vec<GltfMaterial> =
        document.materials().map(|m| materials::material(at, &m, &mut warnings)).collect();
    let normal_map_uv =
        |m: Option<usize>| m.and_then(|m| materials.get(m)).and_then(|m| m.normal_texture).map(|t| t.tex_coord == 1);
    let mut meshes = Vec::new();
    for mesh in document.meshes() {
        meshes.push(meshes::mesh(at, &mesh, &buffers, &normal_map_uv, &mut warnings)?);
    }
    let nodes = nodes::scene_nodes(at, &document, &mut warnings)?;
    Ok(GltfModel { meshes, materials, textures, nodes, warnings })
}

/// The document, with `extensionsRequired` checked against what piazza supports (the crate's
/// own list lacks KHR_mesh_quantization, so its check is done here and skipped there).
fn parse_document(at: At, bytes: &[u8]) -> Result<gltf::Gltf, GltfError> {
    let raw = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| crate_error(at, e))?;
    let mut json = raw.document.into_json();
    for (i, ext) in json.extensions_required.iter().enumerate() {
        if !SUPPORTED_EXTENSIONS.contains(&ext.as_str()) {
            return Err(at.err(
                format!("extensionsRequired[{i}]"),
                format!(
                    "requires extension {ext}, which piazza does not support (it supports {})",
                    SUPPORTED_EXTENSIONS.join(", ")
                ),
            ));
        }
    }
    json.extensions_required.clear();
    precheck::precheck(at, &json)?;
    let document = gltf::Document::from_json(json).map_err(|e| crate_error(at, e))?;
    Ok(gltf::Gltf { document, blob: raw.blob })
}

fn crate_error(at: At, e: gltf::Error) -> GltfError {
    match e {
        gltf::Error::Validation(errors) => match errors.first() {
            Some((path, first)) => {
                let more = if errors.len() > 1 { format!(" (and {} more)", errors.len() - 1) } else { String::new() };
                at.err(path.to_string(), format!("{first}{more}"))
            }
            None => at.err("", "invalid glTF"),
        },
        gltf::Error::Deserialize(e) => at.err("", format!("line {}, column {}: {e}", e.line(), e.column())),
        gltf::Error::Binary(e) => at.err("", format!("not a valid GLB: {e}")),
        other => at.err("", other.to_string()),
    }
}
