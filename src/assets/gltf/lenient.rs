//! A lenient first pass over the JSON, before the `gltf` crate's typed deserialisation: the
//! crate's serde types are stricter than the spec (and the Khronos validator) in a few places,
//! and would refuse valid files for them. Each rewrite keeps the meaning of the file:
//!
//! - an integer written with a fraction of zero (`"count": 1.0`) is that integer (JSON has one
//!   number type; the validator accepts it);
//! - `extras` are dropped: piazza reads none, and the crate wants an object where the spec allows
//!   any JSON value;
//! - a scene without `nodes` has none (the property is optional);
//! - animations and skins are dropped, after counting them for the warning that piazza does not
//!   play them: they change nothing piazza draws, and the crate's types refuse valid ones (an
//!   animation channel target without `node`, which KHR_animation_pointer uses).

use serde_json::{Map, Value};

/// What the pass removed that the loader still reports.
#[derive(Default)]
pub struct Dropped {
    pub animations: usize,
    pub skins: usize,
}

/// Rewrites `root` (the parsed JSON) in place.
pub fn normalise(root: &mut Value) -> Dropped {
    integers_and_extras(root);
    let mut dropped = Dropped::default();
    let Some(object) = root.as_object_mut() else { return dropped };
    let count = |object: &mut Map<String, Value>, key: &str| match object.remove(key) {
        Some(Value::Array(a)) => a.len(),
        Some(_) => 1,
        None => 0,
    };
    dropped.animations = count(object, "animations");
    dropped.skins = count(object, "skins");
    if let Some(Value::Array(nodes)) = object.get_mut("nodes") {
        for node in nodes.iter_mut().filter_map(Value::as_object_mut) {
            node.remove("skin");
        }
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
    fn integral_floats_become_integers_and_extras_and_animations_go() {
        let mut v = json!({
            "accessors": [{"count": 1.0, "min": [-2.0, 0.5], "extras": 42}],
            "scenes": [{"name": "s"}],
            "animations": [{}, {}],
            "nodes": [{"skin": 0, "mesh": 0}],
            "extras": "any value",
        });
        let d = normalise(&mut v);
        assert_eq!((d.animations, d.skins), (2, 0));
        assert_eq!(
            v,
            json!({"accessors": [{"count": 1, "min": [-2, 0.5]}], "scenes": [{"name": "s", "nodes": []}], "nodes": [{"mesh": 0}]})
        );
    }
}
