//! The frame's transients, made by the graph and aliased: images whose uses in a frame never
//! overlap are bound to one block of memory (Frostbite's FrameGraph, O'Donnell 2017). The
//! lives come from a frame's declarations ([`FrameLives`]); the owner makes its images with
//! [`make_transients`] from them, and every later frame checks that its own lives still keep
//! each block's images apart (`GraphError::AliasOverlap` otherwise, and the owner makes them
//! again from that frame's lives).
//!
//! The executor synchronizes each hand-over: an image's first use in a frame starts from
//! `UNDEFINED` and waits on the last use of whichever image held the memory before
//! ([`AliasSlot::last_use`]), with a memory barrier, since an image barrier's scopes cover
//! only its own image.

use super::declare::{Handle, Lifetime, PassDecl, Resource};
use crate::vk::barrier::ImageAccess;
use crate::vk::{Device, Image, ImageDesc, SharedMemory, VkResult};
use ash::vk;
use std::cell::Cell;
use std::collections::BTreeMap;
use std::rc::Rc;
use std::sync::Arc;

/// The kept passes, by position in the frame, from the first that uses a transient to the last.
pub type Life = (usize, usize);

fn overlap(a: Life, b: Life) -> bool {
    !(a.1 < b.0 || b.1 < a.0)
}

/// The lives of one frame's transients, by resource name.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FrameLives {
    lives: BTreeMap<String, Life>,
}

impl FrameLives {
    pub fn get(&self, name: &str) -> Option<Life> {
        self.lives.get(name).copied()
    }

    /// From the first use of any of `names` to the last (the parts of one image).
    pub fn spanning(&self, names: &[&str]) -> Option<Life> {
        names.iter().filter_map(|n| self.get(n)).reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
    }
}

/// Each resource's life among the kept passes (by index; `None`: no kept pass uses it); one
/// read after the frame (exported) lives to its end. One walk over the uses: it runs twice a
/// frame, before recording and in the executor.
pub(super) fn spans(resources: &[Resource], passes: &[&PassDecl], kept: &[bool]) -> Vec<Option<Life>> {
    let mut spans: Vec<Option<Life>> = vec![None; resources.len()];
    for (i, pass) in passes.iter().enumerate().filter(|&(i, _)| kept[i]) {
        for u in &pass.uses {
            let span = &mut spans[u.resource.0 as usize];
            *span = Some(span.map_or((i, i), |(first, _)| (first, i)));
        }
    }
    for (span, r) in spans.iter_mut().zip(resources) {
        if let (Some(span), true) = (span.as_mut(), r.exported) {
            span.1 = passes.len();
        }
    }
    spans
}

/// The transients' lives by name, from [`spans`]: what their owner makes them again for.
pub(super) fn lives(resources: &[Resource], spans: &[Option<Life>]) -> FrameLives {
    let lives = resources
        .iter()
        .zip(spans)
        .filter(|(r, _)| r.lifetime == Lifetime::Transient)
        .filter_map(|(r, span)| Some((r.name.to_string(), (*span)?)))
        .collect();
    FrameLives { lives }
}

/// Two images of one block that this frame uses at once, if any: the block's images must be
/// made again from this frame's lives. Two parts of one image (its mips) may be.
pub(super) fn overlapping(resources: &[Resource], spans: &[Option<Life>]) -> Option<(String, String)> {
    let aliased = || resources.iter().zip(spans).filter_map(|(r, span)| Some((r, r.alias.as_ref()?.heap, (*span)?)));
    let raw = |r: &Resource| match r.handle {
        Handle::Image { raw, .. } => Some(raw),
        Handle::Buffer { .. } => None,
    };
    for (i, (a, heap, life)) in aliased().enumerate() {
        let other = |&(b, h, l): &(&Resource, u32, Life)| h == heap && overlap(life, l) && raw(b) != raw(a);
        if let Some((b, _, _)) = aliased().skip(i + 1).find(other) {
            return Some((a.name.to_string(), b.name.to_string()));
        }
    }
    None
}

/// The last use of a block of shared memory, by any of its images: where the next image's
/// first use starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HeapUse {
    pub access: ImageAccess,
    pub image: vk::Image,
    /// Every use of the block since its image took it over, the first included: what the next
    /// image's hand-over waits on. Its last use alone is not enough where images differ in size:
    /// the part of the block only an earlier, larger image covered was last touched by that
    /// image, and the chain of barriers since reaches it only through each hand-over's wait
    /// including the one before's (found by synchronization validation: Hi-Z's pyramid, then
    /// SSAO's output, then two bloom levels in one block).
    pub since_hand_over: BlockUses,
}

/// Stages and accesses of a block's memory.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BlockUses {
    pub stages: vk::PipelineStageFlags2,
    pub access: vk::AccessFlags2,
}

impl BlockUses {
    pub fn of(access: ImageAccess) -> BlockUses {
        BlockUses { stages: access.stages(), access: access.access() }
    }

    pub fn and(self, other: BlockUses) -> BlockUses {
        BlockUses { stages: self.stages | other.stages, access: self.access | other.access }
    }
}

/// Which block of shared memory an image is bound to, and that block's last use (one cell that
/// all its images hold, kept across frames like an image's own state).
#[derive(Clone, Debug)]
pub struct AliasSlot {
    pub heap: u32,
    pub last_use: Rc<Cell<HeapUse>>,
}

/// Groups images into blocks of shared memory: largest first, each into the first block whose
/// memory types it accepts and none of whose images lives while it does. An image no pass uses
/// (no life) fits any block. Returns each image's block, `None` for an image alone in its own.
pub fn plan_heaps(requirements: &[vk::MemoryRequirements], lives: &[Option<Life>]) -> Vec<Option<usize>> {
    let mut order: Vec<usize> = (0..requirements.len()).collect();
    order.sort_by_key(|&i| (std::cmp::Reverse(requirements[i].size), i));
    let mut heaps: Vec<(u32, Vec<usize>)> = Vec::new(); // (memory types, images)
    let mut heap_of = vec![0; requirements.len()];
    for i in order {
        let fits = |(types, members): &(u32, Vec<usize>)| {
            types & requirements[i].memory_type_bits != 0
                && members.iter().all(|&m| match (lives[i], lives[m]) {
                    (Some(a), Some(b)) => !overlap(a, b),
                    _ => true,
                })
        };
        match heaps.iter().position(fits) {
            Some(h) => {
                heaps[h].0 &= requirements[i].memory_type_bits;
                heaps[h].1.push(i);
                heap_of[i] = h;
            }
            None => {
                heap_of[i] = heaps.len();
                heaps.push((requirements[i].memory_type_bits, vec![i]));
            }
        }
    }
    // Blocks numbered in order of their first image, so a plan reads in declaration order.
    let mut number = BTreeMap::new();
    (0..requirements.len())
        .map(|i| {
            let h = heap_of[i];
            (heaps[h].1.len() > 1).then(|| {
                let next = number.len();
                *number.entry(h).or_insert(next)
            })
        })
        .collect()
}

/// An image the graph made for the frame, with the block it shares, if any.
pub struct Transient {
    pub image: Image,
    pub alias: Option<AliasSlot>,
}

/// Device memory some transients take: as bound, and each alone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TransientMemory {
    pub bound: u64,
    pub alone: u64,
}

/// Makes `descs` for the frame, aliased as their `lives` in it allow (`None` for one the frame
/// does not use; each alone without lives: the first frame, before any was declared). Returns
/// them in order, and the memory they take.
pub fn make_transients(
    device: &Arc<Device>,
    descs: &[ImageDesc],
    lives: Option<&[Option<Life>]>,
) -> VkResult<(Vec<Transient>, TransientMemory)> {
    let unbound = descs.iter().map(|d| Image::unbound(device, d)).collect::<VkResult<Vec<_>>>()?;
    let requirements: Vec<_> = unbound.iter().map(|u| u.requirements).collect();
    let heaps = match lives {
        Some(lives) => plan_heaps(&requirements, lives),
        None => vec![None; descs.len()],
    };
    let count = heaps.iter().flatten().max().map_or(0, |&h| h + 1);
    let mut memory = Vec::with_capacity(count);
    for h in 0..count {
        let members: Vec<&vk::MemoryRequirements> =
            requirements.iter().zip(&heaps).filter(|(_, &m)| m == Some(h)).map(|(r, _)| r).collect();
        let joint = vk::MemoryRequirements {
            size: members.iter().map(|r| r.size).max().unwrap_or(0),
            alignment: members.iter().map(|r| r.alignment).max().unwrap_or(1),
            memory_type_bits: members.iter().fold(!0, |bits, r| bits & r.memory_type_bits),
        };
        memory.push((SharedMemory::new(device, &format!("transients {h}"), joint)?, Rc::new(Cell::default())));
    }
    let mut bytes: u64 = memory.iter().map(|(m, _)| m.requirements.size).sum();
    let mut made = Vec::with_capacity(descs.len());
    for ((image, heap), r) in unbound.into_iter().zip(heaps).zip(&requirements) {
        made.push(match heap {
            Some(h) => {
                let (shared, last_use) = &memory[h];
                Transient {
                    image: image.bind_shared(shared)?,
                    alias: Some(AliasSlot { heap: h as u32, last_use: last_use.clone() }),
                }
            }
            None => {
                bytes += r.size;
                Transient { image: image.bind_own()?, alias: None }
            }
        });
    }
    Ok((made, TransientMemory { bound: bytes, alone: requirements.iter().map(|r| r.size).sum() }))
}
