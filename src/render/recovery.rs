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

use super::frame::FrameResources;
use super::present::PresentTarget;
use crate::vk::barrier::{cmd_barriers, image_barrier, ImageAccess};
use crate::vk::command::{Fence, Semaphore};
use crate::vk::error::Context as _;
use crate::vk::{Device, VkResult};
use ash::vk;
use std::sync::Arc;

/// The points of a frame where a test can make it fail ([`super::Renderer::inject_fault`]), in
/// the order the frame reaches them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultPoint {
    /// Culling, sorting and light binning.
    Prepare,
    /// Reallocating shadow maps, targets or the skybox binding for a changed scene.
    Resources,
    /// Writing the frame's uniform and storage buffers.
    Upload,
    /// Inside the pass of this name (a top-level pass such as `"lighting"`), after its debug
    /// label and timestamp span have opened.
    Pass(&'static str),
    /// Just before `vkQueueSubmit2`, after the command buffer has ended.
    Submit,
}

/// The top-level passes a [`FaultPoint::Pass`] can name.
pub const FAULT_PASSES: [&str; 8] = ["shadow", "gbuffer", "ssao", "lighting", "post", "debug", "hud", "present"];

impl FaultPoint {
    /// `prepare`, `resources`, `upload`, `submit`, or `pass NAME` (one of [`FAULT_PASSES`]).
    pub fn parse(text: &str) -> Option<FaultPoint> {
        let words: Vec<&str> = text.split_whitespace().collect();
        Some(match words.as_slice() {
            ["prepare"] => FaultPoint::Prepare,
            ["resources"] => FaultPoint::Resources,
            ["upload"] => FaultPoint::Upload,
            ["submit"] => FaultPoint::Submit,
            ["pass", name] => FaultPoint::Pass(FAULT_PASSES.iter().copied().find(|p| p == name)?),
            _ => return None,
        })
    }
}

/// The error a fault injection produces.
pub fn injected(point: FaultPoint) -> crate::vk::VkError {
    crate::vk::VkError::InjectedFault(format!("{point:?}"))
}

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
    if let Some(to) = &present {
        let range =
            vk::ImageSubresourceRange::default().aspect_mask(vk::ImageAspectFlags::COLOR).level_count(1).layer_count(1);
        cmd_barriers(
            d,
            cmd,
            &[image_barrier(to.image, range, ImageAccess::SwapchainAcquired, ImageAccess::TransferDst)],
            &[],
        );
        let black = vk::ClearColorValue { float32: [0.0, 0.0, 0.0, 1.0] };
        // SAFETY: the image was just transitioned to TRANSFER_DST_OPTIMAL; `cmd` is recording.
        unsafe { d.cmd_clear_color_image(cmd, to.image, vk::ImageLayout::TRANSFER_DST_OPTIMAL, &black, &[range]) };
        cmd_barriers(d, cmd, &[image_barrier(to.image, range, ImageAccess::TransferDst, ImageAccess::Present)], &[]);
    }
    // SAFETY: `cmd` is recording.
    unsafe { d.end_command_buffer(cmd) }.call("vkEndCommandBuffer")?;
    // The fence may be signalled (the frame failed before its submit) or reset with nothing
    // pending (vkQueueSubmit2 itself failed); either way `submit` resets it right before.
    frame.submit(device, present.as_ref())
}
