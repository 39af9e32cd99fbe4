//! Checks a frame's declarations and decides what runs: a read of a transient that no earlier
//! pass wrote is an error naming both; a pass whose writes nothing reads (and that has no side
//! effects) is culled.

use super::declare::{Lifetime, PassDecl, Resource};
use std::fmt;

/// A declaration the graph cannot run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GraphError {
    /// `pass` reads the transient `resource` before any pass of the frame wrote it.
    ReadBeforeWrite { pass: String, resource: String },
    /// Two passes have the same name, so their timings could not be told apart.
    DuplicatePass { pass: String },
    /// Two transients bound to the same memory are both in use at once in this frame: they were
    /// made for a frame whose passes used them apart (`transient.rs`).
    AliasOverlap { first: String, second: String },
}

impl fmt::Display for GraphError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self {
            GraphError::ReadBeforeWrite { pass, resource } => {
                write!(f, "pass {pass} reads {resource}, which no earlier pass of the frame writes")
            }
            GraphError::DuplicatePass { pass } => write!(f, "two passes are named {pass}"),
            GraphError::AliasOverlap { first, second } => {
                write!(f, "{first} and {second} share memory but are both in use in this frame")
            }
        }
    }
}

impl std::error::Error for GraphError {}

/// Which passes run, in declaration order: `kept[i]` for the i-th declared pass.
pub fn check(resources: &[Resource], passes: &[&PassDecl]) -> Result<Vec<bool>, GraphError> {
    let mut written = vec![false; resources.len()];
    for (i, pass) in passes.iter().enumerate() {
        if passes[..i].iter().any(|p| p.name == pass.name) {
            return Err(GraphError::DuplicatePass { pass: pass.name.to_string() });
        }
        for u in &pass.uses {
            let r = u.resource.0 as usize;
            if u.reads() && !written[r] && resources[r].lifetime == Lifetime::Transient {
                return Err(GraphError::ReadBeforeWrite {
                    pass: pass.name.to_string(),
                    resource: resources[r].name.to_string(),
                });
            }
        }
        for u in pass.uses.iter().filter(|u| u.writes()) {
            written[u.resource.0 as usize] = true;
        }
    }
    Ok(cull(resources, passes))
}

/// Walks the list backwards: a pass is kept if it has side effects, writes an exported or
/// history resource, or writes something a kept later pass reads before anyone writes it over.
fn cull(resources: &[Resource], passes: &[&PassDecl]) -> Vec<bool> {
    let mut needed: Vec<bool> = resources.iter().map(|r| r.exported || r.lifetime == Lifetime::History).collect();
    let mut kept = vec![false; passes.len()];
    for (i, pass) in passes.iter().enumerate().rev() {
        let keep = pass.side_effects || pass.uses.iter().any(|u| u.writes() && needed[u.resource.0 as usize]);
        if !keep {
            continue;
        }
        kept[i] = true;
        // What it discards, earlier passes need not write (unless it also reads it).
        for u in pass.uses.iter().filter(|u| !u.reads()) {
            needed[u.resource.0 as usize] = false;
        }
        for u in pass.uses.iter().filter(|u| u.reads()) {
            needed[u.resource.0 as usize] = true;
        }
    }
    kept
}
