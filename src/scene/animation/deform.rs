//! Morphing and skinning on the CPU: the reference the GPU deform pass (glsl/deform.comp) is
//! tested against, term for term, and the bounds a deformed mesh is culled with.
//!
//! Morph targets first (`p + sum w_t * dp_t`, likewise normals and tangents), then linear blend
//! skinning: `p' = sum w_i * J_i * p`; normals through the blend of the joints' normal matrices
//! (`transpose(inverse(J_i))`), tangents through the blend of the joints, as the glTF Sample
//! Viewer does; both renormalised.

use crate::assets::gltf::MeshDeform;
use crate::assets::{Aabb, Vertex};
use glam::{Mat3, Mat4, Vec3};

/// The normal matrix of each joint matrix (upper 3x3 of the inverse transpose).
pub fn normal_matrices(joints: &[Mat4]) -> Vec<Mat3> {
    joints.iter().map(|j| Mat3::from_mat4(*j).inverse().transpose()).collect()
}

/// `rest` morphed by `weights` and skinned by `joints` (empty: not skinned).
pub fn deform_vertices(rest: &[Vertex], deform: &MeshDeform, weights: &[f32], joints: &[Mat4]) -> Vec<Vertex> {
    let normals = normal_matrices(joints);
    rest.iter()
        .enumerate()
        .map(|(i, v)| {
            let (mut p, mut n, mut t) =
                (Vec3::from(v.position), Vec3::from(v.normal), Vec3::from_slice(&v.tangent[..3]));
            for (target, &w) in deform.targets.iter().zip(weights) {
                if w != 0.0 {
                    p += w * Vec3::from(target.positions[i]);
                    n += w * Vec3::from(target.normals[i]);
                    t += w * Vec3::from(target.tangents[i]);
                }
            }
            if let Some(inf) = deform.influences.as_ref().filter(|_| !joints.is_empty()) {
                let inf = &inf[i];
                let mut skin = Mat4::ZERO;
                let mut normal = Mat3::ZERO;
                for (&j, &w) in inf.joints.iter().zip(&inf.weights) {
                    if w > 0.0 {
                        let j = (j as usize).min(joints.len() - 1);
                        skin += joints[j] * w;
                        normal += normals[j] * w;
                    }
                }
                p = skin.transform_point3(p);
                n = normal * n;
                t = skin.transform_vector3(t);
            }
            let mut out = *v;
            out.position = p.into();
            out.normal = n.normalize_or_zero().into();
            let t = t.normalize_or_zero();
            out.tangent = [t.x, t.y, t.z, v.tangent[3]];
            out
        })
        .collect()
}

/// Per-vertex boxes of the morphed positions: each target's weight may range over
/// `[lo[t], hi[t]]` (from its default and every keyframe value).
fn morph_boxes(rest: &[Vertex], deform: &MeshDeform, lo: &[f32], hi: &[f32]) -> Vec<Aabb> {
    rest.iter()
        .enumerate()
        .map(|(i, v)| {
            let p = Vec3::from(v.position);
            let (mut min, mut max) = (p, p);
            for (t, target) in deform.targets.iter().enumerate() {
                let d = Vec3::from(target.positions[i]);
                let (a, b) = (d * lo.get(t).copied().unwrap_or(0.0), d * hi.get(t).copied().unwrap_or(0.0));
                min += a.min(b);
                max += a.max(b);
            }
            Aabb { min, max }
        })
        .collect()
}

/// Bounds that hold the mesh in every pose: the morphed boxes with weights in `[lo, hi]`, and
/// when skinned, each joint's share of them carried by that joint's matrix in each pose of
/// `poses` (a skinned vertex lies in the convex hull of its joints' images, its weights being
/// non-negative and summing to 1).
pub fn deformed_bounds(rest: &[Vertex], deform: &MeshDeform, lo: &[f32], hi: &[f32], poses: &[Vec<Mat4>]) -> Aabb {
    let boxes = morph_boxes(rest, deform, lo, hi);
    let Some(influences) = deform.influences.as_ref().filter(|_| !poses.is_empty()) else {
        return boxes.iter().fold(Aabb::EMPTY, |a, b| a.union(b));
    };
    let joints = poses.iter().map(Vec::len).max().unwrap_or(0);
    let mut per_joint = vec![Aabb::EMPTY; joints];
    for (b, inf) in boxes.iter().zip(influences) {
        for (&j, &w) in inf.joints.iter().zip(&inf.weights) {
            if w > 0.0 {
                if let Some(slot) = per_joint.get_mut(j as usize) {
                    *slot = slot.union(b);
                }
            }
        }
    }
    let mut out = Aabb::EMPTY;
    for pose in poses {
        for (b, m) in per_joint.iter().zip(pose) {
            if !b.is_empty() {
                out = out.union(&b.transformed(m));
            }
        }
    }
    out
}
