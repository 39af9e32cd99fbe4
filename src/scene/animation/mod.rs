//! glTF animation in the scene: sampling channels at a time (`sample`), playing a file's clips
//! on its nodes (`player`), and morphing and skinning on the CPU (`deform`, the reference for
//! the renderer's deform pass and the source of a deformed mesh's bounds). The clips, skins
//! and morph targets come from the glTF loader (`assets::gltf::animation`, `deform`), checked.
//! `controls` is what the viewer's keys and panel do to them.

pub mod controls;
pub mod deform;
pub mod player;
pub mod sample;

pub use player::{clip_list, ClipChoice, DeformedMesh, GltfAnimator, Playback};

use crate::assets::{Assets, GltfAsset};
use crate::scene::hierarchy::{Hierarchy, NodeId};
use crate::scene::object::{Object, ObjectKind};
use std::sync::Arc;

/// The animator for a glTF just instantiated under scene object `object` (`nodes`: the scene
/// node of each file node). Each mesh object with morph targets or a skin gets its own copy
/// of the mesh to be deformed into, which the object then draws. `None` when the file has no
/// animation, skin or morph target.
pub fn animator(
    asset: &Arc<GltfAsset>,
    object: &str,
    nodes: Vec<Option<NodeId>>,
    objects: &mut [Object],
    assets: &mut Assets,
) -> Option<GltfAnimator> {
    let mut deformed = Vec::new();
    for n in &asset.nodes {
        let (Some(m), Some(node)) = (n.mesh, nodes.get(n.index).copied().flatten()) else { continue };
        let (Some(Some(source)), Some(Some(deform))) = (asset.meshes.get(m), asset.deforms.get(m)) else { continue };
        let skin = n.skin.filter(|_| deform.is_skinned());
        if skin.is_none() && deform.targets.is_empty() {
            continue;
        }
        let Some(o) = objects.get_mut(node.index()) else { continue };
        let ObjectKind::Mesh(mesh) = &mut o.kind else { continue };
        let target = assets.deformed_copy(*source, &o.name, assets.mesh(*source).aabb);
        mesh.mesh = target;
        let targets = deform.targets.len();
        let given = n.weights.as_deref().unwrap_or(&deform.default_weights);
        let default_weights: Vec<f32> = (0..targets).map(|t| given.get(t).copied().unwrap_or(0.0)).collect();
        deformed.push(DeformedMesh {
            node,
            file_node: n.index,
            source: *source,
            target,
            deform: deform.clone(),
            skin,
            weights: default_weights.clone(),
            default_weights,
        });
    }
    if deformed.is_empty() && asset.animations.is_empty() {
        return None;
    }
    Some(GltfAnimator::new(object.to_string(), asset.clone(), nodes, deformed))
}

/// Samples per clip when growing deformed bounds over an animation (besides its keyframes).
const BOUND_SAMPLES: usize = 120;

/// Grows each deformed mesh's bounds (its copy's, in `assets`) to hold it in every pose of
/// every clip: the clips sampled at each keyframe and at [`BOUND_SAMPLES`] even steps, the
/// hierarchy posed for each and left at the rest pose after.
pub fn grow_bounds(animator: &mut GltfAnimator, h: &mut Hierarchy, assets: &mut Assets) {
    if animator.deformed.is_empty() {
        return;
    }
    let saved = animator.playback;
    animator.playback = Playback::new(ClipChoice::All, 1.0, false);
    let mut times: Vec<f32> = vec![0.0];
    for clip in animator.clips() {
        times.extend(clip.channels.iter().flat_map(|c| c.keyframes.times.iter().copied()));
        let d = clip.duration();
        times.extend((0..=BOUND_SAMPLES).map(|i| d * i as f32 / BOUND_SAMPLES as f32));
    }
    times.sort_by(f32::total_cmp);
    times.dedup();
    // Weight ranges per deformed mesh: its defaults and every keyframe value of its channels.
    let ranges: Vec<(Vec<f32>, Vec<f32>)> = animator
        .deformed
        .iter()
        .map(|d| {
            let (mut lo, mut hi) = (d.default_weights.clone(), d.default_weights.clone());
            for c in animator.clips().iter().flat_map(|a| &a.channels) {
                if c.node == d.file_node && c.property == crate::assets::gltf::AnimatedProperty::Weights {
                    for (k, v) in c.keyframes.values.iter().enumerate() {
                        let t = k % c.keyframes.components;
                        if t < lo.len() {
                            lo[t] = lo[t].min(*v);
                            hi[t] = hi[t].max(*v);
                        }
                    }
                }
            }
            (lo, hi)
        })
        .collect();
    let mut poses: Vec<Vec<Vec<glam::Mat4>>> = vec![Vec::new(); animator.deformed.len()];
    for &t in &times {
        animator.pose_at(h, t as f64);
        for (i, d) in animator.deformed.iter().enumerate() {
            if d.skin.is_some() {
                poses[i].push(animator.joints(h, d));
            }
        }
    }
    for (i, d) in animator.deformed.iter().enumerate() {
        let rest = &assets.mesh(d.source).vertices;
        let (lo, hi) = &ranges[i];
        let b = deform::deformed_bounds(rest, &d.deform, lo, hi, &poses[i]);
        let b = if b.is_empty() || !b.min.is_finite() || !b.max.is_finite() { assets.mesh(d.source).aabb } else { b };
        assets.set_mesh_bounds(d.target, b);
    }
    animator.playback = saved;
    animator.pose_at(h, 0.0);
}
