//! The default scene's node tree (or `scenes[0]`'s): TRS or matrix transforms, meshes, cameras
//! and KHR_lights_punctual lights, parents listed before their children.

use super::error::{At, GltfError};
use glam::{Mat4, Quat, Vec3};

/// A camera as glTF has it (the aspect ratio is the viewport's, as in most viewers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GltfCamera {
    /// `yfov` the full vertical angle in radians; `zfar` `None` is infinite.
    Perspective { yfov: f32, znear: f32, zfar: Option<f32> },
    /// Half-extents of the view.
    Orthographic { xmag: f32, ymag: f32, znear: f32, zfar: f32 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GltfLightKind {
    /// Lux.
    Directional,
    /// Candela; `range` `None` is unlimited.
    Point { range: Option<f32> },
    /// Candela; cone half-angles in radians.
    Spot { range: Option<f32>, inner_cone: f32, outer_cone: f32 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GltfLight {
    pub kind: GltfLightKind,
    /// Linear RGB.
    pub color: Vec3,
    pub intensity: f32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct GltfNode {
    /// The node's name, else `nodes[i]`.
    pub name: String,
    /// Its index in the file's `nodes`.
    pub index: usize,
    /// Index into the model's node list (always earlier than this node).
    pub parent: Option<usize>,
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
    pub mesh: Option<usize>,
    pub camera: Option<GltfCamera>,
    pub light: Option<GltfLight>,
    /// Index into the model's skins.
    pub skin: Option<usize>,
    /// The node's own default morph weights (they override its mesh's).
    pub weights: Option<Vec<f32>>,
}

fn transform(at: At, node: &gltf::Node) -> Result<(Vec3, Quat, Vec3), GltfError> {
    let path = format!("nodes[{}]", node.index());
    let (t, r, s) = match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            let m = Mat4::from_cols_array_2d(&matrix);
            if !m.is_finite() {
                return Err(at.err(format!("{path}.matrix"), "expected finite numbers"));
            }
            // A negative determinant comes out as a negative x scale, which the renderer's
            // winding flip handles like any mirrored node.
            let (s, r, t) = m.to_scale_rotation_translation();
            (t, r, s)
        }
        gltf::scene::Transform::Decomposed { translation, rotation, scale } => {
            (Vec3::from(translation), Quat::from_array(rotation), Vec3::from(scale))
        }
    };
    if !t.is_finite() || !r.is_finite() || !s.is_finite() {
        return Err(at.err(path, "expected a finite translation, rotation and scale"));
    }
    let r = if r.length_squared() > 1e-12 { r.normalize() } else { Quat::IDENTITY };
    Ok((t, r, s))
}

fn camera(c: gltf::Camera) -> GltfCamera {
    match c.projection() {
        gltf::camera::Projection::Perspective(p) => {
            GltfCamera::Perspective { yfov: p.yfov(), znear: p.znear(), zfar: p.zfar() }
        }
        gltf::camera::Projection::Orthographic(o) => {
            GltfCamera::Orthographic { xmag: o.xmag(), ymag: o.ymag(), znear: o.znear(), zfar: o.zfar() }
        }
    }
}

fn light(l: gltf::khr_lights_punctual::Light) -> GltfLight {
    use gltf::khr_lights_punctual::Kind;
    let kind = match l.kind() {
        Kind::Directional => GltfLightKind::Directional,
        Kind::Point => GltfLightKind::Point { range: l.range() },
        Kind::Spot { inner_cone_angle, outer_cone_angle } => {
            GltfLightKind::Spot { range: l.range(), inner_cone: inner_cone_angle, outer_cone: outer_cone_angle }
        }
    };
    GltfLight { kind, color: Vec3::from(l.color()), intensity: l.intensity() }
}

/// The light, unless its `type` is not one KHR_lights_punctual defines (the validator's
/// VALUE_NOT_IN_LIST, a warning: a later version's light); then a warning and no light.
fn known_light(
    at: At,
    doc: &gltf::Document,
    l: gltf::khr_lights_punctual::Light,
    warnings: &mut Vec<String>,
) -> Option<GltfLight> {
    let json = doc.as_json().extensions.as_ref()?.khr_lights_punctual.as_ref()?.lights.get(l.index())?;
    if matches!(json.type_, gltf::json::validation::Checked::Invalid) {
        let path = format!("extensions.KHR_lights_punctual.lights[{}].type", l.index());
        let warning = at.warning(&path, "is not a light type piazza knows; the light is left out", "VALUE_NOT_IN_LIST");
        if !warnings.contains(&warning) {
            warnings.push(warning);
        }
        return None;
    }
    Some(light(l))
}

/// The nodes of the default scene (else `scenes[0]`; with no scenes at all, every node no other
/// node lists as a child), depth first. A node reached twice (a cycle, or two parents) is an
/// error: glTF node trees are disjoint.
pub fn scene_nodes(at: At, doc: &gltf::Document, warnings: &mut Vec<String>) -> Result<Vec<GltfNode>, GltfError> {
    let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; doc.nodes().len()];
            for n in doc.nodes() {
                for c in n.children() {
                    is_child[c.index()] = true;
                }
            }
            let roots: Vec<gltf::Node> = doc.nodes().filter(|n| !is_child[n.index()]).collect();
            if !roots.is_empty() {
                warnings.push(format!("{}: no scenes; drawing every root node", at.0.display()));
            }
            roots
        }
    };
    let mut visited = vec![false; doc.nodes().len()];
    let mut out = Vec::new();
    let mut stack: Vec<(gltf::Node, Option<usize>)> = roots.into_iter().rev().map(|n| (n, None)).collect();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut visited[node.index()], true) {
            return Err(at.err(
                format!("nodes[{}]", node.index()),
                "is reached twice (a cycle, a second parent or listed twice in the scene); node trees must be disjoint",
            ));
        }
        let (translation, rotation, scale) = transform(at, &node)?;
        let me = out.len();
        out.push(GltfNode {
            name: node.name().map_or_else(|| format!("nodes[{}]", node.index()), str::to_string),
            index: node.index(),
            parent,
            translation,
            rotation,
            scale,
            mesh: node.mesh().map(|m| m.index()),
            camera: node.camera().map(camera),
            light: node.light().and_then(|l| known_light(at, doc, l, warnings)),
            skin: node.skin().map(|s| s.index()),
            weights: node.weights().map(<[f32]>::to_vec),
        });
        let children: Vec<gltf::Node> = node.children().collect();
        stack.extend(children.into_iter().rev().map(|c| (c, Some(me))));
    }
    Ok(out)
}
