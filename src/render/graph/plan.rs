//! The barriers a frame needs, planned from the declarations and from how each resource was
//! last used (its [`State`], kept by its owner across frames). No Vulkan calls: the executor
//! turns each [`Transition`] into a sync2 barrier with barrier.rs's table, the one source of
//! stages, access masks and layouts.

use super::declare::{Access, Handle, Mode, PassDecl, Resource, ResourceId, State, Use};
use super::transient::{BlockUses, HeapUse};

/// One dependency to record before a pass: `resource` goes from `from` to `to`; `discard`: its
/// old contents are not kept (old layout `UNDEFINED`); `hand_over`: `from` was another image's
/// use of the memory `resource` shares (its first use in the frame), so the dependency is also
/// a memory barrier, waiting on `waits` (every use of the block since the image before took it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Transition {
    pub resource: ResourceId,
    pub from: Access,
    pub to: Access,
    pub discard: bool,
    pub hand_over: bool,
    pub waits: BlockUses,
}

/// Whether going from `from` to `to` needs a barrier: always, unless both only read with the
/// same access (same layout, nothing to make visible).
pub fn needs_barrier(from: Access, to: Access) -> bool {
    from != to || from.writes() || to.writes()
}

/// The transitions before each pass (`planned[i]`: pass `i`'s), in one list.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Planned {
    transitions: Vec<Transition>,
    /// Where each pass's transitions start in `transitions`, and where the last one's end.
    starts: Vec<usize>,
}

impl std::ops::Index<usize> for Planned {
    type Output = [Transition];

    fn index(&self, pass: usize) -> &[Transition] {
        &self.transitions[self.starts[pass]..self.starts[pass + 1]]
    }
}

/// The transitions before each kept pass (none before a culled one), moving every resource's
/// state as the passes will.
pub fn plan(resources: &[Resource], passes: &[&PassDecl], kept: &[bool]) -> Planned {
    let mut used = vec![false; resources.len()];
    let mut planned = Planned { transitions: Vec::with_capacity(4 * passes.len()), starts: vec![0] };
    for (pass, &kept) in passes.iter().zip(kept) {
        if kept {
            plan_uses(resources, &pass.uses, &mut used, &mut planned.transitions);
        }
        planned.starts.push(planned.transitions.len());
    }
    planned
}

/// The barriers after the last pass: every exported resource with a final access, to it.
pub fn plan_end(resources: &[Resource]) -> Vec<Transition> {
    let ends: Vec<_> = resources
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            r.final_access.map(|access| Use { resource: ResourceId(i as u32), access, mode: Mode::Read })
        })
        .collect();
    let mut transitions = Vec::new();
    plan_uses(resources, &ends, &mut vec![true; resources.len()], &mut transitions);
    transitions
}

/// Adds the transitions before `uses` to `before`; `used`: which resources the frame used
/// before them.
fn plan_uses(resources: &[Resource], uses: &[Use], used: &mut [bool], before: &mut Vec<Transition>) {
    for u in uses {
        let r = u.resource.0 as usize;
        let resource = &resources[r];
        // A transient's first use in the frame discards (check.rs), so it may follow whichever
        // image of its block of memory was used last.
        let hand_over = resource.alias.is_some() && !std::mem::replace(&mut used[r], true);
        let discard = u.mode == Mode::Discard || hand_over;
        let mut waits = BlockUses::default();
        let from = match (&resource.state, u.access) {
            (State::Image(state), Access::Image(to)) => {
                let own = state.replace(to);
                let from = match (&resource.alias, resource.handle) {
                    (Some(slot), Handle::Image { raw, .. }) => {
                        let last = slot.last_use.get();
                        let since_hand_over = match hand_over {
                            true => BlockUses::of(to),
                            false => last.since_hand_over.and(BlockUses::of(to)),
                        };
                        slot.last_use.set(HeapUse { access: to, image: raw, since_hand_over });
                        if hand_over {
                            waits = last.since_hand_over;
                            last.access
                        } else {
                            own
                        }
                    }
                    _ => own,
                };
                Some(Access::Image(from))
            }
            (State::Buffer(state), Access::Buffer(to)) => state.replace(Some(to)).map(Access::Buffer),
            // Graph::resource pairs an image's handle with an image's state.
            (_, access) => unreachable!("{} used as {access:?}", resources[u.resource.0 as usize].name),
        };
        // A buffer not used since it was made has nothing to wait for.
        let Some(from) = from else { continue };
        if hand_over || needs_barrier(from, u.access) {
            before.push(Transition { resource: u.resource, from, to: u.access, discard, hand_over, waits });
        }
    }
}
