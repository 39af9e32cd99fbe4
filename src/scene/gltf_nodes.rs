//! A glTF's node tree as scene objects under a parent object: each node an object named
//! `parent/node`, its mesh drawn with the file's materials, its camera and KHR_lights_punctual
//! light converted to piazza's (the spec's units: candela and lux are piazza's plain intensity,
//! as the glTF Sample Viewer uses them; the range window is the spec's).

use super::camera::{Camera, Projection, DEFAULT_FAR};
use super::hierarchy::{Hierarchy, NodeId};
use super::light::{Light, LightKind, DEFAULT_SHADOW_BIAS, DEFAULT_SHADOW_NORMAL_BIAS};
use super::object::{MeshObject, Object, ObjectKind};
use super::transform::{is_degenerate_scale, Transform};
use crate::assets::gltf::{GltfCamera, GltfLight, GltfLightKind};
use crate::assets::GltfAsset;
use glam::Vec3;
use std::collections::HashMap;

/// Radiance below which an unlimited-range light is cut off (a thousandth of a unit: invisible
/// at any sane exposure), so light culling has a finite sphere to bin.
const UNLIMITED_RANGE_CUTOFF: f32 = 1e-3;

/// The scene light for a glTF light. A light without `range` reaches where its inverse-square
/// radiance drops to [`UNLIMITED_RANGE_CUTOFF`].
pub fn scene_light(l: &GltfLight) -> Light {
    let range = |r: Option<f32>| {
        r.filter(|r| r.is_finite() && *r > 0.0).unwrap_or_else(|| {
            (l.intensity.max(0.0) * l.color.max_element().max(0.0) / UNLIMITED_RANGE_CUTOFF).sqrt().max(1e-3)
        })
    };
    let kind = match l.kind {
        GltfLightKind::Directional => LightKind::Directional,
        GltfLightKind::Point { range: r } => LightKind::Point { range: range(r) },
        GltfLightKind::Spot { range: r, inner_cone, outer_cone } => {
            let outer = outer_cone.clamp(1e-4, std::f32::consts::FRAC_PI_2 - 1e-4);
            LightKind::Spot { range: range(r), inner_angle: inner_cone.max(0.0).min(outer), outer_angle: outer }
        }
    };
    Light {
        kind,
        color: l.color.max(Vec3::ZERO),
        intensity: l.intensity.max(0.0),
        shadows: false,
        shadow_bias: DEFAULT_SHADOW_BIAS,
        shadow_normal_bias: DEFAULT_SHADOW_NORMAL_BIAS,
        soft: None,
    }
}

/// The scene camera for a glTF camera (the aspect ratio follows the viewport; an infinite far
/// plane becomes piazza's default far, or 1000 x near if that is further).
pub fn scene_camera(c: &GltfCamera) -> Camera {
    let projection = match *c {
        GltfCamera::Perspective { yfov, znear, zfar } => {
            let near = znear.max(1e-4);
            let far = zfar.filter(|f| *f > near).unwrap_or(DEFAULT_FAR.max(near * 1000.0));
            Projection::Perspective { fov_y: yfov.clamp(1e-3, 3.1), near, far }
        }
        GltfCamera::Orthographic { ymag, znear, zfar, .. } => {
            let near = znear.max(0.0);
            Projection::Orthographic { height: (2.0 * ymag.abs()).max(1e-4), near, far: zfar.max(near + 1e-3) }
        }
    };
    Camera { projection }
}

/// Where the glTF objects go and the scene's name table.
pub struct Target<'a> {
    pub hierarchy: &'a mut Hierarchy,
    pub objects: &'a mut Vec<Object>,
    pub by_name: &'a mut HashMap<String, NodeId>,
    pub warnings: &'a mut Vec<String>,
}

/// What [`instantiate`] added.
pub struct Instantiated {
    /// Objects added.
    pub added: usize,
    /// By index in the file's `nodes`: the scene node made for it (`None`: not in the scene).
    pub nodes: Vec<Option<NodeId>>,
}

/// Adds `asset`'s nodes as descendants of `parent` (named `parent_name`). A node with a mesh
/// and a camera or light gets the camera or light as a child object (`node/camera`,
/// `node/light`), since a piazza object is one kind; the node's own object (its mesh, if it
/// has one) is at the node it names.
pub fn instantiate(asset: &GltfAsset, parent: NodeId, parent_name: &str, t: Target) -> Instantiated {
    let before = t.objects.len();
    let files = asset.nodes.iter().map(|n| n.index + 1).max().unwrap_or(0);
    let mut by_file: Vec<Option<NodeId>> = vec![None; files];
    let mut nodes: Vec<NodeId> = Vec::with_capacity(asset.nodes.len());
    let mut names: Vec<String> = Vec::with_capacity(asset.nodes.len());
    for n in &asset.nodes {
        let (parent_node, parent_name) = match n.parent {
            Some(p) => (nodes[p], names[p].clone()),
            None => (parent, parent_name.to_string()),
        };
        let mut name = format!("{parent_name}/{}", n.name);
        if t.by_name.contains_key(&name) {
            name = format!("{name}#{}", n.index);
        }
        let mut scale = n.scale;
        if is_degenerate_scale(scale) {
            // glTF hides nodes with a zero scale; piazza's hierarchy needs an invertible matrix.
            scale = Vec3::splat(1e-6).copysign(scale);
            t.warnings.push(format!("{}: nodes[{}]: zero scale drawn as 1e-6", asset.file.display(), n.index));
        }
        let rest = Transform { position: n.translation, rotation: n.rotation, scale };
        let mut kinds: Vec<(&str, ObjectKind)> = Vec::new();
        if let Some(m) = n.mesh.and_then(|m| asset.meshes.get(m).copied().flatten()) {
            kinds.push((
                "mesh",
                ObjectKind::Mesh(MeshObject { mesh: m, material: None, cast_shadows: true, variant: None }),
            ));
        }
        if let Some(c) = &n.camera {
            kinds.push(("camera", ObjectKind::Camera(scene_camera(c))));
        }
        if let Some(l) = &n.light {
            kinds.push(("light", ObjectKind::Light(scene_light(l))));
        }
        let mut kinds = kinds.into_iter();
        let kind = kinds.next().map_or(ObjectKind::Empty, |(_, k)| k);
        // The scale was made invertible above and the parent exists, so adding cannot fail; if
        // it did, the node's subtree hangs off its parent instead.
        let Ok(node) = t.hierarchy.add(Some(parent_node), rest) else {
            nodes.push(parent_node);
            names.push(parent_name);
            continue;
        };
        push(t.objects, t.by_name, name.clone(), node, kind, rest);
        by_file[n.index] = Some(node);
        for (what, kind) in kinds {
            if let Ok(extra) = t.hierarchy.add(Some(node), Transform::IDENTITY) {
                push(t.objects, t.by_name, format!("{name}/{what}"), extra, kind, Transform::IDENTITY);
            }
        }
        nodes.push(node);
        names.push(name);
    }
    Instantiated { added: t.objects.len() - before, nodes: by_file }
}

fn push(
    objects: &mut Vec<Object>,
    by_name: &mut HashMap<String, NodeId>,
    name: String,
    node: NodeId,
    kind: ObjectKind,
    rest: Transform,
) {
    by_name.insert(name.clone(), node);
    objects.push(Object { name, node, kind, rest, behaviours: Vec::new() });
}
