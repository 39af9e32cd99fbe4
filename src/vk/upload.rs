//! Uploads, always through a staging buffer: lavapipe's single host-visible memory type would
//! let a direct map of device memory work here and break on a real GPU.

use super::barrier::{buffer_barrier, cmd_barriers, image_barrier, BufferAccess, ImageAccess};
use super::buffer::{Buffer, BufferDesc};
use super::command::submit_and_wait;
use super::device::Device;
use super::error::{VkError, VkResult};
use super::image::{Image, ImageDesc};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

fn staging(device: &Arc<Device>, name: &str, bytes: &[u8]) -> VkResult<Buffer> {
    let mut staging = Buffer::new(
        device,
        &BufferDesc {
            name: &format!("{name} staging"),
            size: bytes.len() as u64,
            usage: vk::BufferUsageFlags::TRANSFER_SRC,
            location: MemoryLocation::CpuToGpu,
        },
    )?;
    staging.write(0, bytes)?;
    Ok(staging)
}

/// A GPU-only buffer holding `bytes`, ready for `ready_for` once this returns.
pub fn upload_buffer(
    device: &Arc<Device>,
    name: &str,
    usage: vk::BufferUsageFlags,
    bytes: &[u8],
    ready_for: BufferAccess,
) -> VkResult<Buffer> {
    let buffer = Buffer::new(
        device,
        &BufferDesc {
            name,
            size: bytes.len() as u64,
            usage: usage | vk::BufferUsageFlags::TRANSFER_DST,
            location: MemoryLocation::GpuOnly,
        },
    )?;
    let staging = staging(device, name, bytes)?;
    submit_and_wait(device, &format!("upload {name}"), |cmd| {
        let region = vk::BufferCopy::default().size(bytes.len() as u64);
        // SAFETY: both buffers are live and large enough; `cmd` is recording.
        unsafe { device.raw.cmd_copy_buffer(cmd, staging.raw, buffer.raw, &[region]) };
        cmd_barriers(&device.raw, cmd, &[], &[buffer_barrier(buffer.raw, BufferAccess::TransferDst, ready_for)]);
        Ok(())
    })?;
    Ok(buffer)
}

/// An image whose mip `i`, layer `l` is `levels[i][l]` (tightly packed texels), left ready to be
/// sampled by fragment shaders.
pub fn upload_image(device: &Arc<Device>, desc: &ImageDesc, levels: &[Vec<&[u8]>]) -> VkResult<Image> {
    if levels.len() != desc.mip_levels as usize || levels.iter().any(|l| l.len() != desc.layers as usize) {
        return Err(VkError::Other(format!(
            "{}: upload data does not match {} mips x {} layers",
            desc.name, desc.mip_levels, desc.layers
        )));
    }
    let mut desc = desc.clone();
    desc.usage |= vk::ImageUsageFlags::TRANSFER_DST;
    let image = Image::new(device, &desc)?;
    let mut bytes = Vec::new();
    let mut regions = Vec::new();
    for (mip, layers) in levels.iter().enumerate() {
        let w = (desc.extent.width >> mip).max(1);
        let h = (desc.extent.height >> mip).max(1);
        for (layer, data) in layers.iter().enumerate() {
            regions.push(
                vk::BufferImageCopy::default()
                    .buffer_offset(bytes.len() as u64)
                    .image_subresource(
                        vk::ImageSubresourceLayers::default()
                            .aspect_mask(image.aspect)
                            .mip_level(mip as u32)
                            .base_array_layer(layer as u32)
                            .layer_count(1),
                    )
                    .image_extent(vk::Extent3D { width: w, height: h, depth: 1 }),
            );
            bytes.extend_from_slice(data);
            // Keep every region 16-byte aligned: a multiple of any texel size piazza uses.
            bytes.resize(bytes.len().next_multiple_of(16), 0);
        }
    }
    let staging = staging(device, desc.name, &bytes)?;
    submit_and_wait(device, &format!("upload {}", desc.name), |cmd| {
        let range = image.full_range();
        cmd_barriers(
            &device.raw,
            cmd,
            &[image_barrier(image.raw, range, ImageAccess::Undefined, ImageAccess::TransferDst)],
            &[],
        );
        // SAFETY: regions lie inside the staging buffer and the image; `cmd` is recording.
        unsafe {
            device.raw.cmd_copy_buffer_to_image(
                cmd,
                staging.raw,
                image.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &regions,
            )
        };
        cmd_barriers(
            &device.raw,
            cmd,
            &[image_barrier(image.raw, range, ImageAccess::TransferDst, ImageAccess::FragmentSampled)],
            &[],
        );
        Ok(())
    })?;
    Ok(image)
}
