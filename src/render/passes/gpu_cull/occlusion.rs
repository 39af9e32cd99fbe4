//! Occlusion culling's phase 2 on the GPU culler's buffers (the late dispatch, see the parent
//! module's docs and docs/architecture.md), and the copy of the per-object statuses that the
//! culling debug view reads back.

use super::{buffer, CullIds, GpuCull, GROUP_SIZE, LATE_PUSH_BYTES};
use crate::render::graph::{Access, Graph, Queue, ResourceId};
use crate::render::hiz::HiZ;
use crate::render::pass::PassContext;
use crate::vk::barrier::{BufferAccess, ImageAccess};
use crate::vk::{Buffer, Device, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

impl GpuCull {
    /// Declares occlusion culling's phase 2, `cull_late` (after the G-buffer drew phase 1 and
    /// `hiz` built the pyramid, `pyramid`, from its depth): the late buckets' commands and the
    /// visibility bits for the next frame.
    pub fn add_late<'a>(&'a self, g: &mut Graph<'a>, cull: &CullIds, hiz: &'a HiZ, pyramid: &[ResourceId]) {
        let mut pass = g
            .pass("cull_late", Queue::Compute)
            .modify_buffer(cull.counts, BufferAccess::ComputeReadWrite)
            .modify_buffer(cull.commands, BufferAccess::ComputeReadWrite)
            .modify_buffer(cull.visibility, BufferAccess::ComputeReadWrite);
        for &level in pyramid {
            pass = pass.read(level, ImageAccess::ComputeSampled);
        }
        let slot = cull.slot;
        pass.record(move |ctx| {
            self.record_late(ctx, slot, hiz);
            Ok(())
        });
    }

    fn record_late(&self, ctx: &PassContext, slot: usize, hiz: &HiZ) {
        let Some(view_proj) = self.occlusion else { return };
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let s = &self.slots[slot];
        let (levels, screen) = hiz.levels();
        let late_base = self.late_base() as u32;
        let words = [self.objects, self.buckets.len() as u32, late_base, levels];
        let size = [screen.width as f32, screen.height as f32, 0.0, 0.0];
        let mut push = [0u8; LATE_PUSH_BYTES as usize];
        push[..64].copy_from_slice(bytemuck::bytes_of(&view_proj.to_cols_array()));
        push[64..80].copy_from_slice(bytemuck::bytes_of(&words));
        push[80..].copy_from_slice(bytemuck::bytes_of(&size));
        if self.objects > 0 {
            // SAFETY: set 0 holds this frame's data (as for the early dispatch), set 1 the
            // pyramid `hiz` just built (sampled, as the pass declared).
            unsafe {
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.late_pipeline.raw);
                let sets = [s.set, hiz.read_set()];
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.late_layout.raw, 0, &sets, &[]);
                d.cmd_push_constants(cmd, self.late_layout.raw, self.late_layout.push_stages, 0, &push);
                d.cmd_dispatch(cmd, self.objects.div_ceil(GROUP_SIZE), 1, 1);
            }
        }
    }

    /// Declares `cull_status`: this frame's per-object statuses (what the camera's culling
    /// found) copied for the debug view, read back with the counters once the frame has
    /// finished (`last_status`). Nothing where `begin_frame` made no status buffer.
    pub fn add_status_copy<'a>(&'a self, g: &mut Graph<'a>, cull: &CullIds) {
        let Some(status) = cull.status else { return };
        g.export_as(status, Access::Buffer(BufferAccess::HostRead));
        let slot = cull.slot;
        g.pass("cull_status", Queue::Transfer)
            .read_buffer(cull.visibility, BufferAccess::TransferSrc)
            .write_buffer(status, BufferAccess::TransferDst)
            .side_effects()
            .record(move |ctx| {
                let s = &self.slots[slot];
                let bytes = u64::from(s.status_copied) * 4;
                if let Some(status) = &s.status {
                    // SAFETY: both buffers hold `bytes`; the graph ordered the shaders' writes first.
                    unsafe {
                        let copy = vk::BufferCopy::default().size(bytes);
                        ctx.device.raw.cmd_copy_buffer(ctx.cmd, self.visibility.raw, status.raw, &[copy])
                    };
                }
                Ok(())
            });
    }

    /// Per object, what the camera's culling found in the last finished frame that copied its
    /// statuses (`CULL_STATUS_*`; empty before one has).
    pub fn last_status(&self) -> &[u32] {
        &self.last_status
    }

    /// The late bucket of camera bucket `index` (drawn by the G-buffer's second phase).
    pub fn late_bucket(&self, index: usize) -> usize {
        self.late_base() + index
    }
}

/// The per-object visibility words (GPU-only; filled on the GPU before first use, copied out
/// for the debug view).
pub(super) fn visibility_buffer(device: &Arc<Device>, size: u64) -> VkResult<Buffer> {
    let usage =
        vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST | vk::BufferUsageFlags::TRANSFER_SRC;
    buffer(device, "cull visibility", size, usage, MemoryLocation::GpuOnly)
}
