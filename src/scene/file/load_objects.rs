//! Builds the object tree: nodes, names, kinds, materials, behaviours. Walks the file's tree
//! with an explicit stack (hierarchies thousands of levels deep are fine) and rebuilds an
//! object's field path only when it has an error to report.

use super::error::{SceneError, Seg};
use super::parse::Source;
use super::raw::{ProjectionName, RawBehaviour, RawCamera, RawLight, RawObject};
use crate::assets::{Assets, MaterialHandle};
use crate::scene::behaviour::Behaviour;
use crate::scene::camera::*;
use crate::scene::hierarchy::{Hierarchy, NodeId};
use crate::scene::light::*;
use crate::scene::light::{DEFAULT_SHADOW_BIAS, DEFAULT_SHADOW_NORMAL_BIAS};
use crate::scene::object::{MeshObject, Object, ObjectKind};
use crate::scene::transform::Transform;
use crate::scene::variants::{ModelVariants, DEFAULT_VARIANT};
use glam::Vec3;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// Where object `i` sits in the file: its parent object and its index among the siblings.
struct Origin {
    parent: Option<usize>,
    slot: usize,
}

pub struct Built {
    pub hierarchy: Hierarchy,
    pub objects: Vec<Object>,
    pub by_name: HashMap<String, NodeId>,
    /// One per glTF object with animations, skins or morph targets.
    pub animators: Vec<crate::scene::animation::GltfAnimator>,
    /// One per glTF object whose file has KHR_materials_variants variants.
    pub variant_models: Vec<ModelVariants>,
}

pub struct ObjectBuilder<'a> {
    pub src: &'a Source,
    pub assets: &'a mut Assets,
    pub materials: &'a BTreeMap<String, MaterialHandle>,
    origins: Vec<Origin>,
    /// look_at_target behaviours to resolve once every name is known: (object, index, name).
    targets: Vec<(usize, usize, String)>,
}

impl<'a> ObjectBuilder<'a> {
    pub fn new(src: &'a Source, assets: &'a mut Assets, materials: &'a BTreeMap<String, MaterialHandle>) -> Self {
        ObjectBuilder { src, assets, materials, origins: Vec::new(), targets: Vec::new() }
    }

    /// The field path of object `i` followed by `more` keys.
    fn path(&self, i: usize, more: &[&str]) -> Vec<Seg> {
        let mut rev = Vec::new();
        let mut cur = Some(i);
        while let Some(c) = cur {
            let o = &self.origins[c];
            rev.push(Seg::Index(o.slot));
            rev.push(Seg::Key(if o.parent.is_some() { "children" } else { "objects" }.into()));
            cur = o.parent;
        }
        rev.reverse();
        rev.extend(more.iter().map(|k| Seg::Key(k.to_string())));
        rev
    }

    fn error(&self, i: usize, more: &[&str], message: impl Into<String>) -> SceneError {
        self.src.error_at(&self.path(i, more), message)
    }

    fn error_key(&self, i: usize, more: &[&str], message: impl Into<String>) -> SceneError {
        self.src.error_at_key(&self.path(i, more), message)
    }

    pub fn build(mut self, roots: Vec<RawObject>) -> Result<Built, SceneError> {
        let mut out = Built {
            hierarchy: Hierarchy::new(),
            objects: Vec::new(),
            by_name: HashMap::new(),
            animators: Vec::new(),
            variant_models: Vec::new(),
        };
        let mut first_seen: HashMap<String, usize> = HashMap::new();
        let mut stack: Vec<(RawObject, Option<usize>, usize)> =
            roots.into_iter().enumerate().rev().map(|(slot, o)| (o, None, slot)).collect();
        while let Some((mut raw, parent, slot)) = stack.pop() {
            let i = self.origins.len();
            self.origins.push(Origin { parent, slot });
            let children = std::mem::take(&mut raw.children);
            stack.extend(children.into_iter().enumerate().rev().map(|(s, c)| (c, Some(i), s)));
            let name = match &raw.name {
                Some(n) => {
                    if let Some(&first) = first_seen.get(n) {
                        let first_path = super::error::format_path(&self.path(first, &[]));
                        return Err(self.error(
                            i,
                            &["name"],
                            format!("expected a unique name, found \"{n}\" again (first at {first_path})"),
                        ));
                    }
                    first_seen.insert(n.clone(), i);
                    n.clone()
                }
                None => format!("unnamed{i}"),
            };
            let rest = Transform {
                position: raw.position.map_or(Vec3::ZERO, |p| p.0),
                rotation: raw.rotation.map_or(glam::Quat::IDENTITY, |r| r.0),
                scale: raw.scale.map_or(Vec3::ONE, |s| s.0),
            };
            let parent_node = parent.map(|p| out.objects[p].node);
            // Scale was checked non-zero while reading; an error here would be a bug, reported anyway.
            let node = out.hierarchy.add(parent_node, rest).map_err(|e| self.error(i, &["scale"], e.to_string()))?;
            if let Some(target) = raw.look_at {
                if (target.0 - out.hierarchy.position(node)).length_squared() < 1e-12 {
                    let [x, y, z] = target.0.to_array();
                    return Err(self.error(
                        i,
                        &["look_at"],
                        format!("expected a point away from the object's own position, found [{x}, {y}, {z}]"),
                    ));
                }
                out.hierarchy.look_at(node, target.0, Vec3::Y);
            }
            let kind = self.kind(i, &raw)?;
            let behaviours = self.behaviours(i, &raw.behaviours)?;
            if raw.name.is_some() {
                out.by_name.insert(name.clone(), node);
            }
            let rest = *out.hierarchy.local(node);
            out.objects.push(Object { name: name.clone(), node, kind, rest, behaviours });
            if let Some(file) = &raw.gltf {
                self.add_gltf(i, file, node, &name, raw.animation.as_ref(), raw.variant.as_deref(), &mut out)?;
            } else if raw.animation.is_some() {
                return Err(self.error_key(i, &["animation"], "animation needs a gltf on the same object"));
            } else if raw.variant.is_some() {
                return Err(self.error_key(i, &["variant"], "variant needs a gltf on the same object"));
            }
        }
        for (i, b, target) in std::mem::take(&mut self.targets) {
            let mut path = self.path(i, &["behaviours"]);
            path.extend([Seg::Index(b), Seg::Key("look_at_target".into()), Seg::Key("target".into())]);
            let node = match out.by_name.get(&target) {
                Some(&n) if n != out.objects[i].node => n,
                Some(_) => {
                    return Err(self
                        .src
                        .error_at(&path, format!("expected another object's name, found \"{target}\" (itself)")))
                }
                None => {
                    return Err(self
                        .src
                        .error_at(&path, format!("expected the name of an object in this scene, found \"{target}\"")))
                }
            };
            if let Some(Behaviour::LookAtTarget { target, .. }) = out.objects[i].behaviours.get_mut(b) {
                *target = node;
            }
        }
        Ok(out)
    }

    fn kind(&mut self, i: usize, raw: &RawObject) -> Result<ObjectKind, SceneError> {
        let set: Vec<&str> = [
            ("mesh", raw.mesh.is_some()),
            ("gltf", raw.gltf.is_some()),
            ("light", raw.light.is_some()),
            ("camera", raw.camera.is_some()),
        ]
        .iter()
        .filter(|(_, s)| *s)
        .map(|(n, _)| *n)
        .collect();
        if set.len() > 1 {
            return Err(self.error_key(
                i,
                &[set[1]],
                format!("expected at most one of mesh, gltf, light, camera, found {}", set.join(" and ")),
            ));
        }
        if raw.mesh.is_none() {
            for field in ["material", "cast_shadows"] {
                let present = if field == "material" { raw.material.is_some() } else { raw.cast_shadows.is_some() };
                if present {
                    return Err(self.error_key(i, &[field], format!("{field} needs a mesh on the same object")));
                }
            }
        }
        if let Some(mesh) = &raw.mesh {
            let dir = self.src.file.parent().unwrap_or(Path::new("")).to_path_buf();
            let handle = self.assets.load_mesh(mesh, &dir).map_err(|e| self.error(i, &["mesh"], e.to_string()))?;
            let material = match &raw.material {
                None => None,
                Some(name) => Some(*self.materials.get(name).ok_or_else(|| {
                    let names: Vec<&str> = self.materials.keys().map(String::as_str).collect();
                    let expected = if names.is_empty() {
                        "a material named in \"materials\" (there are none)".to_string()
                    } else {
                        format!("one of {}", names.join(", "))
                    };
                    self.error(i, &["material"], format!("expected {expected}, found \"{name}\""))
                })?),
            };
            return Ok(ObjectKind::Mesh(MeshObject {
                mesh: handle,
                material,
                cast_shadows: raw.cast_shadows.unwrap_or(true),
                variant: None,
            }));
        }
        if let Some(l) = &raw.light {
            return self.light(i, l).map(ObjectKind::Light);
        }
        if let Some(c) = &raw.camera {
            return self.camera(i, c).map(ObjectKind::Camera);
        }
        Ok(ObjectKind::Empty)
    }

    /// Loads the glTF `file` (relative to the scene file) and adds its nodes under object `i`,
    /// drawn with its KHR_materials_variants variant `variant` if one is named. They get
    /// origins like file objects so object indices and origins stay in step.
    #[allow(clippy::too_many_arguments)]
    fn add_gltf(
        &mut self,
        i: usize,
        file: &str,
        node: NodeId,
        name: &str,
        animation: Option<&super::raw::RawAnimation>,
        variant: Option<&str>,
        out: &mut Built,
    ) -> Result<(), SceneError> {
        let dir = self.src.file.parent().unwrap_or(Path::new("")).to_path_buf();
        let path = crate::assets::paths::resolve(&dir, file);
        let asset = self.assets.load_gltf(&path).map_err(|e| self.error(i, &["gltf"], e.to_string()))?;
        let mut warnings = Vec::new();
        let first_added = out.objects.len();
        let target = crate::scene::gltf_nodes::Target {
            hierarchy: &mut out.hierarchy,
            objects: &mut out.objects,
            by_name: &mut out.by_name,
            warnings: &mut warnings,
        };
        let made = crate::scene::gltf_nodes::instantiate(&asset, node, name, target);
        self.add_variants(i, &asset, &path, name, variant, first_added, out)?;
        let playback = match animation {
            None => None,
            Some(a) => Some(self.playback(i, a, &asset)?),
        };
        for w in warnings {
            self.assets.warn(w);
        }
        self.origins.extend((0..made.added).map(|slot| Origin { parent: Some(i), slot }));
        if let Some(mut a) = crate::scene::animation::animator(&asset, name, made.nodes, &mut out.objects, self.assets)
        {
            if let Some(p) = playback {
                a.playback = p;
            }
            out.animators.push(a);
        }
        Ok(())
    }

    /// Registers the variants of the glTF just added as `out.objects[first_added..]` (under
    /// object `i`, named `name`), drawn with `variant` if the file names one.
    #[allow(clippy::too_many_arguments)]
    fn add_variants(
        &self,
        i: usize,
        asset: &crate::assets::GltfAsset,
        file: &Path,
        name: &str,
        variant: Option<&str>,
        first_added: usize,
        out: &mut Built,
    ) -> Result<(), SceneError> {
        if asset.variants.is_empty() {
            return match variant {
                Some(_) => Err(self.error(
                    i,
                    &["variant"],
                    format!(
                        "expected a glTF with KHR_materials_variants variants, found {} (it has none)",
                        file.display()
                    ),
                )),
                None => Ok(()),
            };
        }
        let added = &out.objects[first_added..];
        let meshes = added.iter().filter(|o| matches!(o.kind, ObjectKind::Mesh(_))).map(|o| o.node).collect();
        let mut model = ModelVariants {
            object: name.to_string(),
            file: file.to_path_buf(),
            variants: asset.variants.clone(),
            meshes,
            active: None,
        };
        if let Some(v) = variant {
            let chosen = model.parse(v).map_err(|_| {
                let names = model.names().join(", ");
                self.error(i, &["variant"], format!("expected one of {names} (or {DEFAULT_VARIANT}), found \"{v}\""))
            })?;
            model.apply(&mut out.objects, chosen);
        }
        out.variant_models.push(model);
        Ok(())
    }

    /// A glTF object's `animation`: the clip (checked against the file's), speed and looping.
    fn playback(
        &self,
        i: usize,
        a: &super::raw::RawAnimation,
        asset: &crate::assets::GltfAsset,
    ) -> Result<crate::scene::animation::Playback, SceneError> {
        use super::raw::RawClip;
        use crate::scene::animation::{ClipChoice, Playback};
        let clips = &asset.animations;
        let clip = match &a.clip {
            None => ClipChoice::All,
            Some(RawClip::Name(n)) => {
                ClipChoice::parse(n, clips).map_err(|e| self.error(i, &["animation", "clip"], e))?
            }
            Some(RawClip::Index(k)) => {
                ClipChoice::parse(&k.to_string(), clips).map_err(|e| self.error(i, &["animation", "clip"], e))?
            }
        };
        let speed = a.speed.unwrap_or(1.0);
        if !speed.is_finite() {
            return Err(self.error(i, &["animation", "speed"], format!("expected a finite number, found {speed}")));
        }
        Ok(Playback::new(clip, speed, a.looping.unwrap_or(false)))
    }

    fn light(&self, i: usize, l: &RawLight) -> Result<Light, SceneError> {
        let refuse =
            |field: &str, what: &str| self.error_key(i, &["light", field], format!("a {what} light has no {field}"));
        let kind = match l.kind {
            LightType::Directional => {
                for (field, set) in [
                    ("range", l.range.is_some()),
                    ("inner_angle", l.inner_angle.is_some()),
                    ("outer_angle", l.outer_angle.is_some()),
                ] {
                    if set {
                        return Err(refuse(field, "directional"));
                    }
                }
                LightKind::Directional
            }
            LightType::Point => {
                for (field, set) in [("inner_angle", l.inner_angle.is_some()), ("outer_angle", l.outer_angle.is_some())]
                {
                    if set {
                        return Err(refuse(field, "point"));
                    }
                }
                LightKind::Point { range: l.range.map_or(DEFAULT_RANGE, |r| r.0) }
            }
            LightType::Spot => {
                let outer = l.outer_angle.map_or(DEFAULT_OUTER_ANGLE_DEGREES, |a| a.0);
                let inner = l.inner_angle.map_or(DEFAULT_INNER_ANGLE_DEGREES.min(outer), |a| a.0);
                if outer >= 90.0 {
                    return Err(self.error(
                        i,
                        &["light", "outer_angle"],
                        format!("expected a half-angle below 90 degrees, found {outer}"),
                    ));
                }
                if inner > outer {
                    return Err(self.error(
                        i,
                        &["light", "inner_angle"],
                        format!("expected at most outer_angle ({outer}), found {inner}"),
                    ));
                }
                LightKind::Spot {
                    range: l.range.map_or(DEFAULT_RANGE, |r| r.0),
                    inner_angle: inner.to_radians(),
                    outer_angle: outer.to_radians(),
                }
            }
        };
        let soft = match &l.soft {
            None => None,
            // The sun's size is an angle: its penumbra grows by 2 tan(size / 2) per unit of
            // distance, which is unbounded at 180 degrees; real suns are half a degree.
            Some(s) if kind == LightKind::Directional && s.size.0 >= 45.0 => {
                return Err(self.error(
                    i,
                    &["light", "soft", "size"],
                    format!("expected a directional light's angular diameter below 45 degrees, found {}", s.size.0),
                ));
            }
            Some(s) if kind == LightKind::Directional => Some(SoftShadows { size: s.size.0.to_radians() }),
            Some(s) => Some(SoftShadows { size: s.size.0 }),
        };
        Ok(Light {
            kind,
            color: l.color.map_or(Vec3::ONE, |c| c.0),
            intensity: l.intensity.map_or(1.0, |v| v.0),
            shadows: l.shadows.unwrap_or(false),
            shadow_bias: l.shadow_bias.map_or(DEFAULT_SHADOW_BIAS, |v| v.0),
            shadow_normal_bias: l.shadow_normal_bias.map_or(DEFAULT_SHADOW_NORMAL_BIAS, |v| v.0),
            soft,
        })
    }

    fn camera(&self, i: usize, c: &RawCamera) -> Result<Camera, SceneError> {
        let near = c.near.map_or(DEFAULT_NEAR, |v| v.0);
        let far = c.far.map_or(DEFAULT_FAR, |v| v.0);
        if far <= near {
            return Err(self.error(i, &["camera", "far"], format!("expected a number > near ({near}), found {far}")));
        }
        let projection = match c.projection.unwrap_or(ProjectionName::Perspective) {
            ProjectionName::Perspective => {
                if c.height.is_some() {
                    return Err(self.error_key(
                        i,
                        &["camera", "height"],
                        "a perspective camera has no height (use fov)",
                    ));
                }
                let fov = c.fov.map_or(DEFAULT_FOV_DEGREES, |v| v.0);
                if fov >= 180.0 {
                    return Err(self.error(
                        i,
                        &["camera", "fov"],
                        format!("expected a vertical angle below 180 degrees, found {fov}"),
                    ));
                }
                Projection::Perspective { fov_y: fov.to_radians(), near, far }
            }
            ProjectionName::Orthographic => {
                if c.fov.is_some() {
                    return Err(self.error_key(
                        i,
                        &["camera", "fov"],
                        "an orthographic camera has no fov (use height)",
                    ));
                }
                Projection::Orthographic { height: c.height.map_or(DEFAULT_ORTHO_HEIGHT, |v| v.0), near, far }
            }
        };
        Ok(Camera { projection })
    }

    fn behaviours(&mut self, i: usize, raw: &[RawBehaviour]) -> Result<Vec<Behaviour>, SceneError> {
        let mut out = Vec::with_capacity(raw.len());
        for (b, r) in raw.iter().enumerate() {
            let axis = |name: &str, v: Option<super::values::V3>| -> Result<Vec3, SceneError> {
                let a = v.map_or(Vec3::Y, |v| v.0);
                a.try_normalize().ok_or_else(|| {
                    let mut p = self.path(i, &["behaviours"]);
                    p.extend([Seg::Index(b), Seg::Key(name.into()), Seg::Key("axis".into())]);
                    self.src.error_at(&p, "expected a non-zero axis, found [0, 0, 0]")
                })
            };
            out.push(match r {
                RawBehaviour::Spin(s) => {
                    Behaviour::Spin { axis: axis("spin", s.axis)?, speed: s.speed.map_or(30.0, |v| v.0) }
                }
                RawBehaviour::Orbit(o) => Behaviour::Orbit {
                    center: o.center.map_or(Vec3::ZERO, |v| v.0),
                    axis: axis("orbit", o.axis)?,
                    speed: o.speed.map_or(30.0, |v| v.0),
                },
                RawBehaviour::Bob(o) => Behaviour::Bob {
                    axis: axis("bob", o.axis)?,
                    amplitude: o.amplitude.map_or(0.25, |v| v.0),
                    speed: o.speed.map_or(180.0, |v| v.0),
                    phase: o.phase.map_or(0.0, |v| v.0),
                },
                RawBehaviour::LookAtTarget(t) => {
                    self.targets.push((i, b, t.target.clone()));
                    let up = t.up.map_or(Vec3::Y, |v| v.0).try_normalize().unwrap_or(Vec3::Y);
                    Behaviour::LookAtTarget { target: NodeId(0), up }
                }
            });
        }
        Ok(out)
    }
}
