//! The barriers a frame needs, planned from the declarations and from how each resource was
//! last used (its [`State`], kept by its owner across frames). No Vulkan calls: the executor
//! turns each [`Transition`] into a sync2 barrier with barrier.rs's table, the one source of
//! stages, access masks and layouts.

use super::declare::{Access, Mode, PassDecl, Resource, ResourceId, State, Use};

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

/// The transitions before each kept pass, moving every resource's state as the passes will.
pub fn plan(resources: &[Resource], passes: &[&PassDecl], kept: &[bool]) -> Vec<Vec<Transition>> {
    passes.iter().zip(kept).map(|(pass, &kept)| if kept { plan_pass(resources, pass) } else { Vec::new() }).collect()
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
    plan_uses(resources, &ends)
}

fn plan_pass(resources: &[Resource], pass: &PassDecl) -> Vec<Transition> {
    plan_uses(resources, &pass.uses)
}

fn plan_uses(resources: &[Resource], uses: &[Use]) -> Vec<Transition> {
    let mut before = Vec::new();
    for u in uses {
        let discard = u.mode == Mode::Discard;
        let from = match (&resources[u.resource.0 as usize].state, u.access) {
            (State::Image(state), Access::Image(to)) => Some(Access::Image(state.replace(to))),
            (State::Buffer(state), Access::Buffer(to)) => state.replace(Some(to)).map(Access::Buffer),
            // Graph::resource pairs an image's handle with an image's state.
            (_, access) => unreachable!("{} used as {access:?}", resources[u.resource.0 as usize].name),
        };
        // A buffer not used since it was made has nothing to wait for.
        let Some(from) = from else { continue };
        if needs_barrier(from, u.access) {
            before.push(Transition { resource: u.resource, from, to: u.access, discard });
        }
    }
    before
}
