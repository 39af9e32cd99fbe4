//! glTF animations and skins as CPU data: each channel's keyframes read through piazza's own
//! accessor reader (range-checked) and checked as the spec and the Khronos validator ask
//! (input times finite and strictly increasing, an output count that matches the interpolation,
//! the component count the target path needs), every error naming its JSON path. Sampling them
//! at a time is the scene's (`scene::animation`): this file only reads and checks.

use super::accessor::read_floats;
use super::error::{At, GltfError};
use glam::Mat4;

/// How a sampler interpolates between keyframes (glTF 2.0 3.11.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    Step,
    Linear,
    /// Hermite with an in-tangent, value and out-tangent per keyframe.
    CubicSpline,
}

/// What a channel drives on its node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnimatedProperty {
    Translation,
    /// A unit quaternion, x y z w.
    Rotation,
    Scale,
    /// The node's mesh's morph target weights.
    Weights,
}

impl AnimatedProperty {
    /// The glTF `target.path` name.
    pub fn name(self) -> &'static str {
        match self {
            AnimatedProperty::Translation => "translation",
            AnimatedProperty::Rotation => "rotation",
            AnimatedProperty::Scale => "scale",
            AnimatedProperty::Weights => "weights",
        }
    }
}

/// A channel's keyframes: `times` strictly increasing, `values` `components` floats per
/// keyframe (times three for CUBICSPLINE: in-tangent, value, out-tangent).
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframes {
    pub interpolation: Interpolation,
    pub times: Vec<f32>,
    pub values: Vec<f32>,
    pub components: usize,
}

impl Keyframes {
    /// The first and last keyframe times.
    pub fn range(&self) -> (f32, f32) {
        (self.times.first().copied().unwrap_or(0.0), self.times.last().copied().unwrap_or(0.0))
    }
}

/// One channel: a property of node `node` (its index in the file's `nodes`).
#[derive(Clone, Debug, PartialEq)]
pub struct GltfChannel {
    pub node: usize,
    pub property: AnimatedProperty,
    pub keyframes: Keyframes,
}

/// One clip.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfAnimation {
    /// The animation's name, else `animations[i]`.
    pub name: String,
    pub channels: Vec<GltfChannel>,
}

impl GltfAnimation {
    /// The last keyframe time over every channel (0 for a clip without channels).
    pub fn duration(&self) -> f32 {
        self.channels.iter().map(|c| c.keyframes.range().1).fold(0.0, f32::max)
    }
}

/// A skin: the joints (file node indices) and each one's inverse bind matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfSkin {
    pub name: String,
    pub joints: Vec<usize>,
    /// One per joint (identity where the file gives none).
    pub inverse_bind: Vec<Mat4>,
}

/// The validator's checks on a sampler's input: finite and strictly increasing.
fn check_times(at: At, path: &str, times: &[f32]) -> Result<(), GltfError> {
    if let Some(i) = times.iter().position(|t| !t.is_finite()) {
        return Err(at.err(path, format!("element {i} is not a finite number")).with_code("ACCESSOR_INVALID_FLOAT"));
    }
    if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(at
            .err(
                path,
                format!("times must be strictly increasing: element {} ({}) follows {}", i + 1, times[i + 1], times[i]),
            )
            .with_code("ACCESSOR_ANIMATION_INPUT_NON_INCREASING"));
    }
    if times.is_empty() {
        return Err(at.err(path, "has no keyframes").with_code("ACCESSOR_EMPTY"));
    }
    Ok(())
}

/// Reads every animation. `channel_indices[a]` is the file's index of each channel the lenient
/// pass kept (for messages); `morph_targets(node)` is how many morph targets the node's mesh
/// has (`None`: no mesh), which a `weights` channel's output is counted against.
/// Whether `a` has data to read: a buffer view on a loaded buffer, or sparse values (an
/// accessor with neither is zeros, and a placeholder buffer has no bytes: the validator leaves
/// such data unchecked, and piazza does not play what it cannot read).
pub fn has_data(a: &gltf::Accessor, buffers: &[Vec<u8>]) -> bool {
    match a.view() {
        Some(v) => buffers.get(v.buffer().index()).is_some_and(|b| !b.is_empty()),
        None => a.sparse().is_some(),
    }
}

pub fn animations(
    at: At,
    doc: &gltf::Document,
    buffers: &[Vec<u8>],
    channel_indices: &[Vec<usize>],
    morph_targets: &dyn Fn(usize) -> Option<usize>,
    warnings: &mut Vec<String>,
) -> Result<Vec<GltfAnimation>, GltfError> {
    let mut out = Vec::new();
    for animation in doc.animations() {
        let a = animation.index();
        let mut channels = Vec::new();
        for (k, channel) in animation.channels().enumerate() {
            let file_k = channel_indices.get(a).and_then(|c| c.get(k)).copied().unwrap_or(k);
            let path = format!("animations[{a}].channels[{file_k}]");
            // The crate does not validate channel targets (its `Animation::validate` skips
            // them) and its `node()` unwraps: the index is checked here first.
            let node = doc.as_json().animations[a].channels[k].target.node.value();
            if node >= doc.nodes().len() {
                return Err(at
                    .err(
                        format!("{path}.target.node"),
                        format!("no nodes[{node}] (the file has {})", doc.nodes().len()),
                    )
                    .with_code("UNRESOLVED_REFERENCE"));
            }
            let sampler = channel.sampler();
            let sampler_path = format!("animations[{a}].samplers[{}]", sampler.index());
            let property = match channel.target().property() {
                gltf::animation::Property::Translation => AnimatedProperty::Translation,
                gltf::animation::Property::Rotation => AnimatedProperty::Rotation,
                gltf::animation::Property::Scale => AnimatedProperty::Scale,
                gltf::animation::Property::MorphTargetWeights => AnimatedProperty::Weights,
            };
            let interpolation = match sampler.interpolation() {
                gltf::animation::Interpolation::Step => Interpolation::Step,
                gltf::animation::Interpolation::Linear => Interpolation::Linear,
                gltf::animation::Interpolation::CubicSpline => Interpolation::CubicSpline,
            };
            if !has_data(&sampler.input(), buffers) || !has_data(&sampler.output(), buffers) {
                warnings.push(format!(
                    "{}: {sampler_path}: its accessors have no data to read; {path} not played",
                    at.0.display()
                ));
                continue;
            }
            let input_path = format!("{sampler_path}.input");
            let input = read_floats(at, &input_path, &sampler.input(), buffers)?;
            if input.components != 1 {
                return Err(at.err(input_path, "expected SCALAR times").with_code("INCOMPATIBLE_ACCESSOR_TYPE"));
            }
            check_times(at, &input_path, &input.data)?;
            let output_path = format!("{sampler_path}.output");
            let output = read_floats(at, &output_path, &sampler.output(), buffers)?;
            if let Some(i) = output.data.iter().position(|v| !v.is_finite()) {
                return Err(at
                    .err(output_path, format!("element {} is not a finite number", i / output.components.max(1)))
                    .with_code("ACCESSOR_INVALID_FLOAT"));
            }
            let components = match property {
                AnimatedProperty::Translation | AnimatedProperty::Scale => 3,
                AnimatedProperty::Rotation => 4,
                AnimatedProperty::Weights => match morph_targets(node) {
                    Some(n) if n > 0 => n,
                    _ => {
                        return Err(at.err(
                            format!("{path}.target"),
                            format!("animates the weights of nodes[{node}], whose mesh has no morph targets"),
                        ))
                    }
                },
            };
            let expected_type = if property == AnimatedProperty::Weights { 1 } else { components };
            if output.components != expected_type {
                return Err(at
                    .err(output_path, format!("a {} channel needs {expected_type}-component values", property.name()))
                    .with_code("INCOMPATIBLE_ACCESSOR_TYPE"));
            }
            let per_key = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
            if interpolation == Interpolation::CubicSpline && input.data.len() < 2 {
                return Err(at.err(input_path, "CUBICSPLINE needs at least two keyframes"));
            }
            let expected = input.data.len() * per_key * components;
            if output.data.len() != expected {
                return Err(at
                    .err(
                        output_path,
                        format!(
                            "has {} values; {} keyframes of {components} component{} with {:?} interpolation need {expected}",
                            output.data.len(),
                            input.data.len(),
                            if components == 1 { "" } else { "s" },
                            interpolation
                        ),
                    )
                    .with_code("ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_COUNT"));
            }
            channels.push(GltfChannel {
                node,
                property,
                keyframes: Keyframes { interpolation, times: input.data, values: output.data, components },
            });
        }
        let name = animation.name().map_or_else(|| format!("animations[{a}]"), str::to_string);
        out.push(GltfAnimation { name, channels });
    }
    Ok(out)
}

/// Reads every skin: joints and inverse bind matrices (identity without the accessor).
pub fn skins(at: At, doc: &gltf::Document, buffers: &[Vec<u8>]) -> Result<Vec<GltfSkin>, GltfError> {
    let mut out = Vec::new();
    for skin in doc.skins() {
        let s = skin.index();
        let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
        if joints.is_empty() {
            return Err(at.err(format!("skins[{s}].joints"), "has no joints").with_code("EMPTY_ARRAY"));
        }
        let inverse_bind = match skin.inverse_bind_matrices().filter(|a| has_data(a, buffers)) {
            None => vec![Mat4::IDENTITY; joints.len()],
            Some(accessor) => {
                let path = format!("skins[{s}].inverseBindMatrices");
                let m = read_floats(at, &path, &accessor, buffers)?;
                if m.components != 16 {
                    return Err(at.err(path, "expected MAT4").with_code("INCOMPATIBLE_ACCESSOR_TYPE"));
                }
                if m.count() != joints.len() {
                    return Err(at
                        .err(path, format!("has {} matrices for {} joints", m.count(), joints.len()))
                        .with_code("INVALID_IBM_ACCESSOR_COUNT"));
                }
                if m.data.iter().any(|v| !v.is_finite()) {
                    return Err(at.err(path, "expected finite numbers").with_code("ACCESSOR_INVALID_FLOAT"));
                }
                (0..m.count()).map(|i| Mat4::from_cols_slice(&m.data[i * 16..i * 16 + 16])).collect()
            }
        };
        let name = skin.name().map_or_else(|| format!("skins[{s}]"), str::to_string);
        out.push(GltfSkin { name, joints, inverse_bind });
    }
    Ok(out)
}
