//! Scene objects: a named node of the hierarchy with what it is (empty, mesh, light, camera).

use super::behaviour::Behaviour;
use super::camera::Camera;
use super::hierarchy::NodeId;
use super::light::Light;
use super::transform::Transform;
use crate::assets::{MaterialHandle, MeshHandle};

#[derive(Clone, Debug, PartialEq)]
pub enum ObjectKind {
    /// A transform only (a group, a pivot).
    Empty,
    Mesh(MeshObject),
    Light(Light),
    Camera(Camera),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshObject {
    pub mesh: MeshHandle,
    /// The scene's material for every submesh; `None` uses each submesh's MTL material, else
    /// the default material.
    pub material: Option<MaterialHandle>,
    pub cast_shadows: bool,
    /// The KHR_materials_variants variant of its glTF that the submeshes are drawn with (an
    /// index into the file's variants; `None`: each primitive's own material). Unused with
    /// `material`.
    pub variant: Option<usize>,
}

#[derive(Clone, Debug)]
pub struct Object {
    /// Unique within the scene (generated as `object<N>` when the file gives none).
    pub name: String,
    pub node: NodeId,
    pub kind: ObjectKind,
    /// The transform the file gave, which behaviours start from at every time.
    pub rest: Transform,
    pub behaviours: Vec<Behaviour>,
}

impl Object {
    /// `empty`, `mesh`, `light` or `camera`, as summaries print it.
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            ObjectKind::Empty => "empty",
            ObjectKind::Mesh(_) => "mesh",
            ObjectKind::Light(_) => "light",
            ObjectKind::Camera(_) => "camera",
        }
    }
}
