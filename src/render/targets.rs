//! Screen-sized render targets, owned in one place and recreated together on resize. Each
//! remembers how it was last used, so every transition is written as "to" only.

use crate::vk::barrier::{image_barrier, ImageAccess};
use crate::vk::{Device, Image, ImageDesc, VkResult};
use ash::vk;
use std::sync::Arc;

/// Linear HDR radiance (the lighting output, before tonemapping).
pub const HDR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Reverse-Z depth: 1 at the near plane, cleared to 0.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
/// The final image; sRGB so the hardware encodes on write and readback gives display bytes.
pub const OUTPUT_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

/// The names tests and debug views use to ask for a target.
pub const TARGET_NAMES: [&str; 3] = ["hdr", "depth", "output"];

pub struct Target {
    pub image: Image,
    pub access: ImageAccess,
}

impl Target {
    fn new(
        device: &Arc<Device>,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
    ) -> VkResult<Target> {
        let usage = usage | vk::ImageUsageFlags::TRANSFER_SRC; // every target can be read back
        Ok(Target {
            image: Image::new(device, &ImageDesc::new_2d(name, extent, format, usage))?,
            access: ImageAccess::Undefined,
        })
    }

    /// The barrier that moves this target to `to`, remembering the new access.
    pub fn transition(&mut self, to: ImageAccess) -> vk::ImageMemoryBarrier2<'static> {
        let from = std::mem::replace(&mut self.access, to);
        image_barrier(self.image.raw, self.image.full_range(), from, to)
    }

    /// Like [`Target::transition`], but the old contents are discarded (cleared next).
    pub fn discard_to(&mut self, to: ImageAccess) -> vk::ImageMemoryBarrier2<'static> {
        let barrier = self.transition(to);
        barrier.old_layout(vk::ImageLayout::UNDEFINED)
    }
}

pub struct Targets {
    pub extent: vk::Extent2D,
    pub hdr: Target,
    pub depth: Target,
    pub output: Target,
}

impl Targets {
    pub fn new(device: &Arc<Device>, extent: vk::Extent2D) -> VkResult<Targets> {
        use vk::ImageUsageFlags as U;
        Ok(Targets {
            extent,
            hdr: Target::new(device, "hdr", extent, HDR_FORMAT, U::COLOR_ATTACHMENT | U::SAMPLED)?,
            depth: Target::new(device, "depth", extent, DEPTH_FORMAT, U::DEPTH_STENCIL_ATTACHMENT | U::SAMPLED)?,
            output: Target::new(device, "output", extent, OUTPUT_FORMAT, U::COLOR_ATTACHMENT)?,
        })
    }

    pub fn get(&self, name: &str) -> Option<&Target> {
        match name {
            "hdr" => Some(&self.hdr),
            "depth" => Some(&self.depth),
            "output" => Some(&self.output),
            _ => None,
        }
    }

    pub fn get_mut(&mut self, name: &str) -> Option<&mut Target> {
        match name {
            "hdr" => Some(&mut self.hdr),
            "depth" => Some(&mut self.depth),
            "output" => Some(&mut self.output),
            _ => None,
        }
    }
}
