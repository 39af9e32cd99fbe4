//! A lenient first pass over the JSON, before the `gltf` crate's typed deserialisation: the
//! crate's serde types are stricter than the spec (and the Khronos validator) in a few places,
//! and would refuse valid files for them. Each rewrite keeps the meaning of the file:
//!
//! - an integer written with a fraction of zero (`"count": 1.0`) is that integer (JSON has one
//!   number type; the validator accepts it);
//! - `extras` are dropped: piazza reads none, and the crate wants an object where the spec allows
//!   any JSON value;
//! - a scene without `nodes` has none (the property is optional);
//! - an animation channel the crate cannot type is dropped, its JSON path kept for a warning: a
//!   target without `node` (KHR_animation_pointer's), or a `path` other than the four glTF
//!   defines (an extension's); the kept channels' original indices are kept too, so errors
//!   about them name the file's own index.

use serde_json::Value;

/// What the pass removed that the loader still reports.
#[derive(Default)]
pub struct Dropped {
    /// JSON paths of the channels dropped (`animations[0].channels[2]`), with why.
    pub channels: Vec<(String, &'static str)>,
    /// Per animation, the file's index of each channel kept, in order.
    pub channel_indices: Vec<Vec<usize>>,
}

/// The channel target paths the `gltf` crate types.
const TYPED_PATHS: &[&str] = &["translation", "rotation", "scale", "weights"];

/// Drops the channels of `animations` the crate cannot type (see the module comment).
fn untyped_channels(animations: &mut [Value], dropped: &mut Dropped) {
    for (a, animation) in animations.iter_mut().enumerate() {
        let mut kept = Vec::new();
        if let Some(Value::Array(channels)) = animation.get_mut("channels") {
            let mut index = 0;
            channels.retain(|c| {
                let target = c.get("target");
                let why = match (target.and_then(|t| t.get("node")), target.and_then(|t| t.get("path"))) {
                    (_, Some(Value::String(p))) if !TYPED_PATHS.contains(&p.as_str()) => {
                        Some("targets a path piazza does not animate (an extension's)")
                    }
                    (None, Some(_)) => Some("has no target node (KHR_animation_pointer); not played"),
                    _ => None,
                };
                if let Some(why) = why {
                    dropped.channels.push((format!("animations[{a}].channels[{index}]"), why));
                } else {
                    kept.push(index);
                }
                index += 1;
                why.is_none()
            });
        }
        dropped.channel_indices.push(kept);
    }
}

/// Rewrites `root` (the parsed JSON) in place.
pub fn normalise(root: &mut Value) -> Dropped {
    integers_and_extras(root);
    let mut dropped = Dropped::default();
    let Some(object) = root.as_object_mut() else { return dropped };
    if let Some(Value::Array(animations)) = object.get_mut("animations") {
        untyped_channels(animations, &mut dropped);
    }
    if let Some(Value::Array(scenes)) = object.get_mut("scenes") {
        for scene in scenes.iter_mut().filter_map(Value::as_object_mut) {
            scene.entry("nodes").or_insert_with(|| Value::Array(Vec::new()));
        }
    }
    dropped
}

/// Integral floats to integers and `extras` removed, at every depth (iteratively: the JSON
/// parser's depth limit bounds the nesting, but a stack is no cost).
fn integers_and_extras(root: &mut Value) {
    let mut stack = vec![root];
    while let Some(v) = stack.pop() {
        match v {
            Value::Number(n) => {
                if let Some(f) = n.as_f64().filter(|_| n.is_f64()) {
                    let whole = f.fract() == 0.0 && f.abs() < 9.0e15;
                    if whole && f >= 0.0 {
                        *v = Value::from(f as u64);
                    } else if whole {
                        *v = Value::from(f as i64);
                    }
                }
            }
            Value::Array(a) => stack.extend(a.iter_mut()),
            Value::Object(o) => {
                o.remove("extras");
                stack.extend(o.values_mut());
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn integral_floats_become_integers_and_extras_go() {
        let mut v = json!({
            "accessors": [{"count": 1.0, "min": [-2.0, 0.5], "extras": 42}],
            "scenes": [{"name": "s"}],
            "nodes": [{"skin": 0, "mesh": 0}],
            "extras": "any value",
        });
        let d = normalise(&mut v);
        assert!(d.channels.is_empty());
        assert_eq!(
            v,
            json!({"accessors": [{"count": 1, "min": [-2, 0.5]}], "scenes": [{"name": "s", "nodes": []}], "nodes": [{"skin": 0, "mesh": 0}]})
        );
    }

    #[test]
    fn channels_the_crate_cannot_type_are_dropped_and_the_rest_keep_their_file_index() {
        let mut v = json!({"animations": [{"samplers": [], "channels": [
            {"sampler": 0, "target": {"path": "pointer", "extensions": {}}},
            {"sampler": 0, "target": {"node": 0, "path": "rotation"}},
            {"sampler": 0, "target": {"path": "translation"}},
            {"sampler": 0, "target": {"node": 1, "path": "scale"}},
        ]}]});
        let d = normalise(&mut v);
        let paths: Vec<&str> = d.channels.iter().map(|(p, _)| p.as_str()).collect();
        assert_eq!(paths, ["animations[0].channels[0]", "animations[0].channels[2]"]);
        assert_eq!(d.channel_indices, [vec![1, 3]]);
        assert_eq!(v["animations"][0]["channels"].as_array().unwrap().len(), 2);
    }
}
