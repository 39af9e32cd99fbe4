//! A glTF object's animation in a scene: which clips play, how fast, looping or not, and the
//! node tree they drive. Each frame [`GltfAnimator::apply`] samples the clips at the animation
//! time and writes the animated nodes' local transforms into the hierarchy (from their rest
//! pose, so a clip switched off leaves its nodes at rest) and the morph weights of each
//! deformed mesh; the joint matrices are read from the hierarchy after ([`GltfAnimator::joints`]).
//!
//! The animation time is a function of the scene time (`anchor + (scene - anchor_scene) *
//! speed`, frozen while paused), so `render --time T` is reproducible and pausing, scrubbing
//! or changing the speed re-anchors without drift.

use super::sample::sample;
use crate::assets::gltf::{AnimatedProperty, GltfAnimation, MeshDeform};
use crate::assets::{GltfAsset, MeshHandle};
use crate::scene::hierarchy::{Hierarchy, NodeId};
use crate::scene::transform::{is_degenerate_scale, Transform};
use glam::{Mat4, Quat, Vec3};
use std::sync::Arc;

/// Which of a file's clips play.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClipChoice {
    /// Every clip at once (the Sample Viewer's default).
    All,
    None,
    One(usize),
}

impl ClipChoice {
    /// `all`, `none`, a clip index or a clip name; an unknown one is an error listing the clips.
    pub fn parse(text: &str, clips: &[GltfAnimation]) -> Result<ClipChoice, String> {
        match text {
            "all" => return Ok(ClipChoice::All),
            "none" => return Ok(ClipChoice::None),
            _ => {}
        }
        if let Some(i) = clips.iter().position(|c| c.name == text) {
            return Ok(ClipChoice::One(i));
        }
        match text.parse::<usize>() {
            Ok(i) if i < clips.len() => Ok(ClipChoice::One(i)),
            _ => Err(format!("no clip \"{text}\" (expected all, none, {})", clip_list(clips))),
        }
    }

    pub fn plays(self, clip: usize) -> bool {
        match self {
            ClipChoice::All => true,
            ClipChoice::None => false,
            ClipChoice::One(i) => i == clip,
        }
    }
}

/// `0 "Walk", 1 "Run"` or `no clips`.
pub fn clip_list(clips: &[GltfAnimation]) -> String {
    if clips.is_empty() {
        return "no clips: the file has none".into();
    }
    let names: Vec<String> = clips.iter().enumerate().map(|(i, c)| format!("{i} \"{}\"", c.name)).collect();
    format!("an index 0..{} or a name: {}", clips.len() - 1, names.join(", "))
}

/// How an animation plays: clips, speed, looping, and the clock it follows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Playback {
    pub clips: ClipChoice,
    pub speed: f32,
    /// Each clip wraps at its duration; without it each channel holds its last keyframe.
    pub looping: bool,
    paused: bool,
    /// The animation time at scene time `anchor_scene`.
    anchor: f64,
    anchor_scene: f64,
}

impl Default for Playback {
    fn default() -> Self {
        Playback { clips: ClipChoice::All, speed: 1.0, looping: false, paused: false, anchor: 0.0, anchor_scene: 0.0 }
    }
}

impl Playback {
    pub fn new(clips: ClipChoice, speed: f32, looping: bool) -> Playback {
        Playback { clips, speed, looping, ..Playback::default() }
    }

    /// Seconds into the animation at scene time `scene`.
    pub fn time(&self, scene: f64) -> f64 {
        if self.paused {
            self.anchor
        } else {
            self.anchor + (scene - self.anchor_scene) * self.speed as f64
        }
    }

    pub fn paused(&self) -> bool {
        self.paused
    }

    pub fn set_paused(&mut self, paused: bool, scene: f64) {
        self.reanchor(scene);
        self.paused = paused;
    }

    pub fn set_speed(&mut self, speed: f32, scene: f64) {
        self.reanchor(scene);
        self.speed = if speed.is_finite() { speed } else { 1.0 };
    }

    /// Jumps to animation time `time` (the viewer's scrub).
    pub fn seek(&mut self, time: f64, scene: f64) {
        self.anchor = time.max(0.0);
        self.anchor_scene = scene;
    }

    fn reanchor(&mut self, scene: f64) {
        self.anchor = self.time(scene);
        self.anchor_scene = scene;
    }
}

/// A mesh object whose vertices the renderer deforms: it draws `target`, a copy of `source`
/// the deform pass writes each frame.
#[derive(Clone, Debug)]
pub struct DeformedMesh {
    /// The mesh object (and glTF node) in the scene.
    pub node: NodeId,
    /// Its index in the file's `nodes`.
    pub file_node: usize,
    pub source: MeshHandle,
    pub target: MeshHandle,
    pub deform: Arc<MeshDeform>,
    /// Index into the file's skins (the node's), when its mesh is skinned.
    pub skin: Option<usize>,
    /// The node's (else its mesh's) default weights, one per target.
    pub default_weights: Vec<f32>,
    /// The weights at the current time.
    pub weights: Vec<f32>,
}

/// One glTF object's animation state in a scene.
pub struct GltfAnimator {
    /// The scene object the file's nodes hang under.
    pub object: String,
    pub asset: Arc<GltfAsset>,
    /// By file node index: the scene node, for nodes of the default scene.
    pub nodes: Vec<Option<NodeId>>,
    /// By file node index: the rest transform (as the file gives it).
    rest: Vec<Transform>,
    /// File node indices any clip animates (each once).
    animated: Vec<usize>,
    pub playback: Playback,
    pub deformed: Vec<DeformedMesh>,
}

impl GltfAnimator {
    pub fn new(object: String, asset: Arc<GltfAsset>, nodes: Vec<Option<NodeId>>, deformed: Vec<DeformedMesh>) -> Self {
        let mut rest = vec![Transform::IDENTITY; nodes.len()];
        for n in &asset.nodes {
            if let Some(r) = rest.get_mut(n.index) {
                *r = Transform { position: n.translation, rotation: n.rotation, scale: n.scale };
            }
        }
        let mut animated: Vec<usize> = asset
            .animations
            .iter()
            .flat_map(|a| a.channels.iter())
            .filter(|c| c.property != AnimatedProperty::Weights)
            .map(|c| c.node)
            .filter(|&n| nodes.get(n).copied().flatten().is_some())
            .collect();
        animated.sort_unstable();
        animated.dedup();
        GltfAnimator { object, asset, nodes, rest, animated, playback: Playback::default(), deformed }
    }

    pub fn clips(&self) -> &[GltfAnimation] {
        &self.asset.animations
    }

    /// The longest clip that plays (what the viewer's scrub bar spans).
    pub fn duration(&self) -> f32 {
        let clips = self.clips().iter().enumerate();
        clips.filter(|(i, _)| self.playback.clips.plays(*i)).map(|(_, c)| c.duration()).fold(0.0, f32::max)
    }

    /// Poses the nodes and sets the morph weights for scene time `scene`.
    pub fn apply(&mut self, h: &mut Hierarchy, scene: f64) {
        let t = self.playback.time(scene);
        self.pose_at(h, t);
    }

    /// Poses the nodes and weights at animation time `t` (seconds).
    pub fn pose_at(&mut self, h: &mut Hierarchy, t: f64) {
        let mut pose: Vec<(usize, Transform)> = self.animated.iter().map(|&n| (n, self.rest[n])).collect();
        for d in &mut self.deformed {
            d.weights.clone_from(&d.default_weights);
        }
        let mut value = [0.0f32; 4];
        let mut weights = Vec::new();
        for (clip_index, clip) in self.asset.animations.iter().enumerate() {
            if !self.playback.clips.plays(clip_index) {
                continue;
            }
            let duration = clip.duration() as f64;
            let local = if self.playback.looping && duration > 0.0 { t.rem_euclid(duration) } else { t };
            let local = local as f32;
            for c in &clip.channels {
                match c.property {
                    AnimatedProperty::Weights => {
                        weights.resize(c.keyframes.components, 0.0);
                        sample(&c.keyframes, local, false, &mut weights);
                        for d in self.deformed.iter_mut().filter(|d| d.file_node == c.node) {
                            let n = d.weights.len().min(weights.len());
                            d.weights[..n].copy_from_slice(&weights[..n]);
                        }
                    }
                    property => {
                        let Ok(i) = pose.binary_search_by_key(&c.node, |(n, _)| *n) else { continue };
                        let rotation = property == AnimatedProperty::Rotation;
                        sample(&c.keyframes, local, rotation, &mut value);
                        let tr = &mut pose[i].1;
                        match property {
                            AnimatedProperty::Translation => tr.position = Vec3::from_slice(&value[..3]),
                            AnimatedProperty::Rotation => tr.rotation = Quat::from_slice(&value),
                            _ => tr.scale = Vec3::from_slice(&value[..3]),
                        }
                    }
                }
            }
        }
        for (n, mut tr) in pose {
            let Some(node) = self.nodes[n] else { continue };
            if is_degenerate_scale(tr.scale) {
                // A scale keyed to zero hides the node; the hierarchy needs an invertible matrix.
                tr.scale = Vec3::splat(1e-6).copysign(tr.scale);
            }
            if !tr.position.is_finite() || !tr.rotation.is_finite() {
                continue;
            }
            if *h.local(node) != tr {
                let _ = h.set_local(node, tr);
            }
        }
    }

    /// The joint matrices of deformed mesh `d` at the hierarchy's current pose, in the mesh
    /// node's own space: `inverse(mesh world) * joint world * inverse bind`. The vertices come
    /// out in the mesh node's space, so the node's world matrix places them, as for any mesh
    /// (the spec ignores the skinned node's transform: this cancels it). Empty when unskinned.
    pub fn joints(&self, h: &Hierarchy, d: &DeformedMesh) -> Vec<Mat4> {
        let Some(skin) = d.skin.and_then(|s| self.asset.skins.get(s)) else { return Vec::new() };
        let to_mesh = h.world_matrix(d.node).inverse();
        skin.joints
            .iter()
            .zip(&skin.inverse_bind)
            .map(|(&j, ibm)| match self.nodes.get(j).copied().flatten() {
                Some(node) => to_mesh * h.world_matrix(node) * *ibm,
                None => Mat4::IDENTITY,
            })
            .collect()
    }
}
