//! Pipeline-statistics queries keyed by pass name (`profile --stats`): the vertex-shader,
//! clipping (primitives), fragment-shader and compute-shader invocations of every span.
//!
//! Queries of one type may not nest, so each span counts only its own work, in segments: a
//! span's query ends when a child span opens (the child gets its own) and a new one begins for
//! the span when the child closes. A span's counts are then the sum of its segments and of its
//! children's. Spans open and close outside rendering instances (the graph opens a pass's span
//! before the pass begins rendering), so a segment may cover several render instances, as a
//! query outside a render pass may.

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkResult};
use ash::vk;
use std::sync::Arc;

/// The counters, in the order Vulkan writes them (ascending bit order).
const COUNTED: vk::QueryPipelineStatisticFlags = vk::QueryPipelineStatisticFlags::from_raw(
    vk::QueryPipelineStatisticFlags::VERTEX_SHADER_INVOCATIONS.as_raw()
        | vk::QueryPipelineStatisticFlags::CLIPPING_PRIMITIVES.as_raw()
        | vk::QueryPipelineStatisticFlags::FRAGMENT_SHADER_INVOCATIONS.as_raw()
        | vk::QueryPipelineStatisticFlags::COMPUTE_SHADER_INVOCATIONS.as_raw(),
);
const COUNTERS: usize = 4;

/// What one pass made the pipeline do.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct PipelineCounts {
    /// Vertex-shader invocations (a post-transform cache may run fewer than the indices).
    pub vertices: u64,
    /// Primitives out of the clipping stage, before back-face culling (a clipped primitive may
    /// count as more than one).
    pub primitives: u64,
    /// Fragment-shader invocations (a device may count helper invocations and whole quads).
    pub fragments: u64,
    /// Compute-shader invocations: threads, not workgroups.
    pub compute: u64,
}

impl std::ops::AddAssign<&PipelineCounts> for PipelineCounts {
    fn add_assign(&mut self, o: &PipelineCounts) {
        self.vertices += o.vertices;
        self.primitives += o.primitives;
        self.fragments += o.fragments;
        self.compute += o.compute;
    }
}

/// One span's counts, its children's included.
#[derive(Clone, Debug, PartialEq)]
pub struct PassCounts {
    /// Full path, e.g. `post/fxaa`, as the span's timing has it.
    pub name: String,
    /// 0 for top-level passes.
    pub depth: usize,
    pub counts: PipelineCounts,
}

struct Span {
    name: String,
    depth: usize,
    /// Its own queries (each a segment of the span outside its children).
    segments: Vec<u32>,
    /// Whether every segment found room in the pool (else no counts are reported for it).
    complete: bool,
}

/// One frame slot's pool of pipeline-statistics queries.
pub struct PipelineStatsQueries {
    pool: vk::QueryPool,
    capacity: u32,
    next: u32,
    spans: Vec<Span>,
    /// The spans open now, innermost last.
    open: Vec<usize>,
    /// Whether a query is active now (for the innermost open span).
    active: bool,
    /// Segments that did not fit; reported once so a too-small pool is noticed.
    dropped: u32,
    device: Arc<Device>,
}

impl PipelineStatsQueries {
    /// `capacity` is in spans (each takes at most two segments on average: one before its
    /// first child and one after each child). `None` where the device lacks
    /// `pipelineStatisticsQuery`.
    pub fn new(device: &Arc<Device>, name: &str, capacity: u32) -> VkResult<Option<PipelineStatsQueries>> {
        if !device.features.pipeline_statistics {
            return Ok(None);
        }
        let capacity = capacity * 2;
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::PIPELINE_STATISTICS)
            .query_count(capacity)
            .pipeline_statistics(COUNTED);
        // SAFETY: plain creation on a live device with the feature enabled.
        let pool = unsafe { device.raw.create_query_pool(&info, None) }.call("vkCreateQueryPool")?;
        device.set_name(pool, name);
        let device = device.clone();
        Ok(Some(PipelineStatsQueries {
            pool,
            capacity,
            next: 0,
            spans: Vec::new(),
            open: Vec::new(),
            active: false,
            dropped: 0,
            device,
        }))
    }

    /// Starts a frame, outside any rendering instance: resets every query in `cmd`, forgetting
    /// the previous frame's spans.
    pub fn reset(&mut self, cmd: vk::CommandBuffer) {
        // SAFETY: `cmd` is recording; the previous frame using this pool has completed.
        unsafe { self.device.raw.cmd_reset_query_pool(cmd, self.pool, 0, self.capacity) };
        self.next = 0;
        self.spans.clear();
        self.open.clear();
        self.active = false;
    }

    /// Opens span `name` below the innermost open one, outside any rendering instance.
    pub fn begin(&mut self, cmd: vk::CommandBuffer, name: &str) {
        self.pause(cmd);
        let name = match self.open.last() {
            Some(&parent) => format!("{}/{name}", self.spans[parent].name),
            None => name.to_string(),
        };
        self.spans.push(Span { name, depth: self.open.len(), segments: Vec::new(), complete: true });
        self.open.push(self.spans.len() - 1);
        self.resume(cmd);
    }

    /// Closes the innermost open span, outside any rendering instance; its parent counts again.
    pub fn end(&mut self, cmd: vk::CommandBuffer) {
        self.pause(cmd);
        self.open.pop();
        self.resume(cmd);
    }

    /// Ends the active segment, if any.
    fn pause(&mut self, cmd: vk::CommandBuffer) {
        if std::mem::take(&mut self.active) {
            // SAFETY: ends the query `resume` made active in this command buffer, outside
            // rendering as it began.
            unsafe { self.device.raw.cmd_end_query(cmd, self.pool, self.next - 1) };
        }
    }

    /// Begins a segment for the innermost open span, if any and if the pool has room.
    fn resume(&mut self, cmd: vk::CommandBuffer) {
        let Some(&span) = self.open.last() else { return };
        if self.next == self.capacity {
            if self.dropped == 0 {
                log::warn!("pipeline-statistics pool full: {} and later spans are not counted", self.spans[span].name);
            }
            self.dropped += 1;
            self.spans[span].complete = false;
            return;
        }
        let q = self.next;
        self.next += 1;
        // SAFETY: `cmd` is recording, outside rendering; query `q` was reset this frame and no
        // other query of this pool is active (`pause` ended the previous one).
        unsafe { self.device.raw.cmd_begin_query(cmd, self.pool, q, vk::QueryControlFlags::empty()) };
        self.spans[span].segments.push(q);
        self.active = true;
    }

    /// Each span's counts (its children's included) in the order the spans opened. Call after
    /// the frame's fence has signalled; a span that lost a segment to a full pool is left out,
    /// and so are its ancestors.
    pub fn read(&self) -> VkResult<Vec<PassCounts>> {
        if self.next == 0 {
            return Ok(Vec::new());
        }
        let mut raw = vec![[0u64; COUNTERS]; self.next as usize];
        // SAFETY: the frame has completed, so every begun (and ended) query is available.
        unsafe { self.device.raw.get_query_pool_results(self.pool, 0, &mut raw, vk::QueryResultFlags::TYPE_64) }
            .call("vkGetQueryPoolResults")?;
        let own: Vec<(PipelineCounts, bool)> = self
            .spans
            .iter()
            .map(|s| {
                let mut counts = PipelineCounts::default();
                for &q in &s.segments {
                    let [vertices, primitives, fragments, compute] = raw[q as usize];
                    counts += &PipelineCounts { vertices, primitives, fragments, compute };
                }
                (counts, s.complete)
            })
            .collect();
        Ok(inclusive(&self.spans, &own))
    }
}

/// Adds each span's descendants (the spans after it, deeper, until one at its depth or above)
/// to its own counts.
fn inclusive(spans: &[Span], own: &[(PipelineCounts, bool)]) -> Vec<PassCounts> {
    (0..spans.len())
        .filter_map(|i| {
            let (mut counts, mut complete) = own[i];
            for j in (i + 1..spans.len()).take_while(|&j| spans[j].depth > spans[i].depth) {
                counts += &own[j].0;
                complete &= own[j].1;
            }
            complete.then(|| PassCounts { name: spans[i].name.clone(), depth: spans[i].depth, counts })
        })
        .collect()
}

impl Drop for PipelineStatsQueries {
    fn drop(&mut self) {
        self.device.retire(Retired::QueryPool(self.pool));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn span(name: &str, depth: usize) -> Span {
        Span { name: name.into(), depth, segments: Vec::new(), complete: true }
    }

    fn counts(fragments: u64) -> PipelineCounts {
        PipelineCounts { fragments, ..PipelineCounts::default() }
    }

    #[test]
    fn a_span_counts_its_own_segments_and_its_descendants() {
        let spans = [span("shadow", 0), span("shadow/sun", 1), span("shadow/sun/c0", 2), span("gbuffer", 0)];
        let own = [(counts(1), true), (counts(10), true), (counts(100), true), (counts(1000), true)];
        let got: Vec<(String, u64)> =
            inclusive(&spans, &own).into_iter().map(|p| (p.name, p.counts.fragments)).collect();
        let want = [("shadow", 111), ("shadow/sun", 110), ("shadow/sun/c0", 100), ("gbuffer", 1000)];
        assert_eq!(got, want.map(|(n, f)| (n.to_string(), f)));
    }

    #[test]
    fn a_span_missing_a_segment_and_its_ancestors_are_left_out() {
        let spans = [span("post", 0), span("post/fxaa", 1), span("hud", 0)];
        let own = [(counts(1), true), (counts(2), false), (counts(3), true)];
        let names: Vec<String> = inclusive(&spans, &own).into_iter().map(|p| p.name).collect();
        assert_eq!(names, ["hud"]);
    }
}
