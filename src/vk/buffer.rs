//! Buffers: one owner per `VkBuffer` and its memory, destroyed through the retire queue.

use super::barrier::BufferState;
use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkError, VkResult};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// How to create a [`Buffer`].
#[derive(Clone, Debug)]
pub struct BufferDesc<'a> {
    pub name: &'a str,
    pub size: u64,
    pub usage: vk::BufferUsageFlags,
    /// `GpuOnly` for anything the GPU reads each frame (filled through staging), `CpuToGpu` for
    /// staging and per-frame uniforms, `GpuToCpu` for readback.
    pub location: MemoryLocation,
}

pub struct Buffer {
    pub raw: vk::Buffer,
    pub size: u64,
    pub name: String,
    /// How the GPU last used it (`None`: not since it was made), kept here so a new buffer
    /// always starts with nothing to wait for; the frame graph moves it.
    pub state: BufferState,
    location: MemoryLocation,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

impl Buffer {
    pub fn new(device: &Arc<Device>, desc: &BufferDesc) -> VkResult<Buffer> {
        let info = vk::BufferCreateInfo::default()
            .size(desc.size.max(1))
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: plain creation on a live device.
        let raw = unsafe { device.raw.create_buffer(&info, None) }.call("vkCreateBuffer")?;
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let allocation = device.allocator().allocate(&AllocationCreateDesc {
            name: desc.name,
            requirements,
            location: desc.location,
            linear: true,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let allocation = match allocation {
            Ok(a) => a,
            Err(source) => {
                // SAFETY: the buffer was never bound or used; it is destroyed once, here.
                unsafe { device.raw.destroy_buffer(raw, None) };
                return Err(VkError::Alloc { name: desc.name.to_string(), source });
            }
        };
        // SAFETY: the memory is fresh, unbound and large enough for `requirements`.
        let bound = unsafe { device.raw.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) };
        let buffer = Buffer {
            state: BufferState::default(),
            raw,
            size: desc.size,
            name: desc.name.to_string(),
            location: desc.location,
            allocation: Some(allocation),
            device: device.clone(),
        };
        bound.call("vkBindBufferMemory")?;
        device.set_name(raw, desc.name);
        Ok(buffer)
    }

    /// The buffer's memory as bytes. Only CPU-visible buffers may be mapped: lavapipe has one
    /// memory type for everything, so mapping a GPU-only buffer would work here and fail on a
    /// real GPU. This refuses it everywhere.
    pub fn mapped_mut(&mut self) -> VkResult<&mut [u8]> {
        if self.location == MemoryLocation::GpuOnly {
            return Err(VkError::NotHostVisible { buffer: self.name.clone() });
        }
        let size = self.size as usize;
        self.allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .map(|s| &mut s[..size])
            .ok_or_else(|| VkError::NotHostVisible { buffer: self.name.clone() })
    }

    /// Copies `bytes` into a CPU-visible buffer at `offset`.
    pub fn write(&mut self, offset: usize, bytes: &[u8]) -> VkResult<()> {
        let (name, size) = (self.name.clone(), self.size);
        let mapped = self.mapped_mut()?;
        let out_of_bounds = || VkError::OutOfBounds { buffer: name, offset, len: bytes.len(), size };
        let dst = mapped.get_mut(offset..offset + bytes.len()).ok_or_else(out_of_bounds)?;
        dst.copy_from_slice(bytes);
        Ok(())
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        if let Some(allocation) = self.allocation.take() {
            self.device.retire(Retired::Buffer(self.raw, allocation));
        }
    }
}
