//! glTF 2.0 (`.gltf` with external or data-URI buffers, `.glb`) into piazza's CPU data: meshes
//! with a submesh per triangle primitive, materials, textures (still encoded: the manager decodes
//! each once, for the usage it is needed for), and the default scene's node tree with cameras
//! and KHR_lights_punctual lights. No Vulkan, no scene types: `scene` turns the nodes into
//! objects and the manager turns the rest into handles.
//!
//! The GLB container is read here (`glb.rs`), the JSON made lenient where the `gltf` crate's
//! types are stricter than the spec (`lenient.rs`), then typed and index-checked by the crate;
//! reading accessors is ours (`accessor.rs`), so every byte range is checked and every error
//! names its JSON path and, where one maps, the Khronos validator's issue code.

pub mod accessor;
pub mod animation;
pub mod buffers;
pub mod checks;
pub mod deform;
pub mod error;
pub mod geometry;
pub mod glb;
pub mod lenient;
pub mod material_layers;
pub mod materials;
pub mod meshes;
pub mod nodes;
pub mod precheck;
pub mod variants;

pub use animation::{AnimatedProperty, GltfAnimation, GltfChannel, GltfSkin, Interpolation, Keyframes};
pub use deform::{Influences, MeshDeform, MorphTarget};
pub use error::GltfError;
pub use materials::{AlphaMode, GltfImage, GltfMaterial, GltfTexture, ImageSource, TextureRef, UvTransform};
pub use meshes::GltfMesh;
pub use nodes::{GltfCamera, GltfLight, GltfLightKind, GltfNode};
pub use variants::{GltfVariants, PrimitiveVariants};

use crate::assets::material_layers::LayerMap;
use error::At;
use std::path::Path;

/// Extensions piazza implements; a file whose `extensionsRequired` names another is refused.
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_materials_anisotropy",
    "KHR_materials_clearcoat",
    "KHR_materials_dispersion",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_iridescence",
    "KHR_materials_sheen",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_unlit",
    "KHR_materials_variants",
    "KHR_materials_volume",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
];

/// A glTF file's content as CPU data.
#[derive(Clone, Debug)]
pub struct GltfModel {
    pub meshes: Vec<GltfMesh>,
    pub materials: Vec<GltfMaterial>,
    pub textures: Vec<GltfTexture>,
    /// Every image, those no texture a material uses included (they are checked too).
    pub images: Vec<GltfImage>,
    /// The scene's nodes, parents before their children.
    pub nodes: Vec<GltfNode>,
    pub animations: Vec<GltfAnimation>,
    pub skins: Vec<GltfSkin>,
    /// KHR_materials_variants: the variants' names and which material each primitive takes
    /// under them.
    pub variants: GltfVariants,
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
    let mut warnings = Vec::new();
    let (document, blob, channel_indices) = parse_document(at, bytes, &mut warnings)?;
    let unsupported: Vec<&str> = document.extensions_used().filter(|e| !SUPPORTED_EXTENSIONS.contains(e)).collect();
    if !unsupported.is_empty() {
        warnings.push(format!(
            "{}: extensionsUsed: {} not supported by piazza; the file is drawn without {}",
            path.display(),
            unsupported.join(", "),
            if unsupported.len() == 1 { "it" } else { "them" }
        ));
    }
    let buffers = buffers::load_buffers(at, &document, blob, path)?;
    let (images, textures) = materials::textures(at, &document, &buffers, path)?;
    let materials: Vec<GltfMaterial> =
        document.materials().map(|m| materials::material(at, &m, document.textures().len(), &mut warnings)).collect();
    let variants = GltfVariants::read(at, &document, &mut warnings);
    let normal_map_uv = |mesh: &gltf::Mesh, prim: &gltf::Primitive| {
        let mapped = variants.primitive(mesh.index(), prim.index()).materials();
        // A tangent frame is needed by a normal map, and by the layers' maps in tangent space
        // (a clearcoat normal map, an anisotropy direction map): the first such map's UV set.
        let normal_uv = |m: usize| {
            let m = materials.get(m)?;
            let layered = [LayerMap::ClearcoatNormal, LayerMap::Anisotropy].map(|w| m.layers.map(w));
            std::iter::once(m.normal_texture).chain(layered).flatten().next().map(|t| t.tex_coord == 1)
        };
        prim.material().index().into_iter().chain(mapped).find_map(normal_uv)
    };
    let mut meshes = Vec::new();
    for mesh in document.meshes() {
        meshes.push(meshes::mesh(at, &mesh, &buffers, &normal_map_uv, &mut warnings)?);
    }
    warnings.extend(accessor::check_unread(at, &document, &buffers));
    let nodes = nodes::scene_nodes(at, &document, &mut warnings)?;
    let morph_targets = |n: usize| {
        let mesh = document.nodes().nth(n)?.mesh()?;
        Some(meshes.get(mesh.index())?.deform.as_ref().map_or(0, |d| d.targets.len()))
    };
    let animations = animation::animations(at, &document, &buffers, &channel_indices, &morph_targets, &mut warnings)?;
    let skins = animation::skins(at, &document, &buffers)?;
    check_skinned_nodes(at, &document, &meshes, &skins, &mut warnings)?;
    Ok(GltfModel { meshes, materials, textures, images, nodes, animations, skins, variants, warnings })
}

/// Each node that has a skin and a mesh: every joint index its mesh's vertices use lies inside
/// the skin (the validator's ACCESSOR_JOINTS_INDEX_OOB); a skin on a mesh without joints is
/// a warning and drawn unskinned.
fn check_skinned_nodes(
    at: At,
    doc: &gltf::Document,
    meshes: &[GltfMesh],
    skins: &[GltfSkin],
    warnings: &mut Vec<String>,
) -> Result<(), GltfError> {
    for node in doc.nodes() {
        let (Some(skin), Some(mesh)) = (node.skin(), node.mesh()) else { continue };
        let Some(m) = meshes.get(mesh.index()) else { continue };
        let joints = skins.get(skin.index()).map_or(0, |s| s.joints.len());
        match m.deform.as_ref().and_then(|d| d.max_joint) {
            Some(max) if max as usize >= joints => {
                return Err(at
                    .err(
                        format!("meshes[{}].primitives", mesh.index()),
                        format!(
                            "joint index {max} is past skins[{}]'s {joints} joints (nodes[{}] skins it)",
                            skin.index(),
                            node.index()
                        ),
                    )
                    .with_code("ACCESSOR_JOINTS_INDEX_OOB"))
            }
            Some(_) => {}
            None => warnings.push(at.warning(
                &format!("nodes[{}].skin", node.index()),
                format_args!("meshes[{}] has no JOINTS_0; drawn unskinned", mesh.index()),
                "NODE_SKIN_NO_JOINTS",
            )),
        }
    }
    Ok(())
}

/// The typed document, the GLB's BIN chunk, and per animation the file's index of each
/// channel kept (`lenient::Dropped::channel_indices`).
type Parsed = (gltf::Document, Option<Vec<u8>>, Vec<Vec<usize>>);

/// The document and the GLB's BIN chunk. The JSON goes through piazza's lenient pass
/// (`lenient.rs`) before the crate's typed deserialisation, and the crate's validation through
/// `tolerated` (faults piazza handles itself where it reads the object); `extensionsRequired`
/// is checked against what piazza supports (the crate's own list lacks KHR_mesh_quantization,
/// so its check is done here and skipped there).
fn parse_document(at: At, bytes: &[u8], warnings: &mut Vec<String>) -> Result<Parsed, GltfError> {
    let (json_bytes, bin) = if glb::is_glb(bytes) {
        let g = glb::split(at, bytes, warnings)?;
        (g.json, g.bin.map(<[u8]>::to_vec))
    } else {
        (bytes, None)
    };
    let mut value: serde_json::Value = serde_json::from_slice(json_bytes)
        .map_err(|e| at.err("", format!("not JSON: {e}")).with_code("INVALID_JSON"))?;
    let dropped = lenient::normalise(&mut value);
    for (path, why) in &dropped.channels {
        warnings.push(format!("{}: {path}: {why}", at.0.display()));
    }
    let mut json: gltf::json::Root = serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let message = e.into_inner().to_string();
        let code = if message.starts_with("missing field") {
            Some("UNDEFINED_PROPERTY")
        } else if message.starts_with("invalid type") {
            Some("TYPE_MISMATCH")
        } else {
            None
        };
        let err = at.err(if path == "." { "top level".to_string() } else { path }, message);
        match code {
            Some(c) => err.with_code(c),
            None => err,
        }
    })?;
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
    checks::refusals(at, &json)?;
    precheck::precheck(at, &json)?;
    validate(at, &json)?;
    checks::warnings(at, &json, warnings);
    precheck::data_layout(at, &json, glb::is_glb(bytes), bin.as_deref(), warnings)?;
    precheck::accessor_layout(at, &json, warnings)?;
    Ok((gltf::Document::from_json_without_validation(json), bin, dropped.channel_indices))
}

/// A fault of the crate's validation that piazza handles where it reads the object, so a valid
/// file that has it loads: an accessor without a bufferView is zeros (spec 3.6.2.3; sparse
/// accessors build on them); a primitive without POSITION is skipped with a warning (the spec
/// allows it: an extension may provide the positions); an unknown accessor or light `type` (the validator's
/// VALUE_NOT_IN_LIST, a warning) is refused by the mesh that reads the accessor, and the light
/// is left out with a warning.
fn tolerated(path: &str, error: &gltf::json::validation::Error) -> bool {
    use gltf::json::validation::Error;
    let accessor = path.starts_with("accessors[") && path.matches('.').count() == 1;
    let light = path.starts_with("extensions.") && path.contains(".lights[") && path.ends_with("].type");
    match error {
        Error::Missing => {
            (accessor && path.ends_with(".bufferView"))
                || (path.starts_with("meshes[") && path.ends_with(".attributes[\"POSITION\"]"))
        }
        Error::Invalid => (accessor && (path.ends_with(".type") || path.ends_with(".componentType"))) || light,
        _ => false,
    }
}

/// The crate's validation (indices in range, required properties, enums), less what piazza
/// tolerates; the crate's accessors `unwrap` on what it would have refused, so nothing else
/// may pass.
fn validate(at: At, json: &gltf::json::Root) -> Result<(), GltfError> {
    use gltf::json::validation::Validate;
    let mut errors = Vec::new();
    json.validate(json, gltf::json::Path::new, &mut |path, error| {
        let path = path().to_string();
        if !tolerated(&path, &error) {
            errors.push((path, error));
        }
    });
    crate_error_list(at, errors)
}

/// The first of the crate's validation errors (and how many more), with the validator's code
/// for its kind.
fn crate_error_list(at: At, errors: Vec<(String, gltf::json::validation::Error)>) -> Result<(), GltfError> {
    use gltf::json::validation::Error;
    let Some((path, first)) = errors.first() else { return Ok(()) };
    let more = if errors.len() > 1 { format!(" (and {} more)", errors.len() - 1) } else { String::new() };
    let err = at.err(path.clone(), format!("{first}{more}"));
    Err(match first {
        Error::IndexOutOfBounds => err.with_code("UNRESOLVED_REFERENCE"),
        Error::Missing => err.with_code("UNDEFINED_PROPERTY"),
        Error::Invalid => err.with_code("VALUE_NOT_IN_LIST"),
        _ => err,
    })
}
