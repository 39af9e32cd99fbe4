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
        cmd_barriers(&device.raw, cmd, &[], &[], &[buffer_barrier(buffer.raw, BufferAccess::TransferDst, ready_for)]);
        Ok(())
    })?;
    buffer.state.set(Some(ready_for)); // what a later transfer into it must wait for
    Ok(buffer)
}

/// An image whose mip `i`, layer `l` is `levels[i][l]` (tightly packed texels), left ready to be
/// sampled by fragment shaders.
pub fn upload_image(device: &Arc<Device>, desc: &ImageDesc, levels: &[Vec<&[u8]>]) -> VkResult<Image> {
    if levels.len() != desc.mip_levels as usize || levels.iter().any(|l| l.len() != desc.layers as usize) {
        return Err(VkError::InvalidData {
            what: desc.name.to_string(),
            problem: format!("upload data does not match {} mips x {} layers", desc.mip_levels, desc.layers),
        });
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
            &[],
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
            &[],
            &[image_barrier(image.raw, range, ImageAccess::TransferDst, ImageAccess::FragmentSampled)],
            &[],
        );
        Ok(())
    })?;
    Ok(image)
}

/// Whether `format` (optimal tiling) can be the source and destination of a linear blit, which
/// [`upload_image_mipmapped`] needs.
pub fn can_blit_mips(device: &Device, format: vk::Format) -> bool {
    // SAFETY: a plain query on the device's own physical device.
    let props = unsafe { device.instance.raw.get_physical_device_format_properties(device.info.raw, format) };
    let need = vk::FormatFeatureFlags::BLIT_SRC
        | vk::FormatFeatureFlags::BLIT_DST
        | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR;
    props.optimal_tiling_features.contains(need)
}

/// A 2D image (one layer) from its level 0, every smaller level built on the GPU by a chain of
/// linear blits, each level from the one above (sRGB formats filter in linear light, as the
/// blit converts). `desc.mip_levels` is the whole chain; check [`can_blit_mips`] first.
pub fn upload_image_mipmapped(device: &Arc<Device>, desc: &ImageDesc, level0: &[u8]) -> VkResult<Image> {
    let mut desc = desc.clone();
    desc.usage |= vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC;
    let image = Image::new(device, &desc)?;
    let staging = staging(device, desc.name, level0)?;
    let level = |mip: u32| image.full_range().base_mip_level(mip).level_count(1);
    let layers = |mip: u32| {
        vk::ImageSubresourceLayers::default()
            .aspect_mask(image.aspect)
            .mip_level(mip)
            .base_array_layer(0)
            .layer_count(1)
    };
    let corner = |mip: u32| vk::Offset3D {
        x: (desc.extent.width >> mip).max(1) as i32,
        y: (desc.extent.height >> mip).max(1) as i32,
        z: 1,
    };
    submit_and_wait(device, &format!("upload {} (GPU mips)", desc.name), |cmd| {
        let d = &device.raw;
        let full = image.full_range();
        cmd_barriers(
            d,
            cmd,
            &[],
            &[image_barrier(image.raw, full, ImageAccess::Undefined, ImageAccess::TransferDst)],
            &[],
        );
        let copy = vk::BufferImageCopy::default().image_subresource(layers(0)).image_extent(vk::Extent3D {
            width: desc.extent.width,
            height: desc.extent.height,
            depth: 1,
        });
        // SAFETY: the region is level 0, which the staging buffer holds exactly; `cmd` is recording.
        unsafe {
            d.cmd_copy_buffer_to_image(cmd, staging.raw, image.raw, vk::ImageLayout::TRANSFER_DST_OPTIMAL, &[copy])
        };
        for mip in 1..desc.mip_levels {
            let src = image_barrier(image.raw, level(mip - 1), ImageAccess::TransferDst, ImageAccess::TransferSrc);
            cmd_barriers(d, cmd, &[], &[src], &[]);
            let blit = vk::ImageBlit::default()
                .src_subresource(layers(mip - 1))
                .src_offsets([vk::Offset3D::default(), corner(mip - 1)])
                .dst_subresource(layers(mip))
                .dst_offsets([vk::Offset3D::default(), corner(mip)]);
            // SAFETY: level mip-1 is TRANSFER_SRC (barrier above), level mip still TRANSFER_DST.
            unsafe {
                d.cmd_blit_image(
                    cmd,
                    image.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    image.raw,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[blit],
                    vk::Filter::LINEAR,
                )
            };
        }
        let last = desc.mip_levels - 1;
        let mut to_sampled =
            vec![image_barrier(image.raw, level(last), ImageAccess::TransferDst, ImageAccess::FragmentSampled)];
        if last > 0 {
            let above = image.full_range().base_mip_level(0).level_count(last);
            to_sampled.push(image_barrier(image.raw, above, ImageAccess::TransferSrc, ImageAccess::FragmentSampled));
        }
        cmd_barriers(d, cmd, &[], &to_sampled, &[]);
        Ok(())
    })?;
    Ok(image)
}
