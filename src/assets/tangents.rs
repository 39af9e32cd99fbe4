//! Per-vertex normals and tangents for loaded meshes.
//!
//! Tangents follow Lengyel ("Computing Tangent Space Basis Vectors for an Arbitrary Mesh", 2001):
//! accumulate each triangle's UV-space s and t directions on its vertices, then Gram-Schmidt the
//! sum against the normal. One pass over triangles and one over vertices, no hashing: it costs a
//! few percent of parsing the OBJ (benches/tangents.rs), where MikkTSpace costs several times it.
//!
//! Convention (shared with `builtin.rs`): the tangent points along +u; `w = +1` when
//! `cross(normal, tangent)` points towards *decreasing* v, i.e. texture "up" with the UV origin
//! top-left; the shader's bitangent is `cross(N, T) * w`.

use super::mesh::Vertex;
use glam::{Vec2, Vec3};
use std::collections::HashMap;

/// Fills in `tangent` for every vertex from positions, normals and UVs. Vertices whose
/// triangles have no usable UV gradient (no UVs, or degenerate ones) get an arbitrary unit
/// tangent perpendicular to the normal with `w = 1`.
pub fn generate_tangents(vertices: &mut [Vertex], indices: &[u32]) {
    let mut tan_u = vec![Vec3::ZERO; vertices.len()];
    let mut tan_v = vec![Vec3::ZERO; vertices.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        if a >= vertices.len() || b >= vertices.len() || c >= vertices.len() {
            continue;
        }
        let p = |i: usize| Vec3::from(vertices[i].position);
        let t = |i: usize| Vec2::from(vertices[i].uv);
        let (e1, e2) = (p(b) - p(a), p(c) - p(a));
        let (d1, d2) = (t(b) - t(a), t(c) - t(a));
        let det = d1.x * d2.y - d2.x * d1.y;
        if det.abs() < 1e-12 || !det.is_finite() {
            continue;
        }
        let r = 1.0 / det;
        // Not normalised: larger triangles weigh more, as in Lengyel's accumulation.
        let sdir = (e1 * d2.y - e2 * d1.y) * r;
        let tdir = (e2 * d1.x - e1 * d2.x) * r;
        for i in [a, b, c] {
            tan_u[i] += sdir;
            tan_v[i] += tdir;
        }
    }
    for (i, v) in vertices.iter_mut().enumerate() {
        let n = Vec3::from(v.normal);
        let t = tan_u[i] - n * n.dot(tan_u[i]);
        let t = match t.try_normalize() {
            Some(t) => t,
            None => {
                v.tangent = n.any_orthonormal_vector().extend(1.0).into();
                continue;
            }
        };
        // tan_v runs along +v, texture "down": the frame is w = +1 when cross(N, T) opposes it.
        let w = if n.cross(t).dot(tan_v[i]) > 0.0 { -1.0 } else { 1.0 };
        v.tangent = t.extend(w).into();
    }
}

/// Replaces every vertex normal with the area-weighted average of the faces around its position,
/// so a model without normals looks smooth even across UV seams (vertices split by UV but sharing
/// a position get the same normal). A vertex whose faces have no area gets +Y.
pub fn generate_normals(vertices: &mut [Vertex], indices: &[u32]) {
    let key = |v: &Vertex| v.position.map(f32::to_bits);
    let mut slot_of: HashMap<[u32; 3], usize> = HashMap::with_capacity(vertices.len());
    let slots: Vec<usize> = vertices
        .iter()
        .map(|v| {
            let next = slot_of.len();
            *slot_of.entry(key(v)).or_insert(next)
        })
        .collect();
    let mut sums = vec![Vec3::ZERO; slot_of.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        if a >= vertices.len() || b >= vertices.len() || c >= vertices.len() {
            continue;
        }
        let p = |i: usize| Vec3::from(vertices[i].position);
        // The cross product's length is twice the area: that is the weight.
        let face = (p(b) - p(a)).cross(p(c) - p(a));
        for i in [a, b, c] {
            sums[slots[i]] += face;
        }
    }
    for (v, &slot) in vertices.iter_mut().zip(&slots) {
        v.normal = sums[slot].try_normalize().unwrap_or(Vec3::Y).into();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(uv: [[f32; 2]; 4]) -> (Vec<Vertex>, Vec<u32>) {
        // A unit quad in XZ facing +Y, corners (-x,-z), (+x,-z), (+x,+z), (-x,+z).
        let pos = [[-0.5, 0.0, -0.5], [0.5, 0.0, -0.5], [0.5, 0.0, 0.5], [-0.5, 0.0, 0.5]];
        let vertices = (0..4)
            .map(|i| Vertex { position: pos[i], normal: [0.0, 1.0, 0.0], uv: uv[i], ..Vertex::default() })
            .collect();
        (vertices, vec![0, 2, 1, 0, 3, 2])
    }

    #[test]
    fn plane_with_top_left_uvs_gets_the_builtin_frame() {
        let (mut v, i) = quad([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        generate_tangents(&mut v, &i);
        for vert in &v {
            assert_eq!(vert.tangent, [1.0, 0.0, 0.0, 1.0]);
        }
    }

    #[test]
    fn mirrored_u_flips_tangent_and_keeps_handedness_right() {
        let (mut v, i) = quad([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 1.0]]);
        generate_tangents(&mut v, &i);
        for vert in &v {
            assert_eq!(vert.tangent, [-1.0, 0.0, 0.0, -1.0], "mirrored in u: tangent -X, left-handed");
        }
        let (mut v, i) = quad([[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]);
        generate_tangents(&mut v, &i);
        for vert in &v {
            assert_eq!(vert.tangent, [1.0, 0.0, 0.0, -1.0], "mirrored in v: same tangent, flipped w");
        }
    }

    #[test]
    fn missing_uvs_give_a_unit_perpendicular_tangent() {
        let (mut v, i) = quad([[0.0, 0.0]; 4]);
        generate_tangents(&mut v, &i);
        for vert in &v {
            let t = Vec3::from_slice(&vert.tangent[..3]);
            assert!((t.length() - 1.0).abs() < 1e-6 && t.dot(Vec3::Y).abs() < 1e-6);
            assert_eq!(vert.tangent[3], 1.0);
        }
    }

    #[test]
    fn generated_normals_follow_counter_clockwise_winding_and_skip_bad_indices() {
        let (mut v, _) = quad([[0.0, 0.0]; 4]);
        for vert in &mut v {
            vert.normal = [0.0; 3];
        }
        generate_normals(&mut v, &[0, 2, 1, 0, 3, 2, 0, 1, 99]);
        assert!(v.iter().all(|vert| vert.normal == [0.0, 1.0, 0.0]), "{v:?}");
    }
}
