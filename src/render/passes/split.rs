//! The workbench's A/B split: the frame is rendered twice, each time with one side's settings.
//! The first (side B) keeps a copy of its finished output; the second (side A, the one
//! presented) copies the kept image's columns right of the split over its own, before the HUD and
//! the panel. Both are copies in queue order, so the CPU never waits; the cost is a second frame
//! on the GPU and two image copies.

use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Lifetime, Queue};
use crate::render::targets::{Target, OUTPUT_FORMAT};
use crate::vk::barrier::ImageAccess;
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
    /// The kept B image (a target, so the graph tracks it), and whether it holds a frame of
    /// its extent.
    kept: Option<(Target, bool)>,
}

impl SplitCompose {
    /// Declares `split` for `step` against the output (after the frame's passes, before its
    /// overlays): nothing when the split is off or has nothing kept to compose.
    pub fn add<'a>(
        &'a mut self,
        g: &mut Graph<'a>,
        f: &FrameRefs<'a>,
        device: &Arc<Device>,
        step: SplitStep,
    ) -> VkResult<()> {
        let output = &f.targets.output;
        let extent = output.image.extent;
        if self.kept.as_ref().is_some_and(|(kept, _)| kept.image.extent != extent) {
            self.kept = None; // a resize: the old copy retires with this frame
        }
        match step {
            SplitStep::Off => {}
            SplitStep::Keep => {
                if self.kept.is_none() {
                    // SAMPLED only because every `Image` has a view, which needs a viewable usage.
                    let usage = vk::ImageUsageFlags::TRANSFER_SRC
                        | vk::ImageUsageFlags::TRANSFER_DST
                        | vk::ImageUsageFlags::SAMPLED;
                    let image = Image::new(device, &ImageDesc::new_2d("split b", extent, OUTPUT_FORMAT, usage))?;
                    self.kept = Some((Target::around(image), false));
                }
                let Some((kept, valid)) = self.kept.as_mut() else { return Ok(()) };
                *valid = true;
                let kept: &'a Target = kept;
                let id = g.image("split_b", Lifetime::Imported, &kept.image, &kept.state);
                g.export(id);
                g.pass("split", Queue::Transfer)
                    .read(f.ids.output, ImageAccess::TransferSrc)
                    .write(id, ImageAccess::TransferDst)
                    .record(move |ctx| {
                        copy(&ctx.device.raw, ctx.cmd, output.image.raw, kept.image.raw, 0, extent);
                        Ok(())
                    });
            }
            SplitStep::ComposeFrom(x) => {
                let Some((kept, true)) = self.kept.as_ref() else { return Ok(()) };
                if x >= extent.width {
                    return Ok(());
                }
                let id = g.image("split_b", Lifetime::Imported, &kept.image, &kept.state);
                g.pass("split", Queue::Transfer)
                    .read(id, ImageAccess::TransferSrc)
                    .modify(f.ids.output, ImageAccess::TransferDst)
                    .record(move |ctx| {
                        copy(&ctx.device.raw, ctx.cmd, kept.image.raw, output.image.raw, x, extent);
                        Ok(())
                    });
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
