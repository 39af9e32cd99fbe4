//! The Khronos validator's semantic rules that decide what piazza reads, on the typed JSON and
//! over every object (as the validator does, used or not): the asset version and node loops
//! are refusals, values piazza clamps (cameras, spot cones, emissive strength) and scenes that
//! list a child node are warnings naming the JSON path and the validator's code.

use super::error::{At, GltfError};
use gltf::json::Root;

/// `"2.0"`-style version strings as (major, minor); `None` when it is not one.
fn version(s: &str) -> Option<(u32, u32)> {
    let (major, minor) = s.split_once('.')?;
    let digits = |p: &str| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit());
    (digits(major) && digits(minor)).then(|| Some((major.parse().ok()?, minor.parse().ok()?))).flatten()
}

/// Faults that make piazza misread the file: a version other than 2.x (or one it cannot read),
/// a minVersion above 2.0, a node that is its own ancestor.
pub fn refusals(at: At, json: &Root) -> Result<(), GltfError> {
    let v = &json.asset.version;
    match version(v) {
        None => {
            return Err(at
                .err("asset.version", format!("\"{v}\" is not a version of the form major.minor"))
                .with_code("PATTERN_MISMATCH"))
        }
        Some((major, _)) if major != 2 => {
            return Err(at
                .err("asset.version", format!("is {v}; piazza reads glTF 2"))
                .with_code("UNKNOWN_ASSET_MAJOR_VERSION"))
        }
        Some(_) => {}
    }
    // Spec 3.2: an implementation that does not support the minVersion must not load the asset.
    if let Some(min) = &json.asset.min_version {
        let m = version(min);
        if m.is_none_or(|m| m > (2, 0)) {
            let err = at.err("asset.minVersion", format!("is {min}; piazza reads glTF 2.0"));
            return Err(if m > version(v) { err.with_code("ASSET_MIN_VERSION_GREATER_THAN_VERSION") } else { err });
        }
    }
    node_loops(at, json)
}

/// Every node must be reachable from a node no other lists as a child; one that is not is on
/// a loop of `children` (or below one).
fn node_loops(at: At, json: &Root) -> Result<(), GltfError> {
    let n = json.nodes.len();
    let children = |i: usize| json.nodes[i].children.iter().flatten().map(|c| c.value()).filter(move |&c| c < n);
    let mut is_child = vec![false; n];
    for i in 0..n {
        for c in children(i) {
            is_child[c] = true;
        }
    }
    let mut reached = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| !is_child[i]).collect();
    while let Some(i) = stack.pop() {
        if !std::mem::replace(&mut reached[i], true) {
            stack.extend(children(i));
        }
    }
    match reached.iter().position(|r| !r) {
        Some(i) => {
            Err(at.err(format!("nodes[{i}]"), "is its own ancestor (a loop of children)").with_code("NODE_LOOP"))
        }
        None => Ok(()),
    }
}

/// Values the validator flags that piazza reads clamped, and scenes that list a child node.
pub fn warnings(at: At, json: &Root, warnings: &mut Vec<String>) {
    for (i, c) in json.cameras.iter().enumerate() {
        if let Some(o) = &c.orthographic {
            if o.xmag == 0.0 || o.ymag == 0.0 {
                let w = at.warning(
                    &format!("cameras[{i}].orthographic"),
                    "xmag or ymag is 0; drawn with a tiny nonzero size",
                    "CAMERA_XMAG_YMAG_ZERO",
                );
                warnings.push(w);
            }
            if o.zfar <= o.znear {
                let w = at.warning(
                    &format!("cameras[{i}].orthographic"),
                    "zfar is not above znear; drawn with far just past near",
                    "CAMERA_ZFAR_LEQUAL_ZNEAR",
                );
                warnings.push(w);
            }
        }
        if let Some(p) = &c.perspective {
            if p.zfar.is_some_and(|f| f <= p.znear) {
                let w = at.warning(
                    &format!("cameras[{i}].perspective"),
                    "zfar is not above znear; drawn with the default far plane",
                    "CAMERA_ZFAR_LEQUAL_ZNEAR",
                );
                warnings.push(w);
            }
        }
    }
    if let Some(lights) = json.extensions.as_ref().and_then(|e| e.khr_lights_punctual.as_ref()) {
        for (i, l) in lights.lights.iter().enumerate() {
            let Some(s) = &l.spot else { continue };
            let (inner, outer) = (s.inner_cone_angle, s.outer_cone_angle);
            if !(inner >= 0.0 && inner < outer && outer <= std::f32::consts::FRAC_PI_2) {
                warnings.push(at.warning(
                    &format!("extensions.KHR_lights_punctual.lights[{i}].spot"),
                    format_args!("cone angles {inner} and {outer} are not 0 <= inner < outer <= pi/2; clamped"),
                    "KHR_LIGHTS_PUNCTUAL_LIGHT_SPOT_ANGLES",
                ));
            }
        }
    }
    for (i, m) in json.materials.iter().enumerate() {
        let strength = m.extensions.as_ref().and_then(|e| e.emissive_strength.as_ref()).map(|s| s.emissive_strength.0);
        if let Some(s) = strength.filter(|s| *s < 0.0 || s.is_nan()) {
            warnings.push(at.warning(
                &format!("materials[{i}].extensions.KHR_materials_emissive_strength.emissiveStrength"),
                format_args!("is {s}, below 0; no emission"),
                "VALUE_NOT_IN_RANGE",
            ));
        }
    }
    let n = json.nodes.len();
    let mut parent = vec![None; n];
    for (i, node) in json.nodes.iter().enumerate() {
        for c in node.children.iter().flatten().filter(|c| c.value() < n) {
            parent[c.value()] = Some(i);
        }
    }
    for (s, scene) in json.scenes.iter().enumerate() {
        for (k, n) in scene.nodes.iter().enumerate() {
            if let Some(p) = parent.get(n.value()).copied().flatten() {
                warnings.push(at.warning(
                    &format!("scenes[{s}].nodes[{k}]"),
                    format_args!("nodes[{}] is a child of nodes[{p}]; drawn as a root", n.value()),
                    "SCENE_NON_ROOT_NODE",
                ));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_are_major_dot_minor() {
        assert_eq!(version("2.0"), Some((2, 0)));
        assert_eq!(version("2.10"), Some((2, 10)));
        assert_eq!(version("1.0.1-dev"), None);
        assert_eq!(version("2."), None);
    }
}
