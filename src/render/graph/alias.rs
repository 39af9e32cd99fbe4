//! How much memory the frame's transients would take if those whose lifetimes do not overlap
//! shared it (Frostbite's FrameGraph, O'Donnell 2017): each transient lives from the first kept
//! pass that uses it to the last; largest first, each goes into the first heap with no live
//! resource during its lifetime, and a heap is as large as its largest resource.
//!
//! The plan is over every transient of the frame; `aliased_bytes` is what the frame's transients
//! take as they are bound (the targets and the passes' images made with them share memory as
//! `transient.rs` planned them; a transient made otherwise owns its own). Sizes are
//! `Handle::bytes`'s estimates, so the three figures compare.

use super::declare::{Lifetime, Resource};
use super::transient::{plan_heaps, Life};
use ash::vk;
use std::collections::BTreeMap;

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

/// The last frame's figures and what they were planned from: a frame whose transients have the
/// same sizes, lives and blocks has the same figures, so a steady view plans them once (they
/// are a report: planning them took a fifth of the frame graph's CPU time on lavapipe).
#[derive(Clone, Debug, Default)]
pub struct AliasingFigures {
    planned_from: Vec<(u64, Life, Option<u32>)>,
    plan: AliasingPlan,
}

impl AliasingFigures {
    /// The figures for the frame whose resources used the kept passes over `spans`, planned
    /// again if they differ from the last frame's.
    pub fn of(&mut self, resources: &[Resource], spans: &[Option<Life>]) -> AliasingPlan {
        let from = used(resources, spans).map(|(r, life)| (r.handle.bytes(), life, r.alias.as_ref().map(|s| s.heap)));
        if !self.planned_from.iter().copied().eq(from.clone()) {
            self.planned_from = from.collect();
            self.plan = plan(resources, spans);
        }
        self.plan
    }
}

/// The transients some kept pass uses, with their lives.
fn used<'r>(
    resources: &'r [Resource],
    spans: &'r [Option<Life>],
) -> impl Iterator<Item = (&'r Resource, Life)> + Clone {
    resources
        .iter()
        .zip(spans)
        .filter(|(r, _)| r.lifetime == Lifetime::Transient)
        .filter_map(|(r, span)| Some((r, (*span)?)))
}

/// The figures for the frame whose resources used the kept passes over `spans`
/// (`transient::spans`).
pub fn plan(resources: &[Resource], spans: &[Option<Life>]) -> AliasingPlan {
    let used: Vec<(&Resource, Life)> = used(resources, spans).collect();
    // As bound: each block of shared memory once, as large as its largest image.
    let mut alone = 0;
    let mut blocks: BTreeMap<u32, u64> = BTreeMap::new();
    for (r, _) in &used {
        match &r.alias {
            Some(slot) => {
                let block = blocks.entry(slot.heap).or_default();
                *block = (*block).max(r.handle.bytes());
            }
            None => alone += r.handle.bytes(),
        }
    }
    // Planned: the targets' own first fit (`plan_heaps`) over every transient, memory types
    // and alignment aside.
    let requirements: Vec<vk::MemoryRequirements> = used
        .iter()
        .map(|(r, _)| vk::MemoryRequirements { size: r.handle.bytes(), alignment: 1, memory_type_bits: !0 })
        .collect();
    let lives: Vec<Option<Life>> = used.iter().map(|&(_, life)| Some(life)).collect();
    let (mut planned_alone, mut planned_blocks) = (Vec::new(), BTreeMap::<usize, u64>::new());
    for (heap, r) in plan_heaps(&requirements, &lives).into_iter().zip(&requirements) {
        match heap {
            Some(h) => {
                let block = planned_blocks.entry(h).or_default();
                *block = (*block).max(r.size);
            }
            None => planned_alone.push(r.size),
        }
    }
    AliasingPlan {
        transient_bytes: requirements.iter().map(|r| r.size).sum(),
        aliased_bytes: alone + blocks.values().sum::<u64>(),
        planned_bytes: planned_alone.iter().sum::<u64>() + planned_blocks.values().sum::<u64>(),
        heaps: planned_alone.len() + planned_blocks.len(),
    }
}
