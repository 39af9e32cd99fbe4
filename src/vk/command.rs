//! Command pools and one-shot submissions (uploads, readback, tests).

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkResult};
use ash::vk;
use std::sync::Arc;

/// A command pool on the graphics queue family; one owner.
pub struct CommandPool {
    pub raw: vk::CommandPool,
    device: Arc<Device>,
}

impl CommandPool {
    pub fn new(device: &Arc<Device>, name: &str, flags: vk::CommandPoolCreateFlags) -> VkResult<CommandPool> {
        let info = vk::CommandPoolCreateInfo::default().queue_family_index(device.queue_family).flags(flags);
        // SAFETY: plain creation on a live device.
        let raw = unsafe { device.raw.create_command_pool(&info, None) }.call("vkCreateCommandPool")?;
        device.set_name(raw, name);
        Ok(CommandPool { raw, device: device.clone() })
    }

    pub fn allocate(&self, name: &str) -> VkResult<vk::CommandBuffer> {
        let info = vk::CommandBufferAllocateInfo::default()
            .command_pool(self.raw)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        // SAFETY: the pool is externally synchronised by its single owner.
        let cmd = unsafe { self.device.raw.allocate_command_buffers(&info) }.call("vkAllocateCommandBuffers")?[0];
        self.device.set_name(cmd, name);
        Ok(cmd)
    }
}

impl Drop for CommandPool {
    fn drop(&mut self) {
        // Destroying the pool frees its command buffers.
        self.device.retire(Retired::CommandPool(self.raw));
    }
}

/// A fence; one owner.
pub struct Fence {
    pub raw: vk::Fence,
    device: Arc<Device>,
}

impl Fence {
    pub fn new(device: &Arc<Device>, name: &str, signaled: bool) -> VkResult<Fence> {
        let flags = if signaled { vk::FenceCreateFlags::SIGNALED } else { vk::FenceCreateFlags::empty() };
        // SAFETY: plain creation on a live device.
        let raw = unsafe { device.raw.create_fence(&vk::FenceCreateInfo::default().flags(flags), None) }
            .call("vkCreateFence")?;
        device.set_name(raw, name);
        Ok(Fence { raw, device: device.clone() })
    }

    pub fn wait(&self) -> VkResult<()> {
        // SAFETY: waiting on a live fence.
        unsafe { self.device.raw.wait_for_fences(&[self.raw], true, u64::MAX) }.call("vkWaitForFences")
    }

    pub fn reset(&self) -> VkResult<()> {
        // SAFETY: the fence is not part of a pending submission (waited first).
        unsafe { self.device.raw.reset_fences(&[self.raw]) }.call("vkResetFences")
    }
}

impl Drop for Fence {
    fn drop(&mut self) {
        self.device.retire(Retired::Fence(self.raw));
    }
}

/// A binary semaphore; one owner.
pub struct Semaphore {
    pub raw: vk::Semaphore,
    device: Arc<Device>,
}

impl Semaphore {
    pub fn new(device: &Arc<Device>, name: &str) -> VkResult<Semaphore> {
        // SAFETY: plain creation on a live device.
        let raw = unsafe { device.raw.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
            .call("vkCreateSemaphore")?;
        device.set_name(raw, name);
        Ok(Semaphore { raw, device: device.clone() })
    }
}

impl Drop for Semaphore {
    fn drop(&mut self) {
        self.device.retire(Retired::Semaphore(self.raw));
    }
}

/// Records commands with `record`, submits them and waits for them to finish. For set-up work
/// (uploads, readback, tests), never the per-frame path.
pub fn submit_and_wait<T>(
    device: &Arc<Device>,
    name: &str,
    record: impl FnOnce(vk::CommandBuffer) -> VkResult<T>,
) -> VkResult<T> {
    let pool = CommandPool::new(device, name, vk::CommandPoolCreateFlags::TRANSIENT)?;
    let cmd = pool.allocate(name)?;
    let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
    // SAFETY: a fresh command buffer from a pool only this function uses.
    unsafe { device.raw.begin_command_buffer(cmd, &begin) }.call("vkBeginCommandBuffer")?;
    let value = record(cmd)?;
    unsafe { device.raw.end_command_buffer(cmd) }.call("vkEndCommandBuffer")?;
    let fence = Fence::new(device, name, false)?;
    let cmd_info = vk::CommandBufferSubmitInfo::default().command_buffer(cmd);
    let submit = vk::SubmitInfo2::default().command_buffer_infos(std::slice::from_ref(&cmd_info));
    // SAFETY: the queue is used from one thread at a time (the renderer's).
    unsafe { device.raw.queue_submit2(device.queue, &[submit], fence.raw) }.call("vkQueueSubmit2")?;
    fence.wait()?;
    Ok(value)
}
