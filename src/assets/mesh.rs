//! CPU-side mesh data: the one vertex layout every pass reads, indices and submeshes.
//!
//! No Vulkan here: meshes are built, loaded and checked anywhere; `render/resources/mesh_pool.rs` moves them to the GPU.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

/// The vertex layout shared by every mesh pipeline (mirrored by the vertex inputs of
/// `glsl/gbuffer.vert`). Tangent `w` is the bitangent's handedness (+1 or -1). `uv1` is the second
/// texture-coordinate set and `color` a linear RGBA vertex colour multiplying the albedo (glTF's
/// TEXCOORD_1 and COLOR_0); meshes without them keep the defaults (zero, opaque white).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    pub tangent: [f32; 4],
    pub uv1: [f32; 2],
    pub color: [f32; 4],
}

impl Default for Vertex {
    /// Everything zero but the colour, which is opaque white (it multiplies the albedo).
    fn default() -> Self {
        Vertex { position: [0.0; 3], normal: [0.0; 3], uv: [0.0; 2], tangent: [0.0; 4], uv1: [0.0; 2], color: [1.0; 4] }
    }
}

const _: () = assert!(std::mem::size_of::<Vertex>() == 72);
const _: () = assert!(std::mem::offset_of!(Vertex, normal) == 12);
const _: () = assert!(std::mem::offset_of!(Vertex, uv) == 24);
const _: () = assert!(std::mem::offset_of!(Vertex, tangent) == 32);
const _: () = assert!(std::mem::offset_of!(Vertex, uv1) == 48);
const _: () = assert!(std::mem::offset_of!(Vertex, color) == 56);

/// A range of the index buffer drawn with one material.
#[derive(Clone, Debug, PartialEq)]
pub struct Submesh {
    pub first_index: u32,
    pub index_count: u32,
    /// Index into the mesh's own material list (from its MTL), if it has one.
    pub material: Option<usize>,
}

/// An axis-aligned bounding box. `min > max` on some axis means empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Aabb {
        points.into_iter().fold(Aabb::EMPTY, |b, p| Aabb { min: b.min.min(p), max: b.max.max(p) })
    }

    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    pub fn half_extent(&self) -> Vec3 {
        (self.max - self.min) * 0.5
    }

    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb { min: self.min.min(other.min), max: self.max.max(other.max) }
    }

    /// The world box of this box under `m`: centre transformed, extent through |M| (Arvo), which
    /// is exact for the transformed box's bounds and cheaper than transforming eight corners.
    pub fn transformed(&self, m: &Mat4) -> Aabb {
        if self.is_empty() {
            return *self;
        }
        let center = m.transform_point3(self.center());
        let e = self.half_extent();
        let abs = |v: glam::Vec4| v.truncate().abs();
        let extent = abs(m.x_axis) * e.x + abs(m.y_axis) * e.y + abs(m.z_axis) * e.z;
        Aabb { min: center - extent, max: center + extent }
    }
}

/// A mesh in CPU memory: vertices, `u32` indices (triangle list), submeshes and bounds.
#[derive(Clone, Debug)]
pub struct MeshData {
    /// Where it came from (`builtin:cube`, a file path), for messages and debug names.
    pub name: String,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub submeshes: Vec<Submesh>,
    /// Object-space bounds of the vertices.
    pub aabb: Aabb,
}

impl MeshData {
    /// A mesh with one submesh covering every index and bounds computed from the vertices.
    pub fn new(name: impl Into<String>, vertices: Vec<Vertex>, indices: Vec<u32>) -> MeshData {
        let aabb = Aabb::from_points(vertices.iter().map(|v| Vec3::from(v.position)));
        let submeshes = vec![Submesh { first_index: 0, index_count: indices.len() as u32, material: None }];
        MeshData { name: name.into(), vertices, indices, submeshes, aabb }
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transformed_box_matches_transformed_corners() {
        let b = Aabb { min: Vec3::new(-1.0, -2.0, -0.5), max: Vec3::new(2.0, 1.0, 0.5) };
        let m = Mat4::from_scale_rotation_translation(
            Vec3::new(2.0, -1.0, 0.5),
            glam::Quat::from_euler(glam::EulerRot::YXZ, 0.7, -0.3, 1.1),
            Vec3::new(3.0, -4.0, 5.0),
        );
        let corners = (0..8).map(|i| {
            let pick = |bit: usize, lo: f32, hi: f32| if i & bit == 0 { lo } else { hi };
            m.transform_point3(Vec3::new(
                pick(1, b.min.x, b.max.x),
                pick(2, b.min.y, b.max.y),
                pick(4, b.min.z, b.max.z),
            ))
        });
        let expected = Aabb::from_points(corners);
        let got = b.transformed(&m);
        assert!((got.min - expected.min).abs().max_element() < 1e-5, "{got:?} vs {expected:?}");
        assert!((got.max - expected.max).abs().max_element() < 1e-5, "{got:?} vs {expected:?}");
    }

    #[test]
    fn empty_box_stays_empty_under_union_identity() {
        let b = Aabb { min: Vec3::ZERO, max: Vec3::ONE };
        assert!(Aabb::EMPTY.is_empty());
        assert_eq!(Aabb::EMPTY.union(&b), b);
        assert!(Aabb::EMPTY.transformed(&Mat4::IDENTITY).is_empty());
    }
}
