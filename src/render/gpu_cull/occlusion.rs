//! Occlusion culling's phase 2 on the GPU culler's buffers (the late dispatch, see the parent
//! module's docs and docs/architecture.md), and the copy of the per-object statuses that the
//! culling debug view reads back.

use super::{buffer, GpuCull, GROUP_SIZE, LATE_PUSH_BYTES};
use crate::render::hiz::HiZ;
use crate::vk::barrier::{buffer_barrier, cmd_barriers, BufferAccess};
use crate::vk::pipeline::PUSH_STAGES;
use crate::vk::{Buffer, Device, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

impl GpuCull {
    /// Records occlusion culling's phase 2 for `slot` (after the G-buffer drew phase 1 and
    /// `hiz` built the pyramid from its depth): the late buckets' commands, ready for the
    /// indirect draws, and the visibility bits for the next frame. Nothing without occlusion.
    pub fn record_late(&mut self, device: &Device, cmd: vk::CommandBuffer, slot: usize, hiz: &HiZ) {
        let Some(view_proj) = self.occlusion else { return };
        let d = &device.raw;
        let s = &self.slots[slot];
        let (commands, counts, visibility) = (s.commands.raw, s.counts.raw, self.visibility.raw);
        cmd_barriers(
            d,
            cmd,
            &[],
            &[
                buffer_barrier(counts, BufferAccess::IndirectRead, BufferAccess::ComputeReadWrite),
                buffer_barrier(commands, BufferAccess::IndirectRead, BufferAccess::ComputeReadWrite),
                buffer_barrier(visibility, BufferAccess::ComputeReadWrite, BufferAccess::ComputeReadWrite),
            ],
        );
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
            // pyramid `hiz` just built (left sampled by its last barrier).
            unsafe {
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.late_pipeline.raw);
                let sets = [s.set, hiz.read_set()];
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.late_layout.raw, 0, &sets, &[]);
                d.cmd_push_constants(cmd, self.late_layout.raw, PUSH_STAGES, 0, &push);
                d.cmd_dispatch(cmd, self.objects.div_ceil(GROUP_SIZE), 1, 1);
            }
        }
        cmd_barriers(
            d,
            cmd,
            &[],
            &[
                buffer_barrier(counts, BufferAccess::ComputeReadWrite, BufferAccess::IndirectRead),
                buffer_barrier(commands, BufferAccess::ComputeReadWrite, BufferAccess::IndirectRead),
            ],
        );
    }

    /// Copies this frame's per-object statuses (what the camera's culling found) for the debug
    /// view, read back with the counters once the frame has finished (`last_status`).
    pub fn record_status_copy(&mut self, device: &Device, cmd: vk::CommandBuffer, slot: usize) -> VkResult<()> {
        let bytes = u64::from(self.objects) * 4;
        let s = &mut self.slots[slot];
        s.status_copied = 0;
        if bytes == 0 {
            return Ok(());
        }
        if s.status.as_ref().is_none_or(|b| b.size < bytes) {
            let usage = vk::BufferUsageFlags::TRANSFER_DST;
            s.status =
                Some(buffer(&self.device, "cull status", bytes.next_power_of_two(), usage, MemoryLocation::GpuToCpu)?);
        }
        let (Some(status), visibility) = (&s.status, self.visibility.raw) else { return Ok(()) };
        let d = &device.raw;
        cmd_barriers(
            d,
            cmd,
            &[],
            &[buffer_barrier(visibility, BufferAccess::ComputeReadWrite, BufferAccess::TransferSrc)],
        );
        // SAFETY: both buffers hold `bytes`; the barrier above ordered the shaders' writes first.
        unsafe { d.cmd_copy_buffer(cmd, visibility, status.raw, &[vk::BufferCopy::default().size(bytes)]) };
        cmd_barriers(
            d,
            cmd,
            &[],
            &[
                buffer_barrier(visibility, BufferAccess::TransferSrc, BufferAccess::ComputeReadWrite),
                buffer_barrier(status.raw, BufferAccess::TransferDst, BufferAccess::HostRead),
            ],
        );
        s.status_copied = self.objects;
        Ok(())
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
