//! A loaded scene: the hierarchy, its objects and the scene-wide sections, with the views the
//! renderer needs (draws, lights, cameras with world matrices) and fixed-step time.

use super::animation::{ClipChoice, GltfAnimator};
use super::behaviour::apply_behaviours;
use super::camera::{Camera, Projection};
use super::clock::{time_at, STEP};
use super::environment::{Environment, PostEffect, Settings, Tonemap};
use super::hierarchy::{Hierarchy, NodeId};
use super::light::Light;
use super::object::{Object, ObjectKind};
use super::script::SceneScript;
use crate::assets::{Aabb, Assets, MaterialHandle, MeshHandle, TextureHandle};
use glam::{Mat4, Vec3};
use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

/// One submesh to draw: where, with which mesh range and material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Draw {
    pub node: NodeId,
    /// World from object.
    pub world: Mat4,
    pub mesh: MeshHandle,
    pub submesh: usize,
    pub first_index: u32,
    pub index_count: u32,
    /// Resolved: the object's material, else the submesh's MTL material, else the default.
    pub material: MaterialHandle,
    /// The world matrix mirrors (negative determinant): front faces wind clockwise.
    pub flips_winding: bool,
    pub cast_shadows: bool,
}

/// One deformed mesh object's inputs for a frame ([`Scene::deforms`]).
#[derive(Clone, Debug)]
pub struct DeformDraw<'a> {
    /// The copy the object draws, which the deform pass writes.
    pub target: MeshHandle,
    /// The rest mesh it is deformed from.
    pub source: MeshHandle,
    pub deform: &'a std::sync::Arc<crate::assets::gltf::MeshDeform>,
    pub weights: &'a [f32],
    pub joints: Vec<Mat4>,
}

/// A light with where it is and where it points (its local -Z) in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightInstance {
    pub node: NodeId,
    pub light: Light,
    pub position: Vec3,
    pub direction: Vec3,
}

/// A camera with its world matrix (world from camera; the view matrix is its inverse).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraInstance {
    pub node: Option<NodeId>,
    pub camera: Camera,
    pub world: Mat4,
}

impl CameraInstance {
    pub fn view(&self) -> Mat4 {
        self.world.inverse()
    }

    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.camera.projection_matrix(aspect) * self.view()
    }
}

/// The smallest radius a framing camera is placed for: a scene whose meshes are all one point
/// is framed as a sphere this size (a micrometre; f32 still resolves it around the origin).
pub const MIN_FRAMING_RADIUS: f32 = 1e-6;

pub struct Scene {
    pub name: String,
    /// The scene file, as it was given to `load`.
    pub file: PathBuf,
    pub(crate) hierarchy: Hierarchy,
    /// Indexed by node: objects and nodes are created together.
    pub(crate) objects: Vec<Object>,
    pub(crate) by_name: HashMap<String, NodeId>,
    /// The glTF objects' animations (clips, skins, morph targets), applied before behaviours.
    pub(crate) animators: Vec<GltfAnimator>,
    /// The glTF objects whose files have KHR_materials_variants variants (`variants.rs`).
    pub(crate) variant_models: Vec<super::variants::ModelVariants>,
    /// Bumped by every variant change (`Scene::variant_revision`).
    pub(crate) variant_revision: u64,
    pub environment: Environment,
    /// The loaded skybox cube map (or its fallback), when the environment names one.
    pub skybox: Option<TextureHandle>,
    /// The decoded `environment.map`, when the environment names one.
    pub environment_map: Option<std::sync::Arc<crate::assets::environment::EnvironmentImage>>,
    pub tonemap: Tonemap,
    pub post: Vec<PostEffect>,
    pub settings: Settings,
    /// The scene's named materials.
    pub materials: BTreeMap<String, MaterialHandle>,
    pub script_name: Option<String>,
    pub(crate) script: Option<Box<dyn SceneScript>>,
    pub(crate) active_camera: Option<NodeId>,
    pub(crate) steps: u64,
    pub(crate) started: bool,
    /// Things worth telling the user that did not stop the load.
    pub warnings: Vec<String>,
}

impl Scene {
    pub fn hierarchy(&self) -> &Hierarchy {
        &self.hierarchy
    }

    pub fn hierarchy_mut(&mut self) -> &mut Hierarchy {
        &mut self.hierarchy
    }

    /// Every object in file order (parents before children).
    pub fn objects(&self) -> impl Iterator<Item = &Object> {
        self.objects.iter()
    }

    pub fn object(&self, node: NodeId) -> &Object {
        &self.objects[node.index()]
    }

    /// The object at `node`, to edit (the viewer's workbench panel).
    pub fn object_mut(&mut self, node: NodeId) -> &mut Object {
        &mut self.objects[node.index()]
    }

    pub fn find(&self, name: &str) -> Option<NodeId> {
        self.by_name.get(name).copied()
    }

    pub fn world_matrix(&self, node: NodeId) -> Mat4 {
        self.hierarchy.world_matrix(node)
    }

    /// Every submesh of every mesh object, with resolved materials (an object's own, else the
    /// submesh's under the object's variant, else the submesh's own, else the default).
    pub fn draws(&self, assets: &Assets) -> Vec<Draw> {
        let mut out = Vec::new();
        for o in &self.objects {
            let ObjectKind::Mesh(m) = &o.kind else { continue };
            let world = self.hierarchy.world_matrix(o.node);
            let flips = world.determinant() < 0.0;
            for (i, s) in assets.mesh(m.mesh).submeshes.iter().enumerate() {
                let material = m
                    .material
                    .or_else(|| assets.submesh_material_in(m.mesh, i, m.variant))
                    .unwrap_or(assets.default_material());
                out.push(Draw {
                    node: o.node,
                    world,
                    mesh: m.mesh,
                    submesh: i,
                    first_index: s.first_index,
                    index_count: s.index_count,
                    material,
                    flips_winding: flips,
                    cast_shadows: m.cast_shadows,
                });
            }
        }
        out
    }

    pub fn lights(&self) -> impl Iterator<Item = LightInstance> + '_ {
        self.objects.iter().filter_map(|o| match o.kind {
            ObjectKind::Light(light) => Some(LightInstance {
                node: o.node,
                light,
                position: self.hierarchy.position(o.node),
                direction: self.hierarchy.forward(o.node),
            }),
            _ => None,
        })
    }

    pub fn cameras(&self) -> impl Iterator<Item = CameraInstance> + '_ {
        self.objects.iter().filter_map(|o| match o.kind {
            ObjectKind::Camera(camera) => {
                Some(CameraInstance { node: Some(o.node), camera, world: self.hierarchy.world_matrix(o.node) })
            }
            _ => None,
        })
    }

    /// The camera node in use: the first in the file unless [`Scene::set_active_camera`] chose.
    pub fn active_camera_node(&self) -> Option<NodeId> {
        self.active_camera
    }

    /// Picks the camera object called `name` (`--camera NAME`).
    pub fn set_active_camera(&mut self, name: &str) -> Result<(), String> {
        let cameras: Vec<&str> =
            self.objects.iter().filter(|o| matches!(o.kind, ObjectKind::Camera(_))).map(|o| o.name.as_str()).collect();
        match self.find(name) {
            Some(n) if matches!(self.objects[n.index()].kind, ObjectKind::Camera(_)) => {
                self.active_camera = Some(n);
                Ok(())
            }
            _ => Err(format!("{}: no camera named \"{name}\" (cameras: {})", self.file.display(), cameras.join(", "))),
        }
    }

    /// The active camera, or, in a scene without one, a camera that frames every mesh.
    pub fn camera(&self, assets: &Assets) -> CameraInstance {
        match self.active_camera {
            Some(n) => match self.objects[n.index()].kind {
                ObjectKind::Camera(camera) => CameraInstance { node: Some(n), camera, world: self.world_matrix(n) },
                _ => self.framing_camera(assets),
            },
            None => self.framing_camera(assets),
        }
    }

    /// World bounds of every mesh object.
    pub fn bounds(&self, assets: &Assets) -> Aabb {
        self.objects.iter().fold(Aabb::EMPTY, |b, o| match &o.kind {
            ObjectKind::Mesh(m) => {
                b.union(&assets.mesh(self.rest_mesh(m.mesh)).aabb.transformed(&self.world_matrix(o.node)))
            }
            _ => b,
        })
    }

    /// The centre and radius of the sphere around every mesh: a unit sphere at the origin for a
    /// scene with no mesh, or whose bounds are not finite (a vertex at 1e38 scaled up), so
    /// what is placed from it is always finite. A point-sized scene gets a radius of
    /// [`MIN_FRAMING_RADIUS`].
    pub fn bounding_sphere(&self, assets: &Assets) -> (Vec3, f32) {
        let b = self.bounds(assets);
        let (center, radius) = (b.center(), b.half_extent().length());
        if b.is_empty() || !center.is_finite() || !radius.is_finite() {
            (Vec3::ZERO, 1.0)
        } else {
            (center, radius.max(MIN_FRAMING_RADIUS))
        }
    }

    /// A 60-degree camera in front of and above the scene's bounds, looking at their centre,
    /// far enough back that the bounding sphere fits the vertical field of view. Its near and
    /// far planes are in proportion to the sphere (near at half the gap to it, far just past
    /// its back), so a model a tenth of a millimetre across and a terrain of a hundred
    /// kilometres both open framed.
    pub fn framing_camera(&self, assets: &Assets) -> CameraInstance {
        let (center, radius) = self.bounding_sphere(assets);
        let fov_y = 60f32.to_radians();
        let distance = radius / (fov_y * 0.5).sin();
        let eye = center + Vec3::new(0.0, 0.35, 1.0).normalize() * distance;
        let world = Mat4::look_at_rh(eye, center, Vec3::Y).inverse();
        let near = (distance - radius).max(radius * 0.01) * 0.5;
        let projection = Projection::Perspective { fov_y, near, far: distance + radius * 2.0 };
        CameraInstance { node: None, camera: Camera { projection }, world }
    }

    /// Seconds since the scene started (fixed steps from 0).
    pub fn time(&self) -> f64 {
        time_at(self.steps)
    }

    /// Advances one fixed step: the script's update, then behaviours at the new time.
    pub fn step(&mut self) {
        if !self.started {
            self.started = true;
            if let Some(mut s) = self.script.take() {
                s.start(self);
                self.script = Some(s);
            }
        }
        self.steps += 1;
        if let Some(mut s) = self.script.take() {
            s.update(self, STEP);
            self.script = Some(s);
        }
        self.apply_behaviours();
    }

    /// Steps until `seconds` (to the nearest step); never goes back.
    pub fn advance_to(&mut self, seconds: f64) {
        let target = super::clock::steps_for(seconds);
        while self.steps < target {
            self.step();
        }
    }

    /// Every glTF object's animation (the viewer's controls, `check`).
    pub fn animators(&self) -> &[GltfAnimator] {
        &self.animators
    }

    pub fn animators_mut(&mut self) -> &mut [GltfAnimator] {
        &mut self.animators
    }

    /// Plays `choice` (`all`, `none`, a clip name or index) on every glTF object: the
    /// `--animation` option. A name or index no animated glTF has is an error listing theirs.
    pub fn choose_clips(&mut self, choice: &str) -> Result<(), String> {
        let mut errors = Vec::new();
        let mut chosen = 0;
        for a in &mut self.animators {
            match ClipChoice::parse(choice, a.clips()) {
                Ok(c) => {
                    a.playback.clips = c;
                    chosen += 1;
                }
                Err(e) => errors.push(format!("{}: {e}", a.object)),
            }
        }
        if chosen == 0 && !errors.is_empty() {
            return Err(errors.join("; "));
        }
        self.apply_behaviours();
        Ok(())
    }

    /// Loops (or stops looping) every glTF object's clips, and poses them again.
    pub fn set_animation_looping(&mut self, looping: bool) {
        for a in &mut self.animators {
            a.playback.looping = looping;
        }
        self.apply_behaviours();
    }

    /// Sets every glTF object's animation to time `t` seconds (the viewer's scrub; a paused
    /// animation stays there) and poses it.
    pub fn seek_animation(&mut self, t: f64) {
        let now = self.time();
        for a in &mut self.animators {
            a.playback.seek(t, now);
        }
        self.apply_behaviours();
    }

    /// The mesh whose rest shape a mesh object draws: a deformed copy's source, else itself
    /// (framing uses the rest pose's bounds, as the glTF Sample Viewer does).
    pub fn rest_mesh(&self, mesh: MeshHandle) -> MeshHandle {
        let deformed = self.animators.iter().flat_map(|a| &a.deformed);
        deformed.clone().find(|d| d.target == mesh).map_or(mesh, |d| d.source)
    }

    /// `node`'s world matrix in the rest pose: the objects' rest transforms (as the file gave
    /// them, before any animation or behaviour) multiplied down from the root.
    pub fn rest_world(&self, node: NodeId) -> Mat4 {
        let mut m = Mat4::IDENTITY;
        let mut cur = Some(node);
        while let Some(n) = cur {
            m = self.objects[n.index()].rest.matrix() * m;
            cur = self.hierarchy.parent(n);
        }
        m
    }

    /// Per deformed mesh object, what the renderer's deform pass needs this frame: its mesh
    /// copy, the rest mesh, the deform data, the morph weights and the joint matrices (in the
    /// mesh node's space; empty when not skinned).
    pub fn deforms(&self) -> Vec<DeformDraw<'_>> {
        let mut out = Vec::new();
        for a in &self.animators {
            for d in &a.deformed {
                out.push(DeformDraw {
                    target: d.target,
                    source: d.source,
                    deform: &d.deform,
                    weights: &d.weights,
                    joints: a.joints(&self.hierarchy, d),
                });
            }
        }
        out
    }

    pub(crate) fn apply_behaviours(&mut self) {
        let t = self.time();
        for a in &mut self.animators {
            a.apply(&mut self.hierarchy, t);
        }
        let driven: Vec<_> = self
            .objects
            .iter()
            .filter(|o| !o.behaviours.is_empty())
            .map(|o| (o.node, o.rest, o.behaviours.clone()))
            .collect();
        if !driven.is_empty() {
            let t = self.time();
            apply_behaviours(&mut self.hierarchy, &driven, t);
        }
    }
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("name", &self.name)
            .field("file", &self.file)
            .field("objects", &self.objects.len())
            .field("script", &self.script_name)
            .field("time", &self.time())
            .finish_non_exhaustive()
    }
}
