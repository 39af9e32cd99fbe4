//! What one frame in flight owns: its command buffer, fence, uniforms and timestamp queries.

use super::gpu_types::FrameUniforms;
use crate::vk::command::{CommandPool, Fence, Semaphore};
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::query::TimestampQueries;
use crate::vk::{Buffer, BufferDesc, Device, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// Timestamp spans per frame: passes and their children, with room to spare.
const SPANS_PER_FRAME: u32 = 128;

pub struct FrameResources {
    pub cmd: vk::CommandBuffer,
    pub pool: CommandPool,
    /// Signalled when this slot's last submission has finished.
    pub fence: Fence,
    /// Signalled by the swapchain when the image this frame presents to may be written.
    pub image_available: Semaphore,
    pub uniforms: Buffer,
    pub set: vk::DescriptorSet,
    pub timestamps: Option<TimestampQueries>,
    /// The device frame number last submitted from this slot (0: never).
    pub submitted: u64,
}

impl FrameResources {
    pub fn new(
        device: &Arc<Device>,
        index: usize,
        layout: &DescriptorSetLayout,
        descriptors: &DescriptorPool,
    ) -> VkResult<Self> {
        let pool = CommandPool::new(device, &format!("frame {index}"), vk::CommandPoolCreateFlags::TRANSIENT)?;
        let cmd = pool.allocate(&format!("frame {index}"))?;
        let uniforms = Buffer::new(
            device,
            &BufferDesc {
                name: &format!("frame {index} uniforms"),
                size: std::mem::size_of::<FrameUniforms>() as u64,
                usage: vk::BufferUsageFlags::UNIFORM_BUFFER,
                location: MemoryLocation::CpuToGpu,
            },
        )?;
        let set = descriptors.allocate(layout, &format!("frame {index}"))?;
        update_set(device, set, &[Write::UniformBuffer { binding: 0, buffer: uniforms.raw, range: uniforms.size }]);
        Ok(FrameResources {
            cmd,
            pool,
            fence: Fence::new(device, &format!("frame {index}"), true)?,
            image_available: Semaphore::new(device, &format!("frame {index} image available"))?,
            uniforms,
            set,
            timestamps: TimestampQueries::new(device, &format!("frame {index} timestamps"), SPANS_PER_FRAME)?,
            submitted: 0,
        })
    }
}
