//! What a transmissive surface sees through itself: a copy of the lit HDR image as it stands
//! before the forward pass (the opaque scene and the layered materials over it), with a mip
//! chain, so a rough surface samples it blurred (KHR_materials_transmission, as the Khronos
//! Sample Renderer does with its opaque framebuffer). Made only in frames that draw a
//! transmissive surface: `transmission/copy`, then one `transmission/mipN` blit per level.

use crate::render::graph::{Graph, Lifetime, Queue, ResourceId};
use crate::render::targets::HDR_FORMAT;
use crate::vk::barrier::{ImageAccess, ImageState};
use crate::vk::{Device, Image, ImageDesc, VkResult};
use ash::vk;
use std::sync::Arc;

pub struct TransmissionSource {
    /// At the render resolution, every mip down to 1x1; sampled by the layered shader.
    pub image: Image,
    /// Each level's last use (the graph declares each level as its own resource).
    states: Vec<ImageState>,
}

impl TransmissionSource {
    pub fn new(device: &Arc<Device>, extent: vk::Extent2D) -> VkResult<TransmissionSource> {
        use vk::ImageUsageFlags as U;
        let mut desc = ImageDesc::new_2d(
            "transmission source",
            extent,
            HDR_FORMAT,
            U::SAMPLED | U::TRANSFER_SRC | U::TRANSFER_DST,
        );
        desc.mip_levels = 32 - extent.width.max(extent.height).max(1).leading_zeros();
        let image = Image::new(device, &desc)?;
        let states = (0..desc.mip_levels).map(|_| ImageState::default()).collect();
        Ok(TransmissionSource { image, states })
    }

    fn level(&self, g: &mut Graph, mip: u32) -> ResourceId {
        let range = vk::ImageSubresourceRange::default()
            .aspect_mask(vk::ImageAspectFlags::COLOR)
            .base_mip_level(mip)
            .level_count(1)
            .layer_count(1);
        let name = format!("transmission source mip {mip}");
        g.image_part((name, "transmission source"), Lifetime::Imported, &self.image, range, &self.states[mip as usize])
    }

    /// Every level as a graph resource, for a pass that samples the whole chain.
    pub fn levels(&self, g: &mut Graph) -> Vec<ResourceId> {
        (0..self.image.mip_levels).map(|m| self.level(g, m)).collect()
    }

    /// Declares the copy of `hdr` into level 0 and the blits down the chain; returns the levels.
    pub fn add(&self, g: &mut Graph, hdr: ResourceId, hdr_image: vk::Image, extent: vk::Extent2D) -> Vec<ResourceId> {
        let levels = self.levels(g);
        let target = self.image.raw;
        g.pass("transmission/copy", Queue::Transfer)
            .read(hdr, ImageAccess::TransferSrc)
            .write(levels[0], ImageAccess::TransferDst)
            .record(move |ctx| {
                blit(ctx.device, ctx.cmd, (hdr_image, 0, extent), (target, 0, extent));
                Ok(())
            });
        for mip in 1..levels.len() {
            let size =
                |m: usize| vk::Extent2D { width: (extent.width >> m).max(1), height: (extent.height >> m).max(1) };
            let (from, to) = (size(mip - 1), size(mip));
            g.pass(format!("transmission/mip{mip}"), Queue::Transfer)
                .read(levels[mip - 1], ImageAccess::TransferSrc)
                .write(levels[mip], ImageAccess::TransferDst)
                .untimed()
                .record(move |ctx| {
                    blit(ctx.device, ctx.cmd, (target, mip as u32 - 1, from), (target, mip as u32, to));
                    Ok(())
                });
        }
        levels
    }
}

/// A linear blit of one level of `from` onto one level of `to` (whole levels).
fn blit(
    device: &Device,
    cmd: vk::CommandBuffer,
    from: (vk::Image, u32, vk::Extent2D),
    to: (vk::Image, u32, vk::Extent2D),
) {
    let corner = |e: vk::Extent2D| vk::Offset3D { x: e.width as i32, y: e.height as i32, z: 1 };
    let layers = |mip: u32| {
        vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).mip_level(mip).layer_count(1)
    };
    let region = vk::ImageBlit::default()
        .src_subresource(layers(from.1))
        .src_offsets([vk::Offset3D::default(), corner(from.2)])
        .dst_subresource(layers(to.1))
        .dst_offsets([vk::Offset3D::default(), corner(to.2)]);
    // SAFETY: `cmd` is recording outside a rendering scope; the graph put the source level in
    // TRANSFER_SRC_OPTIMAL and the destination level in TRANSFER_DST_OPTIMAL just before; both
    // images have the usages (hdr: TRANSFER_SRC; the chain: both) and a blittable float format.
    unsafe {
        device.raw.cmd_blit_image(
            cmd,
            from.0,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            to.0,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &[region],
            vk::Filter::LINEAR,
        );
    }
}
