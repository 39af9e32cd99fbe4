//! Getting back to a frame the next one can start from, after a frame failed between reserving
//! its slot and submitting it.
//!
//! A failed frame leaves three things behind that would otherwise hang or corrupt the next one:
//! a command buffer that was never submitted (so the CPU's record of every image's layout is
//! ahead of the GPU), possibly a fence reset without a submission to signal it, and possibly an
//! acquired swapchain image whose `image_available` semaphore is signalled with nobody waiting.
//! The renderer forgets the tracked layouts (the passes' `forget_contents`), and this module
//! submits a small recovery batch: it waits on the semaphore, clears the swapchain image to
//! black and hands it to presentation (so the caller may present as usual), and signals the
//! slot's fence.

use crate::render::frame::FrameResources;
use crate::render::graph::{Access, Graph, Handle, ImageState, Lifetime, Queue, State};
use crate::render::pass::PassContext;
use crate::render::present::PresentTarget;
use crate::vk::barrier::ImageAccess;
use crate::vk::command::{Fence, Semaphore};
use crate::vk::error::Context as _;
use crate::vk::{Device, VkResult};
use ash::vk;
use std::sync::Arc;

pub use crate::render::fault::{injected, FaultPoint, FAULT_PASSES};

/// Submits the recovery batch for `frame` (see the module comment). If even that fails, the
/// fence and semaphore are replaced by fresh ones (the fence signalled), so nothing waits on a
/// signal that will never come; the old ones are retired like any other handle.
pub fn recover(device: &Arc<Device>, frame: &mut FrameResources, present: Option<PresentTarget>, number: u64) {
    match submit_recovery(device, frame, present) {
        Ok(()) => frame.submitted = number,
        Err(e) => {
            log::error!("recovering from a failed frame: {e}");
            if let Ok(fence) = Fence::new(device, &format!("frame {} fence", frame.index), true) {
                frame.fence = fence;
            }
            if let Ok(semaphore) = Semaphore::new(device, &format!("frame {} image available", frame.index)) {
                frame.image_available = semaphore;
            }
        }
    }
}

fn submit_recovery(device: &Arc<Device>, frame: &mut FrameResources, present: Option<PresentTarget>) -> VkResult<()> {
    let (d, cmd) = (&device.raw, frame.cmd);
    // SAFETY: the slot's fence signalled before the failed frame began, and the failed frame
    // submitted nothing, so its command buffer is not in use (recording or not, a pool reset
    // returns it to the initial state).
    unsafe { d.reset_command_pool(frame.pool.raw, vk::CommandPoolResetFlags::empty()) }.call("vkResetCommandPool")?;
    let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
    // SAFETY: `cmd` was just reset.
    unsafe { d.begin_command_buffer(cmd, &begin) }.call("vkBeginCommandBuffer")?;
    if let Some(t) = frame.timestamps.as_mut() {
        // No spans: the failed frame reports no timings.
        t.reset(cmd);
    }
    if let Some(q) = frame.pipeline_stats.as_mut() {
        q.reset(cmd);
    }
    if let Some(to) = &present {
        // A graph of one pass: the acquired image cleared to black and handed to presentation.
        let range =
            vk::ImageSubresourceRange::default().aspect_mask(vk::ImageAspectFlags::COLOR).level_count(1).layer_count(1);
        let mut g = Graph::default();
        let handle = Handle::Image { raw: to.image, range, format: to.format, extent: to.extent };
        let state = ImageState::new(std::cell::Cell::new(ImageAccess::SwapchainAcquired));
        let swapchain = g.resource("swapchain", Lifetime::Imported, handle, State::Image(state));
        g.export_as(swapchain, Access::Image(ImageAccess::Present));
        g.pass("recovery", Queue::Transfer).write(swapchain, ImageAccess::TransferDst).record(|ctx| {
            let black = vk::ClearColorValue { float32: [0.0, 0.0, 0.0, 1.0] };
            // SAFETY: the pass declared the image a transfer destination; `cmd` is recording.
            unsafe {
                ctx.device.raw.cmd_clear_color_image(
                    ctx.cmd,
                    to.image,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &black,
                    &[range],
                )
            };
            Ok(())
        });
        g.execute(&mut PassContext::new(device, cmd, None))?;
    }
    // SAFETY: `cmd` is recording.
    unsafe { d.end_command_buffer(cmd) }.call("vkEndCommandBuffer")?;
    // The fence may be signalled (the frame failed before its submit) or reset with nothing
    // pending (vkQueueSubmit2 itself failed); either way `submit` resets it right before.
    frame.submit(device, present.as_ref())
}
