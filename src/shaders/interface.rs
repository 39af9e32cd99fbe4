//! What a SPIR-V module asks of its pipeline, read by reflection (`spirq`): its descriptors (type
//! and block size), its push-constant block's size, its input and output locations, and the
//! layout (size and member offsets) of every struct inside a block. Two uses: hot reload checks
//! an edited shader against the build's version (the pipeline layout and vertex input were made
//! for that one, so a shader that compiles but reads a binding the layout lacks, or a larger
//! push-constant block, would fail at the next draw); and the Rust mirrors of the shared structs
//! (`render::gpu_types::LAYOUTS`) are checked against the compiled shaders, not against numbers
//! typed by hand.

use ash::vk;
use spirq::prelude::*;
use spirq::ty::{DescriptorType, Type};
use std::collections::{BTreeMap, BTreeSet};

/// One descriptor a module declares.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Descriptor {
    pub kind: vk::DescriptorType,
    /// The size of a uniform block, or of the fixed part of a storage block (without its
    /// runtime array); `None` for images and samplers.
    pub block_bytes: Option<usize>,
}

/// The explicit layout of a struct inside a block.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct StructLayout {
    /// The array stride where the struct is an array element, else its size (last member's
    /// offset plus its size).
    pub size: usize,
    /// (member name, byte offset), in declaration order.
    pub members: Vec<(String, usize)>,
}

/// The interface of one shader module.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Interface {
    /// (set, binding) of every descriptor the module declares.
    pub bindings: BTreeMap<(u32, u32), Descriptor>,
    /// The push-constant block's size, if there is one.
    pub push_constant_bytes: Option<usize>,
    pub inputs: BTreeSet<u32>,
    pub outputs: BTreeSet<u32>,
    /// Every named struct with an explicit layout reachable from a block, by its GLSL name
    /// (names survive only in modules compiled with debug info: the build's optimised SPIR-V
    /// has none, so the layout test compiles its own copy).
    pub structs: BTreeMap<String, StructLayout>,
}

fn descriptor_kind(ty: &DescriptorType) -> vk::DescriptorType {
    use vk::DescriptorType as V;
    match ty {
        DescriptorType::Sampler() => V::SAMPLER,
        DescriptorType::CombinedImageSampler() => V::COMBINED_IMAGE_SAMPLER,
        DescriptorType::SampledImage() => V::SAMPLED_IMAGE,
        DescriptorType::StorageImage(_) => V::STORAGE_IMAGE,
        DescriptorType::UniformTexelBuffer() => V::UNIFORM_TEXEL_BUFFER,
        DescriptorType::StorageTexelBuffer(_) => V::STORAGE_TEXEL_BUFFER,
        DescriptorType::UniformBuffer() => V::UNIFORM_BUFFER,
        DescriptorType::StorageBuffer(_) => V::STORAGE_BUFFER,
        DescriptorType::InputAttachment(_) => V::INPUT_ATTACHMENT,
        DescriptorType::AccelStruct() => V::ACCELERATION_STRUCTURE_KHR,
    }
}

/// Records every named struct inside `ty`; `stride` is the enclosing array's, if any.
fn collect_structs(ty: &Type, stride: Option<usize>, out: &mut BTreeMap<String, StructLayout>) {
    match ty {
        Type::Struct(s) => {
            let members = s
                .members
                .iter()
                .filter_map(|m| Some((m.name.clone().unwrap_or_default(), m.offset?)))
                .collect::<Vec<_>>();
            if let (Some(name), false) = (s.name(), members.is_empty()) {
                let size = stride.or_else(|| ty.nbyte()).or_else(|| ty.min_nbyte()).unwrap_or(0);
                out.insert(name.to_string(), StructLayout { size, members });
            }
            for m in &s.members {
                collect_structs(&m.ty, None, out);
            }
        }
        Type::Array(a) => collect_structs(&a.element_ty, a.stride, out),
        _ => {}
    }
}

impl Interface {
    /// Reflects `words` (a SPIR-V module); `None` if it is not one spirq can read.
    pub fn of(words: &[u32]) -> Option<Interface> {
        const MAGIC: u32 = 0x0723_0203;
        // spirq indexes past the end of a header this short; the header is checked here.
        if words.len() < 5 || words[0] != MAGIC {
            return None;
        }
        let entry_points = ReflectConfig::new()
            .spv(words)
            .ref_all_rscs(true)
            .combine_img_samplers(true)
            .gen_unique_names(false)
            .reflect()
            .ok()?;
        let mut out = Interface::default();
        for entry in entry_points {
            for var in entry.vars {
                match var {
                    Variable::Input { location, .. } => {
                        out.inputs.insert(location.loc());
                    }
                    Variable::Output { location, .. } => {
                        out.outputs.insert(location.loc());
                    }
                    Variable::Descriptor { desc_bind, desc_ty, ty, .. } => {
                        let kind = descriptor_kind(&desc_ty);
                        let is_buffer =
                            matches!(kind, vk::DescriptorType::UNIFORM_BUFFER | vk::DescriptorType::STORAGE_BUFFER);
                        let block_bytes = is_buffer.then(|| ty.nbyte().or_else(|| ty.min_nbyte())).flatten();
                        collect_structs(&ty, None, &mut out.structs);
                        out.bindings.insert((desc_bind.set(), desc_bind.bind()), Descriptor { kind, block_bytes });
                    }
                    Variable::PushConstant { ty, .. } => {
                        out.push_constant_bytes = ty.nbyte().or_else(|| ty.min_nbyte());
                        collect_structs(&ty, None, &mut out.structs);
                    }
                    _ => {}
                }
            }
        }
        Some(out)
    }

    /// Why a pipeline made for `built` cannot run `self`, if it cannot: a descriptor the build's
    /// version does not use, or one of another type or block size, a push-constant block of
    /// another size, an input nothing provides, or a fragment output beyond its attachments.
    /// Dropping a use is fine; a vertex shader may add outputs (nothing reads them).
    pub fn mismatch(&self, built: &Interface, fragment: bool) -> Option<String> {
        let list = |s: &BTreeSet<u32>| s.iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
        for (&(set, binding), descriptor) in &self.bindings {
            let Some(was) = built.bindings.get(&(set, binding)) else {
                let known: Vec<_> = built.bindings.keys().map(|(s, b)| format!("{s}.{b}")).collect();
                return Some(format!(
                    "uses descriptor set {set} binding {binding}, which its pipeline layout was not made for \
                     (the build's version uses {}); a new binding needs a rebuild of piazza",
                    if known.is_empty() { "none".to_string() } else { known.join(", ") }
                ));
            };
            if descriptor.kind != was.kind {
                return Some(format!(
                    "declares set {set} binding {binding} as {:?}, but its pipeline layout has {:?} there",
                    descriptor.kind, was.kind
                ));
            }
            if descriptor.block_bytes != was.block_bytes {
                return Some(format!(
                    "changes the size of the block at set {set} binding {binding} ({} bytes, the build's {}): \
                     the buffer behind it is filled by Rust for the build's layout",
                    descriptor.block_bytes.unwrap_or(0),
                    was.block_bytes.unwrap_or(0)
                ));
            }
        }
        if self.push_constant_bytes.is_some() && self.push_constant_bytes != built.push_constant_bytes {
            return Some(format!(
                "has a {}-byte push-constant block; its pipeline layout was made for {} bytes",
                self.push_constant_bytes.unwrap_or(0),
                built.push_constant_bytes.unwrap_or(0)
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
        let hdr = tonemap.bindings.get(&(1, 0)).expect("tonemap.frag samples the HDR target at set 1 binding 0");
        assert_eq!(hdr.kind, vk::DescriptorType::COMBINED_IMAGE_SAMPLER);
        let frame = tonemap.bindings.get(&(0, 0)).expect("the frame uniforms");
        assert_eq!(frame.kind, vk::DescriptorType::UNIFORM_BUFFER);
        assert_eq!(frame.block_bytes, Some(std::mem::size_of::<crate::render::gpu_types::FrameUniforms>()));
        assert_eq!(tonemap.outputs, BTreeSet::from([0]));
        let gbuffer = Interface::of(shaders::GBUFFER_FRAG.words).unwrap();
        assert_eq!(gbuffer.outputs, BTreeSet::from([0, 1, 2, 3]), "albedo, normal, emissive, velocity");
        let vertex = Interface::of(shaders::GBUFFER_VERT.words).unwrap();
        assert_eq!(vertex.push_constant_bytes, Some(std::mem::size_of::<crate::render::gpu_types::DrawPush>()));
        let fullscreen = Interface::of(shaders::FULLSCREEN_VERT.words).unwrap();
        assert!(fullscreen.inputs.is_empty() && fullscreen.bindings.is_empty());
        assert_eq!(fullscreen.outputs, BTreeSet::from([0]));
        assert_eq!(Interface::of(&[1, 2, 3]), None, "not SPIR-V");
        for spirv in shaders::ALL {
            assert!(Interface::of(spirv.words).is_some(), "{}", spirv.name);
        }
    }

    #[test]
    fn a_new_or_changed_binding_or_push_block_or_input_is_a_mismatch_and_a_dropped_one_is_not() {
        let ubo = |bytes| Descriptor { kind: vk::DescriptorType::UNIFORM_BUFFER, block_bytes: Some(bytes) };
        let built = Interface {
            bindings: BTreeMap::from([((0, 0), ubo(64)), ((1, 0), ubo(16))]),
            push_constant_bytes: Some(16),
            inputs: BTreeSet::from([0]),
            outputs: BTreeSet::from([0]),
            structs: BTreeMap::new(),
        };
        let mut edited = built.clone();
        edited.bindings.remove(&(1, 0));
        assert_eq!(edited.mismatch(&built, true), None);
        edited.bindings.insert((1, 7), ubo(16));
        let message = edited.mismatch(&built, true).unwrap();
        assert!(message.starts_with("uses descriptor set 1 binding 7,") && message.contains("0.0, 1.0"), "{message}");
        let mut edited = built.clone();
        edited.bindings.insert((0, 0), ubo(80));
        assert!(edited.mismatch(&built, true).unwrap().contains("changes the size of the block at set 0 binding 0"));
        let mut edited = built.clone();
        edited.bindings.insert((0, 0), Descriptor { kind: vk::DescriptorType::STORAGE_BUFFER, block_bytes: Some(64) });
        assert!(edited.mismatch(&built, true).unwrap().contains("STORAGE_BUFFER"));
        let mut edited = built.clone();
        edited.push_constant_bytes = Some(32);
        assert!(edited.mismatch(&built, true).unwrap().contains("32-byte push-constant block"));
        let mut edited = built.clone();
        edited.inputs.insert(3);
        assert!(edited.mismatch(&built, false).unwrap().starts_with("reads input location 3,"));
        let mut edited = built.clone();
        edited.outputs.insert(1);
        assert!(edited.mismatch(&built, true).unwrap().starts_with("writes output location 1,"));
        assert_eq!(edited.mismatch(&built, false), None, "a vertex shader may add outputs");
    }
}
