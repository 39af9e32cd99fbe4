//! Reading targets back to the CPU, and turning their texels into linear floats.

use crate::render::graph::{Access, Graph, ImageState, Lifetime, Queue};
use crate::render::targets::Target;
use crate::vk::barrier::{BufferAccess, ImageAccess};
use crate::vk::error::ReadbackProblem;
use crate::vk::{Buffer, BufferDesc, Device, Image, VkError, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// A target's pixels: the raw bytes as stored, plus their format.
#[derive(Clone, Debug)]
pub struct Pixels {
    pub width: u32,
    pub height: u32,
    pub format: vk::Format,
    /// Row-major from the top-left, tightly packed.
    pub bytes: Vec<u8>,
}

pub fn bytes_per_texel(format: vk::Format) -> Option<usize> {
    match format {
        vk::Format::R8G8B8A8_SRGB
        | vk::Format::R8G8B8A8_UNORM
        | vk::Format::B8G8R8A8_SRGB
        | vk::Format::B8G8R8A8_UNORM => Some(4),
        vk::Format::D32_SFLOAT | vk::Format::R32_SFLOAT => Some(4),
        vk::Format::R8_UNORM => Some(1),
        vk::Format::R16G16_SFLOAT => Some(4),
        vk::Format::R16G16B16A16_SFLOAT => Some(8),
        vk::Format::R32G32B32A32_SFLOAT => Some(16),
        _ => None,
    }
}

/// Copies `target` into host memory (one-shot submit, waits), leaving it as it was.
pub fn read_target(device: &Arc<Device>, target: &Target) -> VkResult<Pixels> {
    let mut access = target.access();
    let pixels = read_image_layer(device, &target.image, &mut access, 0);
    target.state.set(access);
    pixels
}

/// Copies mip 0 of `layer` of `image`, last used as `access`, into host memory and puts the image
/// back as it was.
pub fn read_image_layer(device: &Arc<Device>, image: &Image, access: &mut ImageAccess, layer: u32) -> VkResult<Pixels> {
    read_image_level(device, image, access, layer, 0)
}

fn readback_error(image: &Image, problem: ReadbackProblem) -> VkError {
    VkError::Readback { image: image.name.clone(), problem }
}

/// Copies mip `mip` of `layer` of `image`, last used as `access` (every mip), into host memory
/// and puts the image back as it was.
pub fn read_image_level(
    device: &Arc<Device>,
    image: &Image,
    access: &mut ImageAccess,
    layer: u32,
    mip: u32,
) -> VkResult<Pixels> {
    let texel =
        bytes_per_texel(image.format).ok_or_else(|| readback_error(image, ReadbackProblem::Format(image.format)))?;
    if *access == ImageAccess::Undefined {
        return Err(readback_error(image, ReadbackProblem::NothingRendered));
    }
    if layer >= image.layers {
        return Err(readback_error(image, ReadbackProblem::NoLayer { layer, layers: image.layers }));
    }
    if mip >= image.mip_levels {
        return Err(readback_error(image, ReadbackProblem::NoMip { mip, mips: image.mip_levels }));
    }
    let (width, height) = ((image.extent.width >> mip).max(1), (image.extent.height >> mip).max(1));
    let size = width as u64 * height as u64 * texel as u64;
    let mut buffer = Buffer::new(
        device,
        &BufferDesc {
            name: &format!("{} readback", image.name),
            size,
            usage: vk::BufferUsageFlags::TRANSFER_DST,
            location: MemoryLocation::GpuToCpu,
        },
    )?;
    let restore = *access;
    // A graph of one pass: the image to TRANSFER_SRC and back as it was, the buffer made
    // visible to the host.
    let mut g = Graph::default();
    let state = ImageState::new(std::cell::Cell::new(restore));
    let source = g.image("readback source", Lifetime::Imported, image, &state);
    let into = g.buffer("readback", Lifetime::Imported, &buffer);
    g.export_as(source, Access::Image(restore));
    g.export_as(into, Access::Buffer(BufferAccess::HostRead));
    let raw = buffer.raw;
    g.pass("readback", Queue::Transfer)
        .read(source, ImageAccess::TransferSrc)
        .write_buffer(into, BufferAccess::TransferDst)
        .record(|ctx| {
            let region = vk::BufferImageCopy::default()
                .image_subresource(
                    vk::ImageSubresourceLayers::default()
                        .aspect_mask(image.aspect)
                        .mip_level(mip)
                        .base_array_layer(layer)
                        .layer_count(1),
                )
                .image_extent(vk::Extent3D { width, height, depth: 1 });
            // SAFETY: the buffer holds the whole level; `cmd` is recording; the pass declared the
            // image a transfer source.
            unsafe {
                ctx.device.raw.cmd_copy_image_to_buffer(
                    ctx.cmd,
                    image.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    raw,
                    &[region],
                )
            };
            Ok(())
        });
    g.submit_and_wait(device, "readback")?;
    let bytes = buffer.mapped_mut()?.to_vec();
    Ok(Pixels { width, height, format: image.format, bytes })
}

impl Pixels {
    /// Every texel as linear RGBA floats (sRGB decoded; depth in `r`, with a = 1).
    pub fn to_linear(&self) -> Vec<[f32; 4]> {
        match self.format {
            vk::Format::R8G8B8A8_SRGB => self
                .bytes
                .chunks_exact(4)
                .map(|c| [srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2]), f32::from(c[3]) / 255.0])
                .collect(),
            vk::Format::R8G8B8A8_UNORM => {
                self.bytes.chunks_exact(4).map(|c| [0, 1, 2, 3].map(|i| f32::from(c[i]) / 255.0)).collect()
            }
            vk::Format::R8_UNORM => self.bytes.iter().map(|&b| [f32::from(b) / 255.0, 0.0, 0.0, 1.0]).collect(),
            vk::Format::D32_SFLOAT | vk::Format::R32_SFLOAT => self
                .bytes
                .chunks_exact(4)
                .map(|c| [f32::from_le_bytes([c[0], c[1], c[2], c[3]]), 0.0, 0.0, 1.0])
                .collect(),
            // The velocity target: motion in r and g.
            vk::Format::R16G16_SFLOAT => self
                .bytes
                .chunks_exact(4)
                .map(|c| {
                    let half = |i: usize| half::f16::from_le_bytes([c[2 * i], c[2 * i + 1]]).to_f32();
                    [half(0), half(1), 0.0, 1.0]
                })
                .collect(),
            vk::Format::R16G16B16A16_SFLOAT => self
                .bytes
                .chunks_exact(8)
                .map(|c| [0, 1, 2, 3].map(|i| half::f16::from_le_bytes([c[2 * i], c[2 * i + 1]]).to_f32()))
                .collect(),
            vk::Format::R32G32B32A32_SFLOAT => self
                .bytes
                .chunks_exact(16)
                .map(|c| [0, 1, 2, 3].map(|i| f32::from_le_bytes([c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]])))
                .collect(),
            _ => Vec::new(),
        }
    }

    /// The image as 8-bit sRGB RGBA, ready for a PNG: stored bytes where the target is sRGB,
    /// otherwise linear values clamped and encoded.
    pub fn to_srgb8(&self) -> Vec<u8> {
        if self.format == vk::Format::R8G8B8A8_SRGB {
            return self.bytes.clone();
        }
        self.to_linear()
            .iter()
            .flat_map(|p| {
                [
                    linear_to_srgb(p[0]),
                    linear_to_srgb(p[1]),
                    linear_to_srgb(p[2]),
                    (p[3].clamp(0.0, 1.0) * 255.0).round() as u8,
                ]
            })
            .collect()
    }
}

pub fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

pub fn linear_to_srgb(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.0031308 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_float_targets_decode_to_linear_values() {
        let halves: [u16; 4] = [0x3c00, 0xc000, 0x3555, 0x7c00]; // 1, -2, 0.333, +inf
        let bytes = halves.iter().flat_map(|h| h.to_le_bytes()).collect();
        let pixels = Pixels { width: 1, height: 1, format: vk::Format::R16G16B16A16_SFLOAT, bytes };
        let [r, g, b, a] = pixels.to_linear()[0];
        assert_eq!((r, g), (1.0, -2.0));
        assert_eq!(b, 0.333_251_95);
        assert!(a.is_infinite());
    }

    #[test]
    fn srgb_round_trips_every_byte() {
        for b in 0..=255u8 {
            assert_eq!(linear_to_srgb(srgb_to_linear(b)), b);
        }
    }
}
