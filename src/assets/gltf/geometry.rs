//! Vertex post-processing the spec asks for: flat normals where a primitive has none, MikkTSpace
//! tangents where it has none and a normal map needs them, and welding the de-indexed triangles
//! both produce back into shared vertices.

use crate::assets::Vertex;
use glam::Vec3;
use std::collections::HashMap;

/// One vertex per triangle corner (the triangles' own copies), so per-face values can be set.
pub fn deindex(vertices: &[Vertex], indices: &[u32]) -> Vec<Vertex> {
    indices.iter().map(|&i| vertices[i as usize]).collect()
}

/// Sets each triangle's corners to its face normal (spec 3.7.2.1: "client implementations
/// must calculate flat normals"); degenerate triangles get +Y rather than NaN.
pub fn flat_normals(corners: &mut [Vertex]) {
    for tri in corners.chunks_exact_mut(3) {
        let p = |i: usize| Vec3::from(tri[i].position);
        let n = (p(1) - p(0)).cross(p(2) - p(0)).try_normalize().unwrap_or(Vec3::Y);
        for v in tri.iter_mut() {
            v.normal = n.into();
        }
    }
}

struct Corners<'a> {
    corners: &'a mut [Vertex],
    /// Which UV set the normal map reads.
    uv1: bool,
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.corners.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.corners[face * 3 + vert].position
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.corners[face * 3 + vert].normal
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        let v = &self.corners[face * 3 + vert];
        if self.uv1 {
            v.uv1
        } else {
            v.uv
        }
    }
    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        self.corners[face * 3 + vert].tangent = tangent;
    }
}

/// MikkTSpace tangents (what the spec and the glTF sample models expect) on de-indexed corners.
/// Returns false when the algorithm gave up (it then leaves zero tangents: no normal mapping).
///
/// MikkTSpace's bitangent runs along increasing v; glTF's UV origin is top-left, so increasing v
/// is down the image while a normal map's +Y (and piazza's `cross(N, T) * w`) points up it: the
/// sign is negated, as three.js does for glTF (`computeMikkTSpaceTangents(.., negateSign)`).
pub fn mikktspace_tangents(corners: &mut [Vertex], uv1: bool) -> bool {
    let ok = bevy_mikktspace::generate_tangents(&mut Corners { corners, uv1 });
    for v in corners.iter_mut() {
        v.tangent[3] = -v.tangent[3];
    }
    ok
}

/// Merges bit-identical corners back into shared vertices.
pub fn weld(corners: Vec<Vertex>) -> (Vec<Vertex>, Vec<u32>) {
    let mut seen: HashMap<[u32; 18], u32> = HashMap::with_capacity(corners.len());
    let mut vertices = Vec::with_capacity(corners.len() / 2);
    let mut indices = Vec::with_capacity(corners.len());
    for v in corners {
        let key: [u32; 18] = bytemuck::cast(v);
        let i = *seen.entry(key).or_insert_with(|| {
            vertices.push(v);
            (vertices.len() - 1) as u32
        });
        indices.push(i);
    }
    (vertices, indices)
}

/// [`weld`] for a primitive whose vertices carry more than the [`Vertex`] (skin influences,
/// morph deltas): corners merge only when they also came from the same source vertex
/// (`sources[i]` is corner i's), and each welded vertex's source comes back beside it.
pub fn weld_sources(corners: Vec<Vertex>, sources: &[u32]) -> (Vec<Vertex>, Vec<u32>, Vec<u32>) {
    let mut seen: HashMap<([u32; 18], u32), u32> = HashMap::with_capacity(corners.len());
    let mut vertices = Vec::with_capacity(corners.len() / 2);
    let mut out_sources = Vec::with_capacity(corners.len() / 2);
    let mut indices = Vec::with_capacity(corners.len());
    for (v, &src) in corners.into_iter().zip(sources) {
        let key: [u32; 18] = bytemuck::cast(v);
        let i = *seen.entry((key, src)).or_insert_with(|| {
            vertices.push(v);
            out_sources.push(src);
            (vertices.len() - 1) as u32
        });
        indices.push(i);
    }
    (vertices, indices, out_sources)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(p: [f32; 3], uv: [f32; 2]) -> Vertex {
        Vertex { position: p, normal: [0.0, 0.0, 1.0], uv, ..Vertex::default() }
    }

    #[test]
    fn flat_normal_follows_counter_clockwise_winding() {
        let mut c = vec![v([0.0, 0.0, 0.0], [0.0; 2]), v([1.0, 0.0, 0.0], [0.0; 2]), v([0.0, 1.0, 0.0], [0.0; 2])];
        flat_normals(&mut c);
        assert!(c.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
    }

    #[test]
    fn mikktspace_tangent_points_along_increasing_u() {
        // A quad in XY facing +Z with u along +X and v along -Y (glTF's top-left UV origin).
        let quad = [
            v([0.0, 0.0, 0.0], [0.0, 1.0]),
            v([1.0, 0.0, 0.0], [1.0, 1.0]),
            v([1.0, 1.0, 0.0], [1.0, 0.0]),
            v([0.0, 1.0, 0.0], [0.0, 0.0]),
        ];
        let mut c = deindex(&quad, &[0, 1, 2, 0, 2, 3]);
        assert!(mikktspace_tangents(&mut c, false));
        for t in &c {
            assert!((Vec3::from_slice(&t.tangent[..3]) - Vec3::X).length() < 1e-4, "{:?}", t.tangent);
        }
        // The bitangent cross(N, T) * w must point up the image (decreasing v), here +Y, as a
        // green-up normal map and piazza's built-in meshes have it.
        let b = Vec3::Z.cross(Vec3::X) * c[0].tangent[3];
        assert!((b - Vec3::Y).length() < 1e-4, "{b}");
        let (verts, idx) = weld(c);
        assert_eq!((verts.len(), idx.len()), (4, 6));
    }
}
