//! The workbench's A/B split: the frame is rendered twice, each time with one side's settings.
//! The first (side B) keeps a copy of its finished output; the second (side A, the one
//! presented) copies the kept image's columns right of the split over its own, before the HUD and
//! the panel. Both are copies in queue order, so the CPU never waits; the cost is a second frame
//! on the GPU and two image copies.

use super::pass::PassContext;
use super::targets::{Target, OUTPUT_FORMAT};
use crate::vk::barrier::{cmd_barriers, image_barrier, ImageAccess};
use crate::vk::{Device, Image, ImageDesc, VkResult};
use ash::vk;
use std::sync::Arc;

/// What this frame does about the split.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum SplitStep {
    #[default]
    Off,
    /// Keep a copy of this frame's output (the B side).
    Keep,
    /// Copy the kept image over the output from this column rightwards (the A side).
    ComposeFrom(u32),
}

#[derive(Default)]
pub struct SplitCompose {
    /// The kept B image, and whether it holds a frame of its extent.
    kept: Option<(Image, ImageAccess, bool)>,
}

impl SplitCompose {
    /// Records `step` against `output` (after the frame's passes, before its overlays).
    pub fn record(
        &mut self,
        ctx: &PassContext,
        device: &Arc<Device>,
        step: SplitStep,
        output: &mut Target,
    ) -> VkResult<()> {
        let extent = output.image.extent;
        if self.kept.as_ref().is_some_and(|(image, _, _)| image.extent != extent) {
            self.kept = None; // a resize: the old copy retires with this frame
        }
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        match step {
            SplitStep::Off => {}
            SplitStep::Keep => {
                if self.kept.is_none() {
                    // SAMPLED only because every `Image` has a view, which needs a viewable usage.
                    let usage = vk::ImageUsageFlags::TRANSFER_SRC
                        | vk::ImageUsageFlags::TRANSFER_DST
                        | vk::ImageUsageFlags::SAMPLED;
                    let image = Image::new(device, &ImageDesc::new_2d("split b", extent, OUTPUT_FORMAT, usage))?;
                    self.kept = Some((image, ImageAccess::Undefined, false));
                }
                if let Some((image, access, valid)) = self.kept.as_mut() {
                    let from = std::mem::replace(access, ImageAccess::TransferDst);
                    let barriers = [
                        output.transition(ImageAccess::TransferSrc),
                        image_barrier(image.raw, image.full_range(), from, ImageAccess::TransferDst),
                    ];
                    cmd_barriers(d, cmd, &barriers, &[]);
                    copy(d, cmd, output.image.raw, image.raw, 0, extent);
                    *valid = true;
                }
            }
            SplitStep::ComposeFrom(x) => {
                let Some((image, access, true)) = self.kept.as_mut() else { return Ok(()) };
                if x >= extent.width {
                    return Ok(());
                }
                let from = std::mem::replace(access, ImageAccess::TransferSrc);
                let barriers = [
                    output.transition(ImageAccess::TransferDst),
                    image_barrier(image.raw, image.full_range(), from, ImageAccess::TransferSrc),
                ];
                cmd_barriers(d, cmd, &barriers, &[]);
                copy(d, cmd, image.raw, output.image.raw, x, extent);
            }
        }
        Ok(())
    }
}

/// Copies the columns from `x` to the right edge of `src` into `dst`.
fn copy(d: &ash::Device, cmd: vk::CommandBuffer, src: vk::Image, dst: vk::Image, x: u32, extent: vk::Extent2D) {
    let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
    let region = vk::ImageCopy::default()
        .src_subresource(layers)
        .dst_subresource(layers)
        .src_offset(vk::Offset3D { x: x as i32, y: 0, z: 0 })
        .dst_offset(vk::Offset3D { x: x as i32, y: 0, z: 0 })
        .extent(vk::Extent3D { width: extent.width - x, height: extent.height, depth: 1 });
    // SAFETY: both images have `extent` and were transitioned to the copy layouts above; `cmd`
    // is recording.
    unsafe {
        d.cmd_copy_image(
            cmd,
            src,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            dst,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &[region],
        )
    };
}
