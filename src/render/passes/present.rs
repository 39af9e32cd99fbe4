//! Copying the finished output into a swapchain image for presentation.

use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Access, Graph, Handle, ImageState, Lifetime, Queue, State};
use crate::render::pass::PassContext;
use crate::render::present_draw::{DrawTarget, PresentDrawPass};
use crate::render::targets::Targets;
use crate::vk::barrier::ImageAccess;
use crate::vk::swapchain::PresentMethod;
use crate::vk::VkResult;
use ash::vk;
use std::cell::Cell;

pub use crate::render::frame::PresentTarget;

/// Declares `present`: the output copied into the swapchain image by the target's method (a
/// blit, or a draw where the swapchain allows no blit), which the frame leaves for the
/// presentation engine.
pub fn add_present<'a>(
    g: &mut Graph<'a>,
    f: &FrameRefs<'a>,
    to: &'a PresentTarget,
    draw: &'a mut PresentDrawPass,
) -> VkResult<()> {
    // Just acquired: its contents are discarded, and the barrier waits for the acquire
    // semaphore, which the frame's submit waits on at ALL_TRANSFER.
    let state = ImageState::new(Cell::new(ImageAccess::SwapchainAcquired));
    let range =
        vk::ImageSubresourceRange::default().aspect_mask(vk::ImageAspectFlags::COLOR).level_count(1).layer_count(1);
    let handle = Handle::Image { raw: to.image, range, format: to.format, extent: to.extent };
    let swapchain = g.resource("swapchain", Lifetime::Imported, handle, State::Image(state));
    g.export_as(swapchain, Access::Image(ImageAccess::Present));
    let targets = f.targets;
    match to.method {
        PresentMethod::Blit => {
            g.pass("present", Queue::Transfer)
                .read(f.ids.output, ImageAccess::TransferSrc)
                .write(swapchain, ImageAccess::TransferDst)
                .record(move |ctx| {
                    record_present_blit(ctx, targets, to);
                    Ok(())
                });
        }
        PresentMethod::Draw { encode_srgb } => {
            let target =
                DrawTarget { image: to.image, view: to.view, format: to.format, extent: to.extent, encode_srgb };
            let pipeline = draw.pipeline(to.format)?;
            let draw: &'a PresentDrawPass = draw;
            g.pass("present", Queue::Graphics)
                .read(f.ids.output, ImageAccess::FragmentSampled)
                .write(swapchain, ImageAccess::ColorAttachmentWrite)
                .record(move |ctx| {
                    draw.record(ctx, pipeline, &target);
                    Ok(())
                });
        }
    }
    Ok(())
}

/// Blits `output` into the swapchain image (scaling if a resize is still catching up).
fn record_present_blit(ctx: &PassContext, targets: &Targets, to: &PresentTarget) {
    let (d, cmd) = (&ctx.device.raw, ctx.cmd);
    let corner = |e: vk::Extent2D| vk::Offset3D { x: e.width as i32, y: e.height as i32, z: 1 };
    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
    let blit = vk::ImageBlit::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), corner(targets.output_extent)])
        .dst_subresource(layers)
        .dst_offsets([vk::Offset3D::default(), corner(to.extent)]);
    let filter = if targets.output_extent == to.extent { vk::Filter::NEAREST } else { vk::Filter::LINEAR };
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
}
