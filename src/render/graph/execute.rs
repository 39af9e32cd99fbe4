//! Runs a frame's graph: checks it, plans its barriers, and records pass by pass, each inside
//! the labelled, timed spans its path names. The one place outside src/vk where a frame's
//! barriers are recorded.

use super::alias::{AliasingFigures, AliasingPlan};
use super::check::{check, GraphError};
use super::context::PassContext;
use super::declare::{Access, Graph, Handle, PassDecl, Record, Resource, ResourceId};
use super::plan::{plan, plan_end, Transition};
use super::reuse::{relabel, GraphReuse};
use super::transient::{self, FrameLives};
use crate::vk::barrier::{buffer_barrier, cmd_barriers, image_barrier};
use crate::vk::{VkError, VkResult};
use ash::vk;

/// What a frame's graph did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Executed {
    /// Passes recorded, and the names of those culled (nothing read what they write).
    pub recorded: usize,
    pub culled: Vec<String>,
    /// Resources declared, and image and buffer barriers recorded.
    pub resources: usize,
    pub barriers: usize,
    /// The transients' memory, alone and as aliasing would share it.
    pub aliasing: AliasingPlan,
    /// CPU time of checking, culling and planning (the passes' own recording not counted).
    pub plan_ms: f64,
}

impl From<GraphError> for VkError {
    fn from(e: GraphError) -> VkError {
        VkError::InvalidData { what: "the frame graph".into(), problem: e.to_string() }
    }
}

impl Graph<'_> {
    /// Checks the declarations and records every kept pass into `ctx`, starting from each
    /// resource's last use and leaving its state as the frame leaves it.
    pub fn execute(self, ctx: &mut PassContext) -> VkResult<Executed> {
        self.execute_reusing(ctx, &mut GraphReuse::default())
    }

    /// [`Graph::execute`], the aliasing figures planned only if they differ from the last
    /// frame's in `reuse`; gives the graph's lists back to `reuse`, emptied, for the next frame.
    pub fn execute_reusing(self, ctx: &mut PassContext, reuse: &mut GraphReuse) -> VkResult<Executed> {
        let Graph { mut resources, mut passes } = self;
        let executed = execute(&resources, &mut passes, ctx, &mut reuse.figures);
        resources.clear();
        reuse.resources = resources;
        reuse.passes = relabel(passes);
        executed
    }
}

/// Checks `passes` and records every kept one, leaving `passes` empty.
fn execute(
    resources: &[Resource],
    passes: &mut Vec<(PassDecl, Record)>,
    ctx: &mut PassContext,
    figures: &mut AliasingFigures,
) -> VkResult<Executed> {
    let decls: Vec<_> = passes.iter().map(|(d, _)| d).collect();
    let planning = std::time::Instant::now();
    let kept = check(resources, &decls)?;
    let spans = transient::spans(resources, &decls, &kept);
    if let Some((first, second)) = transient::overlapping(resources, &spans) {
        return Err(GraphError::AliasOverlap { first, second }.into());
    }
    let aliasing = figures.of(resources, &spans);
    let before = plan(resources, &decls, &kept);
    let mut executed = Executed {
        resources: resources.len(),
        aliasing,
        plan_ms: planning.elapsed().as_secs_f64() * 1e3,
        ..Executed::default()
    };
    let mut open: Vec<String> = Vec::new();
    let result = (|| {
        for (i, ((decl, record), keep)) in passes.drain(..).zip(&kept).enumerate() {
            if !keep {
                executed.culled.push(decl.name.into_owned());
                continue;
            }
            enter(ctx, &mut open, &decl.name, !decl.untimed)?;
            executed.barriers += record_barriers(ctx, resources, &before[i]);
            record(ctx)?;
            executed.recorded += 1;
        }
        Ok(())
    })();
    if result.is_ok() {
        executed.barriers += record_barriers(ctx, resources, &plan_end(resources));
    }
    for _ in open.drain(..) {
        ctx.end_span();
    }
    result.map(|()| executed)
}

impl Graph<'_> {
    /// The lives of the frame's transients (checked and culled as `execute` will), if the
    /// transients must be made for them: `unplanned` (made without lives, each alone), or two of
    /// one block of shared memory in use at once in this frame. `None`: record as they are.
    pub fn transients_to_remake(&self, unplanned: bool) -> Result<Option<FrameLives>, GraphError> {
        let spans = self.spans()?;
        let remake = unplanned || transient::overlapping(&self.resources, &spans).is_some();
        Ok(remake.then(|| transient::lives(&self.resources, &spans)))
    }

    /// The lives of the frame's transients.
    pub fn lives(&self) -> Result<FrameLives, GraphError> {
        Ok(transient::lives(&self.resources, &self.spans()?))
    }

    /// Each resource's life among the passes `execute` will keep.
    fn spans(&self) -> Result<Vec<Option<transient::Life>>, GraphError> {
        let decls: Vec<_> = self.declarations().collect();
        let kept = check(&self.resources, &decls)?;
        Ok(transient::spans(&self.resources, &decls, &kept))
    }

    /// Records the graph into a command buffer of its own, submits it and waits: the one-off
    /// work outside a frame (uploads, readbacks) goes through the same checks and barriers.
    pub fn submit_and_wait(self, device: &std::sync::Arc<crate::vk::Device>, what: &str) -> VkResult<Executed> {
        crate::vk::command::submit_and_wait(device, what, |cmd| self.execute(&mut PassContext::new(device, cmd, None)))
    }
}

/// Closes the open spans `path` is not under and opens the segments of `path` not yet open
/// (its last one only when the pass is `timed`).
fn enter(ctx: &mut PassContext, open: &mut Vec<String>, path: &str, timed: bool) -> VkResult<()> {
    let (close, shared) = span_steps(open, path, timed);
    for _ in 0..close {
        open.pop();
        ctx.end_span();
    }
    let segments: Vec<&str> = path.split('/').collect();
    let spanned = if timed { segments.len() } else { segments.len() - 1 };
    for segment in &segments[shared..spanned] {
        open.push(segment.to_string());
        ctx.begin_span(segment)?;
    }
    Ok(())
}

/// For the spans `open` (outermost first) and the next pass's `path`: how many to close, and
/// how many of the path's segments stay open. A timed pass's own last segment is always opened
/// anew, so two passes never share a leaf span; an untimed one opens no leaf, and shares every
/// open span its path names.
pub(super) fn span_steps(open: &[String], path: &str, timed: bool) -> (usize, usize) {
    let segments: Vec<&str> = path.split('/').collect();
    let spanned = if timed { segments.len() } else { segments.len() - 1 };
    let common = open.iter().zip(&segments[..spanned]).take_while(|(a, b)| a == *b).count();
    let shared = if timed { common.min(spanned - 1) } else { common };
    (open.len() - shared, shared)
}

fn record_barriers(ctx: &PassContext, resources: &[super::declare::Resource], transitions: &[Transition]) -> usize {
    let mut images = Vec::new();
    let mut buffers = Vec::new();
    let mut memory = Vec::new();
    for t in transitions {
        if t.hand_over {
            // The image before it in the memory is another image: an image barrier's scopes
            // cover only its own, so the wait on the block's uses since that one took it is a
            // memory barrier.
            let to = stages_and_access(t.to);
            memory.push(
                vk::MemoryBarrier2::default()
                    .src_stage_mask(t.waits.stages)
                    .src_access_mask(t.waits.access)
                    .dst_stage_mask(to.0)
                    .dst_access_mask(to.1),
            );
        }
        let ResourceId(r) = t.resource;
        match (resources[r as usize].handle, t.from, t.to) {
            (Handle::Image { raw, range, .. }, Access::Image(from), Access::Image(to)) => {
                let mut barrier = image_barrier(raw, range, from, to);
                if t.hand_over {
                    // Its layout transition writes the block too: it waits on the same uses (the
                    // memory barrier beside it is not in its first scope).
                    barrier = barrier.src_stage_mask(t.waits.stages).src_access_mask(t.waits.access);
                }
                images.push(if t.discard { barrier.old_layout(vk::ImageLayout::UNDEFINED) } else { barrier });
            }
            (Handle::Buffer { raw, .. }, Access::Buffer(from), Access::Buffer(to)) => {
                buffers.push(buffer_barrier(raw, from, to));
            }
            // An image's state is only ever set from an image access, a buffer's from a buffer's.
            (handle, from, to) => unreachable!("{handle:?} used as {from:?} then {to:?}"),
        }
    }
    cmd_barriers(&ctx.device.raw, ctx.cmd, &memory, &images, &buffers);
    images.len() + buffers.len()
}

fn stages_and_access(access: Access) -> (vk::PipelineStageFlags2, vk::AccessFlags2) {
    match access {
        Access::Image(a) => (a.stages(), a.access()),
        Access::Buffer(a) => (a.stages(), a.access()),
    }
}
