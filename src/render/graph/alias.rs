//! How much memory the frame's transients would take if those whose lifetimes do not overlap
//! shared it (Frostbite's FrameGraph, O'Donnell 2017): each transient lives from the first kept
//! pass that uses it to the last; largest first, each goes into the first heap with no live
//! resource during its lifetime, and a heap is as large as its largest resource.
//!
//! The plan is over every transient of the frame; `aliased_bytes` is what the frame's transients
//! take as they are bound (the screen-sized targets share memory as `transient.rs` planned
//! them; a pass's own transients, such as the bloom chain, still own theirs). Sizes are
//! `Handle::bytes`'s estimates, so the three figures compare.

use super::declare::{Lifetime, PassDecl, Resource};

/// Bytes the transients take: each alone, as they are bound now, and in the heaps of the plan.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AliasingPlan {
    pub transient_bytes: u64,
    /// As bound: each block of shared memory once (as large as its largest image), every other
    /// transient alone.
    pub aliased_bytes: u64,
    /// If every transient were aliased as the plan says.
    pub planned_bytes: u64,
    pub heaps: usize,
}

pub fn plan(resources: &[Resource], passes: &[&PassDecl], kept: &[bool]) -> AliasingPlan {
    let mut lives: Vec<(u64, usize, usize)> = Vec::new(); // (bytes, first, last)
    let mut alone = 0;
    let mut blocks: std::collections::BTreeMap<u32, u64> = Default::default();
    for (r, resource) in resources.iter().enumerate() {
        if resource.lifetime != Lifetime::Transient {
            continue;
        }
        let uses: Vec<usize> = passes
            .iter()
            .enumerate()
            .filter(|&(i, p)| kept[i] && p.uses.iter().any(|u| u.resource.0 as usize == r))
            .map(|(i, _)| i)
            .collect();
        if let (Some(&first), Some(&last)) = (uses.first(), uses.last()) {
            // Exported: read after the frame, so alive to its end.
            let last = if resource.exported { passes.len() } else { last };
            lives.push((resource.handle.bytes(), first, last));
            match &resource.alias {
                Some(slot) => {
                    let block = blocks.entry(slot.heap).or_default();
                    *block = (*block).max(resource.handle.bytes());
                }
                None => alone += resource.handle.bytes(),
            }
        }
    }
    lives.sort_by_key(|l| std::cmp::Reverse(l.0));
    let mut heaps: Vec<(u64, Vec<(usize, usize)>)> = Vec::new();
    for (bytes, first, last) in lives.iter().copied() {
        let free = heaps.iter_mut().find(|(_, spans)| spans.iter().all(|&(f, l)| last < f || first > l));
        match free {
            Some((size, spans)) => {
                *size = (*size).max(bytes);
                spans.push((first, last));
            }
            None => heaps.push((bytes, vec![(first, last)])),
        }
    }
    AliasingPlan {
        transient_bytes: lives.iter().map(|l| l.0).sum(),
        aliased_bytes: alone + blocks.values().sum::<u64>(),
        planned_bytes: heaps.iter().map(|h| h.0).sum(),
        heaps: heaps.len(),
    }
}
