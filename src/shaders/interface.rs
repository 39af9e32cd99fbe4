//! What a SPIR-V module asks of its pipeline: the descriptor bindings and the input and output
//! locations it uses, read from its decorations. Hot reload checks an edited shader against the
//! build's version with this, because the pipeline layout and vertex input were made for that
//! one: a shader that compiles but reads a binding the layout lacks would otherwise fail at the
//! next draw (a validation error, or undefined behaviour without the layer).

use std::collections::{BTreeSet, HashMap};

const OP_DECORATE: u32 = 71;
const OP_VARIABLE: u32 = 59;
const DECORATION_LOCATION: u32 = 30;
const DECORATION_BINDING: u32 = 33;
const DECORATION_DESCRIPTOR_SET: u32 = 34;
const STORAGE_INPUT: u32 = 1;
const STORAGE_OUTPUT: u32 = 3;

/// The interface of one shader module.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Interface {
    /// (set, binding) of every descriptor the module declares.
    pub bindings: BTreeSet<(u32, u32)>,
    pub inputs: BTreeSet<u32>,
    pub outputs: BTreeSet<u32>,
}

impl Interface {
    /// Reads `words` (a SPIR-V module); `None` if it is not one.
    pub fn of(words: &[u32]) -> Option<Interface> {
        const MAGIC: u32 = 0x0723_0203;
        if words.len() < 5 || words[0] != MAGIC {
            return None;
        }
        let (mut set, mut binding, mut location) = (HashMap::new(), HashMap::new(), HashMap::new());
        let mut storage = HashMap::new();
        let mut at = 5;
        while at < words.len() {
            let (count, opcode) = ((words[at] >> 16) as usize, words[at] & 0xffff);
            let operands = words.get(at + 1..at + count.max(1))?;
            match (opcode, operands) {
                (OP_DECORATE, [id, DECORATION_DESCRIPTOR_SET, value, ..]) => {
                    set.insert(*id, *value);
                }
                (OP_DECORATE, [id, DECORATION_BINDING, value, ..]) => {
                    binding.insert(*id, *value);
                }
                (OP_DECORATE, [id, DECORATION_LOCATION, value, ..]) => {
                    location.insert(*id, *value);
                }
                (OP_VARIABLE, [_type, id, class, ..]) => {
                    storage.insert(*id, *class);
                }
                _ => {}
            }
            at += count.max(1);
        }
        let mut out = Interface::default();
        for (id, b) in &binding {
            out.bindings.insert((set.get(id).copied().unwrap_or(0), *b));
        }
        for (id, l) in &location {
            match storage.get(id) {
                Some(&STORAGE_INPUT) => out.inputs.insert(*l),
                Some(&STORAGE_OUTPUT) => out.outputs.insert(*l),
                _ => false,
            };
        }
        Some(out)
    }

    /// Why a pipeline made for `built` cannot run `self`, if it cannot: a descriptor or an input
    /// the build's version does not use, or a fragment output beyond its attachments. Dropping
    /// a use is fine; a vertex shader may add outputs (nothing reads them).
    pub fn mismatch(&self, built: &Interface, fragment: bool) -> Option<String> {
        let list = |s: &BTreeSet<u32>| s.iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
        if let Some((set, binding)) = self.bindings.difference(&built.bindings).next() {
            let known: Vec<_> = built.bindings.iter().map(|(s, b)| format!("{s}.{b}")).collect();
            return Some(format!(
                "uses descriptor set {set} binding {binding}, which its pipeline layout was not made for \
                 (the build's version uses {}); a new binding needs a rebuild of piazza",
                if known.is_empty() { "none".to_string() } else { known.join(", ") }
            ));
        }
        if let Some(location) = self.inputs.difference(&built.inputs).next() {
            return Some(format!(
                "reads input location {location}, which nothing provides (the build's version reads {})",
                list(&built.inputs)
            ));
        }
        if fragment {
            if let Some(location) = self.outputs.difference(&built.outputs).next() {
                return Some(format!(
                    "writes output location {location}, which has no attachment (the build's version writes {})",
                    list(&built.outputs)
                ));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders;

    #[test]
    fn the_builds_shaders_read_as_their_glsl_declares() {
        let tonemap = Interface::of(shaders::POST_TONEMAP_FRAG.words).unwrap();
        assert!(tonemap.bindings.contains(&(1, 0)), "tonemap.frag samples the HDR target at set 1 binding 0");
        assert_eq!(tonemap.outputs, BTreeSet::from([0]));
        let gbuffer = Interface::of(shaders::GBUFFER_FRAG.words).unwrap();
        assert_eq!(gbuffer.outputs, BTreeSet::from([0, 1, 2]), "albedo, normal, emissive");
        let fullscreen = Interface::of(shaders::FULLSCREEN_VERT.words).unwrap();
        assert!(fullscreen.inputs.is_empty() && fullscreen.bindings.is_empty());
        assert_eq!(fullscreen.outputs, BTreeSet::from([0]));
        assert_eq!(Interface::of(&[1, 2, 3]), None, "not SPIR-V");
        assert_eq!(Interface::of(&[0x0723_0203, 0, 0, 0, 0, 0x0005_0047]), None, "a truncated instruction");
        for spirv in shaders::ALL {
            assert!(Interface::of(spirv.words).is_some(), "{}", spirv.name);
        }
    }

    #[test]
    fn a_new_binding_or_input_is_a_mismatch_and_a_dropped_one_is_not() {
        let built = Interface {
            bindings: BTreeSet::from([(0, 0), (1, 0)]),
            inputs: BTreeSet::from([0]),
            outputs: BTreeSet::from([0]),
        };
        let mut edited = built.clone();
        edited.bindings.remove(&(1, 0));
        assert_eq!(edited.mismatch(&built, true), None);
        edited.bindings.insert((1, 7));
        let message = edited.mismatch(&built, true).unwrap();
        assert!(message.starts_with("uses descriptor set 1 binding 7,") && message.contains("0.0, 1.0"), "{message}");
        let mut edited = built.clone();
        edited.inputs.insert(3);
        assert!(edited.mismatch(&built, false).unwrap().starts_with("reads input location 3,"));
        let mut edited = built.clone();
        edited.outputs.insert(1);
        assert!(edited.mismatch(&built, true).unwrap().starts_with("writes output location 1,"));
        assert_eq!(edited.mismatch(&built, false), None, "a vertex shader may add outputs");
    }
}
