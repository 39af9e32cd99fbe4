//! The barriers a frame needs, planned from the declarations and from how each resource was
//! last used (carried across frames in [`States`]). Pure bookkeeping, no Vulkan calls: the
//! executor turns each [`Transition`] into a sync2 barrier with barrier.rs's table, the one
//! source of stages, access masks and layouts.

use super::declare::{Access, Handle, Mode, PassDecl, Resource, ResourceId};
use ash::vk;
use std::collections::HashMap;

/// How every image and buffer the graph has seen was last used, by handle (and, for an image,
/// the first mip and layer of the part a resource names), so a frame starts where the last
/// one ended.
#[derive(Default)]
pub struct States {
    images: HashMap<(vk::Image, u32, u32), Access>,
    buffers: HashMap<vk::Buffer, Access>,
}

impl States {
    fn key(handle: &Handle) -> Key {
        match *handle {
            Handle::Image { raw, range, .. } => Key::Image(raw, range.base_mip_level, range.base_array_layer),
            Handle::Buffer { raw, .. } => Key::Buffer(raw),
        }
    }

    /// The access `handle` was last used with (`None`: never, or forgotten).
    pub fn last(&self, handle: &Handle) -> Option<Access> {
        match Self::key(handle) {
            Key::Image(i, m, l) => self.images.get(&(i, m, l)).copied(),
            Key::Buffer(b) => self.buffers.get(&b).copied(),
        }
    }

    pub fn set(&mut self, handle: &Handle, access: Access) {
        match Self::key(handle) {
            Key::Image(i, m, l) => self.images.insert((i, m, l), access),
            Key::Buffer(b) => self.buffers.insert(b, access),
        };
    }

    /// Forgets every image's and buffer's last use: after a frame recorded but never submitted,
    /// or once the images were made again, the next use starts from `UNDEFINED`.
    pub fn forget(&mut self) {
        self.images.clear();
        self.buffers.clear();
    }
}

enum Key {
    Image(vk::Image, u32, u32),
    Buffer(vk::Buffer),
}

/// One dependency to record before a pass: `resource` goes from `from` to `to`; `discard`: its
/// old contents are not kept (old layout `UNDEFINED`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Transition {
    pub resource: ResourceId,
    pub from: Access,
    pub to: Access,
    pub discard: bool,
}

/// Whether going from `from` to `to` needs a barrier: always, unless both only read with the
/// same access (same layout, nothing to make visible).
pub fn needs_barrier(from: Access, to: Access) -> bool {
    from != to || from.writes() || to.writes()
}

/// The transitions before each kept pass, updating `states` as if the passes ran.
pub fn plan(resources: &[Resource], passes: &[&PassDecl], kept: &[bool], states: &mut States) -> Vec<Vec<Transition>> {
    passes
        .iter()
        .zip(kept)
        .map(|(pass, &kept)| {
            if !kept {
                return Vec::new();
            }
            let mut before = Vec::new();
            for u in &pass.uses {
                let handle = &resources[u.resource.0 as usize].handle;
                let from = states.last(handle).unwrap_or(match u.access {
                    Access::Image(_) => Access::Image(crate::vk::barrier::ImageAccess::Undefined),
                    Access::Buffer(_) => u.access,
                });
                let discard = u.mode == Mode::Discard;
                let first_buffer_use = matches!(u.access, Access::Buffer(_)) && states.last(handle).is_none();
                if !first_buffer_use && (needs_barrier(from, u.access) || discard && from != u.access) {
                    before.push(Transition { resource: u.resource, from, to: u.access, discard });
                }
                states.set(handle, u.access);
            }
            before
        })
        .collect()
}
