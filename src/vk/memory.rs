//! Device memory that several images are bound to at once (aliasing: the frame graph's
//! transients whose lifetimes do not overlap). One owner, shared by the images through an `Arc`:
//! it is retired after the last image bound to it, so it outlives every use of them.

use super::deferred::Retired;
use super::device::Device;
use super::error::{VkError, VkResult};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

pub struct SharedMemory {
    allocation: Option<Allocation>,
    /// What it was allocated for: the size, alignment and memory types every image bound to it
    /// fits.
    pub requirements: vk::MemoryRequirements,
    device: Arc<Device>,
}

impl SharedMemory {
    /// Device-local memory meeting `requirements` (the largest size and alignment of the images
    /// to be bound to it, the memory types all of them accept).
    pub fn new(device: &Arc<Device>, name: &str, requirements: vk::MemoryRequirements) -> VkResult<Arc<SharedMemory>> {
        let allocation = allocate_gpu_only(device, name, requirements)?;
        Ok(Arc::new(SharedMemory { allocation: Some(allocation), requirements, device: device.clone() }))
    }

    /// The memory and the offset images are bound at.
    pub fn binding(&self) -> (vk::DeviceMemory, u64) {
        match &self.allocation {
            // SAFETY: only the handle is read; the allocation stays live until this owner drops,
            // after every image bound to it (each holds the `Arc`).
            Some(a) => (unsafe { a.memory() }, a.offset()),
            None => (vk::DeviceMemory::null(), 0),
        }
    }
}

/// Device-local memory for `requirements`, sub-allocated by gpu-allocator: what an image of its
/// own and a block of shared memory are both bound to (at the allocation's offset).
pub(super) fn allocate_gpu_only(
    device: &Device,
    name: &str,
    requirements: vk::MemoryRequirements,
) -> VkResult<Allocation> {
    device
        .allocator()
        .allocate(&AllocationCreateDesc {
            name,
            requirements,
            location: MemoryLocation::GpuOnly,
            linear: false,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })
        .map_err(|source| VkError::Alloc { name: name.to_string(), source })
}

impl Drop for SharedMemory {
    fn drop(&mut self) {
        if let Some(allocation) = self.allocation.take() {
            self.device.retire(Retired::Memory(allocation));
        }
    }
}
