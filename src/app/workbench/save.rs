//! Save: the panel's edits written into a copy of the scene file beside the original
//! (`NAME.edited.jsonc`, then `NAME.edited-1.jsonc`, ...: never over an existing file). The copy
//! is the original parsed and written again with the edited values, so relative paths still
//! resolve; the original's comments are not kept (the parser has no positions to put them back
//! at), which the copy's first line says. An edited material defined inline is rewritten in the
//! copy; one in its own file gets a new file beside that one (`NAME.edited.jsonc`, so its map
//! paths still resolve), which the copy names instead.

use super::params::{background_name, tonemap_name, Settings};
use crate::assets::{Assets, MaterialHandle};
use crate::scene::{FogMode, NodeId, ObjectKind, PostEffect, Scene};
use anyhow::Context as _;
use glam::EulerRot;
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

/// What the panel changed.
pub struct Edits<'a> {
    /// The passes' parameters, if edited.
    pub settings: Option<&'a Settings>,
    /// Nodes whose transform or light changed.
    pub nodes: &'a [NodeId],
    /// Materials whose factors changed (those the scene file names are saved).
    pub materials: &'a [MaterialHandle],
}

/// Writes `scene`'s file with the panel's `edits`: parameters, the current transform and light
/// of each edited node, the current factors of each edited material; returns the new path.
pub fn save_edits(scene: &Scene, assets: &Assets, edits: &Edits) -> anyhow::Result<PathBuf> {
    let (settings, edited) = (edits.settings, edits.nodes);
    let original = &scene.file;
    let text = std::fs::read_to_string(original).with_context(|| format!("reading {}", original.display()))?;
    let stripped = crate::scene::file::jsonc::strip_comments(&text)
        .map_err(|e| anyhow::anyhow!("{}: unterminated comment at byte {}", original.display(), e.0))?;
    let mut root: Value = serde_json::from_str(&stripped).with_context(|| format!("parsing {}", original.display()))?;
    let top = root.as_object_mut().context("the scene file is not a JSON object")?;
    if let Some(s) = settings {
        write_settings(top, s);
    }
    for &node in edited {
        let object = scene.object(node);
        let Some(entry) = find_object(top.get_mut("objects"), &object.name) else { continue };
        let local = scene.hierarchy().local(node);
        let (y, x, z) = local.rotation.to_euler(EulerRot::YXZ);
        entry.insert("position".into(), nums(&local.position.to_array()));
        entry.insert("rotation".into(), nums(&[x.to_degrees(), y.to_degrees(), z.to_degrees()]));
        entry.insert("scale".into(), nums(&local.scale.to_array()));
        if let (ObjectKind::Light(light), Some(Value::Object(l))) = (&object.kind, entry.get_mut("light")) {
            l.insert("color".into(), nums(&light.color.to_array()));
            l.insert("intensity".into(), num(light.intensity));
            l.insert("shadows".into(), json!(light.shadows));
        }
    }
    for &h in edits.materials {
        let Some(name) = scene.materials.iter().find(|(_, &m)| m == h).map(|(n, _)| n.clone()) else { continue };
        let Some(Value::Object(list)) = top.get_mut("materials") else { continue };
        let Some(entry) = list.get_mut(&name) else { continue };
        let m = assets.material(h);
        match entry {
            Value::Object(fields) => write_material(fields, m),
            Value::String(file) => {
                let copy = save_material_file(&original.parent().unwrap_or(Path::new(".")).join(&*file), m)?;
                let new_name = copy.file_name().map_or("".into(), |n| n.to_string_lossy().into_owned());
                *file = Path::new(file.as_str()).with_file_name(new_name).to_string_lossy().replace('\\', "/");
            }
            _ => {}
        }
    }
    let path = free_path(original);
    let header = format!(
        "// Saved by the piazza workbench from {} with the panel's edits; that file's comments are not kept.\n",
        original.file_name().map_or("?".into(), |n| n.to_string_lossy())
    );
    let body = serde_json::to_string_pretty(&root)?;
    std::fs::write(&path, format!("{header}{body}\n")).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

fn write_settings(top: &mut Map<String, Value>, s: &Settings) {
    top.insert("tonemap".into(), json!({ "operator": tonemap_name(s.tonemap), "exposure": num(s.exposure) }));
    let settings = object_at(top, "settings");
    settings.insert("shadow_filter".into(), json!(s.shadow_filter));
    settings.insert(
        "ssao".into(),
        match s.ssao {
            Some(a) => json!({ "samples": a.samples, "radius": num(a.radius), "half_res": a.half_res }),
            None => json!({ "enabled": false }),
        },
    );
    if let Some(fog) = s.fog {
        let f = object_at(object_at(top, "environment"), "fog");
        match fog.mode {
            FogMode::Linear { start, end } => {
                f.insert("start".into(), num(start));
                f.insert("end".into(), num(end));
            }
            FogMode::Exponential { density } | FogMode::ExponentialSquared { density } => {
                f.insert("density".into(), num(density));
            }
        }
    }
    if let Some(env) = s.environment {
        let e = object_at(top, "environment");
        e.insert("intensity".into(), num(env.intensity));
        e.insert("rotation".into(), num(env.rotation_degrees));
        e.insert("background".into(), json!(background_name(env.background)));
        e.insert("background_blur".into(), num(env.background_blur));
    }
    // The post list as the panel edited it, entry by entry (the panel changes values, never
    // the order or the kinds).
    if let Some(Value::Array(post)) = top.get_mut("post") {
        for (entry, effect) in post.iter_mut().zip(&s.post) {
            let Some(e) = entry.as_object_mut() else { continue };
            match effect {
                PostEffect::Sharpen { strength } => drop(e.insert("strength".into(), num(*strength))),
                PostEffect::Edges { threshold, .. } => drop(e.insert("threshold".into(), num(*threshold))),
                PostEffect::Ascii(a) => {
                    e.insert("cell".into(), json!(a.cell));
                    e.insert("exposure".into(), num(a.exposure));
                }
                PostEffect::Bloom { intensity, radius } => {
                    e.insert("intensity".into(), num(*intensity));
                    e.insert("radius".into(), num(*radius));
                }
                PostEffect::Fxaa => {}
            }
        }
    }
    // Every light's shadow bias, as the panel sets them together.
    visit_objects(top.get_mut("objects"), &mut |o| {
        if let Some(Value::Object(l)) = o.get_mut("light") {
            l.insert("shadow_bias".into(), num(s.shadow_bias));
            l.insert("shadow_normal_bias".into(), num(s.shadow_normal_bias));
        }
    });
}

/// A material's factors over its JSON fields (the others, maps included, stay).
fn write_material(fields: &mut Map<String, Value>, m: &crate::assets::Material) {
    fields.insert("albedo".into(), nums(&m.albedo.to_array()));
    fields.insert("roughness".into(), num(m.roughness));
    fields.insert("metallic".into(), num(m.metallic));
    fields.insert("emissive".into(), nums(&m.emissive.to_array()));
}

/// A copy of material file `file` with `m`'s factors, beside it under a free name.
fn save_material_file(file: &Path, m: &crate::assets::Material) -> anyhow::Result<PathBuf> {
    let text = std::fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let stripped = crate::scene::file::jsonc::strip_comments(&text)
        .map_err(|e| anyhow::anyhow!("{}: unterminated comment at byte {}", file.display(), e.0))?;
    let mut value: Value = serde_json::from_str(&stripped).with_context(|| format!("parsing {}", file.display()))?;
    let fields = value.as_object_mut().with_context(|| format!("{}: not a JSON object", file.display()))?;
    write_material(fields, m);
    let path = free_path(file);
    let header = format!(
        "// Saved by the piazza workbench from {} with the panel's edits; that file's comments are not kept.\n",
        file.file_name().map_or("?".into(), |n| n.to_string_lossy())
    );
    let body = serde_json::to_string_pretty(&value)?;
    std::fs::write(&path, format!("{header}{body}\n")).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

/// An `f32` as the JSON number it prints as (`0.05`, not the `0.05000000074505806` of its f64).
fn num(v: f32) -> Value {
    v.to_string().parse::<f64>().ok().and_then(serde_json::Number::from_f64).map_or(Value::Null, Value::Number)
}

fn nums(v: &[f32]) -> Value {
    Value::Array(v.iter().map(|&x| num(x)).collect())
}

/// `map[key]` as an object, made when missing.
fn object_at<'a>(map: &'a mut Map<String, Value>, key: &str) -> &'a mut Map<String, Value> {
    let slot = map.entry(key).or_insert_with(|| json!({}));
    if !slot.is_object() {
        *slot = json!({});
    }
    // Only on Save, never per frame; the slot was made an object on the line above.
    slot.as_object_mut().expect("made an object just above")
}

fn visit_objects(list: Option<&mut Value>, f: &mut dyn FnMut(&mut Map<String, Value>)) {
    let Some(Value::Array(items)) = list else { return };
    for item in items {
        if let Some(o) = item.as_object_mut() {
            f(o);
            visit_objects(o.get_mut("children"), f);
        }
    }
}

/// The object named `name` anywhere in the tree.
fn find_object<'a>(list: Option<&'a mut Value>, name: &str) -> Option<&'a mut Map<String, Value>> {
    let Some(Value::Array(items)) = list else { return None };
    for item in items {
        let Some(o) = item.as_object_mut() else { continue };
        if o.get("name").and_then(Value::as_str) == Some(name) {
            return Some(o);
        }
        if let Some(found) = find_object(o.get_mut("children"), name) {
            return Some(found);
        }
    }
    None
}

/// `DIR/STEM.edited.jsonc`, or `STEM.edited-N.jsonc` with the first N not taken.
pub fn free_path(original: &Path) -> PathBuf {
    let dir = original.parent().unwrap_or(Path::new("."));
    let stem = original.file_stem().map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    let stem = stem.strip_suffix(".edited").unwrap_or(&stem).to_string();
    let first = dir.join(format!("{stem}.edited.jsonc"));
    if !first.exists() {
        return first;
    }
    (1..).map(|n| dir.join(format!("{stem}.edited-{n}.jsonc"))).find(|p| !p.exists()).unwrap_or(first)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_copy_never_takes_an_existing_name() {
        let dir = std::env::temp_dir().join(format!("piazza-save-names-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let original = dir.join("room.jsonc");
        assert_eq!(free_path(&original), dir.join("room.edited.jsonc"));
        std::fs::write(dir.join("room.edited.jsonc"), "{}").unwrap();
        assert_eq!(free_path(&original), dir.join("room.edited-1.jsonc"));
        std::fs::write(dir.join("room.edited-1.jsonc"), "{}").unwrap();
        assert_eq!(free_path(&dir.join("room.edited.jsonc")), dir.join("room.edited-2.jsonc"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn settings_land_where_the_scene_format_reads_them() {
        let mut top = Map::new();
        top.insert("objects".into(), json!([{ "name": "sun", "light": { "type": "directional" } }]));
        let s = Settings {
            exposure: 2.0,
            tonemap: crate::scene::TonemapOperator::Agx,
            ssao: None,
            shadow_filter: 1,
            shadow_bias: 0.05,
            shadow_normal_bias: 2.0,
            fog: None,
            post: Vec::new(),
            environment: Some(crate::render::ibl::SceneEnvironment {
                intensity: 0.5,
                rotation_degrees: -90.0,
                background_blur: 0.25,
                ..crate::render::ibl::SceneEnvironment::new(
                    crate::render::ibl::EnvironmentId(0),
                    crate::scene::Background::Blur,
                )
            }),
        };
        write_settings(&mut top, &s);
        assert_eq!(top["tonemap"], json!({ "operator": "agx", "exposure": 2.0 }));
        assert_eq!(top["settings"]["ssao"], json!({ "enabled": false }));
        assert_eq!(top["settings"]["shadow_filter"], json!(1));
        assert_eq!(top["objects"][0]["light"]["shadow_bias"], json!(0.05));
        assert_eq!(
            top["environment"],
            json!({ "intensity": 0.5, "rotation": -90.0, "background": "blur", "background_blur": 0.25 })
        );
    }
}
