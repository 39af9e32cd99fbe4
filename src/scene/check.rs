//! `piazza check`: load a scene and every file it names without a GPU, and report.

use super::object::ObjectKind;
use super::Scene;
use crate::assets::Assets;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;
use std::path::Path;

/// What `piazza check` prints: a summary, warnings and errors (each with file:line:col when known).
#[derive(Clone, Debug, Default)]
pub struct CheckReport {
    pub summary: String,
    pub warnings: Vec<String>,
    pub errors: Vec<String>,
}

impl CheckReport {
    /// No errors (warnings are allowed): `piazza check` exits 0.
    pub fn is_ok(&self) -> bool {
        self.errors.is_empty()
    }
}

/// Loads `path` with the built-in scripts and summarises it.
pub fn check_scene(path: &Path) -> CheckReport {
    let mut assets = Assets::new();
    let scene = match Scene::load(path, &mut assets) {
        Ok(s) => s,
        Err(e) => {
            return CheckReport {
                summary: format!("{}: not loaded", path.display()),
                warnings: assets.warnings().to_vec(),
                errors: vec![e.to_string()],
            }
        }
    };
    CheckReport { summary: summarise(&scene, &assets), warnings: assets.warnings().to_vec(), errors: Vec::new() }
}

fn plural(n: usize) -> &'static str {
    if n == 1 {
        ""
    } else {
        "s"
    }
}

/// The human summary of a loaded scene.
pub fn summarise(scene: &Scene, assets: &Assets) -> String {
    let mut kinds: BTreeMap<&str, usize> = BTreeMap::new();
    let mut lights: BTreeMap<String, usize> = BTreeMap::new();
    let mut meshes = BTreeSet::new();
    let mut triangles = 0usize;
    for o in scene.objects() {
        *kinds.entry(o.kind_name()).or_default() += 1;
        match &o.kind {
            ObjectKind::Mesh(m) => {
                meshes.insert(m.mesh);
                triangles += assets.mesh(m.mesh).triangle_count();
            }
            ObjectKind::Light(l) => *lights.entry(format!("{:?}", l.light_type()).to_lowercase()).or_default() += 1,
            _ => {}
        }
    }
    let unique_triangles: usize = meshes.iter().map(|&m| assets.mesh(m).triangle_count()).sum();
    let list = |m: &BTreeMap<_, usize>| {
        let parts: Vec<String> = m.iter().map(|(k, v)| format!("{v} {k}")).collect();
        if parts.is_empty() {
            "none".to_string()
        } else {
            parts.join(", ")
        }
    };
    let textures = assets.textures().filter(|(_, t)| !t.name.starts_with("fallback:")).count();
    let mut s = String::new();
    let _ = writeln!(s, "scene \"{}\" ({})", scene.name, scene.file.display());
    let _ = writeln!(s, "  objects:   {} ({})", scene.objects().count(), list(&kinds));
    let _ =
        writeln!(s, "  meshes:    {} unique, {unique_triangles} triangles; {triangles} triangles drawn", meshes.len());
    let _ = writeln!(s, "  textures:  {textures}");
    let _ =
        writeln!(s, "  materials: {} named in the scene, {} in all", scene.materials.len(), assets.materials().count());
    let _ = writeln!(s, "  lights:    {}", list(&lights.iter().map(|(k, v)| (k.as_str(), *v)).collect()));
    let camera = match scene.active_camera_node() {
        Some(n) => format!("\"{}\"", scene.object(n).name),
        None => "none (one framing the scene is made)".to_string(),
    };
    let _ = writeln!(s, "  camera:    {camera}");
    for a in scene.animators() {
        let _ = writeln!(
            s,
            "  animation: \"{}\": {} clip{}, {} skin{}, {} deformed mesh{} (playing {:?}{})",
            a.object,
            a.clips().len(),
            plural(a.clips().len()),
            a.asset.skins.len(),
            plural(a.asset.skins.len()),
            a.deformed.len(),
            if a.deformed.len() == 1 { "" } else { "es" },
            a.playback.clips,
            if a.playback.looping { ", looping" } else { "" }
        );
        for (i, c) in a.clips().iter().enumerate() {
            let _ = writeln!(s, "    clip {i} \"{}\": {:.3} s, {} channels", c.name, c.duration(), c.channels.len());
        }
        for (i, k) in a.asset.skins.iter().enumerate() {
            let _ = writeln!(s, "    skin {i} \"{}\": {} joints", k.name, k.joints.len());
        }
        for d in &a.deformed {
            let skin = d.skin.map_or_else(String::new, |k| format!(", skinned by skin {k}"));
            let name = &scene.object(d.node).name;
            let _ = writeln!(s, "    mesh \"{name}\": {} morph targets{skin}", d.deform.targets.len());
        }
    }
    for m in scene.variant_models() {
        let _ = writeln!(
            s,
            "  variants:  \"{}\": {} variant{} (KHR_materials_variants; drawn: {})",
            m.object,
            m.variants.len(),
            plural(m.variants.len()),
            m.active_name()
        );
        for (i, v) in m.variants.iter().enumerate() {
            let _ = writeln!(
                s,
                "    variant {i} \"{}\": changes {} of the {} primitive{} it maps",
                v.name,
                v.changed,
                v.mapped,
                plural(v.mapped)
            );
        }
    }
    let _ = write!(
        s,
        "  post:      {}",
        if scene.post.is_empty() { "none".to_string() } else { format!("{:?}", scene.post) }
    );
    s
}
