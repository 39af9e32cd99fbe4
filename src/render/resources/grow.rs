//! Host-visible buffers that grow: replaced by one of the next power-of-two size when what they
//! must hold no longer fits (the old one retires with the frame that used it).

use crate::vk::{Buffer, BufferDesc, Device, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Writes the objects `only` lists (`None`: all) into the host-visible buffer `b`, replacing it
/// with one of the next power-of-two size first, and then writing all, when they do not fit;
/// true when replaced (the set must be rewritten).
pub fn write_objects<T: bytemuck::Pod>(
    device: &Arc<Device>,
    b: &mut Buffer,
    all: &[T],
    only: Option<&[u32]>,
) -> VkResult<bool> {
    let bytes: &[u8] = bytemuck::cast_slice(all);
    let Some(only) = only.filter(|_| bytes.len() as u64 <= b.size) else {
        return fit(device, b, bytes);
    };
    let mapped = b.mapped_mut()?;
    let size = size_of::<T>();
    for &i in only {
        let at = i as usize * size;
        // Within `all`, so within the buffer (it holds at least `bytes`).
        if let (Some(src), Some(dst)) = (bytes.get(at..at + size), mapped.get_mut(at..at + size)) {
            dst.copy_from_slice(src);
        }
    }
    Ok(false)
}

/// Writes `bytes` into the host-visible storage buffer `b`, replacing it with one of the next
/// power-of-two size first when they do not fit; true when replaced (the set must be rewritten).
pub fn fit(device: &Arc<Device>, b: &mut Buffer, bytes: &[u8]) -> VkResult<bool> {
    let usage = vk::BufferUsageFlags::STORAGE_BUFFER;
    let grown = reserve(device, b, bytes.len() as u64, usage, MemoryLocation::CpuToGpu)?;
    b.write(0, bytes)?;
    Ok(grown)
}

/// Replaces `b` by a buffer of the next power of two at least `bytes` long when it is shorter
/// (its name kept); true when it did.
pub fn reserve(
    device: &Arc<Device>,
    b: &mut Buffer,
    bytes: u64,
    usage: vk::BufferUsageFlags,
    location: MemoryLocation,
) -> VkResult<bool> {
    if bytes <= b.size {
        return Ok(false);
    }
    let name = b.name.clone();
    *b = Buffer::new(device, &BufferDesc { name: &name, size: bytes.next_power_of_two().max(256), usage, location })?;
    Ok(true)
}
