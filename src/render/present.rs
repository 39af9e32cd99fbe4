//! Copying the finished output into a swapchain image for presentation.

use super::pass::PassContext;
use super::present_draw::{DrawTarget, PresentDrawPass};
use super::targets::Targets;
use crate::vk::barrier::{cmd_barriers, image_barrier, ImageAccess};
use crate::vk::swapchain::PresentMethod;
use crate::vk::VkResult;
use ash::vk;

/// The swapchain image a frame ends in, and the semaphore that says it is done.
#[derive(Clone, Copy, Debug)]
pub struct PresentTarget {
    pub image: vk::Image,
    /// A colour view of `image`, for [`PresentMethod::Draw`].
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    /// Blit, or draw where the swapchain does not allow a blit (see `vk::swapchain`).
    pub method: PresentMethod,
    /// Signalled when the frame has written `image` (the swapchain's per-image semaphore).
    pub render_finished: vk::Semaphore,
}

/// Copies the output into the swapchain image by the target's method, leaving it for present.
pub fn record_present(
    ctx: &PassContext,
    targets: &mut Targets,
    to: &PresentTarget,
    draw: &mut PresentDrawPass,
) -> VkResult<()> {
    match to.method {
        PresentMethod::Blit => {
            record_present_blit(ctx, targets, to);
            Ok(())
        }
        PresentMethod::Draw { encode_srgb } => {
            let target = DrawTarget {
                image: to.image,
                view: to.view,
                format: to.format,
                extent: to.extent,
                encode_srgb,
                from: ImageAccess::SwapchainAcquired,
                to: ImageAccess::Present,
            };
            draw.record(ctx, targets, &target)
        }
    }
}

/// Blits `output` into the swapchain image (scaling if a resize is still catching up) and hands
/// the image to the presentation engine.
pub fn record_present_blit(ctx: &PassContext, targets: &mut Targets, to: &PresentTarget) {
    let (d, cmd) = (&ctx.device.raw, ctx.cmd);
    let range =
        vk::ImageSubresourceRange::default().aspect_mask(vk::ImageAspectFlags::COLOR).level_count(1).layer_count(1);
    let barriers = [
        targets.output.transition(ImageAccess::TransferSrc),
        image_barrier(to.image, range, ImageAccess::SwapchainAcquired, ImageAccess::TransferDst),
    ];
    cmd_barriers(d, cmd, &barriers, &[]);
    let corner = |e: vk::Extent2D| vk::Offset3D { x: e.width as i32, y: e.height as i32, z: 1 };
    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
    let blit = vk::ImageBlit::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), corner(targets.extent)])
        .dst_subresource(layers)
        .dst_offsets([vk::Offset3D::default(), corner(to.extent)]);
    let filter = if targets.extent == to.extent { vk::Filter::NEAREST } else { vk::Filter::LINEAR };
    // SAFETY: both images are in the layouts set just above; `cmd` is recording.
    unsafe {
        d.cmd_blit_image(
            cmd,
            targets.output.image.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            to.image,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &[blit],
            filter,
        )
    };
    cmd_barriers(d, cmd, &[image_barrier(to.image, range, ImageAccess::TransferDst, ImageAccess::Present)], &[]);
}
