//! What a pass records into: the command buffer, the device, the frame's timestamps. Every pass
//! is recorded inside one debug label and one GPU timestamp span (the executor opens them from
//! the pass's path), so timings are keyed by name and a capture tool shows the frame as the
//! list of passes.

use crate::render::fault::{injected, FaultPoint};
use crate::vk::pipeline_stats::PipelineStatsQueries;
use crate::vk::query::TimestampQueries;
use crate::vk::{Device, VkResult};
use ash::vk;
use std::ffi::CString;

/// What a pass records into: the command buffer, the device, and the frame's timestamps.
pub struct PassContext<'a> {
    pub cmd: vk::CommandBuffer,
    pub device: &'a Device,
    timestamps: Option<&'a mut TimestampQueries>,
    /// Each span's pipeline statistics (`profile --stats`), where asked for.
    pipeline_stats: Option<&'a mut PipelineStatsQueries>,
    /// A pass a test asked to fail (`Renderer::inject_fault`).
    fault: Option<FaultPoint>,
}

impl<'a> PassContext<'a> {
    pub fn new(device: &'a Device, cmd: vk::CommandBuffer, timestamps: Option<&'a mut TimestampQueries>) -> Self {
        PassContext { cmd, device, timestamps, pipeline_stats: None, fault: None }
    }

    /// Counts each span's pipeline statistics into `queries` (reset for this frame).
    pub fn with_pipeline_stats(mut self, queries: Option<&'a mut PipelineStatsQueries>) -> Self {
        self.pipeline_stats = queries;
        self
    }

    /// Makes the pass `FaultPoint::Pass(name)` fail once its label and span are open (other
    /// points are ignored here and handed back by [`PassContext::unused_fault`]).
    pub fn fail_in_pass(&mut self, fault: Option<FaultPoint>) {
        self.fault = fault;
    }

    /// The fault given to [`PassContext::fail_in_pass`] if no pass consumed it.
    pub fn unused_fault(&mut self) -> Option<FaultPoint> {
        self.fault.take()
    }

    /// Records `body` as the pass `name`, nested inside any pass that is recording it.
    pub fn record_pass<T>(
        &mut self,
        name: &str,
        body: impl FnOnce(&mut PassContext<'a>) -> VkResult<T>,
    ) -> VkResult<T> {
        let result = self.begin_span(name).and_then(|()| body(self));
        self.end_span();
        result
    }

    /// Opens the labelled, timed span `name` inside the innermost open one. It fails (with the
    /// span open, to be closed by [`PassContext::end_span`] as every span is) where a test asked
    /// this pass to.
    pub fn begin_span(&mut self, name: &str) -> VkResult<()> {
        let label = CString::new(name).unwrap_or_default();
        self.device.begin_label(self.cmd, &label);
        if let Some(t) = self.timestamps.as_deref_mut() {
            t.begin(self.cmd, name);
        }
        if let Some(q) = self.pipeline_stats.as_deref_mut() {
            q.begin(self.cmd, name);
        }
        match self.fault {
            Some(point @ FaultPoint::Pass(pass)) if pass == name => {
                self.fault = None;
                Err(injected(point))
            }
            _ => Ok(()),
        }
    }

    /// Closes the innermost open span.
    pub fn end_span(&mut self) {
        if let Some(t) = self.timestamps.as_deref_mut() {
            t.end(self.cmd);
        }
        if let Some(q) = self.pipeline_stats.as_deref_mut() {
            q.end(self.cmd);
        }
        self.device.end_label(self.cmd);
    }
}
