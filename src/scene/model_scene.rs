//! A Scene for a bare model file (`piazza render model.obj`), as f3d and other viewers open any
//! model: the model at the origin as it was modelled, a default sun and ambient light and a sky,
//! and no camera, so the scene's framing camera ([`Scene::framing_camera`]) is placed from the
//! model's bounds. Which files count as models is decided by extension in one place,
//! [`MODEL_EXTENSIONS`], so another mesh format joins by adding its extension there (the asset
//! manager decides how to load it).

use super::file::SceneError;
use super::script::ScriptRegistry;
use super::Scene;
use crate::assets::{AssetError, Assets, ObjError};
use std::path::Path;

/// File extensions (lower case) opened as a bare model instead of a scene file.
pub const MODEL_EXTENSIONS: &[&str] = &["obj", "gltf", "glb"];

/// The light and sky a bare model is shown under: a sun from the upper right front, casting
/// shadows, and a cool ambient fill so the sides turned away from it are not black.
const DEFAULT_LOOK: &str = r#"
  "environment": { "sky_color": [0.18, 0.24, 0.34], "ambient": { "color": [0.7, 0.76, 0.88], "intensity": 0.2 } },
  "tonemap": { "operator": "aces", "exposure": 1.0 },
  "post": [ { "effect": "fxaa" } ]"#;
const DEFAULT_SUN: &str = r#"{ "name": "default sun", "rotation": [-60, 45, 0],
    "light": { "type": "directional", "color": [1, 0.96, 0.9], "intensity": 1.5, "shadows": true } }"#;

/// Whether `path` names a model file (by its extension, any case) rather than a scene file.
pub fn is_model_file(path: &Path) -> bool {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    MODEL_EXTENSIONS.iter().any(|m| ext.eq_ignore_ascii_case(m))
}

/// How a bare model's scene is lit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelLook {
    /// The default sun (unless the glTF has lights), ambient light, sky, ACES and FXAA.
    Default,
    /// Only the model's own lights, no post effects: the caller lights it (a Render-Fidelity
    /// scenario sets an HDR environment, as the Sample Viewer adds no lights of its own then).
    OwnLightsOnly,
}

/// The scene showing the model file at `path` under the default light, framed by its bounds.
/// A model that cannot be loaded is an error naming the model file, not a generated scene.
pub fn model_scene(path: &Path, assets: &mut Assets, registry: &ScriptRegistry) -> Result<Scene, SceneError> {
    model_scene_with(path, assets, registry, ModelLook::Default)
}

/// [`model_scene`] with the look chosen.
pub fn model_scene_with(
    path: &Path,
    assets: &mut Assets,
    registry: &ScriptRegistry,
    look: ModelLook,
) -> Result<Scene, SceneError> {
    // Loaded here first so its error reads as the model's own; the scene below finds it loaded.
    let warnings_before = assets.warnings().len();
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let is_gltf = ext == "gltf" || ext == "glb";
    // A glTF's own lights replace the default sun; its first camera (if any) is the active one,
    // else the framing camera is used as for OBJ.
    let mut has_lights = false;
    if is_gltf {
        let asset = assets.load_gltf(path).map_err(|e| SceneError::file(path, e.detail()))?;
        has_lights = asset.nodes.iter().any(|n| n.light.is_some());
    } else {
        assets.load_mesh(&path.to_string_lossy(), Path::new("")).map_err(|e| model_error(path, e))?;
    }
    let name = path.file_stem().map_or_else(|| "model".to_string(), |s| s.to_string_lossy().into_owned());
    let file_name = path.file_name().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    // serde_json quotes the names, so any character in a file name is safe in the text.
    let quote = |s: &str| serde_json::to_string(s).unwrap_or_default();
    let sun = if has_lights || look == ModelLook::OwnLightsOnly { String::new() } else { format!("{DEFAULT_SUN},") };
    let look_text = match look {
        ModelLook::Default => DEFAULT_LOOK,
        ModelLook::OwnLightsOnly => r#"  "post": []"#,
    };
    let field = if is_gltf { "gltf" } else { "mesh" };
    let text = format!(
        "{{ \"name\": {}, {look_text},\n  \"objects\": [ {sun}\n    {{ \"name\": {}, \"{field}\": {} }} ] }}",
        quote(&name),
        quote(&name),
        quote(&file_name),
    );
    let mut scene = Scene::from_str(path, &text, assets, registry)?;
    // The model's warnings came before the scene was built, which only collects its own.
    scene.warnings = assets.warnings()[warnings_before..].to_vec();
    fit_look_to_model(&mut scene, assets);
    Ok(scene)
}

/// Scales what the default look measures in world units to the model, so a part a tenth of a
/// millimetre across and a terrain of a hundred kilometres are shadowed and shaded alike: the
/// cascades reach as far as the framing camera sees (the back of the model's bounding sphere),
/// and SSAO's hemisphere is a quarter of the model's radius (what 0.5 is to the demo's
/// two-unit objects).
fn fit_look_to_model(scene: &mut Scene, assets: &Assets) {
    let (_, radius) = scene.bounding_sphere(assets);
    scene.settings.shadow_distance = scene.framing_camera(assets).camera.far();
    scene.settings.ssao.radius = radius * SSAO_RADIUS_PER_MODEL_RADIUS;
}

/// SSAO's radius for a bare model, as a fraction of the model's bounding radius.
const SSAO_RADIUS_PER_MODEL_RADIUS: f32 = 0.25;

/// The model's own error, naming it once: `a.obj:3: f: ...` or `a.obj: has no triangles ...`.
fn model_error(path: &Path, error: AssetError) -> SceneError {
    match error {
        AssetError::Obj { source: ObjError::Syntax { file, line, message }, .. } => {
            SceneError { file: file.into(), position: Some((line, 0)), field: String::new(), message }
        }
        AssetError::Obj { source, .. } => SceneError::file(path, source.to_string()),
        other => SceneError::file(path, other.to_string()),
    }
}
