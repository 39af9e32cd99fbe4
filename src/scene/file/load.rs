//! Scene file to [`Scene`]: parse, check what serde cannot, load what it names.

use super::error::{SceneError, Seg};
use super::load_env;
use super::load_objects::ObjectBuilder;
use super::parse::{parse_jsonc, read_jsonc, Source};
use super::raw::RawScene;
use super::raw_material::{RawMaterial, RawMaterialRef};
use crate::assets::manager::canonical;
use crate::assets::{Assets, MaterialHandle};
use crate::scene::object::ObjectKind;
use crate::scene::script::ScriptRegistry;
use crate::scene::Scene;
use std::collections::BTreeMap;
use std::path::Path;

impl Scene {
    /// Loads the scene file at `path` and everything it names into `assets`, with the built-in
    /// scripts. The error's `Display` is the message for the user.
    pub fn load(path: &Path, assets: &mut Assets) -> Result<Scene, SceneError> {
        Scene::load_with(path, assets, &ScriptRegistry::builtin())
    }

    /// [`Scene::load`] with the scripts of `registry`. A model file (`.obj`) is opened as a
    /// scene of its own ([`crate::scene::model_scene`]).
    pub fn load_with(path: &Path, assets: &mut Assets, registry: &ScriptRegistry) -> Result<Scene, SceneError> {
        if crate::scene::model_scene::is_model_file(path) {
            return crate::scene::model_scene::model_scene(path, assets, registry);
        }
        let (raw, src) = read_jsonc::<RawScene>(path)?;
        build(raw, src, assets, registry)
    }

    /// A scene from `text` as if read from `file` (paths in it resolve against `file`'s folder).
    pub fn from_str(
        file: &Path,
        text: &str,
        assets: &mut Assets,
        registry: &ScriptRegistry,
    ) -> Result<Scene, SceneError> {
        let (raw, src) = parse_jsonc::<RawScene>(file, text)?;
        build(raw, src, assets, registry)
    }
}

fn key(k: &str) -> Seg {
    Seg::Key(k.to_string())
}

fn build(mut raw: RawScene, src: Source, assets: &mut Assets, registry: &ScriptRegistry) -> Result<Scene, SceneError> {
    let warnings_before = assets.warnings().len();
    let materials = materials(&src, &raw, assets)?;
    let environment = load_env::environment(&src, raw.environment.as_ref())?;
    let tonemap = load_env::tonemap(raw.tonemap.as_ref());
    let post = load_env::post(&src, &raw.post)?;
    let settings = load_env::settings(&src, raw.settings.as_ref())?;
    let script = match &raw.script {
        None => None,
        Some(name) => Some(registry.create(name).ok_or_else(|| {
            let names: Vec<&str> = registry.names().collect();
            src.error_at(
                &[key("script")],
                format!("expected a registered script ({}), found \"{name}\"", names.join(", ")),
            )
        })?),
    };
    let skybox =
        environment.skybox.as_ref().map(|dir| assets.load_skybox(dir, &src.file, environment.sky_color.into()));
    // A map lights the scene, so a missing or malformed one is an error, not a fallback.
    let environment_map = match &environment.map {
        Some(path) => Some(std::sync::Arc::new(
            crate::assets::environment::load_environment(path)
                .map_err(|e| src.error_at(&[key("environment"), key("map")], e.to_string()))?,
        )),
        None => None,
    };
    let roots = std::mem::take(&mut raw.objects);
    let built = ObjectBuilder::new(&src, assets, &materials).build(roots)?;
    let active_camera = built.objects.iter().find(|o| matches!(o.kind, ObjectKind::Camera(_))).map(|o| o.node);
    let warnings = assets.warnings()[warnings_before..].to_vec();
    let mut scene = Scene {
        name: raw.name.clone().unwrap_or_else(|| {
            src.file.file_stem().map_or_else(|| "scene".to_string(), |s| s.to_string_lossy().into_owned())
        }),
        file: src.file.clone(),
        hierarchy: built.hierarchy,
        objects: built.objects,
        by_name: built.by_name,
        animators: built.animators,
        variant_models: built.variant_models,
        variant_revision: 0,
        environment,
        skybox,
        environment_map,
        tonemap,
        post,
        settings,
        materials,
        script_name: raw.script.clone(),
        script,
        active_camera,
        steps: 0,
        started: false,
        warnings,
    };
    for a in &mut scene.animators {
        crate::scene::animation::grow_bounds(a, &mut scene.hierarchy, assets);
    }
    scene.apply_behaviours();
    Ok(scene)
}

/// The `materials` section: inline materials and material files (each file read once per
/// [`Assets`]), with texture paths relative to the file that names them.
fn materials(
    src: &Source,
    raw: &RawScene,
    assets: &mut Assets,
) -> Result<BTreeMap<String, MaterialHandle>, SceneError> {
    let dir = src.file.parent().unwrap_or(Path::new(""));
    let mut out = BTreeMap::new();
    for (name, m) in &raw.materials.0 {
        let handle = match m {
            RawMaterialRef::Inline(m) => assets.add_material(&m.to_desc(name, &src.file, dir)),
            RawMaterialRef::File(rel) => {
                let file = crate::assets::paths::resolve(dir, rel);
                let canon = canonical(&file);
                match assets.material_file(&canon) {
                    Some(h) => h,
                    None => {
                        if !file.is_file() {
                            let message = format!("cannot read material file {}: no such file", file.display());
                            return Err(src.error_at(&[key("materials"), key(name)], message));
                        }
                        let (m, _) = read_jsonc::<RawMaterial>(&file)?;
                        let desc = m.to_desc(name, &file, file.parent().unwrap_or(Path::new("")));
                        assets.add_material_file(canon, &desc)
                    }
                }
            }
        };
        out.insert(name.clone(), handle);
    }
    Ok(out)
}

/// Parses a material file's text (for tools and fuzzing): its `MaterialDesc` named `name`.
pub fn parse_material_str(file: &Path, text: &str, name: &str) -> Result<crate::assets::MaterialDesc, SceneError> {
    let (m, _) = parse_jsonc::<RawMaterial>(file, text)?;
    Ok(m.to_desc(name, file, file.parent().unwrap_or(Path::new(""))))
}
