//! The frame as a render graph. Each pass declares the resources it reads and writes and how
//! (an `ImageAccess` or `BufferAccess`, so barrier.rs's table stays the one source of stages,
//! masks and layouts), then gives the code that records it. The graph checks the declarations
//! (a read of a transient nobody wrote is an error naming the pass and the resource), culls
//! passes whose results nothing reads, records every barrier (no pass records its own) and
//! opens each pass's labelled, timed spans. See docs/architecture.md, "The frame graph".
//!
//! The graph depends on no pass; passes depend on it.

mod alias;
mod check;
mod context;
mod declare;
mod execute;
pub mod export;
mod plan;
mod reuse;
pub mod transient;

pub use alias::AliasingPlan;
pub use check::GraphError;
pub use context::PassContext;
pub use declare::{
    Access, BufferState, Graph, Handle, ImageState, Lifetime, Mode, Name, PassBuilder, PassDecl, Queue, Resource,
    ResourceId, State, Use,
};
pub use execute::Executed;
pub use export::GraphView;
pub use plan::{needs_barrier, Transition};
pub use reuse::GraphReuse;
pub use transient::{make_transients, AliasSlot, FrameLives, Transient, TransientMemory};

#[cfg(test)]
mod tests;
